"""The simulator's own take of joint_commands: each message with its publisher's GID,
the same GID the ROS graph names (rclpy Jazzy's callbacks do not get it)."""

from __future__ import annotations

import time

import pytest

from wheelleg_common.publisher_id import gid_bytes

pytestmark = pytest.mark.dds


def _take_all(inbox, n: int, timeout: float = 5.0) -> list:
    got: list = []
    deadline = time.monotonic() + timeout
    while len(got) < n and time.monotonic() < deadline:
        if inbox.wait(0.1):
            got.extend(inbox.take())
    return got


@pytest.mark.parametrize("attribute", [True, False])
def test_messages_come_with_the_publisher_gid_of_the_graph(ros_client, attribute):
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    from wheelleg_ros.gid_inbox import CommandInbox

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    node = ros_client.node
    other = rclpy.create_node("other_commander", context=ros_client.context)
    inbox = CommandInbox(node, JointState, "joint_commands", qos, attribute=attribute)
    try:
        assert inbox.attributable is attribute
        pubs = [node.create_publisher(JointState, "joint_commands", qos),
                other.create_publisher(JointState, "joint_commands", qos)]
        ros_client.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs)
                              and inbox.publisher_count() == 2, 10.0, "the matches")
        gids = {i.node_name: gid_bytes(i.endpoint_gid)
                for i in node.get_publishers_info_by_topic("joint_commands")}
        pubs[0].publish(JointState(name=["a"] * 3, effort=[1.0, 2.0, 3.0]))
        pubs[1].publish(JointState(name=["b"], effort=[4.0]))
        got = _take_all(inbox, 2)
        assert len(got) == 2 and all(error is None for _, _, error in got)
        by_name = {msg.name[0]: gid for msg, gid, _ in got}
        assert {msg.name[0]: list(msg.effort) for msg, _, _ in got} == {
            "a": [1.0, 2.0, 3.0], "b": [4.0]}
        if attribute:
            assert by_name == {"a": gids["wheelleg_test_client"], "b": gids["other_commander"]}
        else:
            assert by_name == {"a": None, "b": None}
        assert list(inbox.take()) == [], "nothing left"
        assert not inbox.wait(0.01)
        # A message larger than the buffer it starts with (and than the shrink limit).
        pubs[0].publish(JointState(name=["x"] * 200_000))
        (msg, _, error), = _take_all(inbox, 1)
        assert error is None and len(msg.name) == 200_000
    finally:
        inbox.close()
        other.destroy_node()
