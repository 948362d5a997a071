"""Counting what a recording misses (wheelleg_bag.gaps), without DDS: ticks missing from
per-tick topics (sim-time stamps), messages lost (publisher sequence numbers), and
the report in ``bag info``, the metrics report's line and a recovered bag."""

from __future__ import annotations

import shutil
from pathlib import Path

from wheelleg_bag.dict_bag import RELIABLE, encoder, stamp
from wheelleg_bag import msgdefs
from wheelleg_bag.info import format_info
from wheelleg_bag.gaps import RecordingCounter, bag_gaps, header_stamp_ns
from wheelleg_bag.reader import Bag
from wheelleg_bag.recover import recover
from wheelleg_bag.writer import BagWriter

JOINTS = "sensor_msgs/msg/JointState"
IMU = "sensor_msgs/msg/Imu"
PERIOD = 2_000_000  # [ns] 500 Hz


def _counter(rows) -> RecordingCounter:
    """rows: (topic, stamp [ns], sequence) in arrival order."""
    encode = {JOINTS: encoder(JOINTS), IMU: encoder(IMU)}
    counter = RecordingCounter()
    for topic, stamp_ns, sequence in rows:
        kind = IMU if "imu" in topic else JOINTS
        counter.topic(topic).add(encode[kind]({"header": {"stamp": stamp(stamp_ns)}}), sequence)
    return counter


def test_header_stamp_is_read_from_cdr():
    data = encoder(JOINTS)({"header": {"stamp": stamp(3_123_456_789)}, "name": ["a"]})
    assert header_stamp_ns(data) == 3_123_456_789
    assert header_stamp_ns(b"\x00\x01") is None


def test_complete_recording_is_clean_even_with_a_republished_start_state():
    """Stamp 0 three times (lockstep start state, the first sent before the recorder
    matched: sequence 2 first), then every tick: nothing missing, nothing lost."""
    rows = [("/joint_states", 0, 2), ("/joint_states", 0, 3)]
    rows += [("/joint_states", k * PERIOD, k + 3) for k in range(1, 500)]
    rows += [("/joint_commands", k * PERIOD, k + 1) for k in range(0, 499)]  # last unanswered
    report = _counter(rows).report()
    assert report.clean, report.summary()
    assert report.summary().startswith("none (2 per-tick topics, up to 500 ticks of 2 ms; "
                                       "0 messages lost")


def test_stall_gap_is_counted_and_told_lost_from_not_published():
    """joint_states: ticks 100-227 lost (sequence jumps by 129); joint_commands: 10 ticks
    never published (a free-running controller skipping states: sequence continues)."""
    rows = [("/joint_states", k * PERIOD, k + 1) for k in range(1000) if not 100 <= k < 228]
    rows += [("/joint_commands", k * PERIOD, i + 1)
             for i, k in enumerate(k for k in range(1000) if not 500 <= k < 510)]
    report = _counter(rows).report()
    by = {t.topic: t for t in report.topics}
    states, commands = by["/joint_states"], by["/joint_commands"]
    assert (states.gaps, states.missing, states.largest_gap, states.lost) == (1, 128, 128, 128)
    assert (commands.gaps, commands.missing, commands.lost) == (1, 10, 0)
    assert report.ticks_missing == 138 and report.lost == 128
    line = report.summary()
    assert "138 ticks missing, 128 messages lost" in line
    assert "/joint_states: 128 ticks missing (1 gap of 128); 128 lost" in line
    assert "/joint_commands: 10 ticks missing (1 gap of 10); 10 not published" in line


def test_late_start_is_missing_at_start_and_sent_before_the_match():
    """joint_commands first recorded at tick 20, its publisher's 21st message."""
    rows = [("/joint_states", k * PERIOD, k + 1) for k in range(100)]
    rows += [("/joint_commands", k * PERIOD, k + 1) for k in range(20, 100)]
    report = _counter(rows).report()
    commands = {t.topic: t for t in report.topics}["/joint_commands"]
    assert (commands.missing_at_start, commands.lost_before_match, commands.lost_total) == (20, 20, 20)
    assert "/joint_commands: 20 ticks missing (20 at start); 20 sent before the recorder matched" \
        in report.summary()


