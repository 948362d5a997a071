"""What a recording misses: control periods absent from the per-tick topics, and
messages that publishers sent but that never reached the bag.

**Ticks.** The simulator publishes ``joint_states``, ``imu/data`` and
``ground_truth/odom`` once per control period, stamped with its sim time, and the
controller answers each state with a ``joint_commands`` stamped with the state it
answers: in a complete recording the stamps of each such topic step by one control
period. A *gap* is a step of more than 1.5 periods; it misses ``round(step / period) -
1`` ticks. The period is read from the data: the topic's most common stamp step (2 ms
at the simulator's 500 Hz ``control_rate``). Repeated stamps (a lockstep simulator
republishes its start state until a controller answers) are not gaps; a stamp older
than the one before is counted as out of order (e.g. the controller's safe command
after the simulator stopped). A topic that starts later than the earliest per-tick
topic of its namespace misses the ticks in between (*at start*); one that stops more
than one tick before the latest misses the ticks beyond that one (*at end*: the
simulator may stop before the answer to its last state comes).

**Lost messages.** The recorder stores each message's DDS publication sequence number
(per publisher: 1, 2, 3, ...) as the MCAP message ``sequence`` and says so in the
channel metadata (``sequence: publisher``). A jump in a publisher's sequence is
messages that publisher sent and the bag does not have (*lost*: e.g. the publisher's
keep-last history overwrote them while the recorder stalled); a per-tick publisher whose
first recorded message is not its first (sequence > 1) sent messages before the
recorder matched it (*before match*). So the ticks a topic misses split into those lost
on the way (the recording's fault) and those never published (a free-running
controller that skipped a state, a simulator that stopped early). Several publishers on
one topic are told apart by their sequences (each continues the stream whose last
sequence is the largest below it; a sequence at or below every stream's starts a new
one): exact when the recorder matched each from its first message, as in a start.sh run.
Other topics are joined when the recorder discovers them, after some publishers spoke
(``/rosout``, ``/parameter_events``: one publisher per node): their losses are counted
only if they had one publisher (the recorder's matched count; in a bag, the offered
QoS profiles, one per publisher).

No rclpy: the recorder counts with :class:`RecordingCounter` as it writes; ``bag info``
and the metrics report use :func:`bag_gaps` on a bag. Stamps come from the raw CDR
bytes (the ``std_msgs/Header`` every per-tick message starts with).
"""

from __future__ import annotations

import bisect
import struct
from collections import Counter
from dataclasses import dataclass, field
from typing import Iterable

#: Topics published once per control period, stamped with sim time (relative names;
#: ``tick_topics`` of ``config/recorder.yaml`` is where the recorder and the tools read them).
TICK_TOPICS = ("joint_states", "imu/data", "joint_commands", "ground_truth/odom")
GAP_FACTOR = 1.5  # a step longer than this many periods is a gap
MAX_STREAMS = 64  # publishers (sequence streams) told apart per topic
SEQUENCE_KEY = "sequence"  # channel metadata key; value "publisher"
SEQUENCE_PUBLISHER = "publisher"
_STAMP_LE = struct.Struct("<iI")
_STAMP_BE = struct.Struct(">iI")


def header_stamp_ns(data: bytes) -> int | None:
    """The ``header.stamp`` [ns] of a serialized (CDR) message that starts with a
    ``std_msgs/Header`` (JointState, Imu, Odometry, ...); None if it cannot be read.

    CDR: 4 bytes of encapsulation (second byte odd = little endian), then the stamp:
    int32 sec, uint32 nanosec."""
    if len(data) < 12:
        return None
    sec, nanosec = (_STAMP_LE if data[1] & 1 else _STAMP_BE).unpack_from(data, 4)
    return sec * 1_000_000_000 + nanosec


def _missing(step_ns: int, period_ns: int) -> int:
    """Ticks a stamp step misses at ``period_ns``."""
    if step_ns <= GAP_FACTOR * period_ns:
        return 0
    return max(1, round(step_ns / period_ns) - 1)


