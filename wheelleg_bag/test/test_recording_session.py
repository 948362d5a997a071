"""The recording session without DDS: batches counted then written, the topic added once
with the offers known then, a batch that cannot be written counted as failed and named,
the gap news of a round and the closing line."""

from __future__ import annotations

import dataclasses
import struct
from pathlib import Path

import pytest

from wheelleg_bag.notices import Notice, OncePerKey
from wheelleg_bag.qos import INFINITE_NS, QosProfile
from wheelleg_bag.reader import Bag
from wheelleg_bag.recording import RecorderConfig
from wheelleg_bag.recording_session import GapNews, RecordingSession, ready_line
from wheelleg_bag.writer import BagWriter
from wheelleg_common.settings import load_node_config

JOINTS = "/joint_states"
JOINT_STATE = "sensor_msgs/msg/JointState"
PERIOD_NS = 2_000_000


def stamped(k: int) -> bytes:
    """CDR bytes (little endian) that start with a header stamped k control periods."""
    sec, nanosec = divmod(k * PERIOD_NS, 1_000_000_000)
    return b"\x00\x01\x00\x00" + struct.pack("<iI", sec, nanosec) + b"\x00" * 16


def entries(ticks, first_sequence: int = 1):
    return [(1_000 + k, 900 + k, stamped(k), first_sequence + i) for i, k in enumerate(ticks)]


def offer() -> QosProfile:
    return QosProfile("keep_last", 10, "reliable", "volatile", INFINITE_NS, INFINITE_NS,
                      "automatic", INFINITE_NS, False)


@pytest.fixture
def session(tmp_path: Path) -> RecordingSession:
    return RecordingSession(BagWriter(tmp_path / "bag", "none", 1 << 20), ("joint_states",))


def test_batches_are_written_and_the_topic_added_once(session: RecordingSession):
    asked = []

    def offers() -> list[QosProfile]:
        asked.append(1)
        return [offer()]

    assert session.write(JOINTS, JOINT_STATE, entries(range(5)), offers) is None
    assert session.write(JOINTS, JOINT_STATE, entries(range(5, 10), 6), offers) is None
    assert len(asked) == 1 and JOINTS in session
    report = session.close()
    assert report.clean
    assert report.line.startswith(f"closed {session.folder}: 10 messages on 1 topics over ")
    assert "; metadata.yaml written; recording gaps: none (1 per-tick topic, up to 10 " \
           "ticks of 2 ms; 0 messages lost)" in report.line
    with Bag(session.folder) as bag:
        assert bag.topics[JOINTS].message_count == 10
        assert bag.topics[JOINTS].offered_qos_profiles == [offer()]
        assert bag.topics[JOINTS].publisher_sequence


def test_a_batch_that_cannot_be_written_is_counted_and_named(session: RecordingSession):
    """A topic already in the bag as another type: its batch is counted (news, gaps) and
    failed, with a notice; the closing line says so and is not clean."""
    session.write(JOINTS, JOINT_STATE, entries(range(3)), lambda: [offer()])
    notice = session.write(JOINTS, "sensor_msgs/msg/Imu", entries(range(3, 5), 4), list)
    assert notice is not None and notice.key == f"failed {JOINTS}"
    assert notice.text.startswith(f"{JOINTS}: 2 messages not written (ValueError: ")
    assert notice.text.endswith("; counted as failed")
    assert session.failed == 2
    report = session.close()
    assert not report.clean and report.line.endswith("; 2 messages failed to be written")


def test_a_failing_file_is_raised(session: RecordingSession, monkeypatch):
    def broken(*_args) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(session.writer, "write_many", broken)
    with pytest.raises(OSError, match="disk full"):
        session.write(JOINTS, JOINT_STATE, entries(range(3)), list)


def test_gap_news_once_per_report(session: RecordingSession):
    """Ticks missing and messages lost since the last line, one line for all topics; a
    topic that is not per-tick with several publishers gives no loss news."""
    session.write(JOINTS, JOINT_STATE, entries(range(10)), list)
    assert session.news.line() is None
    # 3 ticks missing before stamp 15, 3 messages (sequences 13 to 15) lost
    gap = [(2_000, 2_000, stamped(k), sequence) for k, sequence in ((10, 11), (11, 12), (15, 16))]
    session.write(JOINTS, JOINT_STATE, gap, list)
    session.write("/log", "std_msgs/msg/String", [(1, 1, b"\x00\x01\x00\x00", 1),
                                                  (2, 2, b"\x00\x01\x00\x00", 3)], list)
    assert session.news.line() == ("recording gap: /joint_states 3 ticks missing before "
                                   "t = 0.030 s, 3 messages lost; /log 1 message lost")
    assert session.news.line() is None
    news = GapNews()
    counter = session.counter.topic("/two")
    counter.publishers = 2
    news.count("/two", counter, [(1, 1, b"", 1), (2, 2, b"", 5)])
    assert news.line() is None


def test_ready_line_and_notices_once():
    config = load_node_config(RecorderConfig, "recorder")
    assert ready_line(Path("bags/x"), 16, dataclasses.replace(config, flush_period=0.5)) == (
        "ready: recording to bags/x (16 declared topics subscribed; compression zstd, "
        "flush every 0.5 s)")
    once = OncePerKey()
    assert once.first("a") and not once.first("a") and once.first("b")
    assert Notice("k", "t").text == "t"
