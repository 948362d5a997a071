"""The recorder under faults, over DDS: nothing lost silently.

- Stall: the recorder is stopped (SIGSTOP) for 0.3 s while two per-tick topics flow at
  500 Hz. Published with a history depth of 300 (>= 250: 0.5 s at 500 Hz), nothing is
  lost. A gap made on purpose (25 ticks never published) is counted as 25 ticks
  missing, not published, in the closing line and in ``bag info``; and on the topic
  published with depth 10, whatever the stall made DDS drop is counted exactly: the
  messages recorded plus those reported lost are the messages published.
- Discovery again: a declared topic whose publishers come, go and come back with
  other QoS (volatile, transient local, best effort) is discovered and matched again
  each time (subscribed again where its subscription could not match); the recorder
  does not die (no "topic ... is already in the bag"), records every message once and
  closes its bag.
"""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest

from dds_helpers import RECORDER, recorder_args, wait_for_output
from wheelleg_bag.info import format_info
from wheelleg_bag.gaps import bag_gaps
from wheelleg_bag.reader import Bag

pytestmark = pytest.mark.dds

RATE = 500.0  # [Hz]
DEEP, SHALLOW = "/stall/joint_states", "/stall/joint_commands"
TICKS = 600  # 1.2 s
STALL_AT, STALL = 0.3, 0.3  # [s]
DROPPED = range(450, 475)  # ticks never published on DEEP (a gap made on purpose)


def _declared(*topics: str) -> str:
    return "[" + ",".join(f"'{t} sensor_msgs/msg/JointState'" for t in topics) + "]"


def _stop(recorder) -> str:
    recorder.proc.send_signal(signal.SIGINT)
    assert recorder.proc.wait(timeout=30) == 0, recorder.output()[-3000:]
    out = recorder.output()
    assert "closed " in out and "metadata.yaml written" in out
    return out


def test_stall_loses_nothing_at_depth_300_and_every_gap_is_counted(
        launch, ros_client, tmp_path: Path, capsys):
    """See the module docstring (stall)."""
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    bag = tmp_path / "stall"
    recorder = launch(RECORDER, *recorder_args(
        bag, "-p", "include_regex:=/stall/.*", "-p", f"declared_topics:={_declared(DEEP, SHALLOW)}"))
    wait_for_output(ros_client, recorder, "ready: recording", 30.0)
    pubs = {topic: ros_client.node.create_publisher(
        JointState, topic, QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE))
        for topic, depth in ((DEEP, 300), (SHALLOW, 10))}
    for topic, pub in pubs.items():
        wait_for_output(ros_client, recorder, f"{topic}: 1 publisher(s) matched", 30.0)
        ros_client.spin_until(lambda p=pub: p.get_subscription_count() > 0, 30.0, f"{topic} matched")

    msg = JointState(name=[f"j{i}" for i in range(6)], position=[0.0] * 6, velocity=[0.0] * 6,
                     effort=[0.0] * 6)
    published = {DEEP: 0, SHALLOW: 0}
    stopped = resumed = False
    start = time.monotonic()
    for k in range(TICKS):
        now = time.monotonic() - start
        if not stopped and now >= STALL_AT:
            recorder.proc.send_signal(signal.SIGSTOP)
            stopped = True
        if stopped and not resumed and now >= STALL_AT + STALL:
            recorder.proc.send_signal(signal.SIGCONT)
            resumed = True
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(round(k * 1e9 / RATE), 1_000_000_000)
        for topic, pub in pubs.items():
            if topic == DEEP and k in DROPPED:
                continue
            pub.publish(msg)
            published[topic] += 1
        time.sleep(max(0.0, start + (k + 1) / RATE - time.monotonic()))  # pacing, not syncing
    assert resumed
    for pub in pubs.values():
        assert pub.wait_for_all_acked(Duration(seconds=10.0))
    out = _stop(recorder)

    with Bag(bag) as b:
        report = bag_gaps(b)
        counts = {t: b.topics[t].message_count for t in pubs}
    topics = {t.topic: t for t in report.topics}
    deep, shallow = topics[DEEP], topics[SHALLOW]
    # depth 300: only the gap made on purpose, and it was not published
    assert counts[DEEP] == published[DEEP] == TICKS - len(DROPPED)
    assert (deep.gaps, deep.missing, deep.lost) == (1, len(DROPPED), 0)
    assert f"{DEEP}: 25 ticks missing (1 gap of 25); 25 not published" in out
    # depth 10: what was lost (if the stall made DDS drop any) is counted exactly
    assert counts[SHALLOW] + shallow.lost == published[SHALLOW] == TICKS
    assert shallow.missing == shallow.lost
    assert f"recording gaps: {report.summary()}" in out, "closing line and bag agree"
    with Bag(bag) as b:
        info = format_info(b)
    assert "Recording gaps:" in info and f"{DEEP}: 25 ticks missing (1 gap of 25)" in info
    print(f"published {published}, recorded {counts}; {report.summary()}")


