"""Planner node: jump commands and velocity commands in, the reference plan out.

Subscribes ``jump_command`` (wheelleg_msgs/JumpCommand), ``cmd_vel``
(geometry_msgs/Twist, or TwistStamped with ``cmd_vel_stamped``) and
``robot_description`` (the URDF: torso mass, link lengths, wheel radius and knee torque
limit for the planner's torque rule). Publishes

- ``body_plan`` (wheelleg_msgs/BodyPlan, reliable, transient local): the references as
  piecewise cubics, whenever a command changes them; the controller samples it every
  control period, so the planner is not in the per-tick loop;
- ``body_reference`` (wheelleg_msgs/BodyReference): the plan sampled at
  ``reference_rate`` (sim time), for people and plots;
- ``jump_status`` (wheelleg_msgs/JumpStatus): every accepted or rejected command, and
  each phase change once the clock has passed it (stamped with the plan's time). Its
  ``obstacle_height`` field is the H_pt the answer is about: the planned H_pt of an
  accepted jump (and of its phase changes), the commanded H_pt of a rejected one: the
  command's wheel_clearance if it is not 0, else its obstacle_height (as sent, NaN too).

Serves the action ``jump`` (wheelleg_msgs/action/Jump, relative name): a goal is a
JumpCommand stamped 0 through the same path as ``jump_command`` (same checks, jump_status
events, rejection reasons). Every goal is accepted at request time; a jump the planner
rejects is answered at once (ABORTED, result accepted false and the reason, which
``ros2 action send_goal`` prints). One jump at a time: a goal while a jump is under way
is rejected, as a command would be. Cancel requests are refused (the plan is with the
controller; the planner cannot take a jump back). While a goal's jump lasts the node
subscribes ``wbc/status`` and ``joint_states`` (only then: no cost to the control loop
otherwise) and measures the jump from the controller's estimate (jump_action.py): the
feedback at each phase change and every ``action_feedback_period``, the result
``action_landing_window`` after touchdown (SUCCEEDED; ABORTED if the robot did not stay
upright, the clock went back, or no /clock came for ``action_clock_timeout`` s of wall
time). rclpy's ActionServer works with the EventsExecutor (spin_once); the goal's
execute callback is a coroutine that awaits the result's future.

A command takes effect ``command_lead`` s after the planner's clock (the latest
``/clock`` with ``use_sim_time``), so that the new plan reaches the controller before
it matters; commands that come before sim time has started (the clock has not moved
yet) take effect at once, and a jump stamped in the future (at most
``max_schedule_ahead`` s) is planned at once for its stamp: both are what makes a
lockstep run repeatable. Without sim time the node runs on the wall clock, the plan's
time origin is the node's start. Parameters: ``config/planner.yaml``.

Bad input never ends the node (issue 9): /clock is read through
``wheelleg_ros.sim_clock.SimClock`` (malformed stamps, jumps of more than
``max_clock_jump`` and steps back refused; a restarted clock is followed after
``clock_resync_count`` ticks and the plan starts again from stance). A jump command
with a malformed stamp or fields (NaN, negative heights, ...), due more than
``max_schedule_ahead`` ahead (a wall-clock stamp on a sim-time graph is 1.8e9 s ahead)
or more than ``max_command_age`` in the past, and a cmd_vel with a non-finite value, are
refused: one throttled log line per topic and kind, a count, and for jumps an
EVENT_REJECTED on jump_status with the reason. Every callback also catches what it did
not foresee (counted as kind 'error'). ``diagnostics`` (diagnostic_msgs/DiagnosticArray,
every ``diagnostics_period`` s of wall time) carries the counts: status ``planner``,
level OK / WARN (an input refused in the last ``diagnostics_warn_hold`` s, or not ready)
/ ERROR (/clock refused and none accepted in that time).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from typing import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Twist, TwistStamped
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.clock import Clock as RclpyClock
from rclpy.clock_type import ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from wheelleg_msgs.action import Jump
from wheelleg_msgs.msg import BodyPlan, BodyReference, JumpCommand, JumpStatus, WbcStatus

from wheelleg_description.robot_model import RobotModel
from wheelleg_common.input_faults import InputFaults, non_finite, stamp_problem
from wheelleg_ros.node_runner import run_node
from wheelleg_ros.plan_message import plan_to_message, reference_message
from wheelleg_ros.sim_clock import SimClock
from wheelleg_common.settings import EnvelopeSettings, shared_field
from wheelleg_planner.config import PlannerConfig, PlannerParameters
from wheelleg_planner.parameters import planner_config_for
from wheelleg_ros.parameters import declare_config
from wheelleg_ros.input_report import InputGuardParams, InputReport
from wheelleg_planner.jump_action import (
    MEASURED_FROM, JumpActionConfig, JumpTimes, JumpTracker, StatusSample,
    command_fields)
from wheelleg_planner.jump_plan import Phase
from wheelleg_planner.planner import JumpDecision, JumpPlanner, JumpRequest, PhaseChange
from wheelleg_planner.validation import command_problem

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
#: A jump stamp within this of the wall clock, on a sim-time graph, is called wall time in
#: the rejection's reason (only the wording depends on it) [s].
WALL_STAMP_WINDOW = 86400.0


@dataclass(frozen=True)
class PlannerNodeConfig(InputGuardParams):
    """Parameters of the planner node (``config/planner.yaml``).

    reference_rate: body_reference rate [Hz] (of sim time with use_sim_time: one sample
        per /clock that crosses a multiple of 1 / reference_rate).
    command_lead: a command takes effect this long after the node's clock [s].
    max_schedule_ahead: a jump stamped further ahead of the clock is rejected [s].
    max_command_age: a jump stamped further in the past is rejected (stale) [s].
    plan_history: the published plan keeps this much of the past [s].
    cmd_vel_stamped: take geometry_msgs/TwistStamped on cmd_vel instead of Twist.
    reference_frame: frame_id of the references (the natural frame's name).
    gravity, ground_friction, envelope: the shared settings (config/robot.yaml).
    planner: the planner core's parameters (PlannerParameters: design choices, 0 =
        derived from robot_description), see wheelleg_planner.config.
    max_clock_jump, clock_resync_count: the /clock check [s of sim time, -]
        (wheelleg_ros.sim_clock.SimClockConfig: max_jump, resync_count).
    diagnostics_period, diagnostics_warn_hold: [s of wall time]
        (input_report.DiagnosticsConfig: period, warn_hold).
    action_landing_window, action_upright_tilt, action_feedback_period,
        action_clock_timeout: the jump action [s of sim time, rad, s of sim time, s of
        wall time] (jump_action.JumpActionConfig).
    """

    reference_rate: float
    command_lead: float
    max_schedule_ahead: float
    max_command_age: float
    plan_history: float
    cmd_vel_stamped: bool
    reference_frame: str = shared_field("reference_frame")
    gravity: float = shared_field("gravity")
    ground_friction: float = shared_field("ground_friction")
    envelope: EnvelopeSettings
    planner: PlannerParameters  # type: ignore[valid-type]
    max_clock_jump: float
    clock_resync_count: int
    diagnostics_period: float
    diagnostics_warn_hold: float
    action_landing_window: float
    action_upright_tilt: float
    action_feedback_period: float
    action_clock_timeout: float

    @property
    def action(self) -> JumpActionConfig:
        return JumpActionConfig(
            landing_window=self.action_landing_window, upright_tilt=self.action_upright_tilt,
            feedback_period=self.action_feedback_period,
            clock_timeout=self.action_clock_timeout)

    def __post_init__(self) -> None:
        self.check_input_guard()
        _ = self.action
        if not self.reference_rate > 0:
            raise ValueError(f"reference_rate must be > 0 Hz, got {self.reference_rate}")
        for name in ("command_lead", "max_schedule_ahead", "max_command_age", "plan_history"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0 s, got {getattr(self, name)}")


@dataclass
class JumpGoal:
    """An action goal whose jump the planner accepted: measured until its result."""

    handle: object  # rclpy.action.server.ServerGoalHandle
    result: Future  # resolved with the Jump.Result once the goal is finished
    tracker: JumpTracker
    decision: JumpDecision


class PlannerNode(Node):
    """Thin ROS glue around :class:`wheelleg_planner.planner.JumpPlanner`."""

    def __init__(self) -> None:
        super().__init__("planner")
        self.config = declare_config(self, PlannerNodeConfig, "planner parameters")
        self.planner: JumpPlanner | None = None
        self.robot: RobotModel | None = None
        self.planner_config: PlannerConfig | None = None  # derived for robot_description
        self.pending_twist: Twist | None = None  # cmd_vel that came before the first tick
        self.last_twist: Twist | None = None  # the last one applied (replayed on a restart)
        self.published_revision = 0
        self.phase_events: list[PhaseChange] = []  # planned, published once the clock is there
        self.jump_heights: dict[int, float] = {}  # planned H_pt of accepted jumps not yet over
        self.faults = InputFaults()  # refused inputs: counted, logged throttled
        self.counts = {"jumps_accepted": 0, "jumps_rejected": 0, "cmd_vel_clamped": 0}
        self.report = InputReport(self.faults, self.config.diagnostics.warn_hold)
        self.clock_wall = -math.inf  # [s, time.monotonic] of the last accepted /clock
        self.sim_clock = SimClock(self, self.config.sim_clock, self.faults,
                                  on_time=self._guard("/clock", self._on_clock), qos=RELIABLE,
                                  on_resync=self._guard("/clock", self._on_resync))
        self.sim_time = self.sim_clock.enabled
        # Plan times are seconds from this origin: 0 on sim time, the start on wall time.
        self.origin_ns = 0 if self.sim_time else self.get_clock().now().nanoseconds
        self.clock_ns: int | None = None  # latest /clock (use_sim_time)
        self.first_clock_ns: int | None = None
        self.next_reference_ns = 0
        self.reference_period_ns = round(1e9 / self.config.reference_rate)
        self.pub_plan = self.create_publisher(BodyPlan, "body_plan", LATCHED)
        # 1 s at 100 Hz: a reliable subscriber (the recorder) stalled for 0.5 s loses
        # nothing (at depth 10 it lost 4-17 per run under load)
        self.pub_reference = self.create_publisher(
            BodyReference, "body_reference",
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.pub_status = self.create_publisher(JumpStatus, "jump_status", RELIABLE)
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, "diagnostics", RELIABLE)
        self.create_subscription(String, "robot_description",
                                 self._guard("robot_description", self._on_description), LATCHED)
        self.create_subscription(JumpCommand, "jump_command",
                                 self._guard("jump_command", self._on_jump), RELIABLE)
        twist_type = TwistStamped if self.config.cmd_vel_stamped else Twist
        self.create_subscription(twist_type, "cmd_vel",
                                 self._guard("cmd_vel", self._on_cmd_vel), RELIABLE)
        if not self.sim_time:
            self.create_timer(1.0 / self.config.reference_rate, self._guard("timer", self._on_timer))
        self.create_timer(self.config.diagnostics.period,
                          self._guard("diagnostics", self._publish_diagnostics),
                          clock=RclpyClock(clock_type=ClockType.STEADY_TIME))
        # the jump action: goals by jump id while their jump is measured
        self.legs: RobotModel | None = None
        self.goals: dict[int, JumpGoal] = {}
        self.measuring: list = []  # the joint_states subscription, while goals are measured
        self.latest_status: StatusSample | None = None  # the newest wbc/status, for new goals
        # wbc/status (100 Hz) always: a goal's first feedback, at acceptance and takeoff,
        # already carries the newest estimate (a subscription made then matches too late)
        self.create_subscription(WbcStatus, "wbc/status",
                                 self._guard("wbc/status", self._on_wbc_status),
                                 QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.action_server = ActionServer(
            self, Jump, "jump", execute_callback=self._execute_goal,
            goal_callback=lambda _request: GoalResponse.ACCEPT,
            cancel_callback=self._on_cancel)
        self.get_logger().info("waiting for robot_description")

    # -- bad input: refused, counted, logged (throttled), never raised ---------------

    def _refuse(self, topic: str, kind: str, reason: str) -> None:
        """Count one refused message; log it unless throttled (InputFaults)."""
        line = self.faults.refuse(topic, kind, reason)
        if line is not None:
            self.get_logger().warning(line)

    def _guard(self, topic: str, callback: Callable) -> Callable:
        """``callback`` that never raises: an exception it did not foresee is counted as
        a refused message on ``topic`` of kind 'error' and logged (throttled)."""
        def guarded(*args) -> None:
            try:
                callback(*args)
            except Exception as exc:  # noqa: BLE001 - a callback must not end the node
                line = self.faults.refuse(topic, "error", f"{type(exc).__name__}: {exc}")
                if line is not None:
                    self.get_logger().error(line)
        return guarded

    def _publish_diagnostics(self) -> None:
        self._check_goal_clock()
        report = self.report.report(
            not_ready=self.not_ready(),
            clock_accepted=self.clock_wall if self.sim_time else math.inf,
            extra={
                "sim_time" if self.sim_time else "time": f"{self.plan_time(self.now_ns()):.3f}",
                "plan_revision": self.published_revision,
                "phase": Phase(int(self.planner.phase)).name.lower() if self.planner else "-",
                **self.counts,
            })
        status = DiagnosticStatus(name=self.get_name(), hardware_id="wheelleg_planner",
                                  message=report.message, level=bytes([report.level]))
        status.values = [KeyValue(key=k, value=v) for k, v in report.values.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = Time(nanoseconds=self.now_ns()).to_msg()
        self.pub_diagnostics.publish(msg)

    # -- time -----------------------------------------------------------------------

    def now_ns(self) -> int:
        """Current time [ns]: the latest /clock with sim time (0 before the first)."""
        if self.sim_time:
            return self.clock_ns if self.clock_ns is not None else 0
        return self.get_clock().now().nanoseconds

    def plan_time(self, t_ns: int) -> float:
        """Planner-core time [s] of the ROS time ``t_ns``."""
        return (t_ns - self.origin_ns) * 1e-9

    def effective_time(self) -> float:
        """When a command received now takes effect [s, core time]: the clock plus
        command_lead, or the clock itself while sim time has not started."""
        now = self.plan_time(self.now_ns())
        if self.sim_time and self.clock_ns == self.first_clock_ns:
            return now
        return now + self.config.command_lead

    def not_ready(self) -> str | None:
        """Why commands cannot be planned yet, if so."""
        if self.planner is None:
            return "no robot_description yet"
        if self.sim_time and self.clock_ns is None:
            return "no /clock yet (use_sim_time is true)"
        return None

    def _on_description(self, msg: String) -> None:
        if self.planner is not None:
            return  # the planner keeps the robot it started with
        try:
            robot = RobotModel.from_urdf(msg.data)
            c = self.config
            envelope = robot.envelope(c.envelope, c.gravity)
            planner_config = planner_config_for(c.planner, robot, envelope, c.ground_friction)
            planner = JumpPlanner(planner_config, robot,
                                  start_time=self.plan_time(self.now_ns()))
        except Exception as exc:  # noqa: BLE001 - ValueError, KeyError, XML ParseError, ...
            self._refuse("robot_description", "value",
                         f"cannot use robot_description: {type(exc).__name__}: {exc}")
            return
        self.robot, self.planner, self.planner_config = robot, planner, planner_config
        self.legs = robot
        self.get_logger().info(
            f"planning with knee torque limit {robot.knee_torque_limit:g} N m, torso "
            f"{robot.torso_mass:g} kg; jumps {planner_config.min_jump_height:g}-"
            f"{planner_config.max_jump_height:g} m; stand height "
            f"{planner_config.stand_height:g} m (derived from robot_description)"
        )
        if not self.sim_time:
            self._publish_plan()
        elif self.clock_ns is not None:
            # /clock came first (a lockstep simulator repeats its start tick, which
            # _on_clock skips): start on the tick we have, or nobody ever would.
            self._tick(self.clock_ns)

    # -- clock: plan start, body_reference, phase changes -------------------------------

    def _on_clock(self, t_ns: int) -> None:
        """An accepted /clock (SimClock: valid, no jump, no step back)."""
        self.clock_wall = time.monotonic()
        if self.clock_ns is not None and t_ns <= self.clock_ns:
            return  # a repeated tick: nothing new to say
        self.clock_ns = t_ns
        if self.first_clock_ns is None:
            self.first_clock_ns = t_ns
        self._tick(t_ns)

    def _on_resync(self, old_ns: int, new_ns: int) -> None:
        """SimClock followed /clock to a timeline of its own. Forward: the plan goes on
        (the phases in between are published as the clock passes them). Back (a
        restarted simulator): the plan starts again from stance at the new time, with
        the last velocity command."""
        if new_ns >= old_ns:
            return
        self.clock_ns = self.first_clock_ns = None  # sim time starts again
        self.next_reference_ns = 0
        self.phase_events.clear()
        self.jump_heights.clear()
        for jump_id in list(self.goals):
            self._finish_goal(jump_id, f"/clock went back from {old_ns * 1e-9:.3f} to "
                              f"{new_ns * 1e-9:.3f} s: the jump was dropped")
        if self.planner is None:
            return
        self.planner = JumpPlanner(self.planner_config, self.robot,
                                   start_time=self.plan_time(new_ns))
        self.published_revision = 0
        self.pending_twist = self.last_twist
        self.get_logger().warning(
            f"/clock went back from {old_ns * 1e-9:.3f} to {new_ns * 1e-9:.3f} s: planning "
            "again from stance")

    def _on_timer(self) -> None:
        self._tick(self.get_clock().now().nanoseconds)

    def _tick(self, t_ns: int) -> None:
        if self.planner is None:
            return
        if self.pending_twist is not None:
            self._apply_twist(self.pending_twist)
            self.pending_twist = None
        if self.published_revision == 0:
            self._publish_plan()  # the first plan: stance, from the first tick on
        t = self.plan_time(t_ns)
        sample = self.planner.sample(t)
        self.phase_events += self.planner.poll_phase_changes()
        while self.phase_events and self.phase_events[0].time <= t:
            change = self.phase_events.pop(0)
            self._publish_phase_change(change.jump_id, int(change.phase), change.time)
        for jump_id, goal in list(self.goals.items()):
            self._goal_feedback(goal, t)
            if goal.tracker.due(t):
                self._finish_goal(jump_id)
        if not self.sim_time or t_ns >= self.next_reference_ns:
            self.next_reference_ns = (t_ns // self.reference_period_ns + 1) * self.reference_period_ns
            self.pub_reference.publish(reference_message(sample, t_ns, self.config.reference_frame))

    def _publish_plan(self) -> None:
        """Publish the planner's reference plan if it changed since the last one."""
        planner = self.planner
        if planner.revision == self.published_revision:
            return
        self.published_revision = planner.revision
        since = min(self.plan_time(self.now_ns()) - self.config.plan_history,
                    planner.changed_from)
        planner.prune(since)
        self.pub_plan.publish(plan_to_message(planner.reference, planner.revision,
                                              planner.changed_from, self.origin_ns,
                                              self.config.reference_frame))

    # -- commands -------------------------------------------------------------------

    def _on_jump(self, msg: JumpCommand) -> JumpDecision:
        """A jump command (topic or action goal): checked, planned or rejected, answered
        on jump_status; the planner's decision."""
        stamp = msg.header.stamp
        kind, problem = "stamp", stamp_problem(stamp.sec, stamp.nanosec)
        if problem is None and self.planner_config is not None:
            kind, problem = "value", command_problem(
                msg.obstacle_height, msg.wheel_clearance, msg.has_distance,
                msg.distance_to_obstacle, msg.obstacle_depth, self.planner_config)
        if problem is None:
            kind, problem = "", self.not_ready()
        stamp_ns = _stamp_ns(stamp)
        ahead = (stamp_ns - self.now_ns()) * 1e-9 if stamp_ns > 0 else 0.0
        if problem is None:
            kind, problem = self._stamp_window_problem(stamp_ns, ahead)
        if problem is not None:
            if kind:  # bad input: counted, logged throttled
                self._refuse("jump_command", kind, f"jump {_describe(msg)} rejected: {problem}")
            else:
                self.get_logger().warning(f"jump {_describe(msg)} rejected: {problem}")
            decision = JumpDecision(False, problem, None, 0)
            self._publish_decision(msg, decision)
            return decision
        # Stamped in the future: planned now for its stamp (the plan reaches the
        # controller ahead of time); otherwise it takes effect after command_lead.
        return self._handle_jump(
            msg, self.plan_time(stamp_ns) if ahead > 0.0 else self.effective_time())

    def _stamp_window_problem(self, stamp_ns: int, ahead: float) -> tuple[str, str | None]:
        """(kind, why) a jump stamped ``stamp_ns`` (> 0), ``ahead`` s after the clock,
        may not be planned: due more than max_schedule_ahead ahead ('future') or more than
        max_command_age ago ('stale'); ('', None) if it may."""
        if stamp_ns == 0:
            return "", None
        stamp, now = stamp_ns * 1e-9, self.plan_time(self.now_ns())
        fix = "send stamp 0 (= now) or the /clock time"
        if ahead > self.config.max_schedule_ahead:
            why = (f"stamped {stamp:.3f} s, {ahead:.3f} s ahead of the clock ({now:.3f} s; "
                   f"more than max_schedule_ahead {self.config.max_schedule_ahead:g} s)")
            if self.sim_time and abs(stamp - time.time()) < WALL_STAMP_WINDOW:
                why += (": that is wall-clock time (header: auto or now on a sim-time graph); "
                        + fix)
            else:
                why += f"; for a jump now {fix}"
            return "future", why
        if -ahead > self.config.max_command_age:
            return "stale", (
                f"stamped {stamp:.3f} s, {-ahead:.3f} s before the clock ({now:.3f} s; more "
                f"than max_command_age {self.config.max_command_age:g} s): a stale command "
                f"does not fire now; for a jump now {fix}")
        return "", None

    def _handle_jump(self, msg: JumpCommand, t: float) -> JumpDecision:
        distance = msg.distance_to_obstacle
        stamp_ns = _stamp_ns(msg.header.stamp)
        stamp = self.plan_time(stamp_ns)
        if msg.has_distance and stamp_ns > 0 and stamp < t and math.isfinite(distance):
            # The distance was measured at the stamp: the robot drives on until t.
            distance -= self.planner.sample(t).forward_speed * (t - stamp)
        request = JumpRequest(
            obstacle_height=msg.obstacle_height,
            has_distance=msg.has_distance,
            distance_to_obstacle=distance,
            obstacle_depth=msg.obstacle_depth,
            wheel_clearance=msg.wheel_clearance,
        )
        decision = self.planner.request_jump(request, t)
        # One call site per severity: rclpy refuses a call site whose severity changes.
        if decision.accepted:
            self.counts["jumps_accepted"] += 1
            self.get_logger().info(f"jump {_describe(msg)} accepted: {decision.reason}")
            self.jump_heights[decision.jump_id] = decision.plan.keys.obstacle_height
            for goal in self.goals.values():  # a goal measuring its landing: cut there
                goal.tracker.on_next_jump(decision.plan.t_start)
            self._publish_plan()
        else:
            self.get_logger().warning(f"jump {_describe(msg)} rejected: {decision.reason}")
        self._publish_decision(msg, decision)
        return decision

    def _publish_decision(self, cmd: JumpCommand, decision: JumpDecision) -> None:
        if not decision.accepted:
            self.counts["jumps_rejected"] += 1
        status = JumpStatus()
        status.header.stamp = Time(nanoseconds=self.now_ns()).to_msg()
        status.event = JumpStatus.EVENT_ACCEPTED if decision.accepted else JumpStatus.EVENT_REJECTED
        status.accepted = decision.accepted
        status.reason = decision.reason
        status.jump_id = decision.jump_id
        status.phase = int(self.planner.phase) if self.planner is not None else 0
        # The H_pt of the answer: planned, or asked (as sent, NaN too: users match on it)
        status.obstacle_height = asked_clearance(cmd)
        plan = decision.plan
        if plan is not None:
            status.obstacle_height = plan.keys.obstacle_height
            keys = plan.keys
            status.takeoff_time = Time(nanoseconds=self._ros_ns(plan.t_start)).to_msg()
            status.takeoff_duration = keys.takeoff_duration
            status.rise_duration = keys.rise_duration
            status.fall_duration = keys.fall_duration
            status.buffer_duration = plan.buffer_duration
            status.liftoff_speed = keys.liftoff_speed
            status.touchdown_speed = keys.touchdown_speed
            status.apex_height = keys.apex_height
        self.pub_status.publish(status)

    def _ros_ns(self, t: float) -> int:
        """ROS time [ns] of the planner-core time ``t`` [s]."""
        return self.origin_ns + round(t * 1e9)

    def _publish_phase_change(self, jump_id: int, phase: int, time_s: float) -> None:
        status = JumpStatus()
        status.header.stamp = Time(nanoseconds=self._ros_ns(time_s)).to_msg()
        status.event = JumpStatus.EVENT_PHASE_CHANGE
        status.accepted = True
        status.jump_id = jump_id
        status.phase = phase
        # The planner drops its plan on the return to stance: the height is kept here.
        height = self.jump_heights.get(jump_id, 0.0)
        if phase == int(Phase.STANCE):
            self.jump_heights.pop(jump_id, None)
        status.obstacle_height = height
        status.reason = f"jump {jump_id}: phase {Phase(phase).name.lower()} at {time_s:.3f} s"
        self.get_logger().info(status.reason)
        self.pub_status.publish(status)
        goal = self.goals.get(jump_id)
        if goal is not None:
            goal.tracker.on_phase(Phase(phase))
            self._goal_feedback(goal, time_s)

    # -- the jump action ----------------------------------------------------------------

    async def _execute_goal(self, handle) -> Jump.Result:
        """A goal, accepted at request time: the jump through the command path; a
        rejection is the result at once (ABORTED), an accepted jump's result comes when
        its landing is measured (_finish_goal)."""
        cmd = JumpCommand(**command_fields(handle.request))  # stamp 0: now
        try:
            decision = self._on_jump(cmd)
        except Exception as exc:  # noqa: BLE001 - a goal must not end the node
            line = self.faults.refuse("jump", "error", f"{type(exc).__name__}: {exc}")
            if line is not None:
                self.get_logger().error(line)
            decision = JumpDecision(False, f"internal error: {type(exc).__name__}: {exc}",
                                    None, 0)
        if not decision.accepted:
            handle.abort()
            return Jump.Result(accepted=False, reason=decision.reason,
                               planned_clearance=asked_clearance(cmd))
        plan = decision.plan
        goal = JumpGoal(handle, Future(), JumpTracker(
            decision.jump_id, JumpTimes(*plan.boundaries()), self.config.action, self.legs),
            decision)
        self.goals[decision.jump_id] = goal
        if self.latest_status is not None:
            goal.tracker.on_status(self.latest_status)  # the estimate now, for the feedback
        self._measure(True)
        self._goal_feedback(goal, self.plan_time(self.now_ns()))
        return await goal.result

    def _on_cancel(self, handle) -> CancelResponse:
        self.get_logger().warning(
            "jump goal: cancel refused: an accepted jump's plan is with the controller "
            "and the planner cannot take it back (before takeoff or in flight)")
        return CancelResponse.REJECT

    def _measure(self, on: bool) -> None:
        """Subscribe joint_states (500 Hz, on), or drop it (off)."""
        if on and not self.measuring:
            self.measuring = [
                self.create_subscription(JointState, "joint_states",
                                         self._guard("joint_states", self._on_joint_states),
                                         QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)),
            ]
        elif not on:
            for subscription in self.measuring:
                self.destroy_subscription(subscription)
            self.measuring = []

    def _on_wbc_status(self, msg: WbcStatus) -> None:
        sample = StatusSample(
            time=self.plan_time(_stamp_ns(msg.header.stamp)), torso_height=msg.torso_height,
            roll=msg.roll, pitch=msg.pitch, left_contact=msg.left_contact,
            right_contact=msg.right_contact, forward_speed=msg.forward_speed,
            reference_speed=msg.reference.forward_speed)
        self.latest_status = sample
        for goal in self.goals.values():
            goal.tracker.on_status(sample)

    def _on_joint_states(self, msg: JointState) -> None:
        if len(msg.name) != len(msg.position):
            return
        t = self.plan_time(_stamp_ns(msg.header.stamp))
        positions = dict(zip(msg.name, msg.position))
        for goal in self.goals.values():
            goal.tracker.on_joints(t, positions)

    def _goal_feedback(self, goal: JumpGoal, t: float) -> None:
        fb = goal.tracker.feedback(t)
        if fb is not None:
            goal.handle.publish_feedback(Jump.Feedback(
                phase=fb.phase, phase_name=fb.phase_name, jump_id=fb.jump_id,
                time_since_takeoff=fb.time_since_takeoff, torso_height=fb.torso_height,
                wheel_clearance=fb.wheel_clearance, forward_speed=fb.forward_speed))

    def _check_goal_clock(self) -> None:
        """Abort the goals if /clock stopped for action_clock_timeout s of wall time."""
        if not (self.goals and self.sim_time):
            return
        silent = time.monotonic() - self.clock_wall
        if silent > self.config.action.clock_timeout:
            for jump_id in list(self.goals):
                self._finish_goal(jump_id, f"no /clock for {silent:.1f} s (at "
                                  f"{self.plan_time(self.now_ns()):.3f} s): the jump's end "
                                  "was not seen")

    def _finish_goal(self, jump_id: int, abort: str | None = None) -> None:
        """Answer a goal with what was measured: SUCCEEDED, or ABORTED (``abort`` says
        why, or the robot did not stay upright)."""
        goal = self.goals.pop(jump_id)
        outcome = goal.tracker.outcome()
        times, plan = goal.tracker.times, goal.decision.plan
        if abort is None and outcome.measured and not outcome.upright:
            abort = "the robot did not stay upright"
        summary = outcome.summary()
        reason = f"{goal.decision.reason}; {summary}"
        if abort is not None:
            reason = f"{abort}; {reason}"
        result = Jump.Result(
            accepted=True, reason=reason, jump_id=jump_id,
            planned_clearance=plan.keys.obstacle_height,
            takeoff_time=self._time_msg(times.takeoff),
            planned_touchdown_time=self._time_msg(times.touchdown),
            measured=outcome.measured, measured_from=MEASURED_FROM,
            apex_clearance=outcome.apex_clearance,
            liftoff_time=self._time_msg(outcome.liftoff_time),
            touchdown_time=self._time_msg(outcome.touchdown_time),
            touchdown_delay=outcome.touchdown_delay,
            landing_speed_error=outcome.landing_speed_error, max_tilt=outcome.max_tilt,
            upright=outcome.upright)
        # One call site per severity: rclpy refuses a call site whose severity changes.
        if abort is None:
            goal.handle.succeed()
            self.get_logger().info(f"jump goal {jump_id} done: {summary}")
        else:
            goal.handle.abort()
            self.get_logger().warning(f"jump goal {jump_id} aborted: {abort}; {summary}")
        goal.result.set_result(result)
        if not self.goals:
            self._measure(False)

    def _time_msg(self, t: float):
        """builtin_interfaces/Time of the core time t [s]; 0 if t is NaN (not seen)."""
        if not math.isfinite(t):
            return Time().to_msg()
        return Time(nanoseconds=self._ros_ns(t)).to_msg()

    def _on_cmd_vel(self, msg: Twist | TwistStamped) -> None:
        if isinstance(msg, TwistStamped):
            problem = stamp_problem(msg.header.stamp.sec, msg.header.stamp.nanosec)
            if problem is not None:
                self._refuse("cmd_vel", "stamp", f"cmd_vel refused: {problem}")
                return
        twist = msg.twist if isinstance(msg, TwistStamped) else msg
        problem = non_finite((twist.linear.x, twist.angular.z), "cmd_vel (linear.x, angular.z)")
        if problem is not None:
            self._refuse("cmd_vel", "value", f"{problem}; the last cmd_vel holds")
            return
        problem = self.not_ready()
        if problem is not None:
            self.get_logger().info(f"cmd_vel held until the first tick: {problem}")
            self.pending_twist = twist
            return
        self._apply_twist(twist)

    def _apply_twist(self, twist: Twist) -> None:
        decision = self.planner.set_velocity_command(
            twist.linear.x, twist.angular.z, self.effective_time())
        if not decision.accepted:
            self.get_logger().warning(f"cmd_vel rejected: {decision.reason}")
            return
        self.last_twist = twist
        if "clamped" in decision.reason:
            self.counts["cmd_vel_clamped"] += 1
        if decision.reason:
            self.get_logger().info(f"cmd_vel: {decision.reason}")
        self._publish_plan()


