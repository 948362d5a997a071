"""Whether a received reference plan is one this robot can track (no rclpy).

The structure of a plan (sizes, finite and increasing times, constant last segments,
known phases) is checked where it is decoded (wheelleg_common.plan_message); this
module checks what it asks of the robot, over every segment (a cubic's extremes are at
its ends or where its derivative vanishes), as strictly as the planner checks a jump.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.description import RobotGeometry
from wheelleg_common.plan import PiecewiseCubic, ReferencePlan, cubic_extremes
from wheelleg_common.reference import Phase


@dataclass(frozen=True)
class PlanLimits:
    """What a plan may ask (``plan_limits.*`` of config/controller.yaml).

    max_forward_speed [m/s], max_yaw_rate [rad/s], max_tilt: |roll|, |pitch| references
    [rad]; max_vertical_acceleration: |torso z''| [m/s^2]."""

    max_forward_speed: float
    max_yaw_rate: float
    max_tilt: float
    max_vertical_acceleration: float

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not value > 0.0:
                raise ValueError(f"plan_limits.{name} must be > 0, got {value}")


def reach(geometry: RobotGeometry) -> tuple[float, float]:
    """(lowest, highest) torso CoM height [m] the legs can hold on the ground: from a
    deep crouch (hip to axle 20 % of the leg length) to straight legs."""
    legs = geometry.thigh_length + geometry.shank_length
    base = geometry.wheel_radius + geometry.torso_size[2] / 2
    return base + 0.2 * legs, base + legs


def _value_problem(name: str, channel: PiecewiseCubic, limit: float, unit: str) -> str | None:
    for start, end, c in channel.segments():
        low, high, _ = cubic_extremes(c, end - start)
        if max(-low, high) > limit:
            return (f"{name} reaches {max(-low, high):.3g} {unit} at t = {start:.3f} s "
                    f"(limit {limit:g})")
    return None


def plan_problem(plan: ReferencePlan, geometry: RobotGeometry, limits: PlanLimits) -> str | None:
    """Why ``plan`` cannot be tracked, if so: a torso height out of the legs' reach on
    the ground, a vertical acceleration, speed, yaw rate or tilt beyond the limits."""
    low, high = reach(geometry)
    for start, end, c in plan.torso_height.segments():
        lo, hi, accel = cubic_extremes(c, end - start)
        if accel > limits.max_vertical_acceleration:
            return (f"torso vertical acceleration {accel:.3g} m/s^2 at t = {start:.3f} s "
                    f"(limit {limits.max_vertical_acceleration:g})")
        middle = start + 0.5 * (end - start) if math.isfinite(end) else start
        if plan.phase_at(middle)[0] != Phase.FLIGHT and (lo < low - 1e-9 or hi > high + 1e-9):
            return (f"torso_height {lo:.3f}-{hi:.3f} m at t = {start:.3f} s on the ground "
                    f"is outside the legs' reach [{low:.2f}, {high:.2f}] m")
    for name, limit, unit in (("forward_speed", limits.max_forward_speed, "m/s"),
                              ("yaw_rate", limits.max_yaw_rate, "rad/s"),
                              ("roll", limits.max_tilt, "rad"),
                              ("pitch", limits.max_tilt, "rad")):
        problem = _value_problem(name, getattr(plan, name), limit, unit)
        if problem is not None:
            return problem
    return None
