"""A publisher's identity in the ROS graph (no rclpy): its rmw GID as bytes.

rmw gives each message the GID of the publisher that sent it (rmw_message_info_t's
publisher_gid: :mod:`wheelleg_ros.gid_inbox` takes messages with it) and the graph gives
each endpoint's GID (``TopicEndpointInfo.endpoint_gid``); both become the same
:data:`GID_SIZE` bytes here, so that a message can be matched to a node of the graph.
"""

from __future__ import annotations

#: Bytes of an rmw GID (RMW_GID_STORAGE_SIZE in Jazzy's rmw/types.h).
GID_SIZE = 16


def gid_bytes(gid) -> bytes:
    """A GID (bytes or a list of ints, e.g. TopicEndpointInfo.endpoint_gid) as the
    GID_SIZE bytes that rmw_message_info_t.publisher_gid carries."""
    return bytes(bytearray(gid)[:GID_SIZE]).ljust(GID_SIZE, b"\0")


def gid_text(gid: bytes | None) -> str:
    """``gid <hex>`` for a log line ('gid ?' for None)."""
    return "gid ?" if gid is None else f"gid {gid.hex()}"
