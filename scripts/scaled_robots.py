#!/usr/bin/env python3
"""The default scenario with scaled or modified copies of the robot, in the in-process loop.

Each robot is made by ``wheelleg_description.scaling.scale_urdf`` (lengths x s, masses
x s^3, inertias x s^5, efforts x s^4; optionally a heavier torso or other link lengths)
and run with nothing else changed: config/*.yaml as they are, every size-dependent value
derived from its URDF. Prints one column per robot: fell, speed errors, the jumps
(asked / got, or rejected with the reason), flight pitch, peak torques against the
limits, peak leg force against f_z_max. It checks nothing (the tests do:
wheelleg_control/test/test_scaled_robots.py).

  .venv/bin/python scripts/scaled_robots.py                 # 1.0, 0.7, 1.3, 0.5
  .venv/bin/python scripts/scaled_robots.py 0.6 1.5 1.0:torso=1.5 1.0:thigh=1.2,shank=0.8
  .venv/bin/python scripts/scaled_robots.py my_robot.urdf     # any URDF file (checked first)
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for package in ("wheelleg_common", "wheelleg_sim", "wheelleg_planner", "wheelleg_control"):
    sys.path.insert(0, str(ROOT / package))

from wheelleg_eval.robot_check import describe  # noqa: E402
from wheelleg_eval.scaled_run import run_robot, run_urdf  # noqa: E402


def parse_robot(text: str) -> tuple[float, dict[str, float]]:
    """'S' or 'S:torso=K,thigh=A,shank=B' -> (s, options)."""
    scale, _, rest = text.partition(":")
    options = {}
    for item in filter(None, rest.split(",")):
        key, _, value = item.partition("=")
        options[{"torso": "torso_mass"}.get(key, key)] = float(value)
    return float(scale), options


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("robots", nargs="*", default=["1.0", "0.7", "1.3", "0.5"],
                        help="S, S:torso=K,thigh=A,shank=B or a URDF file "
                             "(default 1.0 0.7 1.3 0.5)")
    parser.add_argument("--json", type=Path, help="write the figures as JSON")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for text in args.robots:
            if text.endswith(".urdf"):
                try:
                    describe(Path(text).read_text(), text)
                except (OSError, ValueError, KeyError, RuntimeError) as exc:
                    print(f"--- robot {text} ---\nrefused: {exc}", file=sys.stderr)
                    return 2
                result = run_urdf(Path(text))
            else:
                s, options = parse_robot(text)
                result = run_robot(s, Path(tmp), **options)
            rows.append((text, result))
            print(f"--- robot {text} ---")
            print(result.text())
            sys.stdout.flush()
    if args.json:
        args.json.write_text(json.dumps({t: r.figures for t, r in rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
