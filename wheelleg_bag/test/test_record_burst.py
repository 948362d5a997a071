"""The recorder keeps up with bursts and gets latched messages sent before it matched.

Burst: 2 s at 4000 msgs/s (8000 sensor_msgs/JointState, the simulator's 6 joints),
round-robin on 4 reliable keep-last depth-100 topics (the simulator's QoS: 25 ms of
slack per topic at this rate), published by the test while a recorder records. Every
message must be in the bag, each topic's stamps complete and in order. It fails if the
recorder falls behind (its subscriptions' histories overflow while it writes, flushes
or polls discovery) or stalls long enough for the publishers' histories to overflow.

Latched: a reliable transient-local depth-1 ``body_plan`` publisher (the planner's)
sends its only message before the recorder starts; the recorder, with
config/recorder.yaml's declared topics, must record that message exactly once.

Re-subscription: a topic declared without ``transient_local`` whose latched publisher
sent "0" before the recorder started: the recorder must subscribe again (transient
local) to get it, then record "0" and every later message exactly once, and not die:
the one thread that takes drains the old subscription before it destroys it, and a topic
is added to the bag by name once (a message of the old subscription racing with the new
one must not end in "topic ... is already in the bag").
"""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest

from dds_helpers import RECORDER, recorder_args, wait_for_output
from wheelleg_bag.reader import Bag

pytestmark = pytest.mark.dds

PREFIX = "/burst/joint_states_"
TOPICS = 4
RATE = 4000.0  # [msgs/s], all topics
SECONDS = 2.0


def _stop(recorder) -> str:
    recorder.proc.send_signal(signal.SIGINT)
    assert recorder.proc.wait(timeout=30) == 0
    out = recorder.output()
    assert "closed " in out and "metadata.yaml written" in out
    return out


@pytest.mark.realtime  # 25 ms of slack per topic: not beside the other tests' load
def test_burst_is_recorded_completely(launch, ros_client, tmp_path: Path):
    """See the module docstring (burst)."""
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    bag = tmp_path / "burst"
    declared = ",".join(f"'{PREFIX}{i} sensor_msgs/msg/JointState'" for i in range(TOPICS))
    recorder = launch(RECORDER, *recorder_args(
        bag, "-p", f"include_regex:={PREFIX}.*", "-p", f"declared_topics:=[{declared}]"))
    wait_for_output(ros_client, recorder, "ready: recording", 30.0)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    pubs = [ros_client.node.create_publisher(JointState, f"{PREFIX}{i}", qos)
            for i in range(TOPICS)]
    for i in range(TOPICS):
        wait_for_output(ros_client, recorder, f"{PREFIX}{i}: 1 publisher(s) matched", 30.0)
    ros_client.spin_until(lambda: all(p.get_subscription_count() for p in pubs), 10.0,
                          "the recorder's subscriptions")

    msg = JointState(name=[f"j{i}" for i in range(6)], position=[0.1] * 6,
                     velocity=[0.2] * 6, effort=[0.3] * 6)
    count = int(RATE * SECONDS)
    start = time.monotonic()
    for k in range(count):
        ahead = start + k / RATE - time.monotonic()
        if ahead > 0.001:
            time.sleep(ahead)  # pacing, not syncing
        msg.header.stamp.nanosec = k
        pubs[k % TOPICS].publish(msg)
    for p in pubs:
        assert p.wait_for_all_acked(Duration(seconds=10))
    _stop(recorder)

    with Bag(bag) as b:
        stamps = {f"{PREFIX}{i}": [] for i in range(TOPICS)}
        for topic, _, m in b.decoded():
            stamps[topic].append(m.header.stamp.nanosec)
    for i in range(TOPICS):
        expected = list(range(i, count, TOPICS))
        got = stamps[f"{PREFIX}{i}"]
        assert got == expected, (
            f"{PREFIX}{i}: {len(set(expected) - set(got))} of {len(expected)} messages lost")


def test_latched_message_sent_before_start_is_recorded(launch, ros_client, tmp_path: Path):
    """See the module docstring (latched)."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from wheelleg_msgs.msg import BodyPlan

    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = ros_client.node.create_publisher(BodyPlan, "/body_plan", latched)
    pub.publish(BodyPlan())
    bag = tmp_path / "latched"
    recorder = launch(RECORDER, *recorder_args(bag, "-p", "include_regex:=/body_plan"))
    wait_for_output(ros_client, recorder, "/body_plan: 1 publisher(s) matched", 30.0)
    deadline = time.monotonic() + 2.0  # a few discovery periods: no re-subscription
    ros_client.spin_until(lambda: time.monotonic() > deadline, 5.0, "2 s")
    out = _stop(recorder)
    assert "subscribed again" not in out
    with Bag(bag) as b:
        assert b.topics["/body_plan"].message_count == 1
        assert b.topics["/body_plan"].offered_qos_profiles[0].durability == "transient_local"


def test_resubscription_records_each_message_once(launch, ros_client, tmp_path: Path):
    """See the module docstring (re-subscription)."""
    from rclpy.duration import Duration
    from rclpy.event_handler import PublisherEventCallbacks
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    topic = "/resubscribed"
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    matches = [0]  # readers this publisher matched so far: the old, then the new one

    def on_matched(info) -> None:
        matches[0] = info.total_count

    pub = ros_client.node.create_publisher(
        String, topic, latched, event_callbacks=PublisherEventCallbacks(matched=on_matched))
    pub.publish(String(data="0"))  # before the recorder exists: only history delivers it
    bag = tmp_path / "resubscribed"
    recorder = launch(RECORDER, *recorder_args(
        bag, "-p", f"include_regex:={topic}",
        "-p", f"declared_topics:=['{topic} std_msgs/msg/String']"))
    ros_client.spin_until(lambda: matches[0] >= 2, 10.0, "the recorder's second subscription")
    # ... and it has "0" (depth 1: publishing "1" before then could evict "0" unsent).
    assert pub.wait_for_all_acked(Duration(seconds=10))
    k = 1
    start = time.monotonic()
    while time.monotonic() - start < 0.5:
        pub.publish(String(data=str(k)))
        k += 1
        ros_client.executor.spin_once(timeout_sec=0.002)
    out = _stop(recorder)
    assert "subscribed again as std_msgs/msg/String reliable/transient_local" in out
    assert "[FATAL]" not in out and "Traceback" not in out
    with Bag(bag) as b:
        got = [int(m.data) for _, _, m in b.decoded([topic])]
    assert got == list(range(k)), "the latched first message, then all, each once"
