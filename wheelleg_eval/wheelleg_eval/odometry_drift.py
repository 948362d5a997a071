"""The controller's odometry (wheelleg_control.robot_odometry, what ``odom`` and /tf carry)
against the simulator's ground truth, over an in-process run.

Frames: odom starts at the torso CoM's start with the first estimate's yaw; ground truth
is shifted to the same start (the simulator's world starts at the robot's start with yaw
0), so that the two are comparable without alignment. Drift per metre: the final
position error over the distance the torso travelled (ground truth, in the plane);
per jump: how much the position error grew from 0.1 s before takeoff to 0.3 s after
touchdown (the estimator's wheel contact), the flight's IMU-integrated speed and the
landing's slip.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.rotations import quat_to_rpy
from wheelleg_common.scenario import Scenario
from wheelleg_control.odometry import NO_NOISE
from wheelleg_control.robot_odometry import RobotOdometry
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig

#: Before takeoff and after touchdown, the window of a jump's drift [s].
JUMP_WINDOW = (0.1, 0.3)


@dataclass(frozen=True)
class OdometryDrift:
    """Figures of one run (positions [m], headings [rad])."""

    travelled: float  # distance the torso travelled in the plane (ground truth) [m]
    final_error: float  # |odometry - truth| at the end [m]
    max_error: float  # largest |odometry - truth| [m]
    along_track_error: float  # the final error along the true heading [m], signed
    heading_error: float  # odometry heading - true yaw at the end [rad]
    jump_errors: tuple[float, ...]  # growth of |odometry - truth| over each jump [m]
    final_sigma: float  # sqrt of the odometry covariance's x-y trace at the end [m]
    heading_sigma: float  # sqrt of its heading variance at the end [rad]

    @property
    def per_metre(self) -> float:
        """final_error / travelled [m/m]."""
        return self.final_error / self.travelled if self.travelled > 0.0 else math.nan


def measure(scenario: Scenario, config: LoopConfig | None = None, speed: float = 0.0,
            yaw_rate: float = 0.0, noise=None) -> OdometryDrift:
    """Run ``scenario`` (with a constant velocity command (speed [m/s], yaw_rate [rad/s])
    at t = 0 if either is given) and measure the odometry against ground truth;
    ``noise``: the odometry's error model for the covariances (default none)."""
    config = config or LoopConfig.from_files()
    loop = InProcessLoop(config)
    odometry = RobotOdometry(noise or NO_NOISE, 50.0)
    rows: list[tuple[float, ...]] = []  # t, truth x, y, yaw, odom x, y, heading, in flight
    start: list[np.ndarray] = []

    def on_tick(state, reference, out) -> None:
        position = np.asarray(state.base_position[:2], dtype=float)
        if not start:
            start.append(position)
        odometry.update(out.estimate)
        x, y, _, _, _, heading = odometry.pose
        true_yaw = quat_to_rpy(state.base_orientation)[2]
        flight = not any(out.estimate.contact)
        rows.append((out.estimate.time, *(position - start[0]), true_yaw, x, y, heading,
                     float(flight)))

    try:
        if speed or yaw_rate:
            loop.planner.set_velocity_command(speed, yaw_rate, 0.0)
        loop.run(scenario, on_tick)
    finally:
        loop.close()
    a = np.array(rows)
    t, truth, odom = a[:, 0], a[:, 1:3], a[:, 4:6]
    error = np.hypot(*(odom - truth).T)
    steps = np.diff(truth, axis=0)
    end_yaw = a[-1, 3]
    d = odom[-1] - truth[-1]
    cov = odometry.planar.covariance
    return OdometryDrift(
        travelled=float(np.hypot(*steps.T).sum()), final_error=float(error[-1]),
        max_error=float(error.max()),
        along_track_error=float(d[0] * math.cos(end_yaw) + d[1] * math.sin(end_yaw)),
        heading_error=math.remainder(a[-1, 6] - end_yaw, math.tau),
        jump_errors=tuple(_jump_errors(t, a[:, 7] > 0.5, error)),
        final_sigma=math.sqrt(cov[0][0] + cov[1][1]), heading_sigma=math.sqrt(cov[2][2]))


def with_imu(config: LoopConfig, model: str, seed: int) -> LoopConfig:
    """``config`` with the simulator's IMU error model and noise seed."""
    return dataclasses.replace(config, sim=dataclasses.replace(
        config.sim, imu_noise_model=model, noise_seed=seed))


def _jump_errors(t: np.ndarray, flight: np.ndarray, error: np.ndarray) -> list[float]:
    """Growth of the error over each flight (runs of ``flight`` longer than 50 ms)."""
    out = []
    edges = np.flatnonzero(np.diff(flight.astype(int)))
    for up, down in zip(edges[::2], edges[1::2]):
        if not flight[up + 1] or t[down] - t[up] < 0.05:
            continue
        before = np.searchsorted(t, t[up] - JUMP_WINDOW[0])
        after = min(np.searchsorted(t, t[down] + JUMP_WINDOW[1]), len(t) - 1)
        out.append(float(error[after] - error[before]))
    return out
