"""``recover`` rebuilds a readable bag from an MCAP file cut short: what a killed
recorder leaves (flushed chunks, no summary) or a file truncated at any byte."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader

from wheelleg_bag.dict_bag import RELIABLE, encoder, stamp, write_bag
from wheelleg_bag import msgdefs
from wheelleg_bag.reader import Bag, BagError
from wheelleg_bag.recover import recover
from wheelleg_bag.writer import BagWriter

JOINTS = "sensor_msgs/msg/JointState"


def _stamps(folder: Path) -> list[int]:
    with Bag(folder) as bag:
        return [m.header.stamp.nanosec for _, _, m in bag.decoded()]


def test_unclosed_file_recovers_everything_flushed(tmp_path: Path):
    """A file left as by kill -9 (no summary) is unreadable, and recover gives back
    every message written before the last flush, in order, with metadata.yaml."""
    writer = BagWriter(tmp_path / "live", "zstd", 1 << 20)
    writer.add_topic("/joint_states", JOINTS, [RELIABLE], msgdefs.type_hash(JOINTS),
                     msgdefs.full_definition(JOINTS))
    encode = encoder(JOINTS)
    for k in range(300):
        writer.write("/joint_states", 10_000 + k, encode({"header": {"stamp": stamp(k)}}), 10_000 + k)
        if k % 100 == 99:
            writer.flush()  # the recorder does this every flush_period
    writer.write("/joint_states", 99_999, encode({}), 99_999)  # never flushed: lost
    cut = tmp_path / "cut"
    cut.mkdir()
    shutil.copy(writer.mcap_path, cut / "cut_0.mcap")
    with pytest.raises(BagError, match="recover"):
        Bag(cut)

    report = recover(cut)
    assert report.message_count == 300 and report.topic_count == 1
    assert "unreadable record" in report.stop_reason or report.stop_reason == "end of file"
    assert _stamps(cut) == list(range(300))
    assert (cut / "cut_0.mcap.cut").is_file()
    with Reader(cut) as reader:
        assert reader.message_count == 300
    with pytest.raises(FileExistsError):
        recover(cut)


@pytest.mark.parametrize("keep", [0.2, 0.5, 0.77, 0.95, 0.999])
def test_truncated_file_recovers_a_prefix(tmp_path: Path, keep: float):
    """Cut anywhere, the recovered messages are the first ones written, in order."""
    rows = [("/joint_states", JOINTS, 1000 + k, {"header": {"stamp": stamp(k)}}) for k in range(400)]
    full = tmp_path / "full"
    write_bag(full, rows, compression="none", chunk_size=2048)  # ~15 chunks
    data = (full / "full_0.mcap").read_bytes()
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "cut_0.mcap").write_bytes(data[: int(len(data) * keep)])

    report = recover(cut)
    recovered = _stamps(cut)
    assert recovered == list(range(len(recovered)))
    assert report.message_count == len(recovered)
    if keep >= 0.5:
        assert len(recovered) >= 100, "complete chunks before the cut are recovered"
