"""The path follower (wheelleg_navigation) in the in-process loop: it gets the controller's
odometry (wheelleg_control.robot_odometry, what ``odom`` carries) at the odometry rate and
commands the planner as its node does over DDS; the simulator's ground truth measures
how well the robot follows the path and how far its odometry drifts.

Frames: odom starts at the torso CoM's start (the world origin, heading +x); ground truth
is shifted to the same start, so the path (given in odom) is also where the robot should
be in the world. Cross-track error: the distance from the true torso CoM to the path, near
the follower's progress.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.params import config_dir, read_params_file
from wheelleg_common.rotations import quat_to_rpy
from wheelleg_common.scenario import Scenario
from wheelleg_common.settings import load_node_config
from wheelleg_control.node_config import ControllerNodeConfig
from wheelleg_control.robot_odometry import RobotOdometry
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig
from wheelleg_navigation.follower_config import PathFollowerConfig
from wheelleg_navigation.path_follower import PathFollower
from wheelleg_planner.planner import JumpRequest

#: Below this torso height the robot has fallen [m] (it stands at 0.85 m).
FALLEN_HEIGHT = 0.5


@dataclass(frozen=True)
class LapFigures:
    """One lap: where the odometry said it ended against where the robot was."""

    lap: int  # 1, 2, ...
    end_time: float  # sim time the odometry crossed the lap's end [s]
    cross_track_median: float  # true |cross-track| over the lap [m]
    cross_track_max: float  # [m]
    odometry_error: float  # |odometry - truth| at the lap's end [m]
    heading_error: float  # odometry heading - true yaw at the lap's end [rad]


@dataclass(frozen=True, eq=False)
class PathRunResult:
    """A run along the path."""

    completed: bool  # the follower reached the goal
    fell: bool
    end_time: float  # [s]
    travelled: float  # true distance in the plane [m]
    laps: tuple[LapFigures, ...]
    jumps: tuple[str, ...]  # the planner's answer to each jump asked for
    box_touches: int  # control ticks with a contact between the robot and a box
    cross_track_median: float  # whole run [m]
    cross_track_max: float  # [m]
    samples: np.ndarray  # per tick: t, true x, y, yaw, odom x, y, heading, cross-track,
    #                      progress, true z (SAMPLE_COLUMNS)


#: The columns of PathRunResult.samples.
SAMPLE_COLUMNS = ("t", "x", "y", "yaw", "odom_x", "odom_y", "odom_heading", "cross_track",
                  "progress", "z")


def path_follower_config() -> PathFollowerConfig:
    """The follower's parameters of config/path_follower.yaml."""
    return load_node_config(PathFollowerConfig, "path_follower")


def path_world(config: LoopConfig) -> LoopConfig:
    """``config`` with the path scenario's boxes (config/path_follower.yaml, the simulator's
    section)."""
    world = read_params_file(config_dir() / "path_follower.yaml", "simulator")
    boxes = {key.split(".", 1)[1]: tuple(float(v) for v in value)
             for key, value in world.items() if key.startswith("world.obstacle_")}
    return dataclasses.replace(config, sim=dataclasses.replace(config.sim, **boxes))


def run_path(follower_config: PathFollowerConfig | None = None,
             config: LoopConfig | None = None, duration: float | None = None
             ) -> PathRunResult:
    """Follow the configured path in the world of ``config`` (default: the project's files
    with the path scenario's box) for ``duration`` s of sim time (default: the config's)."""
    import pybullet as pb

    fc = follower_config or path_follower_config()
    config = config or path_world(LoopConfig.from_files())
    duration = fc.duration if duration is None else duration
    path = fc.square.path()
    if path is None:
        raise ValueError("square.side is 0: no path to follow in-process")
    follower = PathFollower(path, fc.pursuit, fc.jumps, fc.square.laps)
    controller = load_node_config(ControllerNodeConfig, "controller")
    odom_rate = controller.odom_rate
    odometry = RobotOdometry(controller.odom, odom_rate)
    loop = InProcessLoop(config)
    period = 1.0 / config.control_rate
    every = max(1, round(config.control_rate / odom_rate))
    rows: list[tuple[float, ...]] = []  # t, true x, y, yaw, odom x, y, heading, cross, s, z
    laps: list[LapFigures] = []
    answers: list[str] = []
    touches = [0]
    start: list[np.ndarray] = []
    tick = [0]

    def on_tick(state, reference, out) -> None:
        t = out.estimate.time
        odometry.update(out.estimate)
        position = np.asarray(state.base_position[:2], dtype=float)
        if not start:
            start.append(position)
        truth = position - start[0]
        true_yaw = quat_to_rpy(state.base_orientation)[2]
        x, y, _, _, _, heading = odometry.pose
        if tick[0] % every == 0:
            lap = follower.lap
            step = follower.step(t, x, y, heading, out.estimate.forward_speed)
            loop.planner.set_velocity_command(step.forward_speed, step.yaw_rate, t + period)
            if step.jump is not None:
                j = step.jump
                decision = loop.planner.request_jump(JumpRequest(
                    j.obstacle_height, True, step.distance_to_obstacle, step.obstacle_depth,
                    wheel_clearance=j.wheel_clearance), t + period)
                answers.append(f"t {t:.2f} s, {step.distance_to_obstacle:.2f} m ahead: "
                               + ("accepted" if decision.accepted else "rejected")
                               + f" ({decision.reason})")
                if not decision.accepted:
                    follower.jump_refused(decision.reason)
            if follower.lap > lap:
                laps.append(_lap(follower.lap, follower.lap_length, t, rows, truth, true_yaw,
                                 (x, y, heading)))
        tick[0] += 1
        near = path.closest(*truth, follower.progress - 2.0, follower.progress + 2.0)
        rows.append((t, *truth, true_yaw, x, y, heading, near.distance, follower.progress,
                     state.base_position[2]))
        for box in loop.world.obstacle_ids:
            if pb.getContactPoints(bodyA=loop.world.robot_id, bodyB=box,
                                   physicsClientId=loop.world.client_id):
                touches[0] += 1

    try:
        loop.run(Scenario(duration, (), ()), on_tick)
    finally:
        loop.close()
    a = np.array(rows)
    steps = np.diff(a[:, 1:3], axis=0)
    return PathRunResult(
        completed=follower.done, fell=bool(np.min(a[:, 9]) < FALLEN_HEIGHT),
        end_time=float(a[-1, 0]), travelled=float(np.hypot(*steps.T).sum()),
        laps=tuple(laps), jumps=tuple(answers), box_touches=touches[0],
        cross_track_median=float(np.median(a[:, 7])), cross_track_max=float(np.max(a[:, 7])),
        samples=a)


def _lap(lap: int, lap_length: float, t: float, rows: list[tuple[float, ...]],
         truth: np.ndarray, true_yaw: float, pose: tuple[float, float, float]) -> LapFigures:
    """The figures of lap ``lap`` (its rows: progress within the lap's arc length)."""
    a = np.array(rows)
    s = a[:, 8]
    cross = a[(s >= (lap - 1) * lap_length) & (s < lap * lap_length), 7]
    return LapFigures(lap, t, float(np.median(cross)), float(np.max(cross)),
                      float(math.hypot(pose[0] - truth[0], pose[1] - truth[1])),
                      math.remainder(pose[2] - true_yaw, math.tau))
