"""The controller node's policy, without rclpy: one :class:`ControllerSession` per node.

The node hands the session what comes in (robot_description, each joint state and IMU
sample, each body_plan and body_reference, a wall-clock timer) as plain values and gives
it :class:`SessionOutputs`: the session publishes through it and asks it for the ROS
graph's publishers and for the plans waiting in the GID inbox. The session owns the
whole-body controller and the reference supervisor (both made once robot_description
is in), the sensor stamps' gates, the refusal counts and every decision of the node:

- **Ticks.** The newest state is answered once its IMU sample (same stamp) is in, the
  plans that came first taken first; with ``require_reference`` not before the first
  plan. Before any plan the robot balances in place at the height the estimator gives
  for the first state. Each tick: one command (``joint_commands``), then the odometry
  (robot_odometry.py: ``odom`` at ``odom_rate``, /tf where due, both from one pose),
  then a wbc/status at ``status_rate`` of sim time, and on every tick with something to
  say (a refusal, a failed QP, a mode change, a graph change).
- **Faults.** A state the controller cannot use (sensor_check), or a controller failure:
  the safe command and an ERROR status. A refused input (a stamp off its sensor's
  timeline, a plan that fails decoding, plan_check or the planner's identity, a bad
  body_reference) is counted per topic and kind (InputFaults), logged in one throttled
  line, said in the next wbc/status and on diagnostics.
- **Stale inputs.** No joint state for ``stale_timeout`` s of wall time: the safe
  command (stamped with the last state answered) and ERROR, until states come again.
- **The graph.** Every ``graph_period`` s: the publishers of the watched topics
  (publisher_watch.py); body_plan's go to the reference supervisor.
- **Diagnostics.** Every ``diagnostics_period`` s of wall time and at once when the level
  changes (controller_status.py).

Times: state stamps [ns of sim time]; ``wall`` [s] of the session's monotonic clock.
"""

from __future__ import annotations

import math
import time
from typing import Callable, Iterable, Protocol

import numpy as np

from wheelleg_common.clock_guard import ClockGate
from wheelleg_common.input_faults import InputFaults, non_finite, stamp_problem
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.levels import ERROR, OK, WARN
from wheelleg_common.safety import safe_torques
from wheelleg_control.controller_parameters import controller_configs_for
from wheelleg_control.controller_status import (DiagnosticsPace, DiagnosticsReport, TickStatus,
                                                diagnostics_status, diagnostics_values, join,
                                                reference_status, stale_text)
from wheelleg_control.node_config import ControllerNodeConfig
from wheelleg_common.plan_reading import PlanFault, PlanReading, decode_plan
from wheelleg_control.planner_inputs import ReferenceReading
from wheelleg_control.publisher_watch import WATCHED, PublisherWatch
from wheelleg_control.reference_supervisor import Endpoint, ReferenceSupervisor
from wheelleg_control.robot_odometry import OdomSample, RobotOdometry
from wheelleg_control.sensor_check import (ImuReading, JointReading, SensorFault, measurements,
                                           safe_velocities)
from wheelleg_control.stale_inputs import StaleInputs
from wheelleg_control.tf_frames import TfFrames
from wheelleg_control.tick_schedule import TickSchedule
from wheelleg_control.whole_body_controller import WholeBodyController
from wheelleg_description.robot_model import RobotModel
from wheelleg_description.tf_tree import TfTree, Transform

#: payload_estimate is sent again when the estimate moved this much [kg] (half the
#: planner's rounding step, wheelleg_planner.planner.PAYLOAD_STEP = 0.1 kg).
PAYLOAD_RESEND = 0.05
#: What a crowd on body_plan means when plans carry their publisher's GID.
GID_RULE = "only the planner's plans (by publisher GID) are taken"
#: ... and before robot_description (no supervisor yet).
FIRST_PLAN_RULE = "the first plan's publisher is the planner"


