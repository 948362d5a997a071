"""tf2_msgs in the venv (interfaces/tf2_msgs_for_pypi_wheels, built by scripts/bootstrap.sh
where the PyPI wheels have none): the classes import, a TFMessage survives rclpy's CDR
serialization, and the type hashes are a full Jazzy install's, so that RViz, Foxglove,
tf2 and rosbag2 accept /tf and /tf_static."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

#: RIHS01 of ros2/geometry2 jazzy's tf2_msgs/msg/TFMessage, as published by third-party
#: tools that talk to a full install (e.g. rmw_zenoh liveliness tokens for /tf).
TFMESSAGE_RIHS01 = "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087"


def test_tfmessage_round_trips_through_cdr() -> None:
    """Two transforms (stamp, frames, translation, rotation) serialize with rclpy and
    deserialize to the same values; TF2Error's constants are geometry2's."""
    from geometry_msgs.msg import Quaternion, Transform, TransformStamped, Vector3
    from rclpy.serialization import deserialize_message, serialize_message
    from tf2_msgs.action import LookupTransform
    from tf2_msgs.msg import TF2Error, TFMessage
    from tf2_msgs.srv import FrameGraph

    sent = TFMessage()
    for k, child in enumerate(("base_link", "left_wheel_link")):
        t = TransformStamped()
        t.header.stamp.sec, t.header.stamp.nanosec = 3, 350_000_000 + k
        t.header.frame_id = "odom" if k == 0 else "left_shank_link"
        t.child_frame_id = child
        t.transform = Transform(translation=Vector3(x=0.1 * k, y=-0.2, z=0.62),
                                rotation=Quaternion(x=0.0, y=0.0998, z=0.0, w=0.995))
        sent.transforms.append(t)
    data = serialize_message(sent)
    got = deserialize_message(data, TFMessage)
    assert got == sent
    assert [t.child_frame_id for t in got.transforms] == ["base_link", "left_wheel_link"]
    assert got.transforms[1].header.stamp.nanosec == 350_000_001
    assert (TF2Error.NO_ERROR, TF2Error.LOOKUP_ERROR, TF2Error.CONNECTIVITY_ERROR,
            TF2Error.EXTRAPOLATION_ERROR, TF2Error.INVALID_ARGUMENT_ERROR,
            TF2Error.TIMEOUT_ERROR, TF2Error.TRANSFORM_ERROR) == (0, 1, 2, 3, 4, 5, 6)
    assert hasattr(FrameGraph.Response(), "frame_yaml")
    assert LookupTransform.Goal().advanced is False


def test_tfmessage_type_hash_is_jazzys() -> None:
    """The type hash rosidl computed for the installed TFMessage (the type-description
    JSON in the install prefix the imported module comes from) is the official one."""
    import tf2_msgs

    prefix = Path(tf2_msgs.__file__).resolve().parents[4]  # <prefix>/lib/pythonX.Y/site-packages/tf2_msgs
    description = prefix / "share" / "tf2_msgs" / "msg" / "TFMessage.json"
    if not description.exists():
        pytest.skip(f"{description} absent (a tf2_msgs installed without type descriptions)")
    hashes = {h["type_name"]: h["hash_string"]
              for h in json.loads(description.read_text())["type_hashes"]}
    assert hashes["tf2_msgs/msg/TFMessage"] == TFMESSAGE_RIHS01
