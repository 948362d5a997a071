#!/usr/bin/env python3
"""Fly timed jumps over boxes in the in-process loop and measure the wheels' clearance.

For each (speed, box top, box depth): the robot ramps to the speed, a box stands
``--ahead`` m beyond where the wheels are when the speed has settled, and the planner gets
a JumpCommand-like JumpRequest with the box's top, depth and distance (it chooses H_pt and
times the takeoff). From the simulator's ground truth (both wheel axles, every control
tick from the command to 1 s after touchdown) the smallest distance between a wheel disc
and the box in the sagittal plane is measured, and PyBullet's contact points tell whether
the robot touched the box. Prints one row per case; checks nothing.

    .venv/bin/python scripts/jump_boxes.py                      # the default grid (~1 min)
    .venv/bin/python scripts/jump_boxes.py --speeds 2.0 --tops 0.3 --depths 0.2
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys

import numpy as np
import pybullet as pb

from wheelleg_description.robot_model import RobotModel
from wheelleg_common.scenario import Scenario
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig
from wheelleg_planner.planner import JumpPlanner, JumpRequest


def fly(speed: float, top: float, depth: float, ahead: float) -> dict:
    """One case; returns the decision and the measurements."""
    base = LoopConfig.from_files()
    settle = speed / base.planner.max_forward_acceleration + (
        base.planner.max_forward_acceleration / base.planner.max_forward_jerk) + 0.3
    # where the wheels are when the speed has settled: the ramp's distance (trapezoid)
    robot = RobotModel.from_file(base.urdf)
    probe = JumpPlanner(base.planner, robot)
    probe.set_velocity_command(speed, 0.0, 0.0)
    ts = np.arange(0.0, settle, 1e-3)
    v = np.array([probe.sample(t).forward_speed for t in ts])
    travelled = float(np.sum(0.5 * (v[1:] + v[:-1])) * 1e-3)
    box_x = base.sim.initial_wheel_x + travelled + ahead
    config = dataclasses.replace(base, sim=dataclasses.replace(
        base.sim, obstacle_x=(box_x,), obstacle_depth=(depth,), obstacle_width=(1.0,),
        obstacle_height=(top,)))
    loop = InProcessLoop(config)
    R = robot.wheel_radius
    decision = None
    rows: list[tuple[float, float, float, float, float]] = []
    touches: list[float] = []

    def on_tick(state, reference, out) -> None:
        nonlocal decision
        if decision is None and state.time >= settle:
            wheel_x = float(np.mean(state.wheel_centers[:, 0]))
            decision = loop.planner.request_jump(
                JumpRequest(top, True, box_x - wheel_x, depth), state.time)
        if decision is not None:
            (lx, _, lz), (rx, _, rz) = state.wheel_centers
            rows.append((state.time, lx, lz, rx, rz))
        if pb.getContactPoints(bodyA=loop.world.robot_id, bodyB=loop.world.obstacle_ids[0],
                               physicsClientId=loop.world.client_id):
            touches.append(state.time)

    plan_end = settle + 5.0 + 2.0
    try:
        trace = loop.run(Scenario(plan_end, (0.0,), (speed,)), on_tick=on_tick).arrays()
    finally:
        loop.close()
    result = {"decision": decision, "touches": touches, "fell": bool(np.min(trace["z"]) < 0.5)}
    if decision is None or not decision.accepted:
        return result
    plan = decision.plan
    r = np.array(rows)
    window = (r[:, 0] >= plan.t_start) & (r[:, 0] <= plan.touchdown_time + 1.0)
    gaps = []
    for x, z in ((r[window, 1], r[window, 2]), (r[window, 3], r[window, 4])):
        dx = np.maximum(np.maximum(box_x - x, x - (box_x + depth)), 0.0)
        dz = np.maximum(z - top, 0.0)
        gaps.append(np.hypot(dx, dz) - R)
    gap = np.minimum(*gaps)
    i = int(np.argmin(gap))
    over = (r[window, 1] > box_x) & (r[window, 1] < box_x + depth)
    above = (np.min(r[window, 2][over]) - R - top) if over.any() else math.nan
    result.update(clearance=float(gap[i]), at=float(r[window, 0][i] - plan.liftoff_time),
                  above=float(above), H_pt=plan.keys.obstacle_height)
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--speeds", type=float, nargs="+", default=[1.5, 2.0, 2.5])
    parser.add_argument("--tops", type=float, nargs="+", default=[0.25, 0.30, 0.35, 0.40, 0.45])
    parser.add_argument("--depths", type=float, nargs="+", default=[0.1, 0.2, 0.3])
    parser.add_argument("--ahead", type=float, default=3.5,
                        help="box near edge beyond the wheels when the speed has settled [m]")
    args = parser.parse_args(argv)
    print("speed  top   depth  answer    H_pt   clearance (at s after liftoff)  "
          "over-top  contacts  fell")
    for speed in args.speeds:
        for top in args.tops:
            for depth in args.depths:
                res = fly(speed, top, depth, args.ahead)
                d = res["decision"]
                if d is None:
                    print(f"{speed:4.2f}  {top:4.2f}  {depth:4.2f}   no command")
                    continue
                if not d.accepted:
                    print(f"{speed:4.2f}  {top:4.2f}  {depth:4.2f}   rejected: {d.reason}")
                    continue
                print(f"{speed:4.2f}  {top:4.2f}  {depth:4.2f}   accepted  {res['H_pt']:.3f}  "
                      f"{res['clearance']:+.3f} m ({res['at']:.3f})"
                      f"            {res['above']:+.3f}    {len(res['touches']):4d}     "
                      f"{'yes' if res['fell'] else 'no'}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
