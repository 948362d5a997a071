"""Simulator node: steps the PyBullet world and puts it on DDS.

Publishes ``/clock``, ``joint_states``, ``imu/data``, ``ground_truth/odom``,
``robot_description`` (transient local) and ``diagnostics``; takes torques on
``joint_commands`` (sensor_msgs/JointState, effort by joint name).

Lockstep (default): the node publishes the state of step k stamped with sim time t_k
and steps only when the command stamped t_k arrives. Sim time starts once the first
command arrives (the start state is republished every ``start_state_period`` until
then). The wait rests on the answer's arrival: while the commander is in the ROS graph
(or was heard since the last graph check) it lasts up to ``lockstep_timeout`` (a bound
for a hung commander, WARN on diagnostics after 1 s); after that time-out, and while no
commander is in the graph, the node steps at real time with the held, then the safe
command (see :mod:`wheelleg_sim.command_gate`), until the commander answers again.

Free-running (``lockstep: false``): sim time also starts with the first valid command;
then at each wall tick (control_rate x real_time_factor) the node takes the newest
valid command, steps one control period and publishes the new state. A command is held
for ``gate.hold_time`` (sim time after the stamp of the state it answers), then the safe
command applies. The node never steps faster to catch up: a tick missed by more than a
period counts as an overrun and the schedule is re-anchored.

Commands (both modes), taken by the main loop itself with each message's publisher GID
(:mod:`wheelleg_sim.command_inbox`): no message content raises. A command is refused,
counted per kind on ``diagnostics`` and logged (one line per kind and second) when its
stamp is not a valid time or answers no published state (negative, nanosec >= 1e9, in
the future, not a multiple of the period), when sizes or names are wrong, or an effort
is NaN/inf; a late answer to a state already stepped is counted as stale. A refused
answer to the current state still ends the lockstep wait, with the held or safe command.
One commander (:mod:`wheelleg_sim.commander`): the publisher of the first valid command
claims ``joint_commands``; other publishers' commands are refused (``foreign``); the
publishers are looked up in the graph every ``graph_check_period``, and more than one is
an ERROR naming their nodes and GIDs. Efforts beyond the URDF limits are clamped,
counted per joint and reported (WARN). Held commands are a WARN, the safe command an
ERROR, each with the sim time it began.

Deadline accounting (both modes): every period is FRESH (the command answers the newest
published state), LATE (an older valid command, held) or SAFE; totals and a sliding
window of ``deadline.window`` s (wall) are published on ``diagnostics`` (1 Hz wall),
WARN/ERROR by ``deadline.warn_ratio`` / ``deadline.error_ratio``, logged when not OK,
and summarised in one ``deadline summary:`` line at exit (and a ``command summary:``).

Per period the node publishes joint_states and imu/data first (the controller's
inputs), then ground_truth/odom, ``/clock`` (only when sim time crosses a multiple of
1 / ``clock_rate``, and for every start state) and, once a wall second, diagnostics.

Parameters: ``config/sim.yaml`` via ``--ros-args --params-file``.
"""

from __future__ import annotations

import array
import signal
import sys
import time
from dataclasses import dataclass

import numpy as np
import rclpy
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import String

from wheelleg_common.input_faults import InputFaults, stamp_problem
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.node_runner import run_node
from wheelleg_common.params import dataclass_from_params, node_parameters
from wheelleg_common.rotations import quat_to_matrix
from wheelleg_sim.command_gate import (
    ERROR,
    OK,
    WARN,
    ClampCounter,
    CommandError,
    CommandGate,
    CommandSource,
    Deadline,
    DeadlineConfig,
    DeadlineMonitor,
    DeadlineStats,
    Escalation,
    GateConfig,
    parse_command,
)
from wheelleg_sim.command_inbox import CommandInbox
from wheelleg_sim.commander import CommanderWatch, Publisher, gid_bytes
from wheelleg_sim.description_files import urdf_path
from wheelleg_sim.world import SimConfig, SimState, SimWorld

#: joint_commands: the main loop takes every waiting command at each turn.
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
COMMAND_TOPIC = "joint_commands"
#: Lockstep: a wait for an answer longer than this is a WARN on diagnostics [s wall].
STALL_REPORT = 1.0
#: A command from a publisher the last graph check did not see: look again within [s].
GRAPH_RECHECK = 0.05
#: A refused or clamped command keeps diagnostics at WARN for this long [s wall].
RECENT = 2.0


