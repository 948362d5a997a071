"""A bag written from messages given as dicts, without DDS (tests, examples, converted
data): each message is serialized to CDR with the definitions installed in the venv
(mcap_ros2's encoder) and padded to a multiple of 4 bytes, as DDS delivers (and the
recorder records) them."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mcap_ros2._dynamic import serialize_dynamic

from wheelleg_bag import msgdefs
from wheelleg_bag.qos import INFINITE_NS, QosProfile
from wheelleg_bag.writer import BagWriter

RELIABLE = QosProfile("unknown", 0, "reliable", "volatile", INFINITE_NS, INFINITE_NS,
                      "automatic", INFINITE_NS, False)
LATCHED = QosProfile("unknown", 0, "reliable", "transient_local", INFINITE_NS, INFINITE_NS,
                     "automatic", INFINITE_NS, False)


def encoder(type_name: str):
    """dict -> CDR bytes for ``type_name``, padded to a multiple of 4 bytes."""
    encode = serialize_dynamic(type_name, msgdefs.full_definition(type_name))[type_name]

    def padded(fields: dict[str, Any]) -> bytes:
        data = encode(fields)
        return data + bytes(-len(data) % 4)

    return padded


def stamp(ns: int) -> dict[str, int]:
    """A builtin_interfaces/Time dict."""
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def write_bag(
    folder: Path,
    messages: list[tuple[str, str, int, dict[str, Any]]],
    qos: dict[str, QosProfile] | None = None,
    compression: str = "zstd",
    chunk_size: int = 64 * 1024,
) -> list[bytes]:
    """Write (topic, type, log time [ns], message dict) rows; return the payloads."""
    writer = BagWriter(folder, compression, chunk_size)
    encoders: dict[str, Any] = {}
    payloads = []
    for topic, type_name, log_ns, fields in messages:
        if topic not in encoders:
            encoders[topic] = encoder(type_name)
            writer.add_topic(topic, type_name, [(qos or {}).get(topic, RELIABLE)],
                             msgdefs.type_hash(type_name), msgdefs.full_definition(type_name))
        data = encoders[topic](fields)
        writer.write(topic, log_ns, data, log_ns)
        payloads.append(data)
    writer.close()
    return payloads