def _matched_now(out: str, topic: str) -> int | None:
    """Publishers the recorder's current subscription of ``topic`` has matched, as its
    log says (None before its first match line)."""
    lines = [line for line in out.splitlines() if f"subscribed to {topic} " in line
             or f"{topic}: " in line and "publisher(s) matched" in line]
    count = None
    for line in lines:
        if f"subscribed to {topic} " in line:
            count = None
        else:
            count = int(line.split(f"{topic}: ")[1].split()[0])
    return count


def test_topic_discovered_again_does_not_kill_the_recorder(launch, ros_client, tmp_path: Path):
    """See the module docstring (discovery again). The topic is declared transient
    local (as robot_description); round 0: a volatile publisher, which that subscription
    cannot match (the recorder subscribes again, volatile); round 1: a latched one (the
    volatile subscription matches it, kept); round 2: a best-effort one (subscribed
    again, best effort; which may drop a message, so its messages are only checked for
    order and duplicates)."""
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    topic = "/churn/robot_description"
    bag = tmp_path / "churn"
    recorder = launch(RECORDER, *recorder_args(
        bag, "-p", "include_regex:=/churn/.*", "-p", "discovery_period:=0.05",
        "-p", f"declared_topics:=['{topic} std_msgs/msg/String transient_local']"))
    wait_for_output(ros_client, recorder, "ready: recording", 30.0)
    sent = []
    rounds = ((ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
              (ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL),
              (ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE))
    for round_, (reliability, durability) in enumerate(rounds):
        pub = ros_client.node.create_publisher(String, topic, QoSProfile(
            depth=10, reliability=reliability, durability=durability))
        ros_client.spin_until(
            lambda: pub.get_subscription_count() > 0 and _matched_now(recorder.output(), topic) == 1,
            30.0, f"round {round_}: the recorder matched")
        for i in range(5):
            sent.append(f"round {round_} message {i}")
            pub.publish(String(data=sent[-1]))
        assert pub.wait_for_all_acked(Duration(seconds=10.0))
        ros_client.node.destroy_publisher(pub)
        ros_client.spin_until(lambda: _matched_now(recorder.output(), topic) == 0, 30.0,
                              f"round {round_}: gone for the recorder")
    assert recorder.proc.poll() is None, recorder.output()[-3000:]
    out = _stop(recorder)
    assert "already in the bag" not in out and "Traceback" not in out
    assert "subscribed again as std_msgs/msg/String reliable/volatile" in out
    assert "subscribed again as std_msgs/msg/String best_effort/volatile" in out
    assert out.count("subscribed again") == 2, out[-3000:]
    with Bag(bag) as b:
        got = [m.data for _, _, m in b.decoded([topic])]
    assert got[:10] == sent[:10], out[-3000:]  # the reliable rounds: every message, once
    late = got[10:]  # best effort may drop a message: what came is in order, once
    assert late == [m for m in sent[10:] if m in late], got
