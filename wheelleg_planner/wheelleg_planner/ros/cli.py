"""What the ``jump`` and ``drive`` command-line tools share.

Both take ROS arguments after ``--ros-args`` (``-r __ns:=/robot1`` moves them to a
robot's namespace; topics are relative, ``/clock`` is absolute), wait (bounded) until
their publisher matches the planner's subscription and publish once: ``jump`` then
waits for the planner's answer on jump_status, ``drive`` lingers briefly.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Callable, Sequence

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rclpy.subscription import Subscription
from rclpy.utilities import remove_ros_args

from wheelleg_ros.qos import reliable

#: Exit codes of the tools.
EXIT_OK = 0  # accepted / sent
EXIT_REJECTED = 1  # the planner rejected the command
EXIT_TIMEOUT = 2  # no planner matched, or no answer in time (also: bad usage)
EXIT_INTERRUPTED = 130  # Ctrl-C

#: Reliable, volatile: the QoS of the planner's command and status topics.
RELIABLE = reliable(10)

EPILOG_COMMON = """\
ROS arguments go after --ros-args, e.g. `--ros-args -r __ns:=/robot1` to talk to the
robot in namespace /robot1. The DDS domain is ROS_DOMAIN_ID; scripts/bootstrap.sh sets
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless it is set already.
"""


def parse_args(parser: argparse.ArgumentParser, argv: Sequence[str] | None) -> tuple[
    argparse.Namespace, list[str]
]:
    """(parsed non-ROS arguments, the full argv for rclpy.init); argv[0] is the program."""
    argv = list(sys.argv if argv is None else argv)
    own = remove_ros_args(args=argv)[1:]
    return parser.parse_args(own), argv


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = float(text)
    if not (value > 0.0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def finite_float(text: str) -> float:
    """argparse type: a finite number."""
    value = float(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
    return value


def fail(message: str, code: int) -> int:
    """Print ``message`` to stderr and return ``code``."""
    print(message, file=sys.stderr)
    return code


class CliNode:
    """An rclpy node in its own context, spun on demand with a bounded wait."""

    def __init__(self, name: str, argv: Sequence[str]) -> None:
        self.context = rclpy.Context()
        rclpy.init(args=list(argv), context=self.context)
        self.node = rclpy.create_node(f"{name}_{os.getpid()}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, condition: Callable[[], bool], timeout: float) -> bool:
        """Spin until ``condition()`` holds (True) or ``timeout`` s have passed (False)."""
        deadline = time.monotonic() + timeout
        while not condition():
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                return False
            self.executor.spin_once(timeout_sec=min(remaining, 0.05))
        return True

    def drain(self) -> None:
        """Run the callbacks of messages that have already arrived."""
        for _ in range(100):
            self.executor.spin_once(timeout_sec=0.0)

    def wait_for_planner(
        self,
        publishers: Sequence[Publisher] = (),
        subscriptions: Sequence[Subscription] = (),
        also_publishes: Sequence[str] = (),
        timeout: float = 10.0,
    ) -> bool:
        """Wait until our endpoints are matched with the planner's; False after ``timeout``.

        The planner is a node that subscribes to every topic of ``publishers`` and
        publishes every topic of ``subscriptions`` and ``also_publishes`` (names
        relative to this node's namespace). A matched count alone is not enough, as a
        bag recorder subscribes to our topics too: we also wait until every endpoint
        discovered on those topics that can match ours has matched it.
        """
        node = self.node
        extra = [node.resolve_topic_name(name) for name in also_publishes]
        me = (node.get_name(), node.get_namespace())

        def nodes(infos) -> set[tuple[str, str]]:
            return {(i.node_name, i.node_namespace) for i in infos} - {me}

        def ready() -> bool:
            candidates: set[tuple[str, str]] | None = None
            for pub in publishers:
                infos = [i for i in node.get_subscriptions_info_by_topic(pub.topic_name)
                         if (i.node_name, i.node_namespace) != me]
                # Our writer is volatile: a transient-local reader never matches it.
                compatible = [i for i in infos
                              if i.qos_profile.durability != DurabilityPolicy.TRANSIENT_LOCAL]
                if pub.get_subscription_count() < max(len(compatible), 1):
                    return False
                found = nodes(infos)
                candidates = found if candidates is None else candidates & found
            for sub in subscriptions:
                infos = [i for i in node.get_publishers_info_by_topic(sub.topic_name)
                         if (i.node_name, i.node_namespace) != me]
                # Our reader is reliable: a best-effort writer never matches it.
                compatible = [i for i in infos
                              if i.qos_profile.reliability != ReliabilityPolicy.BEST_EFFORT]
                if sub.get_publisher_count() < max(len(compatible), 1):
                    return False
                found = nodes(infos)
                candidates = found if candidates is None else candidates & found
            for topic in extra:
                found = nodes(node.get_publishers_info_by_topic(topic))
                candidates = found if candidates is None else candidates & found
            return bool(candidates)

        return self.spin_until(ready, timeout)

    def publish_and_linger(self, publisher: Publisher, msg: object, linger: float) -> bool:
        """Publish ``msg``, then stay up to ``linger`` s or until every matched reader has
        acknowledged it (True). rmw_fastrtps publishes synchronously (the sample is on the
        wire when publish returns) but acknowledges only on its next heartbeat (~3 s),
        so False here does not mean lost; lingering covers an asynchronous publish mode.
        """
        publisher.publish(msg)
        return publisher.wait_for_all_acked(Duration(nanoseconds=round(linger * 1e9)))

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def run(body: Callable[[], int]) -> int:
    """Run a tool's body; Ctrl-C gives EXIT_INTERRUPTED without a traceback."""
    try:
        return body()
    except (KeyboardInterrupt, ExternalShutdownException):
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
