"""A robust sim-time source: /clock read by the node itself, checked before it moves the
node's ROS clock.

rclpy's own TimeSource (rclpy/time_source.py, jazzy) subscribes ``/clock`` when
``use_sim_time`` is true and passes every message to ``Time.from_msg``: a stamp with
``sec = -1`` raises ("Seconds value must not be negative") out of the callback and the
node dies; a single ``/clock`` at 1e9 s moves the clock there, and every later real tick
moves it back. :class:`SimClock` takes that job over:

- it keeps the meaning of ``use_sim_time`` (``-p use_sim_time:=true`` = sim time; the
  ROSClock of the node is made active by rclpy as before), destroys the /clock
  subscription rclpy's TimeSource made (found through the public ``node.subscriptions``:
  the one on /clock whose callback belongs to a TimeSource; no monkeypatching) and
  subscribes /clock itself;
- each /clock goes through :class:`ClockGate` (pure, no rclpy): malformed stamps
  (negative seconds, nanoseconds outside [0, 1e9)), forward steps larger than
  ``max_jump`` and backward steps are refused, counted and logged (throttled) through
  :class:`~wheelleg_common.input_faults.InputFaults`; an accepted time is set on the
  node's ROSClock with ``set_ros_time_override`` as TimeSource does, so timers and
  ``get_clock().now()`` work as with rclpy's own handling;
- a simulator never jumps: sim time starts at 0 and moves in small steps. The first
  clock is accepted at once if it is within ``max_jump`` of 0 (a simulator starting);
  any other first clock, a restart (back to ~0) or a looping bag replay is followed once
  ``resync_count`` consecutive refused ticks form a timeline of their own (each later
  than the one before, by at most ``max_jump``; at the start of sim time, t <=
  ``max_jump``, a repeated stamp counts too: a restarted lockstep simulator republishes
  its start state), with a warning. One stray message, or a stranger repeating one
  stamp, never moves the clock; a stranger's clock within ``max_jump`` ahead of the
  real one cannot be told from it (the node's clock then runs ahead by at most that
  until the real one passes it);
- ``use_sim_time`` is read once: a later change is refused (set-parameters answers
  unsuccessful with the reason), so that rclpy's TimeSource never subscribes again.
"""

from __future__ import annotations

from typing import Any, Callable

from wheelleg_common.clock_guard import ClockGate, SimClockConfig
from wheelleg_common.input_faults import InputFaults

CLOCK_TOPIC = "/clock"
USE_SIM_TIME = "use_sim_time"


class SimClock:
    """The node's /clock reader in place of rclpy's TimeSource (see the module doc).

    ``SimClock(node, config, faults, on_time=None, qos=None, on_resync=None,
    read_without_sim_time=False)``: with ``use_sim_time`` true (``enabled``), takes
    /clock over from rclpy's TimeSource and moves the node's ROS clock to each accepted
    time, so that ``node.get_clock().now()`` and timers run on sim time. /clock is
    subscribed with ``qos`` (default: rclpy's, best effort, depth 1). Each accepted
    /clock, repeats of the same time included (a lockstep simulator republishes its
    start state), then goes to ``on_time(t_ns)``; a resync (the clock followed to a
    timeline of its own, see :class:`ClockGate`) first to ``on_resync(old_ns, new_ns)``.
    Refusals are counted in ``faults`` under topic '/clock', kinds 'stamp', 'jump',
    'backward', and logged (throttled) at WARN.

    With ``use_sim_time`` false the node runs on the wall clock; /clock is read (and
    checked the same way) only with ``read_without_sim_time``, for a node that follows
    sim time itself without a ROS clock on it (the scenario player). Either way
    ``use_sim_time`` cannot change after start (rclpy's TimeSource would subscribe
    again).
    """

    def __init__(self, node: Any, config: SimClockConfig, faults: InputFaults,
                 on_time: Callable[[int], None] | None = None, qos: Any = None,
                 on_resync: Callable[[int, int], None] | None = None,
                 read_without_sim_time: bool = False) -> None:
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        self.node = node
        self.gate = ClockGate(config)
        self.faults = faults
        self.on_time = on_time
        self.on_resync = on_resync
        parameter = node.get_parameter(USE_SIM_TIME) if node.has_parameter(USE_SIM_TIME) else None
        self.enabled = bool(parameter is not None and parameter.value is True)
        node.add_on_set_parameters_callback(self._on_set_parameters)
        self.subscription = None
        if self.enabled:
            if drop_time_source_subscription(node) == 0:
                node.get_logger().warning(
                    "use_sim_time: rclpy's TimeSource had no /clock subscription to take over")
            if not node.get_clock().ros_time_is_active:
                raise RuntimeError("use_sim_time is true but rclpy did not make the node's "
                                   "ROS clock use ROS time")
        elif not read_without_sim_time:
            return
        if qos is None:
            qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.subscription = node.create_subscription(Clock, CLOCK_TOPIC, self._on_clock, qos)

    @property
    def last_ns(self) -> int | None:
        """The last accepted /clock [ns], None before the first."""
        return self.gate.last_ns

    def _on_clock(self, msg: Any) -> None:
        previous = self.gate.last_ns
        verdict = self.gate.check(msg.clock.sec, msg.clock.nanosec)
        if not verdict.accepted:
            line = self.faults.refuse(CLOCK_TOPIC, verdict.kind, verdict.reason)
            if line is not None:
                self.node.get_logger().warning(line)
            return
        if verdict.new and self.enabled:
            from rclpy.clock_type import ClockType
            from rclpy.time import Time

            self.node.get_clock().set_ros_time_override(
                Time(nanoseconds=verdict.t_ns, clock_type=ClockType.ROS_TIME))
        if verdict.reason:  # followed after resync_count ticks: say so
            self.node.get_logger().warning(f"{CLOCK_TOPIC}: {verdict.reason}")
        if verdict.resynced and self.on_resync is not None:
            self.on_resync(previous, verdict.t_ns)
        if self.on_time is not None:
            self.on_time(verdict.t_ns)

    def _on_set_parameters(self, parameters: list) -> Any:
        from rcl_interfaces.msg import SetParametersResult

        for parameter in parameters:
            if parameter.name == USE_SIM_TIME and parameter.value is not self.enabled:
                return SetParametersResult(
                    successful=False,
                    reason=f"use_sim_time is read at start ({self.enabled}): restart the "
                           "node with -p use_sim_time:=true/false to change it")
        return SetParametersResult(successful=True)


def drop_time_source_subscription(node: Any) -> int:
    """Destroy the /clock subscription(s) of rclpy's TimeSource on ``node``; how many.

    Found through public API: the node's subscriptions on /clock whose callback is a
    bound method of a ``rclpy.time_source.TimeSource``. The TimeSource keeps its
    (destroyed) handle; it would only touch it again on a use_sim_time change, which
    SimClock refuses."""
    from rclpy.time_source import TimeSource

    ours = [sub for sub in node.subscriptions
            if sub.topic_name == CLOCK_TOPIC
            and isinstance(getattr(sub.callback, "__self__", None), TimeSource)]
    for sub in ours:
        node.destroy_subscription(sub)
    return len(ours)
