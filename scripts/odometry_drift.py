#!/usr/bin/env python3
"""The odometry (what ``odom`` and /tf carry) against ground truth in the in-process loop:
position drift per metre driven and per jump, heading drift, and the 1-sigma the
odometry's covariance gives for them (config/controller.yaml ``odom.*``).

Runs the paper scenario (config/scenario.yaml) and a turn (1 m/s at 0.5 rad/s, 8 s),
with ideal sensors and with the simulator's bmi088 IMU model for each --seed.

Usage: .venv/bin/python scripts/odometry_drift.py [--seed N ...]
"""

from __future__ import annotations

import argparse
import sys

from wheelleg_common.scenario import Scenario
from wheelleg_common.settings import load_node_config
from wheelleg_control.node_config import ControllerNodeConfig
from wheelleg_eval.in_process_loop import LoopConfig, load_scenario
from wheelleg_eval.odometry_drift import measure, with_imu


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, action="append", default=[], metavar="N",
                        help="noise seed of a bmi088 run (repeatable; default 7 and 8)")
    args = parser.parse_args(argv)
    noise = load_node_config(ControllerNodeConfig, "controller").odom
    base = LoopConfig.from_files()
    runs = [("ideal", base)] + [(f"bmi088 seed {s}", with_imu(base, "bmi088", s))
                                for s in (args.seed or [7, 8])]
    cases = [("paper", load_scenario(), 0.0, 0.0), ("turn", Scenario(8.0, (), ()), 1.0, 0.5)]
    print(f"{'case':<6} {'IMU':<16} {'driven m':>8} {'final mm':>9} {'mm/m':>6} "
          f"{'along mm':>8} {'max mm':>7} {'1sig mm':>7} {'head mrad':>9} {'1sig mrad':>9} "
          f"per-jump mm")
    for name, scenario, speed, yaw_rate in cases:
        for imu, config in runs:
            d = measure(scenario, config, speed, yaw_rate, noise)
            jumps = ", ".join(f"{e * 1000:+.1f}" for e in d.jump_errors) or "-"
            print(f"{name:<6} {imu:<16} {d.travelled:8.2f} {d.final_error * 1000:9.1f} "
                  f"{d.per_metre * 1000:6.2f} {d.along_track_error * 1000:+8.1f} "
                  f"{d.max_error * 1000:7.1f} {d.final_sigma * 1000:7.1f} "
                  f"{d.heading_error * 1000:+9.1f} {d.heading_sigma * 1000:9.1f} {jumps}",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