@dataclass
class StampCounter:
    """The stamps of one per-tick topic, counted as they come."""

    first_ns: int | None = None
    last_ns: int | None = None
    repeated: int = 0  # same stamp as the one before (a republished start state)
    out_of_order: int = 0  # older than the one before
    unreadable: int = 0  # no header stamp could be read
    steps: Counter = field(default_factory=Counter)  # stamp step [ns] -> how many

    def add(self, stamp_ns: int | None) -> int:
        """Count one stamp; the ticks missing just before it (0 while the period is
        not known yet)."""
        if stamp_ns is None:
            self.unreadable += 1
            return 0
        last = self.last_ns
        if last is None:
            self.first_ns = self.last_ns = stamp_ns
            return 0
        step = stamp_ns - last
        if step <= 0:
            if step == 0:
                self.repeated += 1
            else:
                self.out_of_order += 1
            return 0
        self.last_ns = stamp_ns
        self.steps[step] += 1
        period = self.period_ns()
        return _missing(step, period) if period else 0

    def period_ns(self) -> int | None:
        """The most common stamp step [ns] (ties: the shortest); None before two
        distinct stamps."""
        if not self.steps:
            return None
        return min(self.steps.items(), key=lambda kv: (-kv[1], kv[0]))[0]

    def gaps(self, period_ns: int | None) -> tuple[int, int, int]:
        """(gaps, ticks missing, ticks of the longest gap) inside the topic."""
        if not period_ns:
            return 0, 0, 0
        gaps = missing = largest = 0
        for step, count in self.steps.items():
            lost = _missing(step, period_ns)
            if lost:
                gaps += count
                missing += lost * count
                largest = max(largest, lost)
        return gaps, missing, largest


@dataclass
class SequenceCounter:
    """The publication sequence numbers of one topic, counted as they come."""

    streams: list[int] = field(default_factory=list)  # last sequence of each, sorted
    lost: int = 0  # jumps inside a stream
    before_match: int = 0  # first sequence - 1 of each stream
    unknown: int = 0  # messages without a sequence number
    publishers: int = 0  # streams seen (publishers told apart)

    def add(self, sequence: int | None) -> int:
        """Count one sequence number; the messages lost just before it."""
        if not sequence or sequence < 0:
            self.unknown += 1
            return 0
        streams = self.streams
        i = bisect.bisect_left(streams, sequence) - 1  # the largest last below it
        if i < 0:  # at or below every stream's last: a publisher of its own
            self.publishers += 1
            if len(streams) < MAX_STREAMS:
                streams.insert(0, sequence)
            self.before_match += sequence - 1
            return 0
        lost = sequence - streams[i] - 1
        del streams[i]
        bisect.insort(streams, sequence)
        self.lost += lost
        return lost


@dataclass
class TopicCounter:
    """Everything counted of one topic."""

    tick: bool  # a per-tick topic (stamps are counted)
    messages: int = 0
    publishers: int = 0  # most publishers matched at once (as the recorder knew them)
    stamps: StampCounter = field(default_factory=StampCounter)
    sequences: SequenceCounter = field(default_factory=SequenceCounter)

    def add(self, data: bytes, sequence: int | None) -> tuple[int, int]:
        """Count one message; (ticks missing, messages lost) just before it."""
        self.messages += 1
        lost = self.sequences.add(sequence)
        missing = self.stamps.add(header_stamp_ns(data)) if self.tick else 0
        return missing, lost


@dataclass(frozen=True)
class TopicReport:
    """What one topic misses."""

    topic: str
    tick: bool
    messages: int
    period_ns: int | None
    gaps: int  # gaps inside the topic (ticks)
    missing: int  # ticks missing inside the topic
    largest_gap: int  # ticks of its longest gap
    missing_at_start: int  # ticks before its first, after its namespace's earliest
    missing_at_end: int  # ticks after its last (beyond one), before the latest
    out_of_order: int
    unreadable: int  # messages whose stamp could not be read
    lost: int | None  # messages lost inside a publisher's stream; None: not known
    before_match: int | None  # messages a publisher sent before the recorder matched it
    publishers: int  # sequence streams seen (0: not known)
    ticks: int  # distinct stamps (per-tick topics)

    @property
    def ticks_missing(self) -> int:
        """Every tick the topic misses (0 for a topic that is not per-tick)."""
        return self.missing + self.missing_at_start + self.missing_at_end

    @property
    def counted(self) -> bool:
        """Losses are counted: sequence numbers known, and one publisher (or a per-tick
        topic, where several are told apart by their sequences; elsewhere a publisher
        the recorder joined late would look like a jump in another's sequence)."""
        return self.lost is not None and (self.tick or self.publishers <= 1)

    @property
    def lost_before_match(self) -> int:
        """Ticks missing at start that their publisher sent before the recorder matched
        it (a lockstep simulator's first start state, sent again until a controller
        answers, is not missing: only ticks missing at start count)."""
        if not (self.tick and self.counted):
            return 0
        return min(self.before_match or 0, self.missing_at_start)

    @property
    def lost_total(self) -> int:
        """Messages published and not in the bag: jumps in a publisher's sequence, and
        on a per-tick topic the ticks missing at start it sent before the recorder
        matched it (other topics the recorder joins late by design)."""
        if not self.counted:
            return 0
        return (self.lost or 0) + self.lost_before_match

    @property
    def clean(self) -> bool:
        """No tick missing, nothing lost, every stamp readable."""
        return not (self.ticks_missing or self.lost_total or self.unreadable)

    def describe(self) -> str:
        """``/joint_commands: 251 ticks missing (1 gap of 231, 20 at start); 251 lost``."""
        parts = []
        if self.gaps:
            parts.append(f"{self.gaps} gap{_s(self.gaps)} of {self.missing}"
                         + (f" (largest {self.largest_gap})" if self.gaps > 1 else ""))
        if self.missing_at_start:
            parts.append(f"{self.missing_at_start} at start")
        if self.missing_at_end:
            parts.append(f"{self.missing_at_end} at end")
        text = [f"{self.ticks_missing} tick{_s(self.ticks_missing)} missing "
                f"({', '.join(parts)})"] if parts else []
        if not self.counted:
            if text and self.lost is not None:
                text.append(f"losses unknown ({self.publishers} publishers)")
        else:
            lost = []
            if self.lost:
                lost.append(f"{self.lost} lost")
            if self.lost_before_match:
                lost.append(f"{self.lost_before_match} sent before the recorder matched")
            # what the sequences cover (not the end: no later message tells)
            unpublished = self.missing + self.missing_at_start - self.lost_total
            if unpublished > 0:
                lost.append(f"{unpublished} not published")
            if lost:
                text.append(", ".join(lost) + (f" ({self.publishers} publishers)"
                                               if self.publishers > 1 else ""))
        if self.unreadable:
            text.append(f"{self.unreadable} without a readable stamp")
        return f"{self.topic}: {'; '.join(text)}"


