"""wheelleg_control.odometry against the simulator's ground truth in the in-process loop:
the paper scenario, and a turn."""

from __future__ import annotations

import numpy as np

from wheelleg_common.scenario import Scenario
from wheelleg_control.odometry import PlanarOdometry
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig, load_scenario


def _odometry_error(scenario: Scenario, speed: float = 0.0, yaw_rate: float = 0.0,
                    ) -> tuple[float, float]:
    """(largest distance [m] between the odometry of the controller's estimate and the
    torso's true path in the plane from its start, distance from the start at the end [m])
    over an in-process run (ideal sensors)."""
    loop = InProcessLoop(LoopConfig.from_files())
    odo = PlanarOdometry()
    errors: list[float] = []
    start: list[np.ndarray] = []
    truth = np.zeros(2)

    def on_tick(state, reference, out) -> None:
        nonlocal truth
        if not start:
            start.append(np.asarray(state.base_position[:2], dtype=float))
        truth = np.asarray(state.base_position[:2], dtype=float) - start[0]
        e = out.estimate
        x, y = odo.update(e.time, e.forward_speed, e.yaw)
        errors.append(float(np.hypot(truth[0] - x, truth[1] - y)))

    try:
        if speed or yaw_rate:
            loop.planner.set_velocity_command(speed, yaw_rate, 0.0)
        loop.run(scenario, on_tick)
    finally:
        loop.close()
    return max(errors), float(np.hypot(*truth))


def test_follows_ground_truth_through_the_paper_scenario():
    """The paper scenario (0 -> 2 m/s, two 0.45 m jumps, 9 s: ~14.9 m straight ahead):
    the odometry ends within 5 mm of the torso's true position (measured 1.2 mm: the
    flights' IMU-integrated speed included)."""
    error, travelled = _odometry_error(load_scenario())
    print(f"paper scenario: odometry off ground truth by at most {error * 1000:.1f} mm "
          f"over {travelled:.2f} m")
    assert travelled > 14.0
    assert error < 0.005


def test_follows_ground_truth_while_turning():
    """Turning at 0.5 rad/s while the speed ramps to 1 m/s (4 s; the torso ends 2.8 m from
    its start): within 0.12 m of the true path. It drifts (REP-105's odom): while the
    yaw rate ramps up the torso slides sideways at up to 0.08 m/s (ground truth), which
    the forward speed along the heading does not see (measured 81 mm; a wrong-signed
    heading or speed would be metres off)."""
    error, travelled = _odometry_error(Scenario(4.0, (), ()), speed=1.0, yaw_rate=0.5)
    print(f"turning: odometry off ground truth by at most {error * 1000:.1f} mm, "
          f"{travelled:.2f} m from the start")
    assert travelled > 1.5
    assert error < 0.12