class SessionOutputs(Protocol):
    """What the session publishes through, and asks the ROS graph (the node)."""

    def publish_command(self, stamp_ns: int, torques: np.ndarray) -> None:
        """joint_commands (torques [N m], JOINT_NAMES order) answering ``stamp_ns``."""

    def publish_transforms(self, transforms: list[Transform], stamp_ns: int) -> None:
        """/tf at ``stamp_ns``."""

    def publish_static_transforms(self, transforms: list[Transform], stamp_ns: int) -> None:
        """/tf_static."""

    def publish_odom(self, sample: OdomSample) -> None:
        """odom (nav_msgs/Odometry)."""

    def publish_status(self, status: TickStatus) -> None:
        """wbc/status."""

    def publish_payload(self, mass: float) -> None:
        """payload_estimate [kg] (for the planner)."""

    def publish_diagnostics(self, report: DiagnosticsReport) -> None:
        """diagnostics."""

    def graph_publishers(self, topic: str) -> list[Endpoint]:
        """The publishers of ``topic`` in the ROS graph now."""

    def take_plans(self) -> Iterable[tuple[PlanReading | None, str]]:
        """The plans waiting in the GID inbox, each (plan, '') or (None, why not taken)."""

    def say(self, level: int, text: str) -> None:
        """Log ``text`` at ``level`` (OK: info)."""


