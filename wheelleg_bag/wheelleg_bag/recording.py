"""What the recorder records and how: its parameters, the topic filter and the list of
topics it subscribes to before they appear. No rclpy here."""

from __future__ import annotations

import re
from dataclasses import dataclass

from wheelleg_bag import robots
from wheelleg_common.params import spec


@dataclass(frozen=True)
class RecorderConfig:
    """Parameters of the recorder node (``config/recorder.yaml``).

    output: bag folder to create; ``time.strftime`` fields are expanded at start
        (``bags/%Y%m%d-%H%M%S``); relative to the working directory; must not exist.
    include_regex: record the topics whose full name matches (``re.fullmatch``, as
        rosbag2's ``--regex``); ``""`` records every topic.
    exclude_regex: never record the topics whose full name matches; ``""`` = none.
    declared_topics: ``"<topic> <pkg/msg/Type> [transient_local]"`` entries subscribed
        at start, before any publisher exists, so that the first messages of a run are
        not lost while discovery runs; relative names resolve in each of ``namespaces``,
        absolute ones (``/clock``, ``/tf``) once. The QoS is reliable/volatile (reliable/transient local with the third
        word: for latched topics, whose last message then comes whenever the publisher
        matches) until publishers show up, then as for discovered topics.
    compression: ``none`` or ``zstd``, per MCAP chunk.
    chunk_size: a chunk is closed once it holds this many bytes [B].
    flush_period: a chunk is closed and the file flushed at least this often [s]:
        what ``kill -9`` can lose.
    discovery_period: how often the ROS graph is polled for new topics [s].
    subscription_depth: keep-last depth of every subscription [messages]; the slack
        the recorder has before a burst overflows it.
    tick_topics: topics published once per control period with sim-time stamps,
        relative names matched at the end of a full name (``joint_states`` matches
        ``/robot1/joint_states``); their gaps are counted (:mod:`wheelleg_bag.gaps`).
    namespaces: the robots' namespaces in which the relative ``declared_topics`` are
        subscribed at start (``["/robot1", "/robot2"]``: one recorder for several robots);
        ``""`` = the recorder's own namespace (one robot, as start.sh runs it); a
        relative namespace is taken inside the recorder's.
    """

    output: str = spec(
        "bag folder to create (must not exist), relative to the working directory; "
        "time.strftime fields are expanded at start")
    include_regex: str = spec(
        "record the topics whose full name matches (re.fullmatch, as rosbag2's --regex); "
        "'' = every topic")
    exclude_regex: str = spec("never record the topics whose full name matches; '' = none")
    declared_topics: tuple[str, ...] = spec(
        "'<topic> <pkg/msg/Type> [transient_local]' entries subscribed at start, before "
        "any publisher exists (relative names in each of namespaces); transient_local: "
        "latched topics")
    compression: str = spec("MCAP chunk compression: none or zstd")
    chunk_size: int = spec("a chunk is closed once it holds this many bytes", "B", low=1)
    flush_period: float = spec(
        "a chunk is closed and the file flushed at least this often: what kill -9 can "
        "lose", "s", low=0.0)
    discovery_period: float = spec("how often the ROS graph is polled for new topics", "s",
                                   low=0.0)
    subscription_depth: int = spec(
        "keep-last depth of every subscription: the slack before a burst overflows it",
        "messages", low=1)
    tick_topics: tuple[str, ...] = spec(
        "topics published once per control period with sim-time stamps, whose gaps are "
        "counted (relative names match the end of a full name)")
    namespaces: tuple[str, ...] = spec(
        "the robots' namespaces in which the relative declared_topics are subscribed at "
        "start; '' = the recorder's own; a relative one is inside the recorder's")

    def __post_init__(self) -> None:
        if not self.output:
            raise ValueError("output must name a bag folder")
        if self.compression not in ("none", "zstd"):
            raise ValueError(f"compression must be 'none' or 'zstd', got '{self.compression}'")
        for name in ("chunk_size", "subscription_depth"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        for name in ("flush_period", "discovery_period"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 s, got {getattr(self, name)}")
        for pattern in (self.include_regex, self.exclude_regex):
            try:
                re.compile(pattern)
            except re.error as exc:
                raise ValueError(f"bad topic regex '{pattern}': {exc}") from None
        declared(self.declared_topics)
        for name in self.tick_topics:
            if not name.strip("/") or " " in name:
                raise ValueError(f"tick_topics entry '{name}' is not a topic name")
        if not self.namespaces:
            raise ValueError("namespaces must name at least one namespace (\"\" = the "
                             "recorder's own)")
        for namespace in self.namespaces:
            if namespace.strip("/"):
                try:
                    robots.normalize(namespace)
                except ValueError as exc:
                    raise ValueError(f"namespaces: {exc}") from None

    def declared_subscriptions(self) -> list[tuple[str, str, bool]]:
        """(topic, type, transient_local) to subscribe at start: see
        :func:`in_namespaces`."""
        return in_namespaces(declared_entries(self.declared_topics), self.namespaces)


class TopicSelector:
    """Which topics to record (include, then exclude, full-name regexes)."""

    def __init__(self, include_regex: str, exclude_regex: str) -> None:
        self._include = re.compile(include_regex) if include_regex else None
        self._exclude = re.compile(exclude_regex) if exclude_regex else None

    def matches(self, topic: str) -> bool:
        """True if ``topic`` (full name) is to be recorded."""
        if self._include is not None and not self._include.fullmatch(topic):
            return False
        return self._exclude is None or not self._exclude.fullmatch(topic)


def declared(entries: tuple[str, ...]) -> list[tuple[str, str]]:
    """(topic, type) pairs of ``declared_topics`` entries (ValueError names a bad one)."""
    return [(topic, type_name) for topic, type_name, _ in declared_entries(entries)]


def declared_entries(entries: tuple[str, ...]) -> list[tuple[str, str, bool]]:
    """(topic, type, transient_local) of ``declared_topics`` entries (ValueError names
    a bad one)."""
    result = []
    for entry in entries:
        parts = entry.split()
        if (
            len(parts) not in (2, 3)
            or parts[1].count("/") != 2
            or (len(parts) == 3 and parts[2] != "transient_local")
        ):
            raise ValueError(
                f"declared_topics entry '{entry}' is not '<topic> <pkg/msg/Type> "
                "[transient_local]'"
            )
        result.append((parts[0], parts[1], len(parts) == 3))
    return result


def in_namespaces(entries: list[tuple[str, str, bool]], namespaces: tuple[str, ...]
                  ) -> list[tuple[str, str, bool]]:
    """The declared ``entries`` (topic, type, transient_local) for each of ``namespaces``:
    a relative topic once per namespace (``joint_states`` in ``/robot1`` ->
    ``/robot1/joint_states``; in ``""``, left relative: the recorder's namespace; in
    ``robot1``, ``robot1/joint_states``: inside the recorder's), an absolute one once;
    namespace by namespace, each in the order of ``entries``; no topic twice."""
    result: dict[str, tuple[str, str, bool]] = {}
    for namespace in namespaces:
        for topic, type_name, transient_local in entries:
            if not topic.startswith("/") and namespace.strip("/"):
                ns = robots.normalize(namespace)
                topic = robots.join(ns, topic) if namespace.startswith("/") else (
                    ns.lstrip("/") + "/" + topic)
            result.setdefault(topic, (topic, type_name, transient_local))
    return list(result.values())
