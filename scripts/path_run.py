#!/usr/bin/env python3
"""The path scenario in the in-process loop (no DDS): the path follower on the
controller's odometry, judged from the simulator's ground truth. Prints per lap the
cross-track error (median, max), the odometry's position and heading error at the lap's
end, and the planner's answer to each jump (config/path_follower.yaml).

Usage: .venv/bin/python scripts/path_run.py [--duration S]
"""

from __future__ import annotations

import argparse
import sys

from wheelleg_eval.path_run import run_path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="sim time [s] (default: config/path_follower.yaml duration)")
    args = parser.parse_args(argv)
    r = run_path(duration=args.duration)
    print(f"{'lap':>3} {'end s':>7} {'cross med m':>11} {'cross max m':>11} "
          f"{'odom err m':>10} {'heading mrad':>12}")
    for lap in r.laps:
        print(f"{lap.lap:>3} {lap.end_time:7.2f} {lap.cross_track_median:11.3f} "
              f"{lap.cross_track_max:11.3f} {lap.odometry_error:10.3f} "
              f"{lap.heading_error * 1000:+12.1f}")
    for answer in r.jumps:
        print("jump:", answer[:160])
    print(f"completed {r.completed}, fell {r.fell}, {r.travelled:.2f} m driven, "
          f"{r.box_touches} ticks touching a box, whole run cross-track median "
          f"{r.cross_track_median:.3f} m, max {r.cross_track_max:.3f} m")
    return 0 if r.completed and not r.fell else 1


if __name__ == "__main__":
    sys.exit(main())
