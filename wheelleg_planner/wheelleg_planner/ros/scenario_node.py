"""Scenario node: plays a scripted run (config/scenario.yaml) into a live graph.

Publishes each ``cmd_vel`` (geometry_msgs/Twist) and ``jump_command``
(wheelleg_msgs/JumpCommand) of the scenario at its sim time, following ``/clock``. Jump
commands go out ``lead_time`` s early, stamped with their due time: the planner holds a
command stamped in the future until its clock gets there, so the jump starts on the
same control tick as in the in-process loop, whatever the DDS latency. Commands wait
until the planner's subscriptions are matched and it runs (its body_plan, transient
local, has come; a command sent while it starts up can be lost) and /clock flows; the node logs "ready: planner matched, clock at T s" then, so
that a launcher can start the controller (and with it sim time) after it. Exits once the scenario's duration has passed.

/clock is read (without ``use_sim_time``: the player needs no ROS clock) through
``wheelleg_ros.sim_clock.SimClock``: a malformed stamp, a jump of more than
``max_clock_jump`` or a step back is refused, counted and logged (throttled), and the
schedule goes on with the next valid tick; the player ends only on a clock that reached
the end from before it (one far-future /clock never ends the run). A clock followed to a
timeline of its own (``clock_resync_count`` ticks: a restarted simulator) skips the
events already due on it and plays the rest. ``diagnostics`` (status ``scenario``,
every ``diagnostics_period`` s of wall time) carries the counts. The four clock and
diagnostics keys, if the parameter file has none, come from the project's
config/scenario.yaml (a short scenario file need not repeat them).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from typing import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Twist
from rclpy.clock import Clock as RclpyClock
from rclpy.clock_type import ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from wheelleg_msgs.msg import BodyPlan, JumpCommand

from wheelleg_common.input_faults import InputFaults
from wheelleg_ros.node_runner import run_node
from wheelleg_ros.parameters import declare_config
from wheelleg_common.scenario import Scenario
from wheelleg_ros.sim_clock import SimClock
from wheelleg_ros.input_report import InputGuardParams, InputReport

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


@dataclass(frozen=True)
class ScenarioNodeConfig(InputGuardParams):
    """lead_time: how early jump commands are sent, stamped with their due time [s].
    max_clock_jump, clock_resync_count: the /clock check [s of sim time, -]
        (wheelleg_ros.sim_clock.SimClockConfig: max_jump, resync_count).
    diagnostics_period, diagnostics_warn_hold: [s of wall time]
        (input_report.DiagnosticsConfig: period, warn_hold)."""

    lead_time: float
    scenario: Scenario
    max_clock_jump: float
    clock_resync_count: int
    diagnostics_period: float
    diagnostics_warn_hold: float

    def __post_init__(self) -> None:
        self.check_input_guard()


class ScenarioNode(Node):
    """Publishes the scenario's commands as sim time passes."""

    def __init__(self) -> None:
        super().__init__("scenario")
        self.config = declare_config(self, ScenarioNodeConfig, "scenario parameters")
        self.events = self.config.scenario.events()
        self.next = 0
        self.finished = False
        self.now_ns: int | None = None  # the latest accepted /clock
        self.before_end = False  # an accepted clock has been before the scenario's end
        self.played = 0
        self.faults = InputFaults()
        self.report = InputReport(self.faults, self.config.diagnostics.warn_hold)
        self.clock_wall = -math.inf  # [s, time.monotonic] of the last accepted /clock
        self.pub_twist = self.create_publisher(Twist, "cmd_vel", RELIABLE)
        self.pub_jump = self.create_publisher(JumpCommand, "jump_command", RELIABLE)
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, "diagnostics", RELIABLE)
        self.sim_clock = SimClock(self, self.config.sim_clock, self.faults,
                                  on_time=self._guard("/clock", self._on_clock), qos=RELIABLE,
                                  on_resync=self._guard("/clock", self._on_resync),
                                  read_without_sim_time=True)
        self.matched = False
        self.planner_running = False
        self.create_subscription(BodyPlan, "body_plan", self._guard("body_plan", self._on_plan),
                                 LATCHED)
        self.create_timer(self.config.diagnostics.period,
                          self._guard("diagnostics", self._publish_diagnostics),
                          clock=RclpyClock(clock_type=ClockType.STEADY_TIME))

    def _guard(self, topic: str, callback: Callable) -> Callable:
        """``callback`` that never raises: an exception is counted as a refused message
        on ``topic`` of kind 'error' and logged (throttled)."""
        def guarded(*args) -> None:
            try:
                callback(*args)
            except Exception as exc:  # noqa: BLE001 - a callback must not end the node
                line = self.faults.refuse(topic, "error", f"{type(exc).__name__}: {exc}")
                if line is not None:
                    self.get_logger().error(line)
        return guarded

    def _planner_matched(self) -> bool:
        """The planner listens (both subscriptions matched) and runs: its body_plan came
        (a command sent while the planner is still starting up can be lost)."""
        return (self.planner_running and self.pub_twist.get_subscription_count() > 0
                and self.pub_jump.get_subscription_count() > 0)

    def _on_plan(self, _msg: BodyPlan) -> None:
        self.planner_running = True

    def _on_resync(self, old_ns: int, new_ns: int) -> None:
        """The clock was followed to a timeline of its own: the events already due on it
        are skipped (not fired late), the rest play as it passes them."""
        now = new_ns * 1e-9
        skip = 0 if new_ns < old_ns else self.next  # back: the later events play again
        while skip < len(self.events) and self.events[skip][0] < now:
            skip += 1
        self.get_logger().warning(
            f"/clock moved from {old_ns * 1e-9:.3f} to {now:.3f} s: the schedule goes on "
            f"from event {skip + 1} of {len(self.events)}")
        self.next, self.before_end, self.finished = skip, False, False

    def _on_clock(self, t_ns: int) -> None:
        """An accepted /clock (repeats too: a lockstep simulator republishes its start)."""
        self.clock_wall = time.monotonic()
        self.now_ns = t_ns
        now = t_ns * 1e-9
        if not self.matched:
            if not self._planner_matched():
                return
            self.matched = True
            self.get_logger().info(f"ready: planner matched, clock at {now:.3f} s")
        while self.next < len(self.events):
            due, kind, value = self.events[self.next]
            lead = self.config.lead_time if kind == "jump" else 0.0
            if now + lead + 1e-9 < due:
                break
            self.next += 1
            self.played += 1
            if kind == "speed":
                twist = Twist()
                twist.linear.x = float(value)
                self.pub_twist.publish(twist)
                self.get_logger().info(f"t={now:.3f} s: cmd_vel {value:g} m/s")
            else:
                cmd = JumpCommand()
                cmd.header.stamp = Time(nanoseconds=round(due * 1e9)).to_msg()
                cmd.wheel_clearance = float(value)  # the paper's H_pt; no obstacle given
                self.pub_jump.publish(cmd)
                self.get_logger().info(f"t={now:.3f} s: jump H_pt {value:g} m due at {due:g} s")
        if now < self.config.scenario.duration:
            self.before_end = True
        elif self.before_end:  # reached from before the end, not one far-future tick
            self.finished = True
            self.get_logger().info(f"t={now:.3f} s: the scenario's end: exiting")
            self._publish_diagnostics()  # the totals, for the recorder and other readers
            self.pub_diagnostics.wait_for_all_acked(Duration(seconds=0.5))

    def _publish_diagnostics(self) -> None:
        not_ready = None
        if self.now_ns is None:
            not_ready = "no /clock yet"
        elif not self.matched:
            not_ready = "the planner has not matched"
        report = self.report.report(not_ready=not_ready, clock_accepted=self.clock_wall, extra={
            "sim_time": "-" if self.now_ns is None else f"{self.now_ns * 1e-9:.3f}",
            "events_played": self.played,
            "events_left": len(self.events) - self.next,
            "duration": f"{self.config.scenario.duration:g}",
        })
        status = DiagnosticStatus(name=self.get_name(), hardware_id="wheelleg_planner",
                                  message=report.message, level=bytes([report.level]))
        status.values = [KeyValue(key=k, value=v) for k, v in report.values.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = Time(nanoseconds=self.now_ns or 0).to_msg()
        self.pub_diagnostics.publish(msg)


def main(args: list[str] | None = None) -> int:
    """Entry point: ``scenario_node --ros-args --params-file config/scenario.yaml``."""
    return run_node(ScenarioNode, "scenario", __doc__, args, done=lambda node: node.finished)


if __name__ == "__main__":
    sys.exit(main())
