"""Recorder node: writes every topic of the graph to a rosbag2-layout MCAP bag.

Subscribes to the ``declared_topics`` at start (the relative ones in each robot
namespace of ``namespaces``: one recorder, one bag for several robots), then polls the
graph every ``discovery_period`` and subscribes to each new topic that the
include/exclude regexes select, with raw (serialized CDR) subscriptions whose QoS
matches the publishers: reliable if all offer reliable, transient local if all offer
it, else best effort / volatile (rosbag2's rule). Each message is stored with
log_time = the time DDS received it and publish_time = the time its publisher sent it
(DDS source timestamp), as rosbag2 does (wall clock, ns since the Unix epoch; the time
it was taken if DDS gave none): log-time order across topics is arrival order; its
MCAP ``sequence`` is the publisher's DDS sequence number. The file is flushed (chunk
closed) every ``flush_period``. SIGINT, SIGTERM, SIGHUP or the death of the process
that started it (start.sh killed, even with SIGKILL:
wheelleg_ros.node_runner.watch_parent): take what DDS already delivered (at most
1 s), close the bag (MCAP summary + metadata.yaml) and print a summary line.

Nothing lost silently (:mod:`wheelleg_bag.gaps`): every missing control period of the
``tick_topics`` (sim-time stamps) and every jump in a publisher's sequence numbers is
counted as it is written, logged (one warning line a second at most) and summed up in
the closing line (``recording gaps: none (...)`` or what each topic misses); ``bag
info`` and the metrics report say the same from the bag. No error of a topic ends the
recording: adding a topic is idempotent (discovery may find a topic again), a batch
that cannot be written is counted as failed with an error line; only a failing file
(OSError) stops the recorder, which then still closes the bag and exits 1.

How it keeps up (scripts/bench_recorder.py; 2 cores, Python holds the GIL): no
executor and no per-message callback. One loop, in one thread, takes every message
each subscription holds (``take_message`` on the rcl handle, raw bytes) and hands the
batch to :meth:`BagWriter.write_many` (the mcap library's writer); then it sleeps
``POLL_PERIOD`` (DDS keeps receiving into each subscription's keep-last history of
``subscription_depth`` meanwhile, and acknowledges, so publishers' histories never wait
on the recorder). Measured (py-spy, bench): with the EventsExecutor's per-message
dispatch the recorder cost 17-33 us of CPU per message; without it about half (Fast
DDS's receive thread ~4 us, taking ~2 us, the mcap library ~5 us). Compressing a chunk
takes a few ms, covered by the subscriptions' depth, so no writer thread or process.
Subscriptions are only ever created, drained and destroyed by that loop (a
re-subscription first takes what the old subscription holds). The subscriptions belong to a hidden second node
(``_recorder_subscriptions``) that no executor spins; the ``recorder`` node itself is
spun (without waiting) once per round, so that its parameter and type description
services answer (``ros2 param list /recorder``).

Parameters: ``config/recorder.yaml`` (see :class:`RecorderConfig`); ``--help``.
"""

from __future__ import annotations

import importlib
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from wheelleg_bag import msgdefs
from wheelleg_bag.gaps import RecordingCounter, TopicCounter
from wheelleg_bag.qos import QosChoice, QosProfile, policy_name, request_for_offers
from wheelleg_bag.recording import RecorderConfig, TopicSelector
from wheelleg_bag.writer import BagWriter
from wheelleg_ros.node_runner import parent_gone, watch_parent
from wheelleg_common.params import ParameterError
from wheelleg_ros.parameters import declare_config

