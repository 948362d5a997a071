"""The ROS graph's publishers of the controller's inputs, counted (no rclpy).

Every ``graph_period`` s of wall time the node counts the publishers of the watched
topics (:data:`WATCHED`); more than one on a topic is an ERROR that names the nodes (a
stranger's messages cannot be told from the real source's), logged when the set changes
and said in every status until one publisher is left. A publisher the graph does not
name yet (its node's discovery info comes after its endpoint's) is looked at again
soon, after :data:`RENAME_WAIT`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.levels import ERROR, OK
from wheelleg_control.reference_supervisor import Endpoint

#: Topics whose publishers are counted (body_plan's also go to the reference supervisor).
WATCHED = ("body_plan", "body_reference", "joint_states", "imu/data")
#: A nameless publisher: the graph is looked at again this long [s wall] later.
RENAME_WAIT = 0.1
#: What a crowd on each topic means, after the publishers' names in the log line.
CROWD_MEANING = {
    "body_reference": "the planner's liveness cannot be told from a stranger's",
}


@dataclass(frozen=True)
class GraphNews:
    """A change of a topic's publishers to log: ERROR (a crowd, or a new one), OK (one
    publisher again)."""

    level: int
    text: str


def publisher_names(publishers: list[Endpoint]) -> str:
    """The publishers' node names, comma separated ('(node not known yet)' for a nameless
    one)."""
    return ", ".join(p.node or "(node not known yet)" for p in publishers)


class PublisherWatch:
    """The counts of :data:`WATCHED` (see the module doc); times in s of wall time."""

    def __init__(self, period: float) -> None:
        self.period = period
        self.problems: dict[str, str] = {}  # topic -> what its crowd is, if > 1 publisher
        self.names: dict[str, str] = {}  # topic -> 'count: names', for diagnostics
        self.last_wall = -math.inf

    def due(self, wall: float) -> bool:
        """Whether the graph is to be counted at ``wall``."""
        return wall - self.last_wall >= self.period

    def begin(self, wall: float) -> None:
        """A count starts at ``wall``."""
        self.last_wall = wall

    def seen(self, topic: str, publishers: list[Endpoint], wall: float) -> None:
        """The publishers of ``topic`` now (their names for diagnostics)."""
        if any(not p.node for p in publishers):  # look again soon for its name
            self.last_wall = min(self.last_wall, wall - self.period + RENAME_WAIT)
        names = publisher_names(publishers)
        self.names[topic] = f"{len(publishers)}: {names}" if publishers else "0"

    def judge(self, topic: str, publishers: list[Endpoint], crowd_rule: str) -> GraphNews | None:
        """What changed on ``topic`` to log; ``crowd_rule``: what the controller accepts
        from a crowd on body_plan."""
        names = publisher_names(publishers)
        if len(publishers) > 1:
            text = f"{len(publishers)} publishers on {topic}: {names}"
            if self.problems.get(topic) == text:
                return None
            self.problems[topic] = text
            meaning = crowd_rule if topic == "body_plan" else CROWD_MEANING.get(
                topic, "messages cannot be told apart")
            return GraphNews(ERROR, f"{text}: {meaning}")
        if topic in self.problems:
            del self.problems[topic]
            return GraphNews(OK, f"{topic}: one publisher again ({names or 'none'})")
        return None
