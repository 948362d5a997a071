"""Closed loop, in-process: the yaw-rate command turns the robot (yaw_control.py), the legs
stay together (leg_symmetry.py) and it leans into the turn (roll_balance.py). Judged from
the simulator's ground truth. Before these (measured on main): 1.5 m/s at 0.5 rad/s gave
0.001 rad/s with the axles up to 0.45 m apart; 2 m/s at 0.75 rad/s fell."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelleg_common.rotations import quat_to_rows
from wheelleg_common.scenario import Scenario
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig

G = 9.81


def _turn(speed: float, yaw_rate: float, duration: float) -> dict[str, np.ndarray]:
    """Ground truth per tick: t, yaw rate (world z), roll, axles' x gap in the torso frame."""
    loop = InProcessLoop(LoopConfig.from_files())
    rows: list[tuple[float, float, float, float]] = []

    def on_tick(state, ref, out) -> None:
        r = quat_to_rows(state.base_orientation)
        x_axis = (r[0], r[3], r[6])  # torso x in the world
        left, right = state.wheel_centers  # LEG_SIDES order
        gap = sum(a * (p - q) for a, p, q in zip(x_axis, right, left))
        roll = math.atan2(r[7], r[8])
        rows.append((state.time, float(state.base_angular_velocity[2]), roll, gap))

    try:
        loop.planner.set_velocity_command(speed, yaw_rate, 0.0)
        loop.run(Scenario(duration, (), ()), on_tick)
    finally:
        loop.close()
    t, w, roll, gap = np.array(rows).T
    return {"t": t, "yaw_rate": w, "roll": roll, "gap": gap}


@pytest.mark.parametrize("speed, yaw_rate", [(0.0, 1.0), (1.0, 0.75)])
def test_yaw_rate_follows_the_command(speed, yaw_rate):
    """After the speed ramp, the mean yaw rate is within 10 % of the command, the axles
    stay within 5 cm of each other along the torso's x, and the robot leans into the turn
    by about atan(v w / g) (0.076 rad at 1 m/s, 0.75 rad/s)."""
    duration = 5.0
    a = _turn(speed, yaw_rate, duration)
    steady = a["t"] > duration - 1.5
    mean_rate = float(np.mean(a["yaw_rate"][steady]))
    print(f"v {speed} m/s, w {yaw_rate} rad/s: yaw rate {mean_rate:.3f} rad/s, max axle gap "
          f"{np.max(np.abs(a['gap'])) * 100:.1f} cm, roll {np.mean(a['roll'][steady]):.3f} rad")
    assert mean_rate == pytest.approx(yaw_rate, rel=0.10)
    assert np.max(np.abs(a["gap"])) < 0.05
    lean = -math.atan(speed * yaw_rate / G)
    assert np.mean(a["roll"][steady]) == pytest.approx(lean, abs=0.03)


def test_controller_ground_matches_the_simulators():
    """config/controller.yaml's ground (friction, gravity) is config/sim.yaml's world by
    default: the QP's friction cone is a share of the real coefficient."""
    config = LoopConfig.from_files()
    assert config.controller.ground_friction == config.sim.ground_friction
    assert config.controller.gravity == config.sim.gravity