HELP = """\
Usage: python -m wheelleg_bag.ros.recorder_node --ros-args --params-file config/recorder.yaml
           [-p output:=DIR] [-p include_regex:=RE] [-p exclude_regex:=RE]
           [-p compression:=none|zstd] [-p chunk_size:=BYTES] [-p flush_period:=S] ...
       (scripts/record passes config/recorder.yaml for you)

Records every topic of the ROS graph (selected by include_regex/exclude_regex) into a
rosbag2-layout bag folder (metadata.yaml + <name>_0.mcap) that ros2 bag, rosbags,
Foxglove and the mcap tools read. Stop with Ctrl-C, SIGTERM or SIGHUP: the bag is
closed and a summary printed, with the recording's gaps (ticks missing from the
tick_topics, messages lost). After kill -9 run 'scripts/bag recover DIR'.

Parameters (all in config/recorder.yaml):
  output              bag folder; strftime fields expanded (default bags/%Y%m%d-%H%M%S)
  include_regex       record topics whose full name matches ("" = all)
  exclude_regex       skip topics whose full name matches ("" = none)
  declared_topics     "topic pkg/msg/Type" entries subscribed before they appear
  compression         none | zstd (per MCAP chunk)
  chunk_size          chunk size [bytes]
  flush_period        close the chunk and flush the file at least this often [s]
  discovery_period    graph polling period [s]
  subscription_depth  keep-last depth of each subscription [messages]
  tick_topics         topics published once per control period (gaps counted)
  namespaces          robots' namespaces the relative declared topics are subscribed in
                      ("" = the recorder's own; e.g. "['/robot1','/robot2']")
"""

MAX_DRAIN = 1.0  # [s] taking already delivered messages after a stop signal
REPORT_PERIOD = 1.0  # [s] at most one log line of new gaps and losses per period
POLL_PERIOD = 0.005  # [s] sleep between two rounds of taking; 25 messages of a 5 kHz topic
FASTDDS_PROFILE = Path(__file__).with_name("fastdds_recorder.xml")  # fast announcements


@dataclass
class _Topic:
    """One recorded topic: its subscription and counters."""

    name: str
    type_name: str
    qos: QosChoice
    handle: Any = None
    msg_class: Any = None
    take: Any = None  # the rcl subscription's take_message(msg_class, raw)
    received: int = 0
    matched: int = 0
    in_bag: bool = False
    offers: list[QosProfile] = field(default_factory=list)
    counter: TopicCounter | None = None  # gaps and losses (wheelleg_bag.gaps)


