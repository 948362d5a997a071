"""Which topics the recorder subscribes to, when, and with which QoS (no rclpy).

At start the recorder subscribes to its declared topics (full names), reliable and
volatile, or reliable and transient local where declared so, before any publisher
exists. Then, every discovery round, each topic of the graph that the include/exclude
regexes select and that has one type is subscribed once a publisher shows up, with the
QoS its publishers offer (:func:`wheelleg_bag.qos.request_for_offers`, rosbag2's rule).

A subscribed topic is looked at again while the graph has more publishers of it than its
subscription matched, or while its publishers' offers are not known: the offered
profiles are updated (and the bag's record of them, :class:`RecordOffers`), and the
topic is subscribed again (:class:`Release`, then :class:`Subscribe` with ``again``)
when the QoS or the type it asks for changed, except for a topic in the bag whose
subscription still matches every publisher (a new transient local subscription would
replay what is recorded already): a subscription that cannot match a publisher (a
transient local one and a volatile publisher, a reliable one and a best-effort
publisher) is always replaced, since that publisher would go unrecorded. A topic in the
bag keeps its type there; a publisher of another type is named once and not recorded.

The planner decides; the recorder node does what each step says and tells the planner
what it did (:meth:`SubscriptionPlanner.subscribed`, :meth:`SubscriptionPlanner.matched`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Container, Iterable, Iterator, Sequence, Union

from wheelleg_bag.notices import Notice
from wheelleg_bag.qos import QosChoice, QosProfile, request_for_offers
from wheelleg_bag.recording import RecorderConfig, TopicSelector


@dataclass
class SubscribedTopic:
    """A topic the recorder holds a subscription of, as the planner knows it."""

    name: str  # full topic name
    type_name: str  # pkg/msg/Type the subscription takes
    qos: QosChoice  # what the subscription asked for
    offers: list[QosProfile] = field(default_factory=list)  # [] = not known yet
    matched: int = 0  # publishers the subscription has matched [count]


@dataclass(frozen=True)
class Subscribe:
    """Subscribe to ``name`` as ``type_name`` with ``qos``; ``offers``: the publishers'
    offered profiles (empty for a declared topic at start); ``again``: it replaces the
    subscription a :class:`Release` just ended."""

    name: str
    type_name: str
    qos: QosChoice
    offers: tuple[QosProfile, ...] = ()
    again: bool = False

    def describe(self) -> str:
        """The log line of a subscription made."""
        return f"subscribed to {self.name} [{self.type_name}] {self.qos.describe()}"

    def describe_again(self) -> str:
        """The log line of a topic subscribed again."""
        return (f"{self.name}: subscribed again as {self.type_name} {self.qos.describe()} "
                "to match its publishers")


@dataclass(frozen=True)
class Release:
    """Take (and record) everything the subscription of ``name`` holds, then destroy it."""

    name: str


@dataclass(frozen=True)
class RecordOffers:
    """The bag's record of the offered QoS profiles of ``name`` is now ``offers``."""

    name: str
    offers: tuple[QosProfile, ...]


Step = Union[Subscribe, Release, RecordOffers, Notice]


class SubscriptionPlanner:
    """What the recorder subscribes to (see the module docstring)."""

    def __init__(self, selector: TopicSelector) -> None:
        self.selector = selector
        self.topics: dict[str, SubscribedTopic] = {}

    @classmethod
    def for_config(cls, config: RecorderConfig) -> SubscriptionPlanner:
        """The planner of ``config``'s include/exclude regexes."""
        return cls(TopicSelector(config.include_regex, config.exclude_regex))

    def declared(self, entries: Iterable[tuple[str, str, bool]]) -> Iterator[Subscribe]:
        """The subscriptions at start, from (full name, type, transient_local) entries:
        each selected one not subscribed yet (asked for as it comes: a subscription
        the node made counts for the next entries)."""
        for name, type_name, transient_local in entries:
            if self.selector.matches(name) and name not in self.topics:
                yield Subscribe(name, type_name, QosChoice(True, transient_local))

    def subscribed(self, step: Subscribe) -> None:
        """The node made the subscription ``step`` asked for."""
        self.topics[step.name] = SubscribedTopic(step.name, step.type_name, step.qos,
                                                 list(step.offers))

    def matched(self, name: str, count: int) -> bool:
        """The subscription of ``name`` matches ``count`` publishers now; True if that
        is a change (the recorder says so)."""
        topic = self.topics[name]
        if count == topic.matched:
            return False
        topic.matched = count
        return True

    def offers(self, name: str, query: Callable[[], list[QosProfile]]) -> list[QosProfile]:
        """The offered profiles of subscribed ``name``; asked of the graph (``query``)
        and kept if none are known yet."""
        topic = self.topics[name]
        if not topic.offers:
            topic.offers = query()
        return topic.offers

    def discover(
        self,
        graph: Iterable[tuple[str, Sequence[str]]],
        publishers: Callable[[str], int],
        offers: Callable[[str], list[QosProfile]],
        recorded: Container[str],
    ) -> Iterator[Step]:
        """The steps of one discovery round, topic by topic, lazily (each asked for
        once the node has done the one before).

        graph: (full name, types) of every topic; publishers(name): how many the graph
        has; offers(name): their offered profiles; recorded: the topics in the bag."""
        for name, types in graph:
            if self.selector.matches(name):
                yield from self._plan(name, list(types), publishers, offers, recorded)

    def _plan(self, name: str, types: list[str], publishers: Callable[[str], int],
              offers_of: Callable[[str], list[QosProfile]],
              recorded: Container[str]) -> Iterator[Step]:
        if len(types) != 1:
            yield Notice(name, f"{name} has several types {types}: not recorded")
            return
        graph_type = types[0]
        topic = self.topics.get(name)
        if topic is not None and topic.offers and publishers(name) <= topic.matched:
            return  # every publisher matched: nothing to do
        offers = offers_of(name)
        if not offers:
            return  # no publisher (yet): its QoS is unknown
        wanted = request_for_offers(offers)
        if topic is None:
            yield Subscribe(name, graph_type, wanted, tuple(offers))
            return
        topic.offers = offers
        if name in recorded:
            yield RecordOffers(name, tuple(offers))
            if graph_type != topic.type_name:
                yield Notice(f"type {name}", f"{name} is now {graph_type}: recorded as "
                             f"{topic.type_name} (its type in the bag) only")
                return
        unmatchable = ((topic.qos.reliable and not wanted.reliable)
                       or (topic.qos.transient_local and not wanted.transient_local))
        if wanted == topic.qos and graph_type == topic.type_name:
            return  # discovery still matching it
        if name in recorded and not unmatchable:
            return
        yield Release(name)  # what the old subscription holds is recorded first
        del self.topics[name]
        type_name = topic.type_name if name in recorded else graph_type
        yield Subscribe(name, type_name, wanted, tuple(offers), again=True)
