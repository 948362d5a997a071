"""QoS profiles as rosbag2 (Jazzy, bag metadata version 9) stores them, and how a
recorder or a player picks its own QoS from the recorded or offered ones.

rosbag2 keeps, per topic, the list of QoS profiles its publishers offered. In
``metadata.yaml`` (version 9) that list is a YAML sequence of mappings with policy
*names* (``reliable``, ``transient_local``, ...); in the MCAP channel metadata key
``offered_qos_profiles`` it is the same sequence dumped to a YAML string. Durations are
``{sec, nsec}``; "infinite" is rmw's ``{sec: 9223372036, nsec: 854775807}``.
No rclpy here: the nodes' conversions (``wheelleg_bag.ros.conversions``) read rclpy's
QoSProfile with :func:`policy_name` and turn a :class:`QosChoice` into a profile of
``wheelleg_ros.qos``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Sequence

import yaml

INFINITE_NS = 2**63 - 1  # rmw's RMW_DURATION_INFINITE [ns]


@dataclass(frozen=True)
class QosProfile:
    """One offered QoS profile; policies by rmw name, durations in ns."""

    history: str  # keep_last | keep_all | system_default | unknown
    depth: int
    reliability: str  # reliable | best_effort | system_default | best_available | unknown
    durability: str  # volatile | transient_local | system_default | best_available | unknown
    deadline_ns: int
    lifespan_ns: int
    liveliness: str  # automatic | manual_by_topic | system_default | best_available | unknown
    liveliness_lease_duration_ns: int
    avoid_ros_namespace_conventions: bool

    def to_dict(self) -> dict[str, Any]:
        """The mapping rosbag2 writes, keys in its order."""
        return {
            "history": self.history,
            "depth": self.depth,
            "reliability": self.reliability,
            "durability": self.durability,
            "deadline": _duration(self.deadline_ns),
            "lifespan": _duration(self.lifespan_ns),
            "liveliness": self.liveliness,
            "liveliness_lease_duration": _duration(self.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions,
        }

    @classmethod
    def from_dict(cls, item: dict[str, Any]) -> QosProfile:
        """Inverse of :meth:`to_dict` (KeyError names a missing policy)."""
        return cls(
            history=str(item["history"]),
            depth=int(item["depth"]),
            reliability=str(item["reliability"]),
            durability=str(item["durability"]),
            deadline_ns=_nanoseconds(item["deadline"]),
            lifespan_ns=_nanoseconds(item["lifespan"]),
            liveliness=str(item["liveliness"]),
            liveliness_lease_duration_ns=_nanoseconds(item["liveliness_lease_duration"]),
            avoid_ros_namespace_conventions=bool(item["avoid_ros_namespace_conventions"]),
        )


@dataclass(frozen=True)
class QosChoice:
    """The policies that decide whether endpoints match (history/depth are local)."""

    reliable: bool
    transient_local: bool

    def describe(self) -> str:
        """E.g. ``reliable/volatile``."""
        return (
            f"{'reliable' if self.reliable else 'best_effort'}/"
            f"{'transient_local' if self.transient_local else 'volatile'}"
        )


def policy_name(policy: Any) -> str:
    """rmw name of an rclpy QoS policy enum member (``ReliabilityPolicy.RELIABLE`` ->
    ``reliable``)."""
    return policy.name.lower()


def profiles_to_yaml(profiles: Sequence[QosProfile]) -> str:
    """The YAML string rosbag2 puts in the MCAP channel metadata (empty list -> "")."""
    if not profiles:
        return ""
    return yaml.safe_dump(
        [p.to_dict() for p in profiles], sort_keys=False, default_flow_style=False
    )


def profiles_from_yaml(text: str | list | None) -> list[QosProfile]:
    """Profiles from a channel-metadata YAML string or a metadata.yaml sequence."""
    if not text:
        return []
    items = yaml.safe_load(text) if isinstance(text, str) else text
    return [QosProfile.from_dict(item) for item in items or []]


def request_for_offers(offers: Iterable[QosProfile]) -> QosChoice:
    """QoS a recorder asks for so that it matches every publisher (rosbag2's rule):
    reliable only if all offer reliable, transient local only if all offer it."""
    offers = list(offers)
    return QosChoice(
        reliable=bool(offers) and all(o.reliability == "reliable" for o in offers),
        transient_local=bool(offers) and all(o.durability == "transient_local" for o in offers),
    )


def offer_for_recorded(recorded: Sequence[QosProfile]) -> QosChoice:
    """QoS a player offers for a recorded topic (rosbag2's rule): the recorded profile
    if all publishers agreed on reliability and durability, else reliable/volatile."""
    if recorded and len({(p.reliability, p.durability) for p in recorded}) == 1:
        return QosChoice(
            reliable=recorded[0].reliability != "best_effort",
            transient_local=recorded[0].durability == "transient_local",
        )
    return QosChoice(reliable=True, transient_local=False)


def _duration(ns: int) -> dict[str, int]:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _nanoseconds(duration: dict[str, Any]) -> int:
    return int(duration["sec"]) * 1_000_000_000 + int(duration["nsec"])
