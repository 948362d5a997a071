"""Which jumps the robot can fly (no rclpy): one jump's plan, or why not; the highest.

:func:`build_jump` plans a jump of wheel clearance H_pt (Eqs. 8-9, with the legs' mass
where ``whole_body_ballistics``) and checks it against the legs' reach, the grip and the
knee torque (validation.load_problem); :func:`highest_flyable_jump` is the highest H_pt
up to ``max_jump_height`` that passes (those rules only get harder with the height).
"""

from __future__ import annotations

from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.config import PlannerConfig
from wheelleg_planner.jump_plan import JumpPlan
from wheelleg_planner.obstacle_timing import CLEARANCE_RESOLUTION
from wheelleg_planner.validation import grip_acceleration_limit, load_problem


def build_jump(config: PlannerConfig, robot: RobotModel, H_pt: float, t: float
               ) -> JumpPlan | str:
    """The plan of a jump of wheel clearance ``H_pt`` [m] from ``t`` [s], or why the robot
    cannot fly it (reach, grip, knee torque)."""
    plan = JumpPlan.create(
        config.stand_height,
        config.liftoff_height,
        config.retracted_height,
        H_pt,
        config.gravity,
        config.buffer_dip,
        grip_acceleration_limit(config, robot),
        t,
        config.wheel_x,
        robot.leg_momentum_factor if config.whole_body_ballistics else 0.0,
    )
    problem = load_problem(plan, config, robot)
    return plan if problem is None else problem


def highest_flyable_jump(config: PlannerConfig, robot: RobotModel) -> float:
    """The highest H_pt [m] in [min_jump_height, max_jump_height] whose plan passes the
    reach, grip and torque rules (to CLEARANCE_RESOLUTION)."""
    low, high = config.min_jump_height, config.max_jump_height
    if not isinstance(build_jump(config, robot, high, 0.0), str):
        return high
    while high - low > CLEARANCE_RESOLUTION:
        middle = 0.5 * (low + high)
        if isinstance(build_jump(config, robot, middle, 0.0), str):
            high = middle
        else:
            low = middle
    return low