def _node_name(namespace: str, name: str) -> str:
    return f"{namespace.rstrip('/')}/{name}"


@dataclass(frozen=True)
class SimNodeConfig:
    """Parameters of the simulator node (``config/sim.yaml``).

    control_rate: command/state exchange rate [Hz]; physics_rate must be a multiple.
    lockstep: True = step only when the answer to the last state arrives.
    lockstep_timeout: lockstep, wall time to wait for that answer while the commander is
        in the graph before stepping without it [s] (with no commander: one period).
    start_state_period: wall time between republications of the start state until the
        first command comes [s].
    graph_check_period: wall time between looks at the publishers of joint_commands [s].
    attribute_commands: take each command with its publisher's GID (one commander).
    real_time_factor: sim seconds per wall second: free-running, and lockstep without a
        commander.
    publisher_depth: history of the state, /clock and diagnostics publishers [messages].
    clock_rate: /clock publish rate [Hz of sim time]; 0 or >= control_rate = every period.
    duration: sim time after which the node exits [s]; 0 = run until stopped.
    gui: open the PyBullet GUI (needs a display).
    odom_frame, base_frame, imu_frame: frame ids (REP-105 odom -> base_link).
    gate: command hold time and safe damping, see GateConfig.
    deadline: window and thresholds of the deadline accounting, see DeadlineConfig.
    world: the PyBullet world, see SimConfig.
    """

    control_rate: float
    lockstep: bool
    lockstep_timeout: float
    start_state_period: float
    graph_check_period: float
    attribute_commands: bool
    real_time_factor: float
    publisher_depth: int
    clock_rate: float
    duration: float
    gui: bool
    odom_frame: str
    base_frame: str
    imu_frame: str
    gate: GateConfig
    deadline: DeadlineConfig
    world: SimConfig

    def __post_init__(self) -> None:
        if not self.control_rate > 0:
            raise ValueError(f"control_rate must be > 0 Hz, got {self.control_rate}")
        ratio = self.world.physics_rate / self.control_rate
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(
                f"physics_rate {self.world.physics_rate} Hz must be a whole multiple of "
                f"control_rate {self.control_rate} Hz"
            )
        for name in ("lockstep_timeout", "start_state_period", "graph_check_period"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 s, got {getattr(self, name)}")
        if not self.publisher_depth >= 1:
            raise ValueError(f"publisher_depth must be >= 1, got {self.publisher_depth}")
        if not self.real_time_factor > 0:
            raise ValueError(f"real_time_factor must be > 0, got {self.real_time_factor}")
        if not self.clock_rate >= 0:
            raise ValueError(f"clock_rate must be >= 0 Hz, got {self.clock_rate}")
        if not self.duration >= 0:
            raise ValueError(f"duration must be >= 0 s, got {self.duration}")

    @property
    def steps_per_command(self) -> int:
        """Physics steps per control period."""
        return round(self.world.physics_rate / self.control_rate)


_LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR"}


def _f64(values: np.ndarray) -> array.array:
    """A float64[] field value without a per-element Python loop."""
    return array.array("d", np.ascontiguousarray(values, dtype=np.float64).tobytes())


class SimulatorNode(Node):
    """Thin ROS glue around :class:`wheelleg_sim.world.SimWorld`."""

    def __init__(self) -> None:
        super().__init__("simulator", automatically_declare_parameters_from_overrides=True)
        self.config = dataclass_from_params(
            SimNodeConfig, node_parameters(self), source="simulator parameters"
        )
        c = self.config
        urdf = urdf_path()
        self.world = SimWorld(c.world, str(urdf), gui=c.gui)
        self.gate = CommandGate(c.gate)
        self.monitor = DeadlineMonitor(c.deadline)
        self.period_ns = round(1e9 / c.control_rate)
        rate = c.clock_rate
        # 0 = /clock every period; else only when sim time crosses a multiple of this.
        self.clock_period_ns = round(1e9 / rate) if 0 < rate < c.control_rate else 0
        # Wall time of one control period at real_time_factor [s].
        self.wall_period = 1.0 / (c.control_rate * c.real_time_factor)

        # Creation order = publish order: the controller's inputs first. History of
        # publisher_depth: a reliable subscriber (the recorder) may stall that long.
        out = QoSProfile(depth=c.publisher_depth, reliability=ReliabilityPolicy.RELIABLE)
        self.pub_joints = self.create_publisher(JointState, "joint_states", out)
        self.pub_imu = self.create_publisher(Imu, "imu/data", out)
        self.pub_odom = self.create_publisher(Odometry, "ground_truth/odom", out)
        self.pub_clock = self.create_publisher(Clock, "/clock", out)
        self.pub_diag = self.create_publisher(DiagnosticArray, "diagnostics", out)
        self.pub_description = self.create_publisher(String, "robot_description", LATCHED)
        self.pub_description.publish(String(data=urdf.read_text()))
        # joint_commands: taken by the main loop itself, with each message's publisher.
        self.inbox = CommandInbox(self, JointState, COMMAND_TOPIC, RELIABLE,
                                  attribute=c.attribute_commands)
        self.commander = CommanderWatch(COMMAND_TOPIC, self.inbox.attributable)
        self.faults = InputFaults()
        self.clamps = ClampCounter(self.world.geometry.effort_limits)
        hold_periods = c.gate.hold_time * c.control_rate
        self.escalation = Escalation(
            c.gate.hold_time, c.gate.safe_damping,
            held_report=1 if c.lockstep else max(2, round(hold_periods / 2)))
        self._init_messages()

        self.step_index = 0  # control periods stepped so far
        self.started = False  # a first valid command arrived (sim time runs)
        self.answered = False  # lockstep: an answer (valid or not) to the current state
        self.answer: np.ndarray | None = None  # lockstep: its torques, None if invalid
        self.newest_stamp_ns = -1  # stamp of the newest valid command
        self.commands_received = 0  # valid commands accepted
        self.rejected = 0  # refused as malformed (stamp, size, names, non-finite, ...)
        self.stale = 0  # answers to a state already stepped
        self.stop_requested = False
        self.last_problem = ""
        self.heard_wall = -np.inf  # when the commander was last heard [s, monotonic]
        self.silent = False  # lockstep: the commander missed lockstep_timeout
        self.waiting_since = time.monotonic()  # lockstep: the current state went out
        self.answer_wait_max = 0.0  # lockstep: longest wait for an answer [s wall]
        self._stall_logged = False
        self._last_warn_wall = -np.inf
        self._last_diag_wall = -np.inf
        self._last_deadline_log_wall = -np.inf
        self._next_graph_check = -np.inf
        self._next_service = -np.inf
        self.spin_executor = None  # the node's executor, set by main (parameter services)
        if not self.inbox.attributable:
            self.get_logger().warning(
                f"{COMMAND_TOPIC}: publishers cannot be told apart "
                f"({self.inbox.unattributable_reason}): a second publisher is reported, "
                "its commands cannot be refused")
        self.get_logger().info(
            f"world ready: {urdf.name}, physics {c.world.physics_rate:g} Hz, "
            f"control {c.control_rate:g} Hz, "
            f"{'lockstep' if c.lockstep else 'free-running'}, /clock "
            + (f"{1e9 / self.clock_period_ns:g} Hz" if self.clock_period_ns
               else "every period")
        )

    def destroy_node(self) -> None:
        self.inbox.close()  # the raw subscription goes before its node
        super().destroy_node()

    # -- time -----------------------------------------------------------------------

    @property
    def now_ns(self) -> int:
        """Sim time of the current state [ns] (exact, no float drift)."""
        return self.step_index * self.period_ns

    @property
    def done(self) -> bool:
        """True once sim time has reached ``duration``."""
        return self.config.duration > 0 and self.now_ns >= round(self.config.duration * 1e9)

    def _running(self) -> bool:
        return rclpy.ok() and not self.done and not self.stop_requested

    # -- input: waiting, taking, the graph ------------------------------------------

    def wait_inputs(self, until: float) -> None:
        """Wait for joint_commands until the monotonic time ``until`` (at most 0.1 s, so
        that signals, the graph check, diagnostics and the parameter services get their
        turn) and handle what came; returns at once after a command was handled."""
        now = time.monotonic()
        if now >= self._next_graph_check:
            self._next_graph_check = now + self.config.graph_check_period
            self.check_graph()
        if now >= self._next_service and self.spin_executor is not None:
            self._next_service = now + 0.1
            self.spin_executor.spin_once(timeout_sec=0.0)
        timeout = min(until - now, 0.1, self._next_graph_check - now)
        if self.take_commands() == 0 and timeout > 0 and self.inbox.wait(timeout):
            self.take_commands()
        self._publish_diagnostics()

    def take_commands(self) -> int:
        """Handle every waiting joint_commands message; how many."""
        n = 0
        for msg, gid, error in self.inbox.take():
            n += 1
            try:
                if error is not None:
                    self._refuse("malformed", error)
                else:
                    self._on_command(msg, gid)
            except Exception as exc:  # the last line of defence: never raise on input
                self._refuse("internal", f"{type(exc).__name__}: {exc}")
        return n

    def check_graph(self) -> None:
        """Look at the publishers of joint_commands (every graph_check_period)."""
        try:
            infos = self.get_publishers_info_by_topic(COMMAND_TOPIC)
        except Exception as exc:  # the context is going down
            self.get_logger().warning(f"graph check failed: {exc}")
            return
        publishers = [Publisher(_node_name(i.node_namespace, i.node_name),
                                gid_bytes(i.endpoint_gid)) for i in infos]
        lines = self.commander.update(publishers)
        for level, line in lines:
            self._log(level, line)
        if lines:
            self._publish_diagnostics(force=True)

    def commander_alive(self, now: float) -> bool:
        """The commander is in the graph, or was heard since the last graph check
        (discovery may lag its first messages)."""
        return (self.commander.commander_present()
                or now - self.heard_wall < self.config.graph_check_period)

    # -- commands -------------------------------------------------------------------

    def _on_command(self, msg: JointState, gid: bytes | None) -> None:
        """One joint_commands message of the publisher ``gid`` (None: unknown)."""
        commander = self.commander
        if commander.is_foreign(gid):
            commander.foreign += 1
            if not commander.in_graph(gid):  # a new publisher: look at the graph soon
                self._next_graph_check = min(self._next_graph_check,
                                             time.monotonic() + GRAPH_RECHECK)
            self._refuse("foreign", f"from {commander.label_of(gid)}, not the commander "
                                    f"{commander.commander_label}")
            return
        self.heard_wall = time.monotonic()
        self.silent = False
        stamp = msg.header.stamp
        problem = stamp_problem(stamp.sec, stamp.nanosec)
        if problem is not None:
            self._refuse("stamp", problem)
            return
        stamp_ns = stamp.sec * 1_000_000_000 + stamp.nanosec
        now = self.now_ns
        lockstep = self.config.lockstep
        if stamp_ns > now or stamp_ns % self.period_ns:
            self._refuse("stamp", f"stamp {stamp_ns * 1e-9:.9g} s answers no published "
                                  f"state (now {now * 1e-9:.3f} s)")
            return
        if stamp_ns < (now if lockstep else self.newest_stamp_ns) or (lockstep and self.answered):
            self.stale += 1  # lockstep: the first answer to a state is the answer
            line = self.faults.refuse(
                COMMAND_TOPIC, "stale",
                f"stamp {stamp_ns * 1e-9:.3f} s answers a state already "
                f"{'answered' if stamp_ns == now else 'stepped'} (now {now * 1e-9:.3f} s): "
                "a late answer")
            if line:
                self.get_logger().info(line)
            return
        try:
            tau = parse_command(msg.name, msg.effort)
        except CommandError as exc:
            self._refuse(exc.kind, str(exc))
            if lockstep:
                self.answered, self.answer = True, None  # a bad answer is still an answer
            return
        line = self.clamps.check(tau, self.heard_wall)
        if line:
            self.get_logger().warning(line)
        self.gate.accept(tau, stamp_ns * 1e-9)
        self.newest_stamp_ns = stamp_ns
        self.commands_received += 1
        if not self.started:
            self.started = True
            if gid is not None:
                self.check_graph()  # name the commander (discovery may lag the message)
            claim = commander.claim(gid, stamp_ns * 1e-9)
            if claim:
                self.get_logger().info(claim)
        if lockstep:
            self.answered, self.answer = True, tau

    def _refuse(self, kind: str, reason: str) -> None:
        """A refused joint_commands message: counted, logged (throttled), reported."""
        if kind != "foreign":
            self.rejected += 1
        line = self.faults.refuse(COMMAND_TOPIC, kind, reason)
        self._problem(f"{COMMAND_TOPIC}: refused ({kind}): {reason}", line)

    def _fallback(self) -> tuple[np.ndarray, Deadline, int | None, CommandSource]:
        """The held (LATE) or safe command for the current period, with its age."""
        tau, source = self.gate.fallback(self.now_ns * 1e-9, self.world.state().dq)
        if source is CommandSource.HELD:
            age = (self.now_ns - self.newest_stamp_ns) // self.period_ns
            return tau, Deadline.LATE, age, source
        return tau, Deadline.SAFE, None, source

    def _newest(self) -> tuple[np.ndarray, Deadline, int | None, CommandSource]:
        """Free-running: the newest valid command, graded against the newest state."""
        if self.newest_stamp_ns == self.now_ns and self.gate.last is not None:
            return self.gate.last, Deadline.FRESH, 0, CommandSource.COMMAND
        return self._fallback()

    def _problem(self, text: str, line: str | None = None) -> None:
        """Remember ``text`` for diagnostics (WARN for 2 s); log ``line`` (already
        throttled) and publish diagnostics with it."""
        self.last_problem = text
        self._last_warn_wall = time.monotonic()
        if line:
            self.get_logger().warning(line)
            self._publish_diagnostics(force=True)

    def _log(self, level: int, line: str) -> None:
        """One log line at a diagnostic level (rclpy: one severity per call site)."""
        logger = self.get_logger()
        if level >= ERROR:
            logger.error(line)
        elif level == WARN:
            logger.warning(line)
        else:
            logger.info(line)

    # -- stepping -------------------------------------------------------------------

    def advance(self, tau: np.ndarray, grade: Deadline, age: int | None,
                source: CommandSource) -> None:
        """Apply ``tau`` for one control period, step, publish the new state."""
        wall = time.monotonic()
        self.monitor.record(grade, age, wall)
        said = self.escalation.record(source, self.now_ns * 1e-9, self.gate.last_time, wall)
        if said is not None:
            self._log(*said)
            self._publish_diagnostics(force=True)
        self.world.apply_torques(tau)
        self.world.step(self.config.steps_per_command)
        self.step_index += 1
        self.publish_state()

    def _clock_due(self) -> bool:
        """/clock for this state: every start state; else when sim time crosses a
        multiple of 1 / clock_rate (or every period when clock_rate is 0)."""
        cp = self.clock_period_ns
        if cp == 0 or self.step_index == 0:
            return True
        now = self.now_ns
        return now // cp != (now - self.period_ns) // cp

    def publish_state(self) -> None:
        """Publish the sensor messages, ground truth, /clock (when due) and diagnostics
        (once a wall second) of the current state."""
        now = self.now_ns
        stamp = TimeMsg(sec=now // 1_000_000_000, nanosec=now % 1_000_000_000)
        state = self.world.state()
        self.pub_joints.publish(self._joint_state(state, stamp))
        self.pub_imu.publish(self._imu(state, stamp))
        self.pub_odom.publish(self._odometry(state, stamp))
        if self._clock_due():
            self._clock_msg.clock = stamp
            self.pub_clock.publish(self._clock_msg)
        self._publish_diagnostics()

    # Messages are built once and refilled (publish serialises at once).

    def _init_messages(self) -> None:
        c = self.config
        self._js_msg = JointState()
        self._js_msg.name = list(JOINT_NAMES)
        self._imu_msg = Imu()
        self._imu_msg.header.frame_id = c.imu_frame
        gyro, accel, tilt = self.world.imu_noise_std(1.0 / c.control_rate)
        for cov, std in (
            (self._imu_msg.orientation_covariance, tilt),  # roll, pitch (yaw drifts)
            (self._imu_msg.angular_velocity_covariance, gyro),
            (self._imu_msg.linear_acceleration_covariance, accel),
        ):
            cov[0] = cov[4] = cov[8] = std * std
        self._odom_msg = Odometry()
        self._odom_msg.header.frame_id = c.odom_frame
        self._odom_msg.child_frame_id = c.base_frame
        self._clock_msg = Clock()

    def _joint_state(self, s: SimState, stamp) -> JointState:
        msg = self._js_msg
        msg.header.stamp = stamp
        msg.position = _f64(s.q)
        msg.velocity = _f64(s.dq)
        msg.effort = _f64(s.tau)
        return msg

    def _imu(self, s: SimState, stamp) -> Imu:
        msg = self._imu_msg
        msg.header.stamp = stamp
        o, g, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
        o.x, o.y, o.z, o.w = s.imu_orientation.tolist()
        g.x, g.y, g.z = s.imu_angular_velocity.tolist()
        a.x, a.y, a.z = s.imu_linear_acceleration.tolist()
        return msg

    def _odometry(self, s: SimState, stamp) -> Odometry:
        msg = self._odom_msg
        msg.header.stamp = stamp
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        p.x, p.y, p.z = s.base_position.tolist()
        q.x, q.y, q.z, q.w = s.base_orientation.tolist()
        # nav_msgs/Odometry: the twist is in the child frame (base_link).
        r_t = quat_to_matrix(s.base_orientation).T
        v, w = msg.twist.twist.linear, msg.twist.twist.angular
        v.x, v.y, v.z = (r_t @ s.base_linear_velocity).tolist()
        w.x, w.y, w.z = (r_t @ s.base_angular_velocity).tolist()
        return msg

    # -- deadline accounting and diagnostics ---------------------------------------

    def achieved_rtf(self, window: bool = False) -> float:
        """Sim seconds per wall second between the first and last period stepped (of
        the window with ``window``); NaN with fewer than two periods."""
        m = self.monitor
        if window:
            n, span = m.window(time.monotonic()).periods, m.window_span()
        else:
            n = m.periods
            span = (m.last_wall - m.first_wall) if m.first_wall is not None else 0.0
        if n < 2 or span <= 0:
            return float("nan")
        return (n - 1) * self.period_ns * 1e-9 / span

    def _deadline_text(self, w: DeadlineStats) -> str:
        median = "-" if w.age_median != w.age_median else f"{w.age_median:g}"
        return (f"deadline: {w.late} late, {w.safe} safe of the {w.periods} periods of the "
                f"last {self.config.deadline.window:g} s ({100 * w.non_fresh_ratio:.1f} % "
                f"not fresh), command age median {median} / max {w.age_max} periods")

    def waiting_for(self) -> float:
        """Lockstep, sim time running: wall time the current state has waited for its
        answer [s]; 0 otherwise."""
        if not (self.config.lockstep and self.started) or self.answered:
            return 0.0
        return time.monotonic() - self.waiting_since

    def problems(self, wall: float) -> list[tuple[int, str]]:
        """Everything not OK now, as (level, text), most severe first."""
        out: list[tuple[int, str]] = []
        if not self.started:
            out.append((WARN, "waiting for the first joint command"))
        else:
            window = self.monitor.window(wall)
            deadline_level = self.monitor.level(window)
            if deadline_level != OK:
                out.append((deadline_level, self._deadline_text(window)))
        for status in (self.escalation.status() if self.started else None,
                       self.commander.status(self.started)):
            if status is not None:
                out.append(status)
        waited = self.waiting_for()
        if waited >= STALL_REPORT:
            out.append((WARN, f"lockstep: waiting {waited:.1f} s for the answer to t = "
                              f"{self.now_ns * 1e-9:.3f} s (the commander "
                              f"{self.commander.commander_label} is in the graph)"))
        if wall - self._last_warn_wall < RECENT:
            out.append((WARN, self.last_problem))
        if wall - self.clamps.last_wall < RECENT:
            out.append((WARN, self.clamps.text()))
        out.sort(key=lambda p: -p[0])
        return out

    def _publish_diagnostics(self, force: bool = False, final: bool = False) -> None:
        wall = time.monotonic()
        if not force and wall - self._last_diag_wall < 1.0:
            return
        self._last_diag_wall = wall
        window = self.monitor.window(wall)
        status = DiagnosticStatus()
        status.name = (f"{self.get_name()}: "
                       + ("lockstep" if self.config.lockstep else "free-running"))
        status.hardware_id = "wheelleg_sim"
        problems = self.problems(wall)
        level = problems[0][0] if problems else OK
        message = "; ".join(text for _, text in problems) if problems else "running"
        if final:
            message = "finished: " + message
        status.level = bytes([level])
        status.message = message
        deadline_level = self.monitor.level(window) if self.started else OK
        if (deadline_level != OK and not final
                and wall - self._last_deadline_log_wall >= 1.0):
            self._last_deadline_log_wall = wall
            self._log(deadline_level, self._deadline_text(window))
        total = self.monitor.totals()

        def ratio(x: float) -> str:
            return "nan" if x != x else f"{x:.4f}"

        def age(x: float) -> str:
            return "nan" if x != x else f"{x:g}"

        def since(t: float | None) -> str:
            return "-" if t is None else f"{t:.3f}"

        esc = self.escalation
        values = {
            "sim_time": f"{self.now_ns * 1e-9:.3f}",
            "mode": "lockstep" if self.config.lockstep else "free-running",
            "level": _LEVEL_NAMES[level],
            # Totals since sim time started.
            "periods": total.periods,
            "fresh": total.fresh,
            "late": total.late,
            "safe": total.safe,
            "fresh_ratio": ratio(total.fresh_ratio),
            "command_age_median": age(total.age_median),  # [control periods]
            "command_age_max": total.age_max,  # [control periods]
            "overruns": self.monitor.overruns,
            "real_time_factor": ratio(self.achieved_rtf()),  # achieved, sim s / wall s
            # The sliding window (deadline.window s of wall time).
            "window": f"{self.config.deadline.window:g}",  # [s wall]
            "window_periods": window.periods,
            "window_fresh": window.fresh,
            "window_late": window.late,
            "window_safe": window.safe,
            "window_fresh_ratio": ratio(window.fresh_ratio),
            "window_command_age_median": age(window.age_median),
            "window_command_age_max": window.age_max,
            "window_real_time_factor": ratio(self.achieved_rtf(window=True)),
            "warn_ratio": f"{self.config.deadline.warn_ratio:g}",
            "error_ratio": f"{self.config.deadline.error_ratio:g}",
            "clock_rate": f"{1e9 / self.clock_period_ns:g}" if self.clock_period_ns
            else f"{self.config.control_rate:g}",  # [Hz sim]
            # What the robot runs on now: command, held (the last valid one, WARN) or
            # safe (ERROR); since when [s sim] ("-" when not).
            "command_source": esc.source.value,
            "held_since": since(esc.held_since),
            "safe_since": since(esc.safe_since),
            "safe_stretches": esc.safe_stretches,
            # Lockstep: the longest wait for an answer and the time-out [s wall].
            "answer_wait_max": f"{self.answer_wait_max:.3f}",
            "lockstep_timeout": f"{self.config.lockstep_timeout:g}",
            # One commander: the publishers of joint_commands and the claimed one.
            **self.commander.values(),
            # Refused commands: per "<topic> <kind>" (stamp, size, names, non-finite,
            # malformed, foreign, stale, internal) and in total (stale and foreign apart).
            **{f"refused {k}": v for k, v in self.faults.totals().items()},
            "commands_stale": self.stale,
            # Commands beyond the URDF effort limits (clamped), in all and per joint.
            "clamped_commands": self.clamps.commands,
            **{f"clamped {k}": v for k, v in self.clamps.counts().items()},
            # Earlier names, kept for existing readers.
            "commands_applied": self.commands_received,  # valid commands received
            "commands_held": total.late,
            "safe_commands": total.safe,
            "commands_rejected": self.rejected,  # refused, not counting stale / foreign
            "last_problem": self.last_problem,
        }
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = Time(nanoseconds=self.now_ns).to_msg()
        self.pub_diag.publish(msg)

    def input_summary(self) -> str:
        """The one-line summary of the commands taken (logged at exit)."""
        refused = ", ".join(f"{k.split(' ', 1)[1]} {v}" for k, v in self.faults.totals().items())
        clamped = ", ".join(f"{k} {v}" for k, v in self.clamps.counts().items())
        wait = (f"; longest lockstep wait for an answer {self.answer_wait_max:.3f} s "
                f"(time-out {self.config.lockstep_timeout:g} s)" if self.config.lockstep else "")
        return (f"command summary: {self.commands_received} applied, refused "
                f"{refused or 'none'}; clamped {self.clamps.commands}"
                + (f" ({clamped})" if clamped else "")
                + f"; most publishers at once {self.commander.max_publishers}, commander "
                f"{self.commander.commander_label}" + wait)

    def finish(self) -> None:
        """At exit: the summary line and one last diagnostics message with the totals."""
        if self.done:
            self.get_logger().info(f"reached duration {self.config.duration:g} s: exiting")
        self.get_logger().info(self.monitor.summary(self.achieved_rtf()))
        self.get_logger().info(self.input_summary())
        try:
            self._publish_diagnostics(force=True, final=True)
            # Give the recorder and other readers the totals before the node goes.
            self.pub_diag.wait_for_all_acked(Duration(seconds=1.0))
        except Exception as exc:  # context already shut down (e.g. a second signal)
            self.get_logger().warning(f"last diagnostics not published: {exc}")

    def install_signal_handlers(self) -> None:
        """SIGINT/SIGTERM end the main loop (so that the totals still go out); a second
        signal interrupts at once."""

        def handler(signum, _frame) -> None:
            if self.stop_requested:
                raise KeyboardInterrupt
            self.stop_requested = True

        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, handler)

    # -- main loops -----------------------------------------------------------------

    def _step(self, tau: np.ndarray, grade: Deadline, age: int | None,
              source: CommandSource) -> None:
        """Lockstep: step with ``tau``, then wait for the answer to the new state."""
        self._step_wall = time.monotonic()
        self.advance(tau, grade, age, source)
        self.waiting_since = time.monotonic()
        self._stall_logged = False

    _step_wall = -np.inf  # when the last lockstep step began [s, monotonic]

    def run_lockstep(self) -> None:
        """Publish state k, wait for its answer, step; until done.

        The wait rests on the answer's arrival, not on a wall-time guess: while the
        commander is in the graph it lasts up to ``lockstep_timeout`` (a generous bound
        for a hung commander; WARN on diagnostics after STALL_REPORT s). A commander
        that missed it is silent: from then on, and while no commander is in the
        graph, the node steps at real time (real_time_factor) with the held, then the
        safe command, and waits again for each answer once the commander is heard."""
        c = self.config
        self.publish_state()
        self.waiting_since = time.monotonic()
        while self._running():
            if self.answered:
                self.answered = False
                if self.step_index > 0:  # the start state's wait includes the start-up
                    self.answer_wait_max = max(self.answer_wait_max,
                                               time.monotonic() - self.waiting_since)
                if self.answer is not None:
                    tau, self.answer = self.answer, None
                    self._step(tau, Deadline.FRESH, 0, CommandSource.COMMAND)
                else:
                    self._step(*self._fallback())  # a refused answer
                continue
            now = time.monotonic()
            if not self.started:  # sim time waits for the first command
                if now - self.waiting_since >= c.start_state_period:
                    self.publish_state()
                    self.waiting_since = now
                self.wait_inputs(self.waiting_since + c.start_state_period)
                continue
            if self.commander_alive(now) and not self.silent:
                deadline = self.waiting_since + c.lockstep_timeout
                if now >= deadline:
                    self.silent = True
                    text = (f"no joint command for {c.lockstep_timeout:g} s at t = "
                            f"{self.now_ns * 1e-9:.3f} s from the commander "
                            f"{self.commander.commander_label} (in the graph): stepping "
                            "with the held or safe command at real time until it answers")
                    self._problem(text, text)
                    self._step(*self._fallback())
                    continue
                if now - self.waiting_since >= STALL_REPORT and not self._stall_logged:
                    self._stall_logged = True
                    self.get_logger().warning(
                        f"lockstep: waiting {now - self.waiting_since:.1f} s for the answer "
                        f"to t = {self.now_ns * 1e-9:.3f} s (the commander "
                        f"{self.commander.commander_label} is in the graph; time-out "
                        f"{c.lockstep_timeout:g} s)")
                    self._publish_diagnostics(force=True)
            else:  # no commander: the world goes on at real time
                deadline = max(self._step_wall + self.wall_period, self.waiting_since)
                if now >= deadline:
                    self._step(*self._fallback())
                    continue
            self.wait_inputs(deadline)

    def run_free(self) -> None:
        """Step at control_rate x real_time_factor on the wall clock with the newest
        command; until done. Sim time starts with the first valid command."""
        period = self.wall_period
        republish = self.config.start_state_period
        self.publish_state()
        published = time.monotonic()
        while self._running() and not self.started:
            if time.monotonic() - published >= republish:
                self.publish_state()  # the start state again, until a controller answers
                published = time.monotonic()
            self.wait_inputs(published + republish)
        next_tick = time.monotonic()  # the first command answers the start state: step
        while self._running():
            now = time.monotonic()
            if now < next_tick:
                self.wait_inputs(next_tick)
                continue
            if now - next_tick > period:  # the simulator itself is late: no catching up
                self.monitor.overrun()
                next_tick = now
            self.advance(*self._newest())
            next_tick += period


def main(args: list[str] | None = None) -> int:
    """Entry point: ``sim_node --ros-args --params-file config/sim.yaml``."""

    def run(node: SimulatorNode, executor: EventsExecutor) -> None:
        node.install_signal_handlers()
        node.spin_executor = executor  # parameter services, spun from the main loop
        try:
            if node.config.lockstep:
                node.run_lockstep()
            else:
                node.run_free()
        finally:
            node.finish()

    return run_node(SimulatorNode, "simulator", __doc__, args, run=run)


if __name__ == "__main__":
    sys.exit(main())
