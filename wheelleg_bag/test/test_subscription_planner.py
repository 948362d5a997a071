"""The recorder's subscription planner, without DDS: which topics it subscribes to, when,
with which QoS, and when it subscribes again (see wheelleg_bag.subscriptions)."""

from __future__ import annotations

from wheelleg_bag.notices import Notice
from wheelleg_bag.qos import INFINITE_NS, QosChoice, QosProfile
from wheelleg_bag.recording import TopicSelector
from wheelleg_bag.subscriptions import RecordOffers, Release, Subscribe, SubscriptionPlanner

STRING = "std_msgs/msg/String"
RELIABLE_VOLATILE = QosChoice(True, False)
LATCHED = QosChoice(True, True)
BEST_EFFORT = QosChoice(False, False)


def offer(reliability: str = "reliable", durability: str = "volatile") -> QosProfile:
    return QosProfile("keep_last", 10, reliability, durability, INFINITE_NS, INFINITE_NS,
                      "automatic", INFINITE_NS, False)


class FakeGraph:
    """Topics, their publishers' offers, and what is in the bag."""

    def __init__(self) -> None:
        self.types: dict[str, list[str]] = {}
        self.offered: dict[str, list[QosProfile]] = {}
        self.recorded: set[str] = set()
        self.queries: list[str] = []

    def publish(self, name: str, *offers: QosProfile, type_name: str = STRING) -> None:
        self.types[name] = [type_name]
        self.offered[name] = list(offers)

    def offers(self, name: str) -> list[QosProfile]:
        self.queries.append(name)
        return list(self.offered.get(name, []))

    def publishers(self, name: str) -> int:
        return len(self.offered.get(name, []))


def run(planner: SubscriptionPlanner, graph: FakeGraph, drained: list[str] | None = None
        ) -> list:
    """One discovery round, done as the node does it (every subscription succeeds; a
    released subscription held a message of the topic, which is then in the bag)."""
    steps = []
    for step in planner.discover(sorted(graph.types.items()), graph.publishers,
                                 graph.offers, graph.recorded):
        steps.append(step)
        if isinstance(step, Subscribe):
            planner.subscribed(step)
        elif isinstance(step, Release) and drained is not None and step.name in drained:
            graph.recorded.add(step.name)
    return steps


def test_declared_topics_selected_once_reliable_or_latched():
    """At start: each selected declared entry once, reliable/volatile or reliable/
    transient local as declared, with no offers yet."""
    planner = SubscriptionPlanner(TopicSelector("", r".*/skip"))
    entries = [("/a", STRING, False), ("/plan", STRING, True), ("/x/skip", STRING, False),
               ("/a", STRING, True)]
    steps = []
    for step in planner.declared(entries):
        steps.append(step)
        planner.subscribed(step)
    assert steps == [Subscribe("/a", STRING, RELIABLE_VOLATILE),
                     Subscribe("/plan", STRING, LATCHED)]
    assert steps[0].describe() == f"subscribed to /a [{STRING}] reliable/volatile"


def test_new_topic_subscribed_as_offered_once_a_publisher_shows_up():
    """No publisher: nothing (its QoS is unknown). Then subscribed with what every
    publisher offers (best effort if one is), and left alone while all are matched."""
    planner = SubscriptionPlanner(TopicSelector("", ""))
    graph = FakeGraph()
    graph.types["/t"] = [STRING]
    assert run(planner, graph) == []
    graph.publish("/t", offer(), offer("best_effort"))
    assert run(planner, graph) == [Subscribe("/t", STRING, BEST_EFFORT,
                                             (offer(), offer("best_effort")))]
    assert planner.matched("/t", 2) and not planner.matched("/t", 2)
    graph.queries.clear()
    assert run(planner, graph) == []
    assert graph.queries == [], "every publisher matched: the graph is not asked"


def test_topic_of_several_types_is_named_and_not_recorded():
    planner = SubscriptionPlanner(TopicSelector("", ""))
    graph = FakeGraph()
    graph.types["/t"] = [STRING, "std_msgs/msg/Int32"]
    (step,) = run(planner, graph)
    assert step == Notice("/t", "/t has several types ['std_msgs/msg/String', "
                          "'std_msgs/msg/Int32']: not recorded")


