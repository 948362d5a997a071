"""Timing and topic selection of bag replay (no rclpy).

Replay keeps the recorded spacing of the messages' receive (log) times, divided by the
rate (:class:`ReplayTimer`; optionally with a /clock of the bag's time). Re-simulation
instead sends each command at the *sim* time at which it was recorded: the last
``/clock`` value received before it (commands such as geometry_msgs/Twist carry no
stamp of their own), once the live /clock has reached it (:class:`ResimSchedule`).

Robots (:mod:`wheelleg_bag.robots`): with a ``namespace`` the player plays that robot's
topics and the global ones (``/clock``, ``/tf``, ``/tf_static``), and relative
``topics`` name the robot's own. Without one, a bag of one robot is played as it is,
relative names matching in any namespace; a bag of several robots is refused, naming
them, unless every topic asked for is an absolute name.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Any, Generic, Iterable, Sequence, TypeVar

from wheelleg_bag import robots
from wheelleg_common.params import spec

RESIM_TOPICS = ("cmd_vel", "jump_command")  # what a user sends to the graph
CLOCK = "/clock"
MAX_SLEEP = 0.05  # [s] the player looks at the time (and ROS) at least this often
T = TypeVar("T")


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

    bag: str = spec("bag folder (or .mcap file) to play (scripts/replay sets it)")
    rate: float = spec("playback speed factor (2 = twice as fast)", "", low=0.0)
    topics: str = spec(
        "space-separated topics to play, '' = all (resim: cmd_vel and jump_command); "
        "relative names match in any namespace")
    loop: bool = spec("play again and again until stopped")
    clock: float = spec(
        "publish /clock from the bag's time at this rate, 0 = off (the recorded /clock "
        "is then not played)", "Hz", low=0.0)
    qos_depth: int = spec("keep-last depth of each publisher", "messages", low=1)
    wait_for_subscribers: int = spec(
        "before playing, wait until every publisher has this many matched subscriptions "
        "(0 = start at once)", "", low=0)
    resim: bool = spec(
        "re-simulate: send the command topics when the live /clock reaches the sim time "
        "they were recorded at (rate, loop and clock do not apply)")
    namespace: str = spec(
        "the robot to play in a bag of several (robot2 or /robot2): its topics and the "
        "global ones; '' = the bag's only robot")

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


def topics_to_play(bag_topics: Iterable[str], config: PlayerConfig) -> list[str]:
    """The topics of a bag that ``config`` plays (:func:`select_for_robot`; not the
    recorded /clock when the player makes its own); ValueError if there are none or no
    robot can be chosen (the message names the robots)."""
    topics = select_for_robot(bag_topics, config.wanted_topics(), config.namespace)
    if config.clock:
        topics = [t for t in topics if t != CLOCK]
    if not topics:
        raise ValueError(f"no topic of {config.bag} matches {config.wanted_topics()}")
    return topics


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


def bag_timeline(bag: Any) -> SimTimeline:
    """The :class:`SimTimeline` of the recorded /clock of an open
    :class:`wheelleg_bag.reader.Bag` (ValueError if it has none)."""
    if CLOCK not in bag.topics:
        return SimTimeline([])
    return SimTimeline([(log_ns, c.clock.sec * 1_000_000_000 + c.clock.nanosec)
                        for _, log_ns, c in bag.decoded([CLOCK])])


@dataclass(frozen=True)
class ReplayStep:
    """What the player does now about the next message."""

    clock_ns: int | None  # publish /clock with this bag time [ns] first; None: not now
    send: bool  # the message is due: send it
    sleep: float  # not due: sleep this long [s], then ask again


class ReplayTimer:
    """The wall-clock schedule of one pass over a bag (monotonic seconds).

    A message is due :func:`wall_offset` after ``start`` (from the pass's first
    message). With ``clock_hz`` > 0, /clock is due every 1 / clock_hz [s] from ``start``
    too, with the bag time elapsed at the rate, never past the message about to be sent
    (a late wake-up would otherwise run the clock beyond the bag). Between two, the
    player sleeps until the next is due, at most :data:`MAX_SLEEP`."""

    def __init__(self, start: float, rate: float, clock_hz: float) -> None:
        """start [s, monotonic]; rate: speed factor [-]; clock_hz: /clock rate [Hz],
        0 = none."""
        self._start = start
        self._rate = rate
        self._clock_hz = clock_hz
        self._next_clock = start
        self._first: int | None = None  # log time of the pass's first message [ns]

    def step(self, now: float, log_time_ns: int) -> ReplayStep:
        """What to do at ``now`` [s] about the message logged at ``log_time_ns``."""
        if self._first is None:
            self._first = log_time_ns
        due = self._start + wall_offset(log_time_ns, self._first, self._rate)
        clock_ns = None
        if self._clock_hz and now >= self._next_clock:
            clock_ns = min(self._first + round((now - self._start) * self._rate * 1e9),
                           log_time_ns)
            self._next_clock += 1.0 / self._clock_hz
        if now >= due:
            return ReplayStep(clock_ns, True, 0.0)
        wake = min(due, self._next_clock) if self._clock_hz else due
        return ReplayStep(clock_ns, False, min(max(wake - now, 0.0), MAX_SLEEP))


class ResimSchedule(Generic[T]):
    """Commands in bag order, each due once the live /clock has reached the sim time at
    which it was recorded (one not due holds back those after it)."""

    def __init__(self, timeline: SimTimeline, messages: Iterable[tuple[int, T]]) -> None:
        """messages: (log time [ns], message) in log-time order."""
        self.pending: list[tuple[int, T]] = [
            (timeline.sim_time_at(log_ns), message) for log_ns, message in messages]
        self.sent = 0  # how many were due so far

    def __len__(self) -> int:
        return len(self.pending)

    @property
    def done(self) -> bool:
        """Every command was due."""
        return self.sent >= len(self.pending)

    def due(self, live_ns: int) -> list[tuple[int, T]]:
        """(sim time [ns], message) of the commands due at the live sim time
        ``live_ns`` [ns] and not given before, in order."""
        start = self.sent
        while self.sent < len(self.pending) and live_ns >= self.pending[self.sent][0]:
            self.sent += 1
        return self.pending[start:self.sent]
