"""Timing and topic selection of bag replay (no rclpy).

Replay keeps the recorded spacing of the messages' receive (log) times, divided by the
rate. Re-simulation instead sends each command at the *sim* time at which it was
recorded: the last ``/clock`` value received before it (commands such as
geometry_msgs/Twist carry no stamp of their own).

Robots (:mod:`wheelleg_bag.robots`): with a ``namespace`` the player plays that robot's
topics and the global ones (``/clock``, ``/tf``, ``/tf_static``), and relative
``topics`` name the robot's own. Without one, a bag of one robot is played as it is,
relative names matching in any namespace; a bag of several robots is refused, naming
them, unless every topic asked for is an absolute name.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Iterable, Sequence

from wheelleg_bag import robots

RESIM_TOPICS = ("cmd_vel", "jump_command")  # what a user sends to the graph


@dataclass(frozen=True)
class PlayerConfig:
    """Parameters of the player node (``config/player.yaml``).

    bag: bag folder (or .mcap file) to play.
    rate: playback speed factor [-] (2 = twice as fast).
    topics: space-separated topics to play, "" = all (re-simulation: cmd_vel and
        jump_command); relative names match in any namespace.
    loop: play again and again until stopped.
    clock: publish /clock from the bag's time at this rate [Hz], 0 = off; the recorded
        /clock topic is then not played.
    qos_depth: keep-last depth of each publisher [messages].
    wait_for_subscribers: before playing, wait until every publisher has this many
        matched subscriptions (0 = start at once).
    resim: re-simulate: send the command topics when the live /clock reaches the sim
        time at which they were recorded (rate, loop and clock do not apply).
    namespace: the robot to play in a bag of several (``robot2`` or ``/robot2``): its
        topics and the global ones; "" = the bag's only robot (every topic).
    """

    bag: str
    rate: float
    topics: str
    loop: bool
    clock: float
    qos_depth: int
    wait_for_subscribers: int
    resim: bool
    namespace: str

    def __post_init__(self) -> None:
        if not self.bag:
            raise ValueError("bag must name a bag folder (-p bag:=DIR)")
        if not self.rate > 0:
            raise ValueError(f"rate must be > 0, got {self.rate}")
        if self.clock < 0:
            raise ValueError(f"clock must be >= 0 Hz, got {self.clock}")
        if self.qos_depth <= 0 or self.wait_for_subscribers < 0:
            raise ValueError("qos_depth must be > 0 and wait_for_subscribers >= 0")
        if self.resim and (self.loop or self.clock):
            raise ValueError("resim follows the live /clock: loop and clock do not apply")
        if self.namespace:
            robots.normalize(self.namespace)  # ValueError names a bad one

    def wanted_topics(self) -> list[str] | None:
        """The topic names asked for (None = all)."""
        names = self.topics.split()
        if not names and self.resim:
            return list(RESIM_TOPICS)
        return names or None


def topic_matches(topic: str, wanted: str) -> bool:
    """``wanted`` names ``topic``: equal, or a relative name ``topic`` ends with
    (``cmd_vel`` matches ``/cmd_vel`` and ``/robot1/cmd_vel``)."""
    if wanted.startswith("/"):
        return topic == wanted
    return topic == "/" + wanted or topic.endswith("/" + wanted)


def select_topics(topics: Iterable[str], wanted: Sequence[str] | None) -> list[str]:
    """The bag topics to replay: all if ``wanted`` is None or empty (sorted)."""
    topics = sorted(topics)
    if not wanted:
        return topics
    return [t for t in topics if any(topic_matches(t, w) for w in wanted)]


def select_for_robot(topics: Iterable[str], wanted: Sequence[str] | None,
                     namespace: str) -> list[str]:
    """The bag topics to replay for the robot in ``namespace`` ("" = none given; see the
    module docstring); NamespaceError if none can be chosen."""
    names = list(topics)
    if not namespace:
        if len(robots.robot_namespaces(names)) > 1 and (
                not wanted or any(not w.startswith("/") for w in wanted)):
            robots.choose_namespace(names, None)  # raises, naming the robots
        return select_topics(names, wanted)
    ns = robots.choose_namespace(names, namespace)
    scope = robots.scope_topics(names, ns)
    if not wanted:
        return scope
    full = {robots.join(ns, w) for w in wanted}
    return [t for t in scope if t in full]


def wall_offset(log_time_ns: int, first_log_time_ns: int, rate: float) -> float:
    """Seconds after the start of playback at which a message is due."""
    if not rate > 0:
        raise ValueError(f"rate must be > 0, got {rate}")
    return (log_time_ns - first_log_time_ns) * 1e-9 / rate


class SimTimeline:
    """Maps receive times in a bag to the sim time then current (from its /clock)."""

    def __init__(self, clock_samples: Sequence[tuple[int, int]]) -> None:
        """clock_samples: (log time [ns], /clock value [ns]) in log-time order."""
        if not clock_samples:
            raise ValueError("the bag has no /clock messages: it cannot be re-simulated")
        self._log_times = [s[0] for s in clock_samples]
        self._sim_times = [s[1] for s in clock_samples]

    def sim_time_at(self, log_time_ns: int) -> int:
        """Sim time [ns] of the last /clock received at or before ``log_time_ns``
        (the first one if the message came before any)."""
        i = bisect.bisect_right(self._log_times, log_time_ns) - 1
        return self._sim_times[max(i, 0)]