def test_unmatchable_subscription_is_replaced_even_in_the_bag():
    """A latched declared topic whose publisher is volatile: that subscription cannot
    match it; released, then subscribed again volatile. In the bag, a best-effort
    publisher after a reliable subscription makes it subscribe again best effort."""
    planner = SubscriptionPlanner(TopicSelector("", ""))
    for step in planner.declared([("/desc", STRING, True)]):
        planner.subscribed(step)
    graph = FakeGraph()
    graph.publish("/desc", offer())
    steps = run(planner, graph)
    assert steps == [Release("/desc"),
                     Subscribe("/desc", STRING, RELIABLE_VOLATILE, (offer(),), again=True)]
    assert steps[1].describe_again() == (
        f"/desc: subscribed again as {STRING} reliable/volatile to match its publishers")
    planner.matched("/desc", 1)
    graph.recorded.add("/desc")
    graph.publish("/desc", offer(), offer("best_effort"))
    steps = run(planner, graph)
    both = (offer(), offer("best_effort"))
    assert steps == [RecordOffers("/desc", both), Release("/desc"),
                     Subscribe("/desc", STRING, BEST_EFFORT, both, again=True)]


def test_matching_subscription_of_a_topic_in_the_bag_is_kept():
    """A volatile subscription matches a latched publisher: kept once the topic is in the
    bag (a transient local one would replay what is recorded); the bag's offers are
    updated. Not in the bag yet, it is subscribed again as offered."""
    planner = SubscriptionPlanner(TopicSelector("", ""))
    for step in planner.declared([("/plan", STRING, False), ("/fresh", STRING, False)]):
        planner.subscribed(step)
    graph = FakeGraph()
    graph.publish("/plan", offer(durability="transient_local"))
    graph.publish("/fresh", offer(durability="transient_local"))
    graph.recorded.add("/plan")
    latched = (offer(durability="transient_local"),)
    assert run(planner, graph) == [
        Release("/fresh"), Subscribe("/fresh", STRING, LATCHED, latched, again=True),
        RecordOffers("/plan", latched)]


def test_type_kept_in_the_bag_and_named_once_another_comes():
    """A topic in the bag keeps its type: a publisher of another type is named (not
    recorded). Not in the bag, the subscription takes the graph's type; released with a
    message of the old type, that message puts the old type in the bag, which it keeps."""
    planner = SubscriptionPlanner(TopicSelector("", ""))
    for step in planner.declared([("/in_bag", STRING, False), ("/racing", STRING, False),
                                  ("/new", STRING, False)]):
        planner.subscribed(step)
    graph = FakeGraph()
    for name in ("/in_bag", "/racing", "/new"):
        graph.publish(name, offer(), type_name="std_msgs/msg/Int32")
    graph.recorded.add("/in_bag")
    steps = run(planner, graph, drained=["/racing"])
    assert steps == [
        RecordOffers("/in_bag", (offer(),)),
        Notice("type /in_bag", "/in_bag is now std_msgs/msg/Int32: recorded as "
               f"{STRING} (its type in the bag) only"),
        Release("/new"),
        Subscribe("/new", "std_msgs/msg/Int32", RELIABLE_VOLATILE, (offer(),), again=True),
        Release("/racing"),
        Subscribe("/racing", STRING, RELIABLE_VOLATILE, (offer(),), again=True),
    ]


def test_offers_known_or_asked_once():
    """The offers a topic is added to the bag with: those known, else asked of the graph
    (and kept: a later round then sees every publisher matched)."""
    planner = SubscriptionPlanner(TopicSelector("", ""))
    for step in planner.declared([("/a", STRING, False)]):
        planner.subscribed(step)
    asked = []

    def query() -> list[QosProfile]:
        asked.append(1)
        return [offer()]

    assert planner.offers("/a", query) == [offer()]
    assert planner.offers("/a", query) == [offer()] and len(asked) == 1
    planner.matched("/a", 1)
    graph = FakeGraph()
    graph.publish("/a", offer())
    assert run(planner, graph) == []
