"""The planner node's messages <-> its core types: jump commands and goals, cmd_vel,
jump_status, the jump action's feedback and result, wbc/status."""

from __future__ import annotations

import math

from geometry_msgs.msg import Twist, TwistStamped
from rclpy.time import Time
from wheelleg_msgs.action import Jump
from wheelleg_msgs.msg import JumpCommand, JumpStatus, WbcStatus

from wheelleg_planner.jump_action import MEASURED_FROM, Feedback, StatusSample, command_fields
from wheelleg_planner.jump_command import StampedJumpRequest
from wheelleg_planner.jump_goals import GoalResult
from wheelleg_planner.jump_status import JumpStatusData, StatusEvent
from wheelleg_planner.plan_clock import PlanClock
from wheelleg_planner.velocity_command import VelocityCommand

_EVENTS = {StatusEvent.ACCEPTED: JumpStatus.EVENT_ACCEPTED,
           StatusEvent.REJECTED: JumpStatus.EVENT_REJECTED,
           StatusEvent.PHASE_CHANGE: JumpStatus.EVENT_PHASE_CHANGE}


def stamp_ns(stamp) -> int:
    """builtin_interfaces/Time as integer ns (negative seconds allowed: never raises)."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def jump_request(msg: JumpCommand) -> StampedJumpRequest:
    """The core's jump command of a wheelleg_msgs/JumpCommand."""
    return StampedJumpRequest(
        stamp_sec=msg.header.stamp.sec, stamp_nanosec=msg.header.stamp.nanosec,
        obstacle_height=msg.obstacle_height, wheel_clearance=msg.wheel_clearance,
        has_distance=msg.has_distance, distance_to_obstacle=msg.distance_to_obstacle,
        obstacle_depth=msg.obstacle_depth)


def goal_request(goal: Jump.Goal) -> StampedJumpRequest:
    """The jump command of a Jump goal: its fields, stamped 0 (now)."""
    return StampedJumpRequest(stamp_sec=0, stamp_nanosec=0, **command_fields(goal))


def velocity_command(msg: Twist | TwistStamped) -> VelocityCommand:
    """The core's cmd_vel of a Twist (no stamp) or TwistStamped (its stamp)."""
    if isinstance(msg, TwistStamped):
        return VelocityCommand(msg.twist.linear.x, msg.twist.angular.z,
                               (msg.header.stamp.sec, msg.header.stamp.nanosec))
    return VelocityCommand(msg.linear.x, msg.angular.z)


def status_message(data: JumpStatusData) -> JumpStatus:
    """The wheelleg_msgs/JumpStatus of ``data``."""
    msg = JumpStatus(
        event=_EVENTS[data.event], accepted=data.accepted, reason=data.reason,
        jump_id=data.jump_id, phase=data.phase, obstacle_height=data.obstacle_height,
        takeoff_time=Time(nanoseconds=data.takeoff_time_ns).to_msg(),
        takeoff_duration=data.takeoff_duration, rise_duration=data.rise_duration,
        fall_duration=data.fall_duration, buffer_duration=data.buffer_duration,
        liftoff_speed=data.liftoff_speed, touchdown_speed=data.touchdown_speed,
        apex_height=data.apex_height)
    msg.header.stamp = Time(nanoseconds=data.stamp_ns).to_msg()
    return msg


def feedback_message(fb: Feedback) -> Jump.Feedback:
    """The Jump.Feedback of ``fb``."""
    return Jump.Feedback(
        phase=fb.phase, phase_name=fb.phase_name, jump_id=fb.jump_id,
        time_since_takeoff=fb.time_since_takeoff, torso_height=fb.torso_height,
        wheel_clearance=fb.wheel_clearance, forward_speed=fb.forward_speed)


def result_message(result: GoalResult, clock: PlanClock) -> Jump.Result:
    """The Jump.Result of an accepted goal's ``result`` (core times through ``clock``)."""
    def time_msg(t: float):
        # builtin_interfaces/Time of the core time t [s]; 0 if t is NaN (not seen)
        return Time(nanoseconds=clock.ros_ns(t)).to_msg() if math.isfinite(t) else Time().to_msg()

    outcome = result.outcome
    return Jump.Result(
        accepted=True, reason=result.reason, jump_id=result.jump_id,
        planned_clearance=result.planned_clearance,
        takeoff_time=time_msg(result.takeoff_time),
        planned_touchdown_time=time_msg(result.planned_touchdown_time),
        measured=outcome.measured, measured_from=MEASURED_FROM,
        apex_clearance=outcome.apex_clearance, liftoff_time=time_msg(outcome.liftoff_time),
        touchdown_time=time_msg(outcome.touchdown_time),
        touchdown_delay=outcome.touchdown_delay,
        landing_speed_error=outcome.landing_speed_error, max_tilt=outcome.max_tilt,
        upright=outcome.upright)


def status_sample(msg: WbcStatus, clock: PlanClock) -> StatusSample:
    """What a wbc/status says, stamped in core time."""
    return StatusSample(
        time=clock.plan_time(stamp_ns(msg.header.stamp)), torso_height=msg.torso_height,
        roll=msg.roll, pitch=msg.pitch, left_contact=msg.left_contact,
        right_contact=msg.right_contact, forward_speed=msg.forward_speed,
        reference_speed=msg.reference.forward_speed, wheel_clearance=msg.wheel_clearance)
