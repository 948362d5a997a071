"""The battery's questions to the jump planner: the jump requests of its script, and
what the planner's speed reference does after a command (asked beforehand, on a
planner of its own, to time a case's events)."""

from __future__ import annotations

import numpy as np

from wheelleg_description.robot_model import RobotModel
from wheelleg_eval.in_process_loop import LoopConfig
from wheelleg_planner.planner import JumpPlanner, JumpRequest

#: Sampling step of the reference when timing it [s].
_STEP = 1e-3
#: The longest speed ramp looked for [s].
_LONGEST_RAMP = 20.0


def new_planner(config: LoopConfig) -> JumpPlanner:
    """A planner as the in-process loop makes it, for asking it things beforehand."""
    return JumpPlanner(config.planner, RobotModel.from_file(config.urdf))


def ramp_time(speed: float, config: LoopConfig) -> float:
    """When the planner's reference reaches ``speed`` [m/s] after 0 -> speed at t = 0
    [s] (sampled every 1 ms, to 20 s)."""
    planner = new_planner(config)
    planner.set_velocity_command(speed, 0.0, 0.0)
    for t in np.arange(0.0, _LONGEST_RAMP, _STEP):
        sample = planner.reference.sample(float(t))
        if abs(sample.forward_speed - speed) < 1e-9 and sample.forward_acceleration == 0.0:
            return float(t)
    raise ValueError(f"the planner's speed reference does not reach {speed} m/s in 20 s")


def axle_travel(speed: float, t: float, config: LoopConfig) -> float:
    """Distance [m] the reference speed covers from 0 to ``t`` [s] after a 0 -> ``speed``
    [m/s] command at 0."""
    planner = new_planner(config)
    planner.set_velocity_command(speed, 0.0, 0.0)
    times = np.arange(0.0, t, _STEP)
    return float(np.sum([planner.reference.sample(x).forward_speed for x in times]) * _STEP)


def jump_request(*, h_pt: float | None = None, top: float | None = None,
                 distance: float = 0.0, depth: float = 0.0) -> JumpRequest:
    """A JumpRequest for an explicit wheel clearance ``h_pt`` [m] (a jump at once, no
    obstacle: obstacle_height 0) or for an obstacle ``top`` [m] high, ``distance`` [m]
    ahead and ``depth`` [m] deep (timed; wheel_clearance 0: the planner chooses H_pt)."""
    timed = top is not None
    return JumpRequest(obstacle_height=top if timed else 0.0, has_distance=timed,
                       distance_to_obstacle=distance, obstacle_depth=depth,
                       wheel_clearance=0.0 if timed else h_pt)
