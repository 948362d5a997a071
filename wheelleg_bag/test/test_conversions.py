"""The nodes' rclpy conversions (no DDS): the QoS a recorder or player asks for is
wheelleg_ros.qos's profile of that choice, an offered profile reads back in rosbag2's
terms, message classes by type name."""

from __future__ import annotations

import pytest

from wheelleg_bag.qos import QosChoice


def test_qos_profiles_of_each_choice():
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    from wheelleg_bag.ros.conversions import qos_profile
    from wheelleg_ros.qos import best_effort, reliable, transient_local

    assert qos_profile(QosChoice(True, False), 7) == reliable(7)
    assert qos_profile(QosChoice(True, True), 7) == transient_local(7)
    assert qos_profile(QosChoice(False, False), 7) == best_effort(7)
    assert qos_profile(QosChoice(False, True), 7) == QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=7, reliability=ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL)
    assert best_effort(7).durability == DurabilityPolicy.VOLATILE, "a profile of its own"


def test_offered_profile_and_message_class():
    from std_msgs.msg import String

    from wheelleg_bag.ros.conversions import message_class, offered_profile, recordable_class
    from wheelleg_ros.qos import transient_local

    offered = offered_profile(transient_local(1))
    assert (offered.history, offered.depth, offered.reliability, offered.durability) == (
        "keep_last", 1, "reliable", "transient_local")
    assert offered.deadline_ns == 0 and offered.liveliness == "system_default"
    assert message_class("std_msgs/msg/String") is String
    assert recordable_class("std_msgs/msg/String") is String
    with pytest.raises((ImportError, AttributeError, ValueError)):
        message_class("std_msgs/msg/NoSuchType")
