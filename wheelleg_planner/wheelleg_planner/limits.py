"""The velocity limits the planner accepts, in SI units, for a user's velocity smoother or
navigation stack (no rclpy): what cmd_vel is clamped to and how the planner ramps it.

Derived from the robot (robot_description) and the planner's design (config/planner.yaml,
config/robot.yaml's envelope) as the planner derives them; the planner node declares
them as read-only parameters ``limits.*`` and puts them on ``diagnostics``.
"""

from __future__ import annotations

from dataclasses import dataclass

from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.config import PlannerConfig
from wheelleg_planner.validation import lateral_limits


@dataclass(frozen=True)
class Limit:
    """One limit: name (the parameter's under ``limits.``), value in ``unit``, what it
    bounds."""

    name: str
    value: float
    unit: str
    description: str


def accepted_limits(config: PlannerConfig, robot: RobotModel) -> tuple[Limit, ...]:
    """The limits of the planner ``config`` derived for ``robot``."""
    lateral = lateral_limits(config, robot)
    return (
        Limit("max_forward_speed", config.max_forward_speed, "m/s",
              "|cmd_vel linear.x| is clamped to this"),
        Limit("max_forward_acceleration", config.max_forward_acceleration, "m/s^2",
              "the forward speed reference's |acceleration| (speeding up and braking)"),
        Limit("max_forward_jerk", config.max_forward_jerk, "m/s^3",
              "the forward speed reference's |jerk|"),
        Limit("max_yaw_rate", config.max_yaw_rate, "rad/s",
              "|cmd_vel angular.z| is clamped to this"),
        Limit("max_yaw_acceleration", config.max_yaw_acceleration, "rad/s^2",
              "the yaw rate reference's |acceleration|"),
        Limit("max_lateral_acceleration", lateral.acceleration, "m/s^2",
              "|linear.x x angular.z| (turning): the yaw rate is clamped to keep within it "
              f"({lateral.describe()})"),
    )


def stopping_distance(speed: float, acceleration: float, jerk: float) -> float:
    """Distance [m] the jerk-limited ramp (|a| <= acceleration, |da/dt| <= jerk) takes
    from ``speed`` [m/s] at zero acceleration to a stop: the speed profile is symmetric
    about its midpoint, so the distance is speed x the ramp's duration / 2."""
    v = abs(speed)
    if v == 0.0:
        return 0.0
    if v * jerk <= acceleration ** 2:  # never reaches the acceleration bound
        duration = 2.0 * (v / jerk) ** 0.5
    else:
        duration = v / acceleration + acceleration / jerk
    return v * duration / 2.0