class RecorderNode(Node):
    """Thin ROS glue around :class:`wheelleg_bag.writer.BagWriter`."""

    def __init__(self) -> None:
        super().__init__("recorder")
        # Subscriptions on a node of their own that no executor spins (the loop takes
        # their messages); this node's services are spun by the loop.
        self.subscriber = rclpy.create_node(
            "_recorder_subscriptions", namespace=self.get_namespace(), context=self.context,
            start_parameter_services=False,
            parameter_overrides=[Parameter("start_type_description_service", value=False)],
        )
        self.config = declare_config(self, RecorderConfig, "recorder parameters")
        self.selector = TopicSelector(self.config.include_regex, self.config.exclude_regex)
        self.writer = BagWriter(
            Path(time.strftime(self.config.output)),
            self.config.compression,
            self.config.chunk_size,
        )
        self.topics: dict[str, _Topic] = {}
        self._warned: set[str] = set()
        self.counter = RecordingCounter(self.config.tick_topics)
        self._news: dict[str, list[int]] = {}  # topic -> [ticks missing, lost, stamp] since the last report
        self.failed = 0  # messages taken but not written (an error naming them was logged)
        for name, type_name, transient_local in self.config.declared_subscriptions():
            topic = self.resolve_topic_name(name)
            if self.selector.matches(topic) and topic not in self.topics:
                self._subscribe(topic, type_name, QosChoice(True, transient_local), [])
        self.get_logger().info(
            f"ready: recording to {self.writer.folder} ({len(self.topics)} declared topics "
            f"subscribed; compression {self.config.compression}, flush every "
            f"{self.config.flush_period:g} s)"
        )

    # -- subscriptions --------------------------------------------------------------

    def discover(self) -> None:
        """Subscribe to new selected topics; match declared ones to their publishers;
        log changes in the number of matched publishers."""
        for topic in self.topics.values():
            matched = topic.handle.get_publisher_count()
            if matched != topic.matched:
                topic.matched = matched
                self.counter.publishers(topic.name, matched)  # losses: see wheelleg_bag.gaps
                self.get_logger().info(f"{topic.name}: {matched} publisher(s) matched")
        for name, types in self.get_topic_names_and_types():
            if not self.selector.matches(name):
                continue
            if len(types) != 1:
                self._warn_once(name, f"{name} has several types {types}: not recorded")
                continue
            topic = self.topics.get(name)
            if (topic is not None and topic.offers
                    and self.count_publishers(name) <= topic.matched):
                continue  # every publisher matched: nothing to do
            offers = self._offers(name)
            if not offers:
                continue  # no publisher (yet): its QoS is unknown
            if topic is None:
                self._subscribe(name, types[0], request_for_offers(offers), offers)
                continue
            topic.offers = offers
            if name in self.writer:
                self.writer.set_offered_qos(name, offers)
            if types[0] != topic.type_name:
                if name in self.writer:
                    self._warn_once(f"type {name}", f"{name} is now {types[0]}: recorded as "
                                    f"{topic.type_name} (its type in the bag) only")
                    continue
            wanted = request_for_offers(offers)
            # A publisher the subscription cannot match (a volatile one after a transient
            # local subscription, a best-effort one after a reliable one) would go
            # unrecorded: subscribe again. A matching subscription of a topic in the bag is
            # kept (a new transient local one would replay what is recorded already).
            unmatchable = ((topic.qos.reliable and not wanted.reliable)
                           or (topic.qos.transient_local and not wanted.transient_local))
            if wanted == topic.qos and types[0] == topic.type_name:
                continue  # discovery still matching it
            if name in self.writer and not unmatchable:
                continue
            self._drain(topic)  # what the old subscription holds is recorded first
            self.subscriber.destroy_subscription(topic.handle)
            del self.topics[name]
            type_name = topic.type_name if name in self.writer else types[0]
            self._subscribe(name, type_name, wanted, offers)
            if name in self.topics:
                self.topics[name].received = topic.received
            self.get_logger().info(
                f"{name}: subscribed again as {type_name} {wanted.describe()} to match its "
                "publishers")

    def _subscribe(
        self, name: str, type_name: str, qos: QosChoice, offers: list[QosProfile]
    ) -> None:
        try:
            package, message = msgdefs.split_type(type_name)
            msg_class = getattr(importlib.import_module(f"{package}.msg"), message)
            msgdefs.full_definition(type_name)
            msgdefs.type_hash(type_name)
        except (ImportError, AttributeError, ValueError, LookupError, OSError) as exc:
            self._warn_once(name, f"{name} ({type_name}) not recorded: {exc}")
            return
        topic = _Topic(name, type_name, qos, offers=list(offers))
        profile = QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=self.config.subscription_depth,
            reliability=ReliabilityPolicy.RELIABLE if qos.reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL
            if qos.transient_local
            else DurabilityPolicy.VOLATILE,
        )
        topic.handle = self.subscriber.create_subscription(
            msg_class, name, _never_called, profile, raw=True
        )
        topic.msg_class = msg_class
        topic.take = topic.handle.handle.take_message
        self.topics[name] = topic
        self.get_logger().info(f"subscribed to {name} [{type_name}] {qos.describe()}")

    def _offers(self, name: str) -> list[QosProfile]:
        return [_profile(info.qos_profile) for info in self.get_publishers_info_by_topic(name)]

    # -- taking -----------------------------------------------------------------------

    def _drain(self, topic: _Topic) -> int:
        """Take every message ``topic``'s subscription holds, count its gaps and
        losses and write them; how many. A message that cannot be written is counted
        in ``failed`` with an error line; only a failing file (OSError) raises."""
        take = topic.take
        msg_class = topic.msg_class
        now = time.time_ns
        batch = []
        while True:
            got = take(msg_class, True)
            if got is None:
                break
            data, info = got
            received = info.get("received_timestamp") or now()
            batch.append((received, info.get("source_timestamp") or received, data,
                          info.get("publication_sequence_number")))
        if not batch:
            return 0
        self._count(topic, batch)
        try:
            if not topic.in_bag:
                if not topic.offers:
                    topic.offers = self._offers(topic.name)
                self.writer.add_topic(  # idempotent: a topic found again keeps its channel
                    topic.name,
                    topic.type_name,
                    topic.offers,
                    msgdefs.type_hash(topic.type_name),
                    msgdefs.full_definition(topic.type_name),
                    publisher_sequence=True,
                )
                topic.in_bag = True
            self.writer.write_many(topic.name, batch)
        except OSError:
            raise  # the bag's file: nothing more can be recorded
        except Exception as exc:  # noqa: BLE001 - the recording goes on; counted, said
            self.failed += len(batch)
            self._warn_once(f"failed {topic.name}", f"{topic.name}: {len(batch)} messages "
                            f"not written ({type(exc).__name__}: {exc}); counted as failed")
            return len(batch)
        topic.received += len(batch)
        return len(batch)

    def _count(self, topic: _Topic, batch: list) -> None:
        """Gaps (per-tick topics) and losses (publisher sequences) of a batch."""
        counter = topic.counter
        if counter is None:
            counter = topic.counter = self.counter.topic(topic.name)
        missing = lost = 0
        stamp = None
        for _, _, data, sequence in batch:
            m, n = counter.add(data, sequence)
            if m or n:
                missing += m
                lost += n
                stamp = counter.stamps.last_ns
        if not counter.tick and max(counter.publishers, counter.sequences.publishers) > 1:
            lost = 0  # several publishers joined late: not told apart (see gaps.py)
        # (what publishers sent before the recorder matched them is in the closing
        # line: a lockstep simulator's first start state is sent again, not missing)
        if missing or lost:
            news = self._news.setdefault(topic.name, [0, 0, 0])
            news[0] += missing
            news[1] += lost
            news[2] = stamp if stamp is not None else (counter.stamps.last_ns or 0)

    def report_news(self) -> None:
        """One warning line for the gaps and losses seen since the last one."""
        if not self._news:
            return
        parts = []
        for name, (missing, lost, stamp) in sorted(self._news.items()):
            what = []
            if missing:
                what.append(f"{missing} tick{'s' if missing != 1 else ''} missing before "
                            f"t = {stamp * 1e-9:.3f} s")
            if lost:
                what.append(f"{lost} message{'s' if lost != 1 else ''} lost")
            parts.append(f"{name} {', '.join(what)}")
        self._news.clear()
        self.get_logger().warning("recording gap: " + "; ".join(parts))

    def take_all(self) -> int:
        """One round: take what every subscription holds; how many messages. A topic
        whose subscription fails is named (once) and the others go on; only a failing
        bag file (OSError) ends the recording."""
        total = 0
        for topic in list(self.topics.values()):
            try:
                total += self._drain(topic)
            except OSError:
                raise
            except Exception as exc:  # noqa: BLE001 - e.g. an rcl error of one subscription
                self._warn_once(f"take {topic.name} {type(exc).__name__}",
                                f"{topic.name}: taking failed ({type(exc).__name__}: {exc})")
        return total

    def discover_safely(self) -> None:
        """:meth:`discover`, an error in it logged (the recording goes on)."""
        try:
            self.discover()
        except Exception as exc:  # noqa: BLE001 - e.g. the graph changing under a query
            self._warn_once(f"discover {type(exc).__name__}",
                            f"topic discovery failed ({type(exc).__name__}: {exc}); retrying")

    def _warn_once(self, key: str, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.get_logger().warning(text)

    # -- main loop --------------------------------------------------------------------

    def received_total(self) -> int:
        """Messages received so far, all topics."""
        return sum(t.received for t in self.topics.values())

    def run(self, stop: list[bool], executor: EventsExecutor | None = None) -> None:
        """Record until ``stop[0]`` is set, then take what DDS already delivered;
        ``executor`` (spun without waiting once a round) serves this node's services."""
        next_discovery = 0.0
        next_flush = time.monotonic() + self.config.flush_period
        next_report = time.monotonic() + REPORT_PERIOD
        while not stop[0]:
            self.take_all()
            if executor is not None:
                executor.spin_once(timeout_sec=0.0)
            now = time.monotonic()
            if now >= next_discovery:
                self.discover_safely()
                next_discovery = now + self.config.discovery_period
            if now >= next_flush:
                self.writer.flush()
                next_flush = now + self.config.flush_period
            if now >= next_report:
                self.report_news()
                next_report = now + REPORT_PERIOD
            time.sleep(POLL_PERIOD)
        deadline = time.monotonic() + MAX_DRAIN
        while time.monotonic() < deadline:
            if self.take_all() == 0:
                time.sleep(0.05)
                if self.take_all() == 0:
                    break
        self.report_news()

    def close(self) -> tuple[str, bool]:
        """Close the bag; return the summary line (with the recording's gaps) and
        whether nothing was missed."""
        summary = self.writer.close()
        gaps = self.counter.report()
        failed = f"; {self.failed} messages failed to be written" if self.failed else ""
        return (
            f"closed {self.writer.folder}: {summary.message_count} messages on "
            f"{len(summary.topics)} topics over {summary.duration_ns * 1e-9:.2f} s; "
            f"metadata.yaml written; recording gaps: {gaps.summary()}{failed}",
            gaps.clean and not self.failed,
        )


def _never_called(_msg: Any) -> None:
    """The subscriptions' callback: no executor spins them, the recorder takes."""


def _profile(qos: QoSProfile) -> QosProfile:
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


def main(args: list[str] | None = None) -> int:
    """Entry point (see HELP)."""
    argv = sys.argv[1:] if args is None else args
    if "-h" in argv or "--help" in argv:
        print(HELP, end="")
        return 0
    # The bag is closed whatever ends the recorder: SIGINT, SIGTERM, SIGHUP (a closed
    # terminal) or its parent's death (start.sh killed, even with SIGKILL: the kernel
    # sends SIGTERM, see wheelleg_ros.node_runner.watch_parent).
    stop = [False]
    nodes: list[RecorderNode] = []

    def on_signal(signum: int, _frame: object) -> None:
        if nodes and not stop[0]:
            nodes[0].get_logger().info(f"{signal.Signals(signum).name}: closing the bag")
        stop[0] = True

    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        if sig != signal.SIGHUP or signal.getsignal(sig) is not signal.SIG_IGN:  # nohup's rule
            signal.signal(sig, on_signal)
    watch_parent()
    if parent_gone():
        print("recorder: the process that started it has ended: not recording", file=sys.stderr)
        return 1
    # Announce this participant every 0.2 s (see the XML) unless the user chose a profile.
    os.environ.setdefault("FASTRTPS_DEFAULT_PROFILES_FILE", str(FASTDDS_PROFILE))
    from wheelleg_ros.node_runner import init_rclpy  # the project's file if none given
    try:
        init_rclpy("recorder", args, signal_handler_options=SignalHandlerOptions.NO)
    except ParameterError as exc:
        print(f"recorder: {exc}", file=sys.stderr)
        return 2
    try:
        node = RecorderNode()
    except (ParameterError, ValueError, OSError) as exc:
        print(f"recorder: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    nodes.append(node)
    executor = EventsExecutor()
    executor.add_node(node)
    status = 0
    try:
        node.run(stop, executor)
    except Exception as exc:  # noqa: BLE001 - the bag is closed all the same, and said
        node.get_logger().error(f"recording stopped by {type(exc).__name__}: {exc}; "
                                "closing the bag")
        status = 1
    finally:
        try:
            line, clean = node.close()
        except Exception as exc:  # noqa: BLE001
            node.get_logger().error(f"the bag could not be closed ({exc}): "
                                    f"'scripts/bag recover {node.writer.folder}'")
            status = 1
        else:
            if clean:
                node.get_logger().info(line)
            else:
                node.get_logger().warning(line)
        executor.shutdown()
        node.subscriber.destroy_node()
        node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == "__main__":
    sys.exit(main())
