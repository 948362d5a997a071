"""ReferencePlan <-> wheelleg_msgs/BodyPlan (a received plan is checked by
wheelleg_common.plan_reading), BodyReferenceSample -> wheelleg_msgs/BodyReference.

Imports the message classes (no rclpy). Knots and phase starts travel as seconds from the
message's header.stamp, the plan's time origin (0 with sim time), so float64 values
cross DDS unchanged and the controller samples exactly the planner's numbers.
"""

from __future__ import annotations

import array

from wheelleg_msgs.msg import BodyPlan, BodyReference, PiecewiseCubic as CubicMsg

from wheelleg_common.plan import PiecewiseCubic, ReferencePlan
from wheelleg_common.plan_reading import PlanReading, decode_plan
from wheelleg_common.reference import BodyReferenceSample

def plan_to_message(plan: ReferencePlan, revision: int, changed_from: float, origin_ns: int,
                    frame_id: str) -> BodyPlan:
    """The BodyPlan message of ``plan`` (times [s] from ``origin_ns``, the header stamp)."""
    msg = BodyPlan()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(origin_ns, 1_000_000_000)
    msg.header.frame_id = frame_id
    msg.revision = revision
    msg.changed_from = changed_from
    msg.phase_starts = array.array("d", plan.phase_starts)
    msg.phases = array.array("B", [int(p) for p in plan.phases])
    msg.jump_ids = array.array("I", plan.jump_ids)
    for name in ReferencePlan.CHANNELS:
        channel: PiecewiseCubic = getattr(plan, name)
        setattr(msg, name, CubicMsg(knots=array.array("d", channel.knots),
                                    coefficients=array.array("d", channel.coefficients)))
    return msg


def origin_ns(msg: BodyPlan) -> int:
    """The plan's time origin [ns] (its header stamp)."""
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def plan_reading(msg: BodyPlan, gid: bytes | None = None) -> PlanReading:
    """A body_plan's values (wheelleg_common.plan_reading.PlanReading), with its
    publisher's ``gid`` where known."""
    stamp = msg.header.stamp
    channels = {name: (getattr(msg, name).knots, getattr(msg, name).coefficients)
                for name in ReferencePlan.CHANNELS}
    return PlanReading(stamp.sec, stamp.nanosec, msg.revision, msg.changed_from,
                       msg.phase_starts, msg.phases, msg.jump_ids, channels, gid)


def plan_from_message(msg: BodyPlan) -> ReferencePlan:
    """The ReferencePlan of ``msg``; a PlanFault (a ValueError with a ``kind``) says what
    makes it unusable (wheelleg_common.plan_reading.decode_plan)."""
    return decode_plan(plan_reading(msg))


def reference_message(sample: BodyReferenceSample, stamp_ns: int, frame_id: str,
                      msg: BodyReference | None = None) -> BodyReference:
    """A BodyReference message of ``sample`` at ``stamp_ns`` (fills ``msg`` if given)."""
    msg = BodyReference() if msg is None else msg
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg.header.frame_id = frame_id
    msg.phase = int(sample.phase)
    msg.phase_elapsed = sample.phase_elapsed
    msg.torso_height = sample.torso_height
    msg.torso_vertical_velocity = sample.torso_vertical_velocity
    msg.torso_vertical_acceleration = sample.torso_vertical_acceleration
    msg.forward_speed = sample.forward_speed
    msg.forward_acceleration = sample.forward_acceleration
    msg.roll = sample.roll
    msg.pitch = sample.pitch
    msg.yaw_rate = sample.yaw_rate
    msg.wheel_position.x = sample.wheel_x
    msg.wheel_position.z = sample.wheel_z
    msg.wheel_velocity.x = sample.wheel_vx
    msg.wheel_velocity.z = sample.wheel_vz
    return msg
