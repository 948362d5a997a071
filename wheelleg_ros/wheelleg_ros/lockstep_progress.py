"""A lockstep peer's report of how far it got: ``lockstep_progress`` (std_msgs/Header).

A node whose outputs a lockstep run depends on (the planner, the scenario player) calls
:meth:`ProgressReporter.report` after it has handled a /clock tick: the stamp is that
sim time (every input up to it handled, every output it caused published), the
frame_id the node's fully qualified name. The simulator steps at most ``peer_lag`` ahead
of it (wheelleg_sim.lockstep_peers). :meth:`ProgressReporter.done` (stamp DONE_SEC s)
says the node is done and holds nothing any more. The contract:
:mod:`wheelleg_common.lockstep`.
"""

from __future__ import annotations

from rclpy.duration import Duration
from rclpy.node import Node
from std_msgs.msg import Header

from wheelleg_common.lockstep import DONE_SEC, PROGRESS_TOPIC
from wheelleg_ros.qos import reliable


class ProgressReporter:
    """Publishes ``node``'s progress on :data:`PROGRESS_TOPIC`."""

    def __init__(self, node: Node) -> None:
        self._pub = node.create_publisher(Header, PROGRESS_TOPIC, reliable(10))
        self._msg = Header(frame_id=node.get_fully_qualified_name())
        self._last_ns: int | None = None

    def report(self, t_ns: int, again: bool = False) -> None:
        """Everything up to sim time ``t_ns`` [ns] is handled (a repeat is not sent unless
        ``again``: a report the simulator may have missed, sent before it matched)."""
        if t_ns == self._last_ns and not again:
            return
        self._last_ns = t_ns
        self._msg.stamp.sec, self._msg.stamp.nanosec = divmod(t_ns, 1_000_000_000)
        self._pub.publish(self._msg)

    def done(self, wait: float = 0.5) -> None:
        """The node is done: it holds the simulator no more (sent, then acknowledged
        within ``wait`` s if the simulator is there)."""
        self._msg.stamp.sec, self._msg.stamp.nanosec = DONE_SEC, 0
        self._pub.publish(self._msg)
        self._pub.wait_for_all_acked(Duration(seconds=wait))
