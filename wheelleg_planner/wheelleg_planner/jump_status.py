"""What the planner says on ``jump_status`` (wheelleg_msgs/JumpStatus), as plain data (no
rclpy).

Every jump command gets one answer, ACCEPTED (with the plan's times and speeds) or
REJECTED (with the reason); each phase change of an accepted jump is a PHASE_CHANGE,
stamped with the plan's boundary time. ``obstacle_height`` is the H_pt the answer is
about: the planned H_pt of an accepted jump and of its phase changes, the commanded
H_pt of a rejected one (StampedJumpRequest.asked_clearance). Times are ROS times [ns].
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from wheelleg_planner.jump_command import StampedJumpRequest
from wheelleg_planner.jump_plan import Phase
from wheelleg_planner.plan_clock import PlanClock
from wheelleg_planner.planner import JumpDecision, PhaseChange


class StatusEvent(Enum):
    """JumpStatus.EVENT_*."""

    ACCEPTED = "accepted"
    REJECTED = "rejected"
    PHASE_CHANGE = "phase change"


@dataclass(frozen=True)
class JumpStatusData:
    """One JumpStatus: the fields of the message, stamps as ROS times [ns], durations
    [s], speeds [m/s], heights [m] (the plan's fields 0 without a plan)."""

    stamp_ns: int
    event: StatusEvent
    accepted: bool
    reason: str
    jump_id: int
    phase: int  # BodyReference.PHASE_* (jump_plan.Phase)
    obstacle_height: float  # H_pt
    takeoff_time_ns: int = 0  # takeoff start p0
    takeoff_duration: float = 0.0  # t01
    rise_duration: float = 0.0  # t12
    fall_duration: float = 0.0  # t23
    buffer_duration: float = 0.0  # p3 -> p4
    liftoff_speed: float = 0.0  # v1
    touchdown_speed: float = 0.0  # v3
    apex_height: float = 0.0  # H_s + H_pt, torso CoM at the apex


def decision_status(command: StampedJumpRequest, decision: JumpDecision, phase: Phase,
                    clock: PlanClock) -> JumpStatusData:
    """The answer to ``command``: ACCEPTED with the plan of ``decision``, or REJECTED
    with its reason; ``phase``: the planner's phase now; stamped with the clock."""
    plan = decision.plan
    event = StatusEvent.ACCEPTED if decision.accepted else StatusEvent.REJECTED
    common = dict(stamp_ns=clock.now_ns(), event=event, accepted=decision.accepted,
                  reason=decision.reason, jump_id=decision.jump_id, phase=int(phase))
    if plan is None:
        return JumpStatusData(obstacle_height=command.asked_clearance, **common)
    keys = plan.keys
    return JumpStatusData(
        obstacle_height=keys.obstacle_height, takeoff_time_ns=clock.ros_ns(plan.t_start),
        takeoff_duration=keys.takeoff_duration, rise_duration=keys.rise_duration,
        fall_duration=keys.fall_duration, buffer_duration=plan.buffer_duration,
        liftoff_speed=keys.liftoff_speed, touchdown_speed=keys.touchdown_speed,
        apex_height=keys.apex_height, **common)


def phase_status(change: PhaseChange, height: float, clock: PlanClock) -> JumpStatusData:
    """The PHASE_CHANGE of ``change`` for a jump of H_pt ``height`` [m], stamped with
    the boundary's time; its reason is the log line ('jump 1: phase flight at 3.486 s')."""
    reason = f"jump {change.jump_id}: phase {change.phase.name.lower()} at {change.time:.3f} s"
    return JumpStatusData(stamp_ns=clock.ros_ns(change.time), event=StatusEvent.PHASE_CHANGE,
                          accepted=True, reason=reason, jump_id=change.jump_id,
                          phase=int(change.phase), obstacle_height=height)