class ControllerSession:
    """See the module doc. ``attributed``: plans come with their publisher's GID (through
    :meth:`SessionOutputs.take_plans`); ``publish_tf``: /tf and /tf_static can be sent."""

    def __init__(self, config: ControllerNodeConfig, outputs: SessionOutputs,
                 attributed: bool = False, publish_tf: bool = False,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.config, self.out, self.clock = config, outputs, clock
        self.attributed, self.publish_tf = attributed, publish_tf
        self.controller: WholeBodyController | None = None
        self.supervisor: ReferenceSupervisor | None = None
        self.frames: TfFrames | None = None  # once the description is known
        self.odometry = RobotOdometry(config.odom, config.odom_rate)
        self.payload_sent: float | None = None  # the last payload_estimate sent [kg]
        self.faults = InputFaults()
        self.state_gate = ClockGate(config.sim_clock)  # joint_states stamps
        self.imu_gate = ClockGate(config.sim_clock)
        self.state: tuple[int, JointReading] | None = None  # newest joint state (stamp, ...)
        self.imu: tuple[int, ImuReading] | None = None  # newest IMU sample
        self.pending_plan: PlanReading | None = None  # came before the description
        self.last_tick_ns = -1  # stamp of the last state answered
        self.skipped_states = 0
        self.held = False  # balancing in place before any plan
        self.status_schedule = TickSchedule(config.status_rate)
        self.force_status = False  # the next tick gets a wbc/status whatever the rate
        self.status_note = ""  # a refusal for the next wbc/status
        self.inputs = StaleInputs(config.stale_timeout, clock())
        self.last_refusal: tuple[float, str] = (-math.inf, "")  # (wall, what)
        self.watch = PublisherWatch(config.graph_period)
        self.diagnostics = DiagnosticsPace(config.diagnostics_period)

    # -- refusals -----------------------------------------------------------------------

    def refuse(self, topic: str, kind: str, reason: str, level: int = WARN,
               note: bool = True) -> None:
        """Count one refused message; one throttled log line; WARN on diagnostics for
        diagnostics_warn_hold and (``note``) on the next wbc/status, with the reason."""
        line = self.faults.refuse(topic, kind, reason)
        self.last_refusal = (self.clock(), f"{topic} {kind}: {reason}")
        if note:
            self.status_note = f"refused {topic} ({kind}): {reason}"
            self.force_status = True
        if line is not None:
            self.out.say(ERROR if level >= ERROR else WARN, line)

    def internal(self, where: str, exc: BaseException) -> None:
        """Something unforeseen in ``where``: counted as kind 'error', never raised."""
        self.refuse(where, "error", f"{type(exc).__name__}: {exc}", ERROR)

    # -- inputs ---------------------------------------------------------------------

    def on_description(self, urdf: str) -> None:
        """robot_description: the controller and the supervisor for this URDF (once)."""
        if self.controller is not None:
            return
        try:
            c = self.config
            robot = RobotModel.from_urdf(urdf)
            derived = controller_configs_for(c.controller, c.plan_limits, c.stop, robot,
                                             robot.envelope(c.envelope, c.gravity),
                                             c.ground_friction)
            controller = WholeBodyController(derived.controller, robot)
        except Exception as exc:  # a stranger's text: any parser error
            self.refuse("robot_description", "content", f"cannot use it: {exc}", ERROR)
            return
        self.controller = controller
        self.supervisor = ReferenceSupervisor(derived.plan_limits, derived.stop,
                                              self.config.planner_timeout, controller.robot)
        if self.attributed:
            self.supervisor.crowd_rule = GID_RULE
        self.out.say(OK, "robot_description received: controlling")
        if self.publish_tf:
            self._start_frames(urdf)
        self._check_graph(self.clock())
        if self.pending_plan is not None:
            self._plan(self.pending_plan)
        self._try_tick()

    def on_state(self, sec: int, nanosec: int, joints: JointReading) -> None:
        """A joint state stamped (sec, nanosec)."""
        try:
            stamp = self._stamp("joint_states", self.state_gate, sec, nanosec)
            if stamp is None or stamp <= self.last_tick_ns:
                return  # answered already (a lockstep simulator republishes its start state)
            if self.state is not None and self.state[0] > self.last_tick_ns:
                self.skipped_states += 1  # newer data came before this one was used
            self.state = (stamp, joints)
            self._try_tick()
        except Exception as exc:
            self.internal("joint_states", exc)

    def on_imu(self, sec: int, nanosec: int, imu: ImuReading) -> None:
        """An IMU sample stamped (sec, nanosec)."""
        try:
            stamp = self._stamp("imu/data", self.imu_gate, sec, nanosec)
            if stamp is not None and stamp > self.last_tick_ns:
                self.imu = (stamp, imu)
                self._try_tick()
        except Exception as exc:
            self.internal("imu/data", exc)

    def on_plan(self, plan: PlanReading) -> None:
        """A body_plan of the plain subscription (publisher unknown)."""
        try:
            self._plan(plan)
        except Exception as exc:
            self.internal("body_plan", exc)

    @property
    def wants_reference_content(self) -> bool:
        """Whether :meth:`on_reference` needs the body_reference itself (only while
        stopping: the planner is back once its references agree with its plan)."""
        return self.supervisor is not None and self.supervisor.needs_reference_content

    def on_reference(self, reading: ReferenceReading | None = None) -> None:
        """The planner's body_reference: its sign of life (``reading`` while stopping)."""
        sup = self.supervisor
        if sup is None:
            return
        wall = self.clock()
        if reading is None or not sup.needs_reference_content:
            sup.heard(wall)
            return
        problem = stamp_problem(reading.sec, reading.nanosec)
        if problem is not None:
            self.refuse("body_reference", "stamp", problem)
            return
        try:
            sample = reading.sample()
        except ValueError as exc:
            self.refuse("body_reference", "content", str(exc))
            return
        sup.heard(wall, sample, reading.sec * 1_000_000_000 + reading.nanosec)

    def on_timer(self) -> None:
        """The wall-clock watchdog: waiting plans, stale inputs, the graph, diagnostics."""
        try:
            self._poll_plans()
            wall = self.clock()
            if self.inputs.lapsed(wall, answered=self.last_tick_ns >= 0):
                self._safe()
            if self.watch.due(wall):
                self._check_graph(wall)
            if self.diagnostics.due(wall, self._diagnostics_status(wall)[0]):
                self._diagnostics(wall)
        except Exception as exc:
            self.internal("timer", exc)

    # -- stamps and plans -----------------------------------------------------------------

    def _stamp(self, topic: str, gate: ClockGate, sec: int, nanosec: int) -> int | None:
        """The stamp [ns] of a sensor message if it is new on that sensor's timeline;
        None (refused and counted, or a repeat) otherwise. An accepted joint state, a
        repeat too (a lockstep simulator republishes its start state while it waits),
        keeps the inputs from going stale."""
        verdict = gate.check(sec, nanosec)
        reason = verdict.reason.replace("/clock", f"{topic} stamp").replace(
            "clock moved", "stamps moved").replace("first clock", f"first {topic} stamp")
        if not verdict.accepted:
            self.refuse(topic, verdict.kind, reason)
            return None
        if topic == "joint_states" and self.inputs.heard(self.clock()):
            self.out.say(OK, "joint states back: controlling again")
        if reason:  # a timeline of its own followed
            self.out.say(WARN, f"{topic}: {reason}")
        if verdict.resynced and topic == "joint_states":  # a new timeline: start over on it
            self.last_tick_ns = -1
            if self.controller is not None:
                self.controller.reset()
            self.odometry.reset()
            if self.frames is not None:
                self.frames.reset()
        return verdict.t_ns if verdict.new or verdict.resynced else None

    def _poll_plans(self) -> None:
        """Take the plans waiting in the body_plan inbox (with their publisher GIDs)."""
        if not self.attributed:
            return
        try:
            for plan, error in self.out.take_plans():
                if plan is None:
                    self.refuse("body_plan", "structure", error or "not taken")
                    continue
                self._plan(plan)
        except Exception as exc:
            self.internal("body_plan", exc)

    def _keeping(self) -> str:
        sup = self.supervisor
        return (f"keeping revision {sup.planner.revision}" if sup.planner is not None
                else "no plan yet")

    def _plan(self, msg: PlanReading) -> None:
        if self.supervisor is None:
            self.pending_plan = msg
            return
        self.pending_plan = None
        keeping = self._keeping()
        problem = stamp_problem(msg.sec, msg.nanosec)
        if problem is None:
            problem = non_finite([msg.changed_from], "changed_from")
        if problem is not None:
            self.refuse("body_plan", "stamp", f"revision {msg.revision}: {problem}; {keeping}")
            return
        try:
            plan = decode_plan(msg)
        except PlanFault as fault:
            self.refuse("body_plan", fault.kind, f"revision {msg.revision}: {fault}; {keeping}")
            return
        verdict = self.supervisor.offer(plan, msg.origin_ns, msg.revision, msg.changed_from,
                                        self.out.graph_publishers("body_plan"), self.clock(),
                                        gid=msg.gid)
        self._verdict(msg.revision, verdict, keeping)

    def _verdict(self, revision: int, verdict, keeping: str) -> None:
        """Log, count or act on the supervisor's verdict on a plan."""
        if not verdict.accepted:
            if verdict.kind:
                self.refuse("body_plan", verdict.kind,
                            f"revision {revision} refused: {verdict.reason}; {keeping}")
            else:  # kept until the graph names its publisher
                self.out.say(OK, f"body_plan {verdict.reason}")
            return
        if verdict.note:
            self.out.say(verdict.level, f"body_plan {verdict.note}")
        self._drain()
        self._try_tick()

    def _drain(self) -> None:
        """Log the supervisor's events (mode changes: rare, not throttled)."""
        sup = self.supervisor
        if sup is None or not sup.events:
            return
        for level, text in sup.events:
            self.out.say(level, text)
        sup.events.clear()
        self.force_status = True

    # -- the ROS graph ------------------------------------------------------------------

    def _check_graph(self, wall: float) -> None:
        """Count the watched topics' publishers; more than one is an ERROR (logged when
        the set changes)."""
        watch, sup = self.watch, self.supervisor
        watch.begin(wall)
        for topic in WATCHED:
            publishers = self.out.graph_publishers(topic)
            watch.seen(topic, publishers, wall)
            if topic == "body_plan" and sup is not None:
                keeping = f"keeping revision {sup.planner.revision if sup.planner else 0}"
                judged = sup.graph(publishers, wall)
                if judged is not None:
                    self._verdict(*judged, keeping)
            news = watch.judge(topic, publishers,
                               sup.crowd_rule if sup is not None else FIRST_PLAN_RULE)
            if news is not None:
                if news.level >= ERROR:
                    self.force_status = True
                self.out.say(news.level, news.text)

    # -- ticks ----------------------------------------------------------------------

    def _try_tick(self) -> None:
        """Run the controller for the newest state once its IMU sample is in (the plans
        that came first are taken first)."""
        self._poll_plans()
        if self.controller is None or self.state is None or self.imu is None:
            return
        stamp = self.state[0]
        if self.imu[0] != stamp or stamp <= self.last_tick_ns:
            return
        if self.supervisor.planner is None and self.config.require_reference:
            return  # no plan yet: the lockstep simulator waits with us
        self.last_tick_ns = stamp
        try:
            self._tick(stamp, self.state[1], self.imu[1])
        except Exception as exc:  # a controller core failure: the safe command, said
            self.internal("tick", exc)
            self._safe(stamp, f"controller error ({type(exc).__name__}: {exc}): safe command")

    def _start_height(self, m) -> float:
        """The torso height [m] the estimator gives for the first state (then it starts
        over: the tick estimates that state again)."""
        height = self.controller.estimator.update(m).height
        self.controller.estimator.reset()
        return height

    def _tick(self, stamp: int, joints: JointReading, imu: ImuReading) -> None:
        try:
            m = measurements(stamp, joints, imu)
        except SensorFault as fault:
            self.refuse(fault.topic, fault.kind, f"{fault}: safe command", ERROR, note=False)
            self._safe(stamp, f"bad sensor input ({fault.topic}: {fault}): safe command")
            return
        sup = self.supervisor
        wall = self.clock()
        if sup.active is None and sup.planner is None and not self.held:
            self.held = True
            height = self._start_height(m)
            sup.hold(height, stamp)
            self.out.say(OK, f"no body_plan: balancing in place at {height:.3f} m")
        reference = sup.reference(stamp, wall)
        self._drain()
        out = self.controller.update(m, reference)
        level, text = reference_status(sup, self.watch.problems)
        if out.qp is not None and not out.qp.ok:
            level = max(level, WARN)
            text = join(f"QP failed (status {out.qp.status}): last solution", text)
            self.force_status = True
        self.out.publish_command(stamp, out.torques)
        self._odometry(out.estimate, m.q, stamp)  # after the command: the simulator waits
        if self.payload_sent is None or abs(out.payload_mass - self.payload_sent) >= PAYLOAD_RESEND:
            self.payload_sent = out.payload_mass
            self.out.publish_payload(out.payload_mass)
        if not self.status_schedule.due(stamp) and not self.force_status:
            return
        self.force_status = False
        if self.status_note:
            level, text = max(level, WARN), join(text, self.status_note)
            self.status_note = ""
        robot, e = self.controller.robot, out.estimate
        support = robot.torso_mass * self.controller.config.gravity
        clearance = robot.wheel_clearance(e.height, e.roll, e.pitch, m.q)
        self.out.publish_status(TickStatus(stamp, level, text or "ok", out, reference, support,
                                           clearance))

    def _safe(self, stamp_ns: int | None = None, text: str | None = None) -> None:
        """Safe command (zero wheels, hip/knee damping) and an error status; without
        ``stamp_ns`` (stale inputs) stamped with the last state answered (it answers no
        new state: a lockstep simulator never takes it for one)."""
        if text is None:
            text = stale_text(self.config.stale_timeout)
            self.out.say(ERROR, text)
        last = self.state[1] if stamp_ns is None and self.state is not None else None
        stamp_ns = stamp_ns if stamp_ns is not None else max(self.last_tick_ns, 0)
        self.out.publish_command(stamp_ns, safe_torques(safe_velocities(last),
                                                        self.config.safe_damping))
        self.out.publish_status(TickStatus(stamp_ns, ERROR, text))

    # -- odometry, /tf and diagnostics ------------------------------------------------------

    def _odometry(self, estimate, positions, stamp: int) -> None:
        """Integrate the odometry; odom and /tf where due (a non-finite estimate: none this
        time, said)."""
        odometry = self.odometry
        odometry.update(estimate)
        try:
            sample = odometry.sample(stamp)
            if sample is not None:
                self.out.publish_odom(sample)
        except Exception as exc:
            self.internal("odom", exc)
        if self.frames is not None:
            try:
                transforms = self.frames.update(odometry.pose, positions, stamp)
                if transforms is not None:
                    self.out.publish_transforms(transforms, stamp)
            except Exception as exc:
                self.internal("tf", exc)

    def _start_frames(self, urdf: str) -> None:
        """The URDF's transform tree; /tf_static at once (stamped with the last state
        answered, 0 before any: tf2 takes static transforms at any time)."""
        c = self.config
        try:
            self.frames = TfFrames(TfTree(urdf, c.frame_prefix), c.odom_frame, c.tf_rate,
                                   JOINT_NAMES)
        except Exception as exc:  # a URDF the controller uses but tf cannot (a floating joint)
            self.out.say(ERROR, f"robot_description: no /tf ({exc})")
            return
        static = self.frames.static_transforms()
        self.out.publish_static_transforms(static, max(self.last_tick_ns, 0))
        self.out.say(OK, self.frames.describe(static))

    def _diagnostics_status(self, wall: float) -> tuple[int, str]:
        since, what = self.last_refusal
        recent = what if wall - since <= self.config.diagnostics_warn_hold else None
        stale = self.config.stale_timeout if self.inputs.stale else None
        return diagnostics_status(reference_status(self.supervisor, self.watch.problems),
                                  recent, stale, self.controller is not None)

    def _diagnostics(self, wall: float) -> None:
        level, text = self._diagnostics_status(wall)
        self.diagnostics.sent(wall, level)
        values = diagnostics_values(level, self.supervisor, self.last_tick_ns, wall,
                                    self.skipped_states, self.faults, self.watch.names)
        if self.controller is not None:
            values["payload_estimate [kg]"] = f"{self.controller.payload.mass:.2f}"
        self.out.publish_diagnostics(DiagnosticsReport(level, text or "ok", values,
                                                       max(self.last_tick_ns, 0)))