def test_namespaces_are_compared_apart_and_two_publishers_told_apart():
    """/robot1 starts at tick 50, /robot2 at 0: neither misses anything at start. Two
    publishers on /robot2/joint_commands (sequences interleaved) lose nothing."""
    rows = [("/robot1/joint_states", k * PERIOD, k - 49) for k in range(50, 150)]
    rows += [("/robot2/joint_states", k * PERIOD, k + 1) for k in range(100)]
    for k in range(100):
        rows.append(("/robot2/joint_commands", k * PERIOD, k + 1))
        if k >= 10:
            rows.append(("/robot2/joint_commands", k * PERIOD, k - 9))  # a second commander
    report = _counter(rows).report()
    assert report.clean, report.summary()
    by = {t.topic: t for t in report.topics}
    assert by["/robot2/joint_commands"].publishers == 2


def test_other_topics_count_losses_of_one_publisher_only():
    counter = RecordingCounter()
    for seq in (5, 6, 7, 10):  # joined late (5), then 8 and 9 lost
        counter.topic("/wbc/status").add(b"\x00\x01\x00\x00", seq)
    for seq in (40, 3, 41, 4):  # /rosout of two nodes, the recorder joined both late
        counter.topic("/rosout").add(b"\x00\x01\x00\x00", seq)
    by = {t.topic: t for t in counter.report().topics}
    assert by["/wbc/status"].lost_total == 2 and by["/rosout"].lost_total == 0
    assert "/wbc/status: 2 lost" in counter.report().summary()


def _write_run(folder: Path, drop: range, publisher_sequence: bool = True) -> Path:
    writer = BagWriter(folder, "zstd", 64 * 1024)
    channels = [writer.add_topic(topic, JOINTS, [RELIABLE], msgdefs.type_hash(JOINTS),
                                 msgdefs.full_definition(JOINTS),
                                 publisher_sequence=publisher_sequence)
                for topic in ("/joint_states", "/joint_commands")]
    # adding a topic again (found again by discovery) is harmless: the same channel
    assert writer.add_topic("/joint_states", JOINTS, [RELIABLE], msgdefs.type_hash(JOINTS),
                            msgdefs.full_definition(JOINTS)) == channels[0]
    encode = encoder(JOINTS)
    for k in range(300):
        data = encode({"header": {"stamp": stamp(k * PERIOD)}})
        writer.write("/joint_states", 1000 + 2 * k, data, 1000 + 2 * k, k + 1)
        if k not in drop:
            writer.write("/joint_commands", 1001 + 2 * k, data, 1001 + 2 * k, k + 1)
    writer.close()
    return writer.folder


def test_bag_info_and_recovered_bag_report_the_same_gap(tmp_path: Path, capsys):
    bag = _write_run(tmp_path / "run", range(100, 131))
    with Bag(bag) as b:
        out = format_info(b)
    assert "Recording gaps:    31 ticks missing, 31 messages lost" in out
    assert "/joint_commands: 31 ticks missing (1 gap of 31); 31 lost" in out
    cut = tmp_path / "cut"
    cut.mkdir()
    shutil.copy(bag / "run_0.mcap", cut / "cut_0.mcap")
    recover(cut)
    with Bag(cut) as recovered, Bag(bag) as original:
        assert bag_gaps(recovered).summary() == bag_gaps(original).summary()


def test_bag_without_publisher_sequences_counts_ticks_only(tmp_path: Path):
    bag = _write_run(tmp_path / "old", range(10, 12), publisher_sequence=False)
    with Bag(bag) as b:
        report = bag_gaps(b)
    assert report.ticks_missing == 2
    assert "losses unknown: no publisher sequence numbers" in report.summary()


def test_a_topic_added_again_with_another_type_is_refused(tmp_path: Path):
    writer = BagWriter(tmp_path / "b", "none", 1024)
    writer.add_topic("/x", JOINTS, [RELIABLE], msgdefs.type_hash(JOINTS),
                     msgdefs.full_definition(JOINTS))
    try:
        writer.add_topic("/x", IMU, [RELIABLE], msgdefs.type_hash(IMU), msgdefs.full_definition(IMU))
    except ValueError as exc:
        assert "already in the bag as sensor_msgs/msg/JointState" in str(exc)
    else:
        raise AssertionError("a second type for /x was accepted")
    writer.close()


def test_a_topic_of_several_publishers_joined_late_counts_no_losses():
    """/parameter_events: the recorder joined after node A sent 30 and node B 58
    messages; B's 59th looks like a jump in A's sequence: not counted, since the
    topic had two publishers matched."""
    counter = RecordingCounter()
    counter.publishers("/parameter_events", 2)
    for seq in (31, 59, 32, 60):
        counter.topic("/parameter_events").add(b"\x00\x01\x00\x00", seq)
    assert counter.report().clean, counter.report().summary()
