"""ReferencePlan <-> wheelleg_msgs/BodyPlan, with the structural checks of a received plan.

Imports the message classes (no rclpy). Knots and phase starts travel as seconds from the
message's header.stamp, the plan's time origin (0 with sim time), so float64 values
cross DDS unchanged and the controller samples exactly the planner's numbers.
"""

from __future__ import annotations

import array
import math

from wheelleg_msgs.msg import BodyPlan, BodyReference, PiecewiseCubic as CubicMsg

from wheelleg_common.plan import ORDER, PiecewiseCubic, ReferencePlan
from wheelleg_common.reference import BodyReferenceSample, Phase

#: Most segments per channel (and phases) a received plan may have: bounds the work
#: of checking and sampling it.
MAX_SEGMENTS = 256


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


def plan_from_message(msg: BodyPlan) -> ReferencePlan:
    """The ReferencePlan of ``msg``; ValueError says what makes it unusable: sizes,
    non-finite or non-increasing times, non-finite coefficients, an unknown phase, a last
    segment that is not constant, too many segments."""
    starts = tuple(msg.phase_starts)
    phases = tuple(msg.phases)
    ids = tuple(msg.jump_ids)
    if not 1 <= len(starts) <= MAX_SEGMENTS or len(phases) != len(starts) or len(ids) != len(starts):
        raise ValueError(f"phases: {len(starts)} starts, {len(phases)} phases, {len(ids)} jump "
                         f"ids (need equal counts, 1 to {MAX_SEGMENTS})")
    _check_times("phase_starts", starts)
    known = {int(p) for p in Phase}
    bad = sorted({p for p in phases if p not in known})
    if bad:
        raise ValueError(f"unknown phase value(s) {bad}")
    channels = {}
    for name in ReferencePlan.CHANNELS:
        channel = getattr(msg, name)
        knots, coefficients = tuple(channel.knots), tuple(channel.coefficients)
        if not 1 <= len(knots) <= MAX_SEGMENTS or len(coefficients) != ORDER * len(knots):
            raise ValueError(f"{name}: {len(knots)} knots and {len(coefficients)} coefficients "
                             f"(need 1 to {MAX_SEGMENTS} knots, {ORDER} coefficients each)")
        _check_times(f"{name} knots", knots)
        if not all(math.isfinite(c) for c in coefficients):
            raise ValueError(f"{name}: non-finite coefficient")
        if any(c != 0.0 for c in coefficients[-ORDER + 1:]):
            raise ValueError(f"{name}: the last segment is not constant (the reference would "
                             "grow without bound)")
        channels[name] = PiecewiseCubic(knots, coefficients)
    return ReferencePlan(starts, tuple(Phase(p) for p in phases), ids, **channels)


def _check_times(what: str, times: tuple[float, ...]) -> None:
    if not all(math.isfinite(t) for t in times):
        raise ValueError(f"{what}: non-finite time")
    if any(b <= a for a, b in zip(times, times[1:])):
        raise ValueError(f"{what}: times do not strictly increase")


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
