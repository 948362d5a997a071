"""The QoS profiles of the wheelleg graph, named for what they are.

Every profile is keep-last; its name says the reliability and the durability, and the
depth is given where it is used (the topic tables in docs/interfaces.md list each):

- :func:`reliable`: reliable, volatile (commands, states, statuses; a reliable keep-last
  writer keeps the samples a subscriber has not acknowledged only up to its depth: it
  never blocks, a stalled reader loses the oldest);
- :func:`best_effort`: best effort, volatile (what only the newest sample of matters: a
  liveness sign, a progress line, /clock as rclpy's TimeSource takes it);
- :func:`transient_local`: reliable, transient local (latched: the last ``depth``
  samples reach a subscriber that comes later: robot_description, body_plan, the world).

And the profiles of the ROS conventions the graph follows: :data:`TF` and
:data:`TF_STATIC`, as tf2_ros's TransformBroadcaster and StaticTransformBroadcaster
offer them.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


def reliable(depth: int) -> QoSProfile:
    """Reliable, volatile, keep-last ``depth`` [messages]."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def best_effort(depth: int) -> QoSProfile:
    """Best effort, volatile, keep-last ``depth`` [messages]."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


def transient_local(depth: int = 1) -> QoSProfile:
    """Reliable, transient local (latched), keep-last ``depth`` [messages]."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


#: ``/tf``: tf2_ros's TransformBroadcaster (reliable, volatile, depth 100).
TF = reliable(100)
#: ``/tf_static``: tf2_ros's StaticTransformBroadcaster (latched, depth 1).
TF_STATIC = transient_local(1)
