"""Write a rosbag2-layout bag: ``<folder>/<name>_0.mcap`` + ``<folder>/metadata.yaml``.

The MCAP file is written with the ``mcap`` library's Writer, as rosbag2's MCAP storage
plugin lays it out: profile ``ros2``; one schema per message type, encoding ``ros2msg``
with the full concatenated definition; one channel per topic, message encoding ``cdr``,
channel metadata ``offered_qos_profiles`` (YAML string) and ``topic_type_hash``; on
close a metadata record ``rosbag2`` holding ``serialized_metadata`` (the YAML of
metadata.yaml's body) and ``ROS_DISTRO``. Messages go into chunks (optionally zstd
compressed); :meth:`BagWriter.flush` ends the current chunk and flushes the file, so
that a process killed without closing loses only what came after the last flush.

Every record is written by the ``mcap`` library: nothing of the format is packed here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO, Sequence

from mcap.writer import CompressionType, Writer

from wheelleg_bag import metadata
from wheelleg_bag.gaps import SEQUENCE_KEY, SEQUENCE_PUBLISHER
from wheelleg_bag.metadata import BagSummary, TopicRecord
from wheelleg_bag.qos import QosProfile, profiles_to_yaml

LIBRARY = "wheelleg_bag 0.1.0"
COMPRESSIONS = {"none": CompressionType.NONE, "zstd": CompressionType.ZSTD}


@dataclass
class _Channel:
    channel_id: int
    record: TopicRecord


class BagWriter:
    """One bag being written. Not thread safe; call from one thread."""

    def __init__(self, folder: Path, compression: str, chunk_size: int) -> None:
        """Create ``folder`` (it must not exist yet) and start its MCAP file.

        compression: ``none`` or ``zstd`` (per chunk). chunk_size: bytes of messages
        after which a chunk is closed [B].
        """
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {sorted(COMPRESSIONS)}, got '{compression}'")
        if chunk_size <= 0:
            raise ValueError(f"chunk_size must be > 0 bytes, got {chunk_size}")
        if folder.exists():
            raise FileExistsError(f"bag folder {folder} already exists: choose another output")
        folder.mkdir(parents=True)
        self.folder = folder
        self.mcap_path = folder / f"{folder.name}_0.mcap"
        self._file: BinaryIO = open(self.mcap_path, "wb")
        self._mcap = Writer(
            self._file, chunk_size=chunk_size, compression=COMPRESSIONS[compression]
        )
        self._mcap.start(profile="ros2", library=LIBRARY)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, _Channel] = {}
        self._first_ns: int | None = None
        self._last_ns = 0
        self._unflushed = 0
        self.closed = False

    def __contains__(self, topic: str) -> bool:
        """True if ``topic`` was added."""
        return topic in self._channels

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return sum(c.record.message_count for c in self._channels.values())

    @property
    def topics(self) -> list[TopicRecord]:
        """The topics added so far, in order."""
        return [c.record for c in self._channels.values()]

    def add_topic(
        self,
        topic: str,
        type_name: str,
        offered_qos_profiles: list[QosProfile],
        type_hash: str,
        definition: str,
        publisher_sequence: bool = False,
    ) -> int:
        """Register a topic and return its channel id; adding a topic again with the
        same type returns the channel it has (a topic discovered twice is normal).

        type_name: ``pkg/msg/Type``; definition: its full ``ros2msg`` text (see
        :mod:`wheelleg_bag.msgdefs`); type_hash: RIHS01 string. publisher_sequence: the
        messages' ``sequence`` will be their publisher's DDS sequence number (channel
        metadata ``sequence: publisher``; see :mod:`wheelleg_bag.gaps`), else the
        channel's message count. ValueError if the topic is in the bag with another type.
        """
        existing = self._channels.get(topic)
        if existing is not None:
            if existing.record.type != type_name:
                raise ValueError(f"topic {topic} is already in the bag as "
                                 f"{existing.record.type}, not {type_name}")
            return existing.channel_id
        schema_id = self._schemas.get(type_name)
        if schema_id is None:
            schema_id = self._mcap.register_schema(type_name, "ros2msg", definition.encode())
            self._schemas[type_name] = schema_id
        channel_id = self._mcap.register_channel(
            topic,
            "cdr",
            schema_id,
            {
                "offered_qos_profiles": profiles_to_yaml(offered_qos_profiles),
                "topic_type_hash": type_hash,
                **({SEQUENCE_KEY: SEQUENCE_PUBLISHER} if publisher_sequence else {}),
            },
        )
        self._channels[topic] = _Channel(
            channel_id, TopicRecord(topic, type_name, list(offered_qos_profiles), type_hash)
        )
        return channel_id

    def set_offered_qos(self, topic: str, profiles: list[QosProfile]) -> None:
        """Replace the QoS profiles metadata.yaml will list for ``topic`` (the channel
        metadata keeps those known when the topic was added)."""
        self._channels[topic].record.offered_qos_profiles = list(profiles)

    def write(self, topic: str, log_time_ns: int, data: bytes, publish_time_ns: int,
              sequence: int | None = None) -> None:
        """Append one serialized (CDR) message of an added topic; times in ns.
        sequence: the publisher's sequence number (MCAP keeps 32 bits), default the
        channel's message count."""
        channel = self._channels[topic]
        self._mcap.add_message(
            channel.channel_id,
            log_time=log_time_ns,
            data=data,
            publish_time=publish_time_ns,
            sequence=(channel.record.message_count if sequence is None
                      else sequence & 0xFFFFFFFF),
        )
        channel.record.message_count += 1
        if self._first_ns is None or log_time_ns < self._first_ns:
            self._first_ns = log_time_ns
        self._last_ns = max(self._last_ns, log_time_ns)
        self._unflushed += 1

    def write_many(self, topic: str,
                   messages: Sequence[tuple[int, int, bytes, int | None]]) -> None:
        """Append serialized (CDR) messages of an added topic, each ``(log_time_ns,
        publish_time_ns, data, sequence)``; same result as :meth:`write` for each, in
        order."""
        for log_time_ns, publish_time_ns, data, sequence in messages:
            self.write(topic, log_time_ns, data, publish_time_ns, sequence)

    def flush(self) -> bool:
        """End the current chunk and flush it to the file; False if nothing was pending."""
        if not self._unflushed:
            return False
        self._mcap.flush()
        self._unflushed = 0
        return True

    def summary(self) -> BagSummary:
        """What metadata.yaml would say now."""
        start = self._first_ns or 0
        return BagSummary(
            relative_file=self.mcap_path.name,
            starting_time_ns=start,
            duration_ns=max(0, self._last_ns - start),
            topics=self.topics,
        )

    def close(self) -> BagSummary:
        """Write the ``rosbag2`` metadata record, the MCAP summary and metadata.yaml."""
        if self.closed:
            raise RuntimeError(f"bag {self.folder} is already closed")
        summary = self.summary()
        body = metadata.bagfile_information(summary)
        self._mcap.add_metadata(
            "rosbag2",
            {"serialized_metadata": metadata.dump(body), "ROS_DISTRO": metadata.ROS_DISTRO},
        )
        self._mcap.finish()
        self._file.close()
        metadata.write(self.folder, summary)
        self.closed = True
        return summary
