"""A recorder killed with SIGKILL leaves a cut MCAP file; ``bag recover`` makes it a
readable bag holding every message up to at most ~1 s before the kill (the recorder
closes a chunk every flush_period = 0.5 s), in order, without gaps."""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader

from dds_helpers import RECORDER, recorder_args, wait_for_output
from wheelleg_bag.recover import recover
from wheelleg_bag.reader import Bag, BagError

pytestmark = pytest.mark.dds

TOPIC = "/kill_test/joint_states"
RATE = 500.0  # [Hz], as the simulator's joint_states
RUN = 1.6  # [s] of publishing before the kill
MAX_LOSS = 1.0  # [s]


def test_kill9_then_recover_loses_at_most_a_second(launch, ros_client, tmp_path: Path, capsys):
    """See the module docstring."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    bag = tmp_path / "killed"
    recorder = launch(RECORDER, *recorder_args(
        bag, "-p", f"include_regex:={TOPIC}",
        "-p", f"declared_topics:=['{TOPIC} sensor_msgs/msg/JointState']"))
    wait_for_output(ros_client, recorder, "ready: recording", 30.0)
    pub = ros_client.node.create_publisher(
        JointState, TOPIC, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    wait_for_output(ros_client, recorder, f"{TOPIC}: 1 publisher(s) matched", 30.0)

    msg = JointState(name=["a"], position=[0.0])
    start = time.monotonic()
    k = 0
    while time.monotonic() - start < RUN:
        msg.header.stamp.nanosec = k
        pub.publish(msg)
        k += 1
        time.sleep(max(0.0, start + k / RATE - time.monotonic()))  # pacing, not syncing
    recorder.proc.send_signal(signal.SIGKILL)
    killed_ns = time.time_ns()
    recorder.proc.wait(timeout=10)

    with pytest.raises(BagError):
        Bag(bag)
    assert recover(bag).message_count > 0
    with Bag(bag) as b:
        rows = [(log_ns, m.header.stamp.nanosec) for _, log_ns, m in b.decoded([TOPIC])]
    with Reader(bag) as reader:
        assert reader.message_count == len(rows)
    stamps = [s for _, s in rows]
    assert stamps == list(range(len(stamps))), "a prefix of what was published, no gap"
    lost_s = (killed_ns - rows[-1][0]) * 1e-9
    print(f"published {k}, recovered {len(rows)}; data lost after kill -9: {lost_s:.3f} s")
    assert 0 <= lost_s <= MAX_LOSS
