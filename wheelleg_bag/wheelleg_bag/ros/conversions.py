"""rclpy <-> the bag's core types, for the recorder and the player: message classes by
type name, QoS profiles (offered ones in rosbag2's terms; the ones to ask for from
:mod:`wheelleg_ros.qos`), messages taken raw from an rcl subscription."""

from __future__ import annotations

import importlib
import time
from typing import Any, Callable

from rclpy.qos import DurabilityPolicy, QoSProfile

from wheelleg_bag import msgdefs
from wheelleg_bag.qos import QosChoice, QosProfile, policy_name
from wheelleg_bag.recording_session import Entry
from wheelleg_ros.qos import best_effort, reliable, transient_local


def message_class(type_name: str) -> type:
    """The rclpy message class of ``pkg/msg/Type`` (ImportError, AttributeError,
    ValueError if there is none)."""
    package, name = msgdefs.split_type(type_name)
    return getattr(importlib.import_module(f"{package}.msg"), name)


def recordable_class(type_name: str) -> type:
    """:func:`message_class`, once the definition and the type hash the bag stores are
    known too (LookupError, OSError otherwise)."""
    msg_class = message_class(type_name)
    msgdefs.full_definition(type_name)
    msgdefs.type_hash(type_name)
    return msg_class


def qos_profile(choice: QosChoice, depth: int) -> QoSProfile:
    """The keep-last ``depth`` [messages] profile of ``choice``."""
    if choice.reliable:
        return transient_local(depth) if choice.transient_local else reliable(depth)
    profile = best_effort(depth)
    if choice.transient_local:  # what best-effort latched publishers offer
        profile.durability = DurabilityPolicy.TRANSIENT_LOCAL
    return profile


def offered_profile(qos: QoSProfile) -> QosProfile:
    """An rclpy QoSProfile as offered by a publisher, in rosbag2's terms."""
    return QosProfile(
        history=policy_name(qos.history),
        depth=qos.depth,
        reliability=policy_name(qos.reliability),
        durability=policy_name(qos.durability),
        deadline_ns=qos.deadline.nanoseconds,
        lifespan_ns=qos.lifespan.nanoseconds,
        liveliness=policy_name(qos.liveliness),
        liveliness_lease_duration_ns=qos.liveliness_lease_duration.nanoseconds,
        avoid_ros_namespace_conventions=qos.avoid_ros_namespace_conventions,
    )


def take_entries(take: Callable[[type, bool], Any], msg_class: type) -> list[Entry]:
    """Every message a raw subscription holds (``take``: its rcl handle's
    ``take_message``), as entries: log time = the time DDS received it, publish time =
    its DDS source timestamp (wall clock [ns since the Unix epoch]; the time it was
    taken if DDS gave none), the publisher's sequence number."""
    now = time.time_ns
    entries: list[Entry] = []
    while True:
        got = take(msg_class, True)
        if got is None:
            return entries
        data, info = got
        received = info.get("received_timestamp") or now()
        entries.append((received, info.get("source_timestamp") or received, data,
                        info.get("publication_sequence_number")))