def asked_clearance(cmd: JumpCommand) -> float:
    """The H_pt a command asks for, as JumpStatus echoes it for a rejection: its
    wheel_clearance unless that is 0, else its obstacle_height."""
    return cmd.wheel_clearance if cmd.wheel_clearance != 0.0 else cmd.obstacle_height


def _describe(cmd: JumpCommand) -> str:
    """'(obstacle top 0.35 m, H_pt 0.45 m, 2 m ahead, 0.3 m deep)' for the log."""
    parts = []
    if cmd.obstacle_height != 0.0:
        parts.append(f"obstacle top {cmd.obstacle_height:g} m")
    if cmd.wheel_clearance != 0.0:
        parts.append(f"H_pt {cmd.wheel_clearance:g} m")
    if cmd.has_distance:
        parts.append(f"{cmd.distance_to_obstacle:g} m ahead, {cmd.obstacle_depth:g} m deep")
    return "(" + ", ".join(parts or ["no height"]) + ")"


def _stamp_ns(stamp) -> int:
    """builtin_interfaces/Time as integer ns (negative seconds allowed: never raises)."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def main(args: list[str] | None = None) -> int:
    """Entry point: ``planner_node --ros-args --params-file config/planner.yaml``."""
    return run_node(PlannerNode, "planner", __doc__, args)


if __name__ == "__main__":
    sys.exit(main())
