#!/usr/bin/env python3
"""The default scenario with scaled or modified copies of the robot, in the in-process loop.

Each robot is made by ``wheelleg_description.scaling.scale_urdf`` (lengths x s, masses
x s^3, inertias x s^5, efforts x s^4; optionally a heavier torso or other link lengths)
and run with nothing else changed: config/*.yaml as they are, every size-dependent value
derived from its URDF. Prints one column per robot: fell, speed errors, the jumps
(asked / got, or rejected with the reason), flight pitch, peak torques against the
limits, peak leg force against f_z_max. It checks nothing (the tests do:
wheelleg_control/test/test_scaled_robots.py). The robots run as tasks of Dask distributed
(wheelleg_eval.engine): a local cluster of --jobs workers, or --scheduler ADDR; the
columns print in the order given.

  .venv/bin/python scripts/scaled_robots.py                 # 1.0, 0.7, 1.3, 0.5
  .venv/bin/python scripts/scaled_robots.py 0.6 1.5 1.0:torso=1.5 1.0:thigh=1.2,shank=0.8
  .venv/bin/python scripts/scaled_robots.py my_robot.urdf     # any URDF file (checked first)
  .venv/bin/python scripts/scaled_robots.py --scheduler tcp://10.0.0.5:8786 0.5 0.7 1.3
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from wheelleg_eval.engine import CaseEngine, EngineError, LostCase, add_engine_arguments
from wheelleg_eval.robot_check import describe
from wheelleg_eval.scaled_run import RobotCase, run_robot_case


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
    add_engine_arguments(parser, "robots")
    args = parser.parse_args()
    cases = []
    for text in args.robots:
        if text.endswith(".urdf"):
            try:
                urdf_text = Path(text).read_text()
                describe(urdf_text, text)
            except (OSError, ValueError, KeyError, RuntimeError) as exc:
                print(f"--- robot {text} ---\nrefused: {exc}", file=sys.stderr)
                return 2
            cases.append((text, RobotCase(text, urdf_text=urdf_text)))
        else:
            s, options = parse_robot(text)
            cases.append((text, RobotCase(text, s, tuple(sorted(options.items())))))
    workers = 0 if args.scheduler is None and len(cases) == 1 else min(args.jobs, len(cases))
    try:
        with CaseEngine(args.scheduler, workers) as engine:
            results = engine.run(run_robot_case, cases)
    except EngineError as error:
        print(f"scaled_robots: {error}", file=sys.stderr)
        return 2
    lost = False
    for text, _ in cases:
        print(f"--- robot {text} ---")
        if isinstance(results[text], LostCase):
            print(f"lost: {results[text].reason}")
            lost = True
        else:
            print(results[text].text())
    if args.json:
        args.json.write_text(json.dumps({t: r.figures for t, r in results.items()
                                         if not isinstance(r, LostCase)}, indent=1))
    return 1 if lost else 0


if __name__ == "__main__":
    sys.exit(main())
