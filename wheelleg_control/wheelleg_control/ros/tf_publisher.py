"""The controller's /tf and /tf_static messages (tf2_msgs/TFMessage) from the transforms
of wheelleg_control.tf_frames (which transforms, and when: there); this module only fills
the messages, the node publishes them."""

from __future__ import annotations

from geometry_msgs.msg import TransformStamped
from tf2_msgs.msg import TFMessage

from wheelleg_description.tf_tree import Transform


class TfMessages:
    """The /tf message, one filled again each time (building 7 TransformStamped costs
    ~60 us), and the /tf_static message."""

    def __init__(self) -> None:
        self._message: TFMessage | None = None

    def message(self, transforms: list[Transform], stamp_ns: int) -> TFMessage:
        """/tf with ``transforms`` (the same frames every time) stamped ``stamp_ns`` [ns]."""
        if self._message is None:
            self._message = TFMessage(transforms=[stamped(t, stamp_ns) for t in transforms])
            return self._message
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        for msg, t in zip(self._message.transforms, transforms):
            stamp = msg.header.stamp
            stamp.sec, stamp.nanosec = sec, nanosec
            v, r = msg.transform.translation, msg.transform.rotation
            v.x, v.y, v.z = t.translation
            r.x, r.y, r.z, r.w = t.rotation
        return self._message

    @staticmethod
    def static_message(transforms: list[Transform], stamp_ns: int) -> TFMessage:
        """/tf_static with ``transforms`` (tf2 reads them at any time)."""
        return TFMessage(transforms=[stamped(t, stamp_ns) for t in transforms])


def stamped(t: Transform, stamp_ns: int) -> TransformStamped:
    """One TransformStamped of ``t`` at ``stamp_ns`` [ns]."""
    msg = TransformStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg.header.frame_id, msg.child_frame_id = t.parent, t.child
    v, r = msg.transform.translation, msg.transform.rotation
    v.x, v.y, v.z = t.translation
    r.x, r.y, r.z, r.w = t.rotation
    return msg