def _s(n: int) -> str:
    return "" if n == 1 else "s"


@dataclass(frozen=True)
class GapReport:
    """The topics of a recording and what they miss."""

    topics: tuple[TopicReport, ...]

    @property
    def ticks(self) -> tuple[TopicReport, ...]:
        """The per-tick topics."""
        return tuple(t for t in self.topics if t.tick)

    @property
    def ticks_missing(self) -> int:
        """Ticks missing, all per-tick topics."""
        return sum(t.ticks_missing for t in self.topics)

    @property
    def lost(self) -> int:
        """Messages published and not in the bag, all topics."""
        return sum(t.lost_total for t in self.topics)

    @property
    def clean(self) -> bool:
        """Nothing missing, nothing lost."""
        return all(t.clean for t in self.topics)

    def summary(self) -> str:
        """One line: ``none (4 per-tick topics, up to 4501 ticks of 2 ms; 0 messages
        lost)``, or the totals and what each topic that misses something misses."""
        details = self.details()
        return self.headline() + (": " + " | ".join(details) if details else "")

    def headline(self) -> str:
        """The totals: ``none (...)`` or ``251 ticks missing, 251 messages lost (...)``."""
        ticks = self.ticks
        periods = sorted({t.period_ns for t in ticks if t.period_ns})
        period = "/".join(f"{p * 1e-6:g}" for p in periods) + " ms" if periods else "no period"
        count = max((t.ticks for t in ticks), default=0)
        known = any(t.counted for t in self.topics)
        lost = (f"{self.lost} message{_s(self.lost)} lost" if known
                else "losses unknown: no publisher sequence numbers in the bag")
        of = (f"{len(ticks)} per-tick topic{_s(len(ticks))}, up to {count} tick{_s(count)}"
              f" of {period}")
        if self.clean:
            order = sum(t.out_of_order for t in ticks)
            extra = f", {order} stamp{_s(order)} out of order" if order else ""
            return f"none ({of}; {lost}{extra})"
        return f"{self.ticks_missing} tick{_s(self.ticks_missing)} missing, {lost} ({of})"

    def details(self) -> list[str]:
        """One line per topic that misses something."""
        return [t.describe() for t in self.topics if not t.clean]

    def select(self, topics: Iterable[str]) -> GapReport:
        """The report of ``topics`` only (e.g. one robot's: :mod:`wheelleg_bag.robots`);
        each topic keeps what it was counted against (its namespace's per-tick topics)."""
        wanted = set(topics)
        return GapReport(tuple(t for t in self.topics if t.topic in wanted))


