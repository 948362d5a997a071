"""Rebuild a readable bag from an MCAP file that was cut short (e.g. the recorder got
``kill -9``): read its records in order with the ``mcap`` stream reader, stopping at the
first record that is incomplete or corrupt, and write what was read as a new, closed
MCAP file plus ``metadata.yaml``. The cut file is kept beside it as ``<file>.cut``.

What is lost is what was never in the file: the messages of the chunk being filled when
the process died (the recorder closes a chunk every ``flush_period``).
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Channel, Footer, Message, Schema
from mcap.stream_reader import StreamReader

from wheelleg_bag.gaps import SEQUENCE_KEY, SEQUENCE_PUBLISHER
from wheelleg_bag.qos import profiles_from_yaml
from wheelleg_bag.writer import BagWriter

COMPRESSION = "zstd"  # of the rebuilt file's chunks
CHUNK_SIZE = 1024 * 1024  # [B]


@dataclass(frozen=True)
class RecoveryReport:
    """What :func:`recover` did."""

    folder: Path
    mcap_path: Path
    cut_path: Path
    message_count: int
    topic_count: int
    start_ns: int
    end_ns: int
    stop_reason: str  # why reading stopped ("complete file" if it had its footer)
    skipped_messages: int  # messages of channels whose Channel record was lost


def recover(path: Path) -> RecoveryReport:
    """Recover the bag folder ``path`` (or the folder of the .mcap file ``path``)."""
    folder, cut_source = _cut_file(path)
    cut_path = cut_source.with_name(cut_source.name + ".cut")
    if cut_path.exists():
        raise FileExistsError(f"{cut_path} exists: this bag was recovered before")
    staging_root = folder.parent / f".{folder.name}.recovering"
    if staging_root.exists():
        shutil.rmtree(staging_root)
    staging_root.mkdir()
    os.rename(cut_source, cut_path)
    try:
        writer = BagWriter(staging_root / folder.name, COMPRESSION, CHUNK_SIZE)
        report = _copy_records(cut_path, writer)
        summary = writer.close()
        for produced in writer.folder.iterdir():
            os.replace(produced, folder / produced.name)
    except BaseException:
        if not cut_source.exists():
            os.rename(cut_path, cut_source)
        raise
    finally:
        shutil.rmtree(staging_root, ignore_errors=True)
    return RecoveryReport(
        folder=folder,
        mcap_path=folder / writer.mcap_path.name,
        cut_path=cut_path,
        message_count=summary.message_count,
        topic_count=len(summary.topics),
        start_ns=summary.starting_time_ns,
        end_ns=summary.starting_time_ns + summary.duration_ns,
        stop_reason=report[0],
        skipped_messages=report[1],
    )


def _copy_records(source: Path, writer: BagWriter) -> tuple[str, int]:
    """Copy schemas, channels and messages until the first unreadable record.

    Returns (why reading stopped, messages skipped for lack of a channel).
    """
    schemas: dict[int, Schema] = {}
    topics: dict[int, str] = {}
    skipped = 0
    with open(source, "rb") as stream:
        size = os.fstat(stream.fileno()).st_size
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    _add_channel(writer, record, schemas, topics)
                elif isinstance(record, Message):
                    topic = topics.get(record.channel_id)
                    if topic is None:
                        skipped += 1
                        continue
                    writer.write(topic, record.log_time, record.data, record.publish_time,
                                 record.sequence)
                elif isinstance(record, Footer):
                    return "complete file", skipped
        except Exception as exc:  # noqa: BLE001 - any parse failure is a broken record
            reason = f"{type(exc).__name__} {exc}".strip()
            return f"unreadable record near byte {stream.tell()} of {size}: {reason}", skipped
    return "end of file", skipped


def _add_channel(
    writer: BagWriter, channel: Channel, schemas: dict[int, Schema], topics: dict[int, str]
) -> None:
    if channel.id in topics or channel.topic in {t.name for t in writer.topics}:
        return  # repeated (e.g. in the summary section)
    schema = schemas.get(channel.schema_id)
    if schema is None:
        return
    writer.add_topic(
        channel.topic,
        schema.name,
        profiles_from_yaml(channel.metadata.get("offered_qos_profiles", "")),
        channel.metadata.get("topic_type_hash", ""),
        schema.data.decode(),
        publisher_sequence=channel.metadata.get(SEQUENCE_KEY) == SEQUENCE_PUBLISHER,
    )
    topics[channel.id] = channel.topic


def _cut_file(path: Path) -> tuple[Path, Path]:
    """(bag folder, the .mcap file to recover)."""
    if path.is_file():
        return path.parent, path
    files = sorted(path.glob("*.mcap")) if path.is_dir() else []
    if len(files) != 1:
        raise FileNotFoundError(f"{path}: expected a bag folder with exactly one .mcap file")
    return path, files[0]
