"""Scenario node: plays a scripted run (config/scenario.yaml) into a live graph.

Publishes each ``cmd_vel`` (geometry_msgs/Twist) and ``jump_command``
(wheelleg_msgs/JumpCommand) of the scenario at its sim time, following ``/clock``. Jump
commands go out ``lead_time`` s early, stamped with their due time: the planner holds a
command stamped in the future until its clock gets there, so the jump starts on the
same control tick as in the in-process loop, whatever the DDS latency. Commands wait
until the planner's subscriptions are matched and it runs (its body_plan, transient
local, has come; a command sent while it starts up can be lost) and /clock flows; the
node logs "ready: planner matched, clock at T s" then, so that a launcher can start the
controller (and with it sim time) after it. Exits once the scenario's duration has
passed. The last speed command is sent again every ``keep_alive_period`` s of sim time
(the planner's ``cmd_vel_timeout`` stops a robot whose commander went silent; a repeat
changes no plan), until the end.

A lockstep peer: after each /clock tick, once ready, it reports on ``lockstep_progress``
that every command due by then (jumps: by then + lead_time) is out, and "done" at its
exit; a lockstep simulator runs at most ``peer_lag`` ahead of it (before it is ready,
not beyond ``peer_lag``), so that the commands are on time whatever the load.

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

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from rclpy.clock import Clock as RclpyClock
from rclpy.clock_type import ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.time import Time
from wheelleg_msgs.msg import BodyPlan, JumpCommand

from wheelleg_common.input_faults import InputFaults
from wheelleg_common.params import spec
from wheelleg_common.scenario import Scenario
from wheelleg_common.settings import shared_field
from wheelleg_ros.callback_guard import CallbackGuard
from wheelleg_ros.diagnostics import diagnostic_array
from wheelleg_ros.input_report import InputGuardParams, InputReport
from wheelleg_ros.lockstep_progress import ProgressReporter
from wheelleg_ros.node_runner import run_node
from wheelleg_ros.parameters import declare_config
from wheelleg_ros.qos import reliable, transient_local
from wheelleg_ros.sim_clock import SimClock


@dataclass(frozen=True)
class ScenarioNodeConfig(InputGuardParams):
    """The scenario node's parameters (``config/scenario.yaml``); the /clock check and the
    diagnostics timing are the shared settings of config/robot.yaml."""

    lead_time: float = spec("jump commands are sent this early, stamped with their due time",
                            "s of sim time")
    keep_alive_period: float = spec(
        "the last cmd_vel is sent again this often (the planner's cmd_vel_timeout); 0 = "
        "never", "s of sim time", low=0.0)
    scenario: Scenario
    max_clock_jump: float = shared_field("max_clock_jump")
    clock_resync_count: int = shared_field("clock_resync_count")
    diagnostics_period: float = shared_field("diagnostics_period")
    diagnostics_warn_hold: float = shared_field("diagnostics_warn_hold")

    def __post_init__(self) -> None:
        self.check_input_guard()


class ScenarioNode(Node):
    """Publishes the scenario's commands as sim time passes."""

    def __init__(self, **node_options: object) -> None:
        super().__init__("scenario", **node_options)  # options: a container's cli_args
        self.config = declare_config(self, ScenarioNodeConfig, "scenario parameters")
        self.events = self.config.scenario.events()
        self.next = 0
        self.finished = False
        self.now_ns: int | None = None  # the latest accepted /clock
        self.before_end = False  # an accepted clock has been before the scenario's end
        self.played = 0
        self.speed: tuple[float, float] | None = None  # (the last cmd_vel [m/s], sent at [s])
        self.faults = InputFaults()
        self.guard = CallbackGuard(self.get_logger(), self.faults)
        self.report = InputReport(self.faults, self.config.diagnostics.warn_hold)
        self.clock_wall = -math.inf  # [s, time.monotonic] of the last accepted /clock
        self.pub_twist = self.create_publisher(Twist, "cmd_vel", reliable(10))
        self.pub_jump = self.create_publisher(JumpCommand, "jump_command", reliable(10))
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, "diagnostics", reliable(10))
        self.progress = ProgressReporter(self)  # a lockstep peer (see the module docstring)
        guard = self.guard.wrap
        self.sim_clock = SimClock(self, self.config.sim_clock, self.faults,
                                  on_time=guard("/clock", self._on_clock), qos=reliable(10),
                                  on_resync=guard("/clock", self._on_resync),
                                  read_without_sim_time=True)
        self.matched = False
        self.planner_running = False
        self.create_subscription(BodyPlan, "body_plan", guard("body_plan", self._on_plan),
                                 transient_local(1))
        self.create_timer(self.config.diagnostics.period,
                          guard("diagnostics", self._publish_diagnostics),
                          clock=RclpyClock(clock_type=ClockType.STEADY_TIME))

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
                self._send_speed(float(value), now)
                self.get_logger().info(f"t={now:.3f} s: cmd_vel {value:g} m/s")
            else:
                cmd = JumpCommand()
                cmd.header.stamp = Time(nanoseconds=round(due * 1e9)).to_msg()
                cmd.wheel_clearance = float(value)  # the paper's H_pt; no obstacle given
                self.pub_jump.publish(cmd)
                self.get_logger().info(f"t={now:.3f} s: jump H_pt {value:g} m due at {due:g} s")
        period = self.config.keep_alive_period
        if self.speed is not None and period > 0.0 and now + 1e-9 >= self.speed[1] + period:
            self._send_speed(self.speed[0], now)  # a keep-alive: the same command
        if now < self.config.scenario.duration:
            self.before_end = True
            self.progress.report(t_ns)  # every command due by now + lead_time is out
        elif self.before_end:  # reached from before the end, not one far-future tick
            self.finished = True
            self.get_logger().info(f"t={now:.3f} s: the scenario's end: exiting")
            self._publish_diagnostics()  # the totals, for the recorder and other readers
            self.pub_diagnostics.wait_for_all_acked(Duration(seconds=0.5))
            self.progress.done()

    def _send_speed(self, speed: float, now: float) -> None:
        twist = Twist()
        twist.linear.x = speed
        self.pub_twist.publish(twist)
        self.speed = (speed, now)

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
        self.pub_diagnostics.publish(diagnostic_array(
            self.get_name(), "wheelleg_planner", report.level, report.message, report.values,
            self.now_ns or 0))


def main(args: list[str] | None = None) -> int:
    """Entry point: ``scenario_node --ros-args --params-file config/scenario.yaml``."""
    return run_node(ScenarioNode, "scenario", __doc__, args, done=lambda node: node.finished)


if __name__ == "__main__":
    sys.exit(main())