class RecordingCounter:
    """Counts the messages of a recording as they are written (topics by full name)."""

    def __init__(self, tick_suffixes: Iterable[str] = TICK_TOPICS) -> None:
        self.tick_suffixes = tuple(s.strip("/") for s in tick_suffixes)
        self.topics: dict[str, TopicCounter] = {}
        self.sequence_known: set[str] = set()

    def is_tick(self, topic: str) -> bool:
        """True if ``topic`` ends with one of the per-tick suffixes."""
        return any(topic == "/" + s or topic.endswith("/" + s) for s in self.tick_suffixes)

    def topic(self, topic: str, sequences: bool = True) -> TopicCounter:
        """The counter of ``topic`` (made on first use); ``sequences``: its messages
        carry publisher sequence numbers."""
        counter = self.topics.get(topic)
        if counter is None:
            counter = self.topics[topic] = TopicCounter(self.is_tick(topic))
            if sequences:
                self.sequence_known.add(topic)
        return counter

    def publishers(self, topic: str, count: int) -> None:
        """``count`` publishers of ``topic`` are matched now (the most is kept)."""
        counter = self.topic(topic)
        counter.publishers = max(counter.publishers, count)

    def report(self) -> GapReport:
        """What each topic misses (per-tick topics: against the others of their
        namespace at start and end)."""
        return _report(self.topics, self.sequence_known, self.tick_suffixes)


def _report(topics: dict[str, TopicCounter], sequence_known: set[str],
            suffixes: tuple[str, ...]) -> GapReport:
    groups: dict[str, list[TopicCounter]] = {}
    for name, c in topics.items():
        if c.tick and c.stamps.first_ns is not None:
            groups.setdefault(_namespace(name, suffixes), []).append(c)
    reports = []
    for name in sorted(topics):
        c = topics[name]
        seq = c.sequences if name in sequence_known else None
        period = gaps = missing = largest = start = end = 0
        if c.tick:
            peers = groups.get(_namespace(name, suffixes), [])
            period = c.stamps.period_ns() or min(
                (p for g in peers if (p := g.stamps.period_ns())), default=0)
            gaps, missing, largest = c.stamps.gaps(period)
            if period and c.stamps.first_ns is not None:
                earliest = min(g.stamps.first_ns for g in peers)
                latest = max(g.stamps.last_ns for g in peers)
                start = max(0, round((c.stamps.first_ns - earliest) / period))
                end = max(0, round((latest - c.stamps.last_ns) / period) - 1)
        reports.append(TopicReport(
            topic=name, tick=c.tick, messages=c.messages, period_ns=period or None,
            gaps=gaps, missing=missing, largest_gap=largest, missing_at_start=start,
            missing_at_end=end, out_of_order=c.stamps.out_of_order,
            unreadable=c.stamps.unreadable,
            lost=None if seq is None else seq.lost,
            before_match=None if seq is None else seq.before_match,
            publishers=0 if seq is None else max(seq.publishers, c.publishers),
            ticks=(sum(c.stamps.steps.values()) + 1) if c.stamps.first_ns is not None else 0))
    return GapReport(tuple(reports))


def _namespace(name: str, suffixes: tuple[str, ...]) -> str:
    for suffix in suffixes:
        if name == "/" + suffix or name.endswith("/" + suffix):
            return name[: len(name) - len(suffix)]
    return name


def bag_gaps(bag, tick_suffixes: Iterable[str] | None = None) -> GapReport:
    """What the open :class:`wheelleg_bag.reader.Bag` misses (``tick_suffixes``:
    default ``tick_topics`` of config/recorder.yaml)."""
    counter = RecordingCounter(configured_tick_topics() if tick_suffixes is None
                               else tick_suffixes)
    counters = {name: counter.topic(name, info.publisher_sequence)
                for name, info in bag.topics.items()}
    for name, count in _offered_publishers(bag).items():
        counter.publishers(name, count)
    for message in bag.messages():
        counters[message.topic].add(message.data, message.sequence
                                    if message.topic in counter.sequence_known else None)
    return counter.report()


def _offered_publishers(bag) -> dict[str, int]:
    """Publishers per topic as the bag knows them: one offered QoS profile each (in the
    channel metadata: when the topic was added; in metadata.yaml: when it was closed)."""
    counts = {name: len(info.offered_qos_profiles) for name, info in bag.topics.items()}
    try:
        from wheelleg_bag.qos import profiles_from_yaml

        info = (bag.metadata or {}).get("rosbag2_bagfile_information", bag.metadata or {})
        for entry in info.get("topics_with_message_count") or []:
            topic = entry["topic_metadata"]
            name = topic["name"]
            count = len(profiles_from_yaml(topic.get("offered_qos_profiles")))
            counts[name] = max(counts.get(name, 0), count)
    except (KeyError, TypeError, ValueError, AttributeError):
        pass
    return counts


def configured_tick_topics() -> tuple[str, ...]:
    """``tick_topics`` of config/recorder.yaml (:data:`TICK_TOPICS` if it has none)."""
    try:
        from wheelleg_common.params import config_dir, read_params_file

        params = read_params_file(config_dir() / "recorder.yaml")
        return tuple(params["tick_topics"])
    except (OSError, KeyError, ValueError, TypeError):
        return TICK_TOPICS
