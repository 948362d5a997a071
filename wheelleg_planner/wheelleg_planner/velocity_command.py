"""A velocity command before the planner core takes it (no rclpy): its checks and what the
planner node says about it.

A cmd_vel (geometry_msgs/Twist, or TwistStamped with a stamp) is refused if its stamp is
malformed or a value is not finite (the last command holds); one that comes before the
planner can plan is held until the first tick; otherwise the planner core takes it
(clamped, deferred or rejected: JumpPlanner.set_velocity_command).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from wheelleg_common.input_faults import non_finite, stamp_problem
from wheelleg_planner.planner import VelocityDecision
from wheelleg_planner.refusal import Refusal


@dataclass(frozen=True)
class VelocityCommand:
    """A cmd_vel: forward speed along the heading [m/s] (linear.x) and yaw rate [rad/s]
    (angular.z); ``stamp`` (sec, nanosec) of a TwistStamped, None for a Twist."""

    forward_speed: float
    yaw_rate: float
    stamp: tuple[int, int] | None = None


def velocity_problem(command: VelocityCommand) -> tuple[Refusal, str] | None:
    """(STAMP or VALUE, the log line) if ``command`` is refused as bad input, else None."""
    if command.stamp is not None:
        problem = stamp_problem(*command.stamp)
        if problem is not None:
            return Refusal.STAMP, f"cmd_vel refused: {problem}"
    problem = non_finite((command.forward_speed, command.yaw_rate),
                         "cmd_vel (linear.x, angular.z)")
    if problem is not None:
        return Refusal.VALUE, f"{problem}; the last cmd_vel holds"
    return None


class VelocityOutcome(Enum):
    """What became of a cmd_vel."""

    REFUSED = "refused"  # bad input (VelocityAnswer.refusal says which)
    HELD = "held"  # before the planner can plan: applied on the first tick
    REJECTED = "rejected"  # the planner core rejected it (the turning rule)
    APPLIED = "applied"  # the planner core took it (maybe clamped or deferred)
    REPEATED = "repeated"  # the same as the last applied: a keep-alive, nothing replanned


@dataclass(frozen=True)
class VelocityAnswer:
    """A cmd_vel's outcome and the line to log ('' for none: applied as sent)."""

    outcome: VelocityOutcome
    line: str
    refusal: Refusal | None = None
    clamped: bool = False  # applied, with a value clamped to a limit

    @staticmethod
    def of(decision: VelocityDecision) -> VelocityAnswer:
        """The answer of the planner core's decision."""
        if not decision.accepted:
            return VelocityAnswer(VelocityOutcome.REJECTED, f"cmd_vel rejected: {decision.reason}")
        return VelocityAnswer(VelocityOutcome.APPLIED,
                              f"cmd_vel: {decision.reason}" if decision.reason else "",
                              clamped=decision.clamped)
