"""Recorder node: writes every topic of the graph to a rosbag2-layout MCAP bag.

Raw (serialized CDR) subscriptions of the ``declared_topics`` at start (relative ones
in each of ``namespaces``: one recorder, one bag for several robots) and of each new
topic the include/exclude regexes select, found by polling the graph every
``discovery_period``, with a QoS that matches the publishers
(:mod:`wheelleg_bag.subscriptions`). Each message is stored as rosbag2 does: log_time =
when DDS received it (log-time order is arrival order), publish_time = its DDS source
timestamp (wall clock [ns since the Unix epoch]; the time it was taken if DDS gave
none), MCAP ``sequence`` = its publisher's DDS sequence number. The file is flushed
(chunk closed) every ``flush_period``. SIGINT, SIGTERM, SIGHUP or the death of the
process that started it (start.sh killed, even with SIGKILL:
wheelleg_ros.node_runner.watch_parent): take what DDS already delivered (at most 1 s),
close the bag (MCAP summary + metadata.yaml) and print a summary line.

Nothing lost silently: gaps and losses are counted as they are written, logged (one
warning line a second at most) and summed up in the closing line
(:mod:`wheelleg_bag.recording_session`, :mod:`wheelleg_bag.gaps`). No error of a topic
ends the recording; only a failing file (OSError) stops the recorder, which then still
closes the bag and exits 1.

How it keeps up: no executor and no per-message callback (see
:mod:`wheelleg_bag.recorder_schedule`). One loop, in one thread, takes every message
each subscription holds (``take_message`` on the rcl handle, raw bytes), hands the
batches to the bag writer and sleeps; it alone creates, drains and destroys the
subscriptions (a re-subscription first takes what the old subscription holds). They
belong to a hidden second node (``_recorder_subscriptions``) that no executor spins; the
``recorder`` node itself is spun (without waiting) once per round, so that its parameter
and type description services answer (``ros2 param list /recorder``).

Parameters: ``config/recorder.yaml`` (see :class:`RecorderConfig`); ``--help``.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path
from typing import Any

import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription

from wheelleg_bag.notices import Notice, OncePerKey
from wheelleg_bag.qos import QosProfile
from wheelleg_bag.recorder_schedule import POLL_PERIOD, RecorderSchedule, drain_after_stop
from wheelleg_bag.recording import RecorderConfig
from wheelleg_bag.recording_session import ClosingReport, RecordingSession, ready_line
from wheelleg_bag.ros.conversions import offered_profile, qos_profile, recordable_class, take_entries
from wheelleg_bag.subscriptions import RecordOffers, Release, Subscribe, SubscriptionPlanner
from wheelleg_common.params import ParameterError
from wheelleg_ros.node_runner import parent_gone, watch_parent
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

FASTDDS_PROFILE = Path(__file__).with_name("fastdds_recorder.xml")  # fast announcements


class RecorderNode(Node):
    """Subscriptions and the graph: the ROS side of the planner and the session."""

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
        self.planner = SubscriptionPlanner.for_config(self.config)
        self.session = RecordingSession.start(self.config)
        self.readers: dict[str, Subscription] = {}  # raw, taken by the loop
        self._notices = OncePerKey()
        for step in self.planner.declared(
                (self.resolve_topic_name(name), type_name, transient_local)
                for name, type_name, transient_local in self.config.declared_subscriptions()):
            self._subscribe(step)
        self.get_logger().info(ready_line(self.session.folder, len(self.readers), self.config))

    def discover(self) -> None:
        """Log changes in the number of matched publishers; do the planner's steps."""
        for name, reader in self.readers.items():
            matched = reader.get_publisher_count()
            if self.planner.matched(name, matched):
                self.session.publishers(name, matched)
                self.get_logger().info(f"{name}: {matched} publisher(s) matched")
        for step in self.planner.discover(self.get_topic_names_and_types(),
                                          self.count_publishers, self._offers, self.session):
            if isinstance(step, Subscribe):
                self._subscribe(step)
                if step.again:
                    self.get_logger().info(step.describe_again())
            elif isinstance(step, Release):
                self._drain(step.name)  # what the old subscription holds is recorded first
                self.subscriber.destroy_subscription(self.readers.pop(step.name))
            elif isinstance(step, RecordOffers):
                self.session.record_offers(step.name, step.offers)
            else:
                self._warn_once(step)

    def _subscribe(self, step: Subscribe) -> None:
        try:
            msg_class = recordable_class(step.type_name)
        except (ImportError, AttributeError, ValueError, LookupError, OSError) as exc:
            self._warn_once(Notice(step.name, f"{step.name} ({step.type_name}) not recorded: {exc}"))
            return
        self.readers[step.name] = self.subscriber.create_subscription(
            msg_class, step.name, _never_called,
            qos_profile(step.qos, self.config.subscription_depth), raw=True)
        self.planner.subscribed(step)
        self.get_logger().info(step.describe())

    def _offers(self, name: str) -> list[QosProfile]:
        return [offered_profile(info.qos_profile)
                for info in self.get_publishers_info_by_topic(name)]

    def _drain(self, name: str) -> int:
        """Take every message the subscription of ``name`` holds and record them; how
        many. Only a failing file (OSError) raises."""
        reader = self.readers[name]
        entries = take_entries(reader.handle.take_message, reader.msg_type)
        if entries:
            notice = self.session.write(
                name, self.planner.topics[name].type_name, entries,
                lambda: self.planner.offers(name, lambda: self._offers(name)))
            if notice is not None:
                self._warn_once(notice)
        return len(entries)

    def take_all(self) -> int:
        """One round: take what every subscription holds; how many messages. A topic
        whose subscription fails is named (once) and the others go on; only a failing
        bag file (OSError) ends the recording."""
        total = 0
        for name in list(self.readers):
            try:
                total += self._drain(name)
            except OSError:
                raise
            except Exception as exc:  # noqa: BLE001 - e.g. an rcl error of one subscription
                kind = type(exc).__name__
                self._warn_once(Notice(f"take {name} {kind}",
                                       f"{name}: taking failed ({kind}: {exc})"))
        return total

    def discover_safely(self) -> None:
        """:meth:`discover`, an error in it logged (the recording goes on)."""
        try:
            self.discover()
        except Exception as exc:  # noqa: BLE001 - e.g. the graph changing under a query
            kind = type(exc).__name__
            self._warn_once(Notice(f"discover {kind}",
                                   f"topic discovery failed ({kind}: {exc}); retrying"))

    def _warn_once(self, notice: Notice) -> None:
        if self._notices.first(notice.key):
            self.get_logger().warning(notice.text)

    def _report_news(self) -> None:
        line = self.session.news.line()
        if line is not None:
            self.get_logger().warning(line)

    def run(self, stop: list[bool], executor: EventsExecutor | None = None) -> None:
        """Record until ``stop[0]`` is set, then take what DDS already delivered;
        ``executor`` (spun without waiting once a round) serves this node's services."""
        schedule = RecorderSchedule(time.monotonic(), self.config.discovery_period,
                                    self.config.flush_period)
        while not stop[0]:
            self.take_all()
            if executor is not None:
                executor.spin_once(timeout_sec=0.0)
            due = schedule.due(time.monotonic())
            if due.discover:
                self.discover_safely()
            if due.flush:
                self.session.flush()
            if due.report:
                self._report_news()
            time.sleep(POLL_PERIOD)
        drain_after_stop(self.take_all)
        self._report_news()

    def close(self) -> ClosingReport:
        """Close the bag; the summary line (with the recording's gaps) and whether
        nothing was missed."""
        return self.session.close()


def _never_called(_msg: Any) -> None:
    """The subscriptions' callback: no executor spins them, the recorder takes."""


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
            report = node.close()
        except Exception as exc:  # noqa: BLE001
            node.get_logger().error(f"the bag could not be closed ({exc}): "
                                    f"'scripts/bag recover {node.session.folder}'")
            status = 1
        else:
            log = node.get_logger().info if report.clean else node.get_logger().warning
            log(report.line)
        executor.shutdown()
        node.subscriber.destroy_node()
        node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == "__main__":
    sys.exit(main())
