"""Read a rosbag2-layout MCAP bag (a folder with metadata.yaml, or one .mcap file),
without rclpy: topics, counts and times from the MCAP summary, messages as raw CDR
bytes or decoded with ``mcap_ros2`` from the schemas stored in the bag."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO, Iterable, Iterator

from mcap.exceptions import McapError
from mcap.reader import McapReader, make_reader
from mcap_ros2.decoder import DecoderFactory

from wheelleg_bag import metadata
from wheelleg_bag.gaps import SEQUENCE_KEY, SEQUENCE_PUBLISHER
from wheelleg_bag.qos import QosProfile, profiles_from_yaml


class BagError(ValueError):
    """The path is not a readable bag."""


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag."""

    name: str
    type: str
    message_count: int
    offered_qos_profiles: list[QosProfile]
    type_hash: str
    serialization_format: str
    #: the messages' MCAP ``sequence`` is their publisher's DDS sequence number
    #: (recorded by this recorder; see :mod:`wheelleg_bag.gaps`)
    publisher_sequence: bool = False


@dataclass(frozen=True)
class RawMessage:
    """One recorded message: serialized bytes, its times [ns] and its MCAP sequence."""

    topic: str
    type: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes
    sequence: int = 0


class Bag:
    """A bag opened for reading; use as a context manager or call :meth:`close`."""

    def __init__(self, path: str | Path) -> None:
        path = Path(path)
        self.folder, self.mcap_path = _locate(path)
        self.metadata: dict[str, Any] | None = None
        if (self.folder / metadata.FILE_NAME).is_file():
            self.metadata = metadata.read(self.folder)
        self._file: BinaryIO = open(self.mcap_path, "rb")
        try:
            self._reader: McapReader = make_reader(
                self._file, decoder_factories=[DecoderFactory()]
            )
            summary = self._reader.get_summary()
        except (McapError, ValueError, EOFError) as exc:
            self._file.close()
            raise BagError(
                f"{self.mcap_path} cannot be read ({exc}); if it was cut short, run "
                f"'scripts/bag recover {self.folder}'"
            ) from exc
        if summary is None or summary.statistics is None:
            self._file.close()
            raise BagError(
                f"{self.mcap_path} has no summary (not closed cleanly?): run "
                f"'scripts/bag recover {self.folder}'"
            )
        stats = summary.statistics
        self.message_count = stats.message_count
        self.start_ns = stats.message_start_time
        self.end_ns = stats.message_end_time
        self.topics: dict[str, TopicInfo] = {}
        for channel in summary.channels.values():
            schema = summary.schemas.get(channel.schema_id)
            self.topics[channel.topic] = TopicInfo(
                name=channel.topic,
                type=schema.name if schema else "",
                message_count=stats.channel_message_counts.get(channel.id, 0),
                offered_qos_profiles=profiles_from_yaml(
                    channel.metadata.get("offered_qos_profiles", "")
                ),
                type_hash=channel.metadata.get("topic_type_hash", ""),
                serialization_format=channel.message_encoding,
                publisher_sequence=channel.metadata.get(SEQUENCE_KEY) == SEQUENCE_PUBLISHER,
            )
        self._ros_distro = next(
            (
                m.metadata.get("ROS_DISTRO", "")
                for m in self._reader.iter_metadata()
                if m.name == "rosbag2"
            ),
            "",
        )

    @property
    def duration_ns(self) -> int:
        """Time from the first to the last message [ns]."""
        return max(0, self.end_ns - self.start_ns)

    @property
    def ros_distro(self) -> str:
        """ROS distribution the bag says it was written for ("" if unknown)."""
        if self.metadata and self.metadata.get("ros_distro"):
            return str(self.metadata["ros_distro"])
        return self._ros_distro

    def size_bytes(self) -> int:
        """Bytes of the bag's files."""
        return sum(p.stat().st_size for p in self.folder.iterdir() if p.is_file())

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[RawMessage]:
        """Raw messages of ``topics`` (all if None), in log-time order."""
        wanted = None if topics is None else list(topics)
        for schema, channel, message in self._reader.iter_messages(
            topics=wanted, log_time_order=True
        ):
            yield RawMessage(
                topic=channel.topic,
                type=schema.name if schema else "",
                log_time_ns=message.log_time,
                publish_time_ns=message.publish_time,
                data=message.data,
                sequence=message.sequence,
            )

    def decoded(self, topics: Iterable[str] | None = None) -> Iterator[tuple[str, int, Any]]:
        """(topic, log time [ns], decoded message) in log-time order."""
        wanted = None if topics is None else list(topics)
        for _, channel, message, decoded in self._reader.iter_decoded_messages(
            topics=wanted, log_time_order=True
        ):
            yield channel.topic, message.log_time, decoded

    def close(self) -> None:
        """Close the file."""
        self._file.close()

    def __enter__(self) -> Bag:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _locate(path: Path) -> tuple[Path, Path]:
    """(bag folder, its .mcap file) for a folder or an .mcap path."""
    if path.is_file():
        return path.parent, path
    if not path.is_dir():
        raise BagError(f"no bag at {path}")
    if (path / metadata.FILE_NAME).is_file():
        files = metadata.read(path).get("relative_file_paths") or []
        if len(files) != 1:
            raise BagError(f"{path}: bags split into {len(files)} files are not supported")
        return path, path / files[0]
    candidates = sorted(path.glob("*.mcap"))
    if len(candidates) != 1:
        raise BagError(f"{path}: expected metadata.yaml or exactly one .mcap file")
    return path, candidates[0]
