"""The ``metadata.yaml`` of a rosbag2 bag folder, as Jazzy's rosbag2 writes it (version 9).

Layout (keys in rosbag2's order)::

    rosbag2_bagfile_information:
      version: 9
      storage_identifier: mcap
      duration: {nanoseconds: N}
      starting_time: {nanoseconds_since_epoch: N}
      message_count: N
      topics_with_message_count:
        - topic_metadata: {name, type, serialization_format: cdr,
                           offered_qos_profiles: [<QoS mappings>], type_description_hash}
          message_count: N
      compression_format: ""      # MCAP chunk compression is inside the file: rosbag2
      compression_mode: ""        # leaves both empty for it too
      relative_file_paths: [<name>_0.mcap]
      files: [{path, starting_time, duration, message_count}]
      custom_data: ~
      ros_distro: jazzy

Times are of the messages' receive (log) times [ns since the Unix epoch].
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from wheelleg_bag.qos import QosProfile

VERSION = 9
ROS_DISTRO = "jazzy"
FILE_NAME = "metadata.yaml"


@dataclass
class TopicRecord:
    """One recorded topic of a bag."""

    name: str
    type: str
    offered_qos_profiles: list[QosProfile]
    type_description_hash: str
    message_count: int = 0
    serialization_format: str = "cdr"


@dataclass
class BagSummary:
    """What metadata.yaml says of a one-file MCAP bag."""

    relative_file: str
    starting_time_ns: int
    duration_ns: int
    topics: list[TopicRecord]
    custom_data: dict[str, str] = field(default_factory=dict)

    @property
    def message_count(self) -> int:
        """Messages in the bag, all topics."""
        return sum(t.message_count for t in self.topics)


def bagfile_information(summary: BagSummary) -> dict[str, Any]:
    """The mapping under ``rosbag2_bagfile_information``."""
    start = {"nanoseconds_since_epoch": summary.starting_time_ns}
    duration = {"nanoseconds": summary.duration_ns}
    return {
        "version": VERSION,
        "storage_identifier": "mcap",
        "duration": duration,
        "starting_time": start,
        "message_count": summary.message_count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.name,
                    "type": t.type,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": [p.to_dict() for p in t.offered_qos_profiles],
                    "type_description_hash": t.type_description_hash,
                },
                "message_count": t.message_count,
            }
            for t in summary.topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [summary.relative_file],
        "files": [
            {
                "path": summary.relative_file,
                "starting_time": dict(start),
                "duration": dict(duration),
                "message_count": summary.message_count,
            }
        ],
        "custom_data": dict(summary.custom_data) or None,
        "ros_distro": ROS_DISTRO,
    }


class _Dumper(yaml.SafeDumper):
    """Block-style YAML as yaml-cpp writes it (``~`` for null)."""


_Dumper.add_representer(type(None), lambda d, _: d.represent_scalar("tag:yaml.org,2002:null", "~"))


def dump(information: dict[str, Any]) -> str:
    """YAML text of a mapping, keys in insertion order."""
    return yaml.dump(information, Dumper=_Dumper, sort_keys=False, default_flow_style=False)


def write(folder: Path, summary: BagSummary) -> Path:
    """Write ``folder/metadata.yaml`` atomically (temp file + rename); return its path."""
    path = folder / FILE_NAME
    tmp = path.with_suffix(".yaml.tmp")
    tmp.write_text(dump({"rosbag2_bagfile_information": bagfile_information(summary)}))
    os.replace(tmp, path)
    return path


def read(folder: Path) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping of a bag folder (ValueError if absent)."""
    path = folder / FILE_NAME
    try:
        document = yaml.safe_load(path.read_text())
        return document["rosbag2_bagfile_information"]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not a rosbag2 metadata file ({exc})") from exc
