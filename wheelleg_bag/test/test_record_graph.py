"""Recording a short graph run over DDS (simulator + joint_hold, 2 s of sim time at
500 Hz): the recorder, stopped with SIGTERM, leaves a complete bag that rosbags'
AnyReader and mcap's reader + mcap_ros2 decode entirely, with no message dropped.

Counting: the simulator (clock_rate 0: /clock every step too) publishes one message
per topic and control step k (stamp
k * 2 ms, k = 0..1000); it may republish step 0 while it waits for the controller.
Zero drops = every stamp of every step is in the bag on /clock, joint_states,
imu/data and ground_truth/odom, joint_commands answers every state, and the
simulator's diagnostics counted every command as applied (none held or replaced)."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from dds_helpers import RECORDER, recorder_args, wait_for_output
from wheelleg_testing.support import project_params

pytestmark = pytest.mark.dds

STEPS = 1000  # 2.0 s at 500 Hz
PERIOD_NS = 2_000_000
SIM_TOPICS = ("/clock", "/joint_states", "/imu/data", "/ground_truth/odom")
#: [ns] The recorder's first step may come this late (see the end of the test).
LATE_MATCH_NS = 50_000_000


def _stamp_ns(topic: str, msg) -> int:
    t = msg.clock if topic == "/clock" else msg.header.stamp
    return t.sec * 1_000_000_000 + t.nanosec


@pytest.mark.slow
def test_graph_run_is_recorded_completely(launch, ros_client, tmp_path: Path):
    """See the module docstring."""
    bag = tmp_path / "run"
    recorder = launch(RECORDER, *recorder_args(bag))
    wait_for_output(ros_client, recorder, "ready: recording", 30.0)
    sim = launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
                 "-p", "duration:=2.0", "-p", "clock_rate:=0.0")  # /clock every step
    # The recorder must have matched the simulator before sim time starts (the start
    # state goes out again every lockstep_timeout until a controller answers; step 0
    # sent before the match is not the recorder's to keep), and the controller's
    # commands before its first answer: the simulator is held (SIGSTOP: no state reaches
    # the new controller) until the recorder has matched the controller, as start.sh does
    # (the controller answers as soon as it has a state; 88 first commands were missing).
    for topic in SIM_TOPICS:
        wait_for_output(ros_client, recorder, f"{topic}: 1 publisher(s) matched", 30.0)
    sim.proc.send_signal(signal.SIGSTOP)
    try:
        launch("wheelleg_control.ros.joint_hold_node", *project_params("joint_hold.yaml"), "-p", "use_sim_time:=true")
        wait_for_output(ros_client, recorder, "/joint_commands: 1 publisher(s) matched", 30.0)
    finally:
        sim.proc.send_signal(signal.SIGCONT)
    assert sim.proc.wait(timeout=60) == 0, sim.output()[-2000:]
    wait_for_output(ros_client, recorder, "/joint_states: 0 publisher(s) matched", 10.0)
    recorder.proc.send_signal(signal.SIGTERM)
    assert recorder.proc.wait(timeout=30) == 0
    assert "SIGTERM: closing the bag" in recorder.output()
    assert "closed " in recorder.output() and "metadata.yaml written" in recorder.output()

    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]}
    with Reader(bag) as reader:
        assert reader.message_count == info["message_count"]

    stamps: dict[str, list[int]] = {t: [] for t in (*SIM_TOPICS, "/joint_commands")}
    with AnyReader([bag], default_typestore=get_typestore(Stores.EMPTY)) as reader:
        decoded = 0
        for connection, _, raw in reader.messages():
            msg = reader.deserialize(raw, connection.msgtype)
            decoded += 1
            if connection.topic in stamps:
                stamps[connection.topic].append(_stamp_ns(connection.topic, msg))
    assert decoded == info["message_count"]

    diagnostics = []
    with open(bag / "run_0.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        per_topic: dict[str, int] = {}
        for _, channel, _, msg in reader.iter_decoded_messages():
            per_topic[channel.topic] = per_topic.get(channel.topic, 0) + 1
            if channel.topic == "/diagnostics":
                diagnostics.append({kv.key: kv.value for kv in msg.status[0].values})
            if channel.topic == "/robot_description":
                assert "<robot" in msg.data
    assert per_topic == counts
    assert counts["/robot_description"] == 1

    # From the first step the recorder got: the recorder's side of a match (its log line)
    # can come before the simulator's (discovery is not symmetric under load), so the
    # first steps may go before the simulator's writers know the recorder; not later.
    first = min(min(stamps[topic]) for topic in SIM_TOPICS)
    assert first <= LATE_MATCH_NS, f"nothing recorded before {first * 1e-9:.3f} s"
    expected = {k * PERIOD_NS for k in range(first // PERIOD_NS, STEPS + 1)}
    for topic in SIM_TOPICS:
        got = stamps[topic]
        assert set(got) == expected, f"{topic}: {len(expected - set(got))} steps missing"
        assert len(got) - len(expected) == max(got.count(0) - 1, 0), \
            f"{topic}: duplicates beyond step 0"
        assert got == sorted(got), f"{topic}: out of order"
    answered = set(stamps["/joint_commands"])
    assert expected - {STEPS * PERIOD_NS} <= answered <= {k * PERIOD_NS for k in range(STEPS + 1)}
    last = max(diagnostics, key=lambda d: float(d["sim_time"]))
    # one valid command per period (the answer to the last state may come in too)
    assert int(last["commands_applied"]) - round(float(last["sim_time"]) * 500) in (0, 1)
    assert last["commands_held"] == last["safe_commands"] == last["commands_rejected"] == "0"
    print(f"recorded {info['message_count']} messages; per topic {counts}; 0 steps missing")
