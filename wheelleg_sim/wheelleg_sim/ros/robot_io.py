"""The DDS side of one simulated robot: its sensor topics, its ``joint_commands`` and
everything the simulator keeps per robot (the commander, refused and clamped commands,
held and safe commands, the deadline accounting, ``diagnostics``).

A simulator node hosts one :class:`RobotIO` per robot of its world. Topic names are
``<namespace>/joint_states`` etc., relative to the node's namespace: with the namespace
"" (one robot) exactly the names of a single-robot graph, so that ``--namespace`` (or
``-r __ns:=``) still moves a whole robot; with ``robot1`` ... ``robotN`` one node in the
root namespace serves ``/robot1/joint_states`` ... ``/robotN/joint_states``.
"""

from __future__ import annotations

import array
import time
from typing import TYPE_CHECKING

import numpy as np
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import String

from wheelleg_common.input_faults import InputFaults, stamp_problem
from wheelleg_common.joints import JOINT_NAMES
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
    DeadlineMonitor,
    DeadlineStats,
    Escalation,
    parse_command,
)
from wheelleg_ros.gid_inbox import CommandInbox
from wheelleg_common.publisher_id import gid_bytes
from wheelleg_sim.commander import CommanderWatch, Publisher
from wheelleg_sim.world import SimRobot, SimState

if TYPE_CHECKING:
    from wheelleg_sim.ros.sim_node import SimulatorNode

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

_LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR"}


def _node_name(namespace: str, name: str) -> str:
    return f"{namespace.rstrip('/')}/{name}"


def _f64(values: np.ndarray) -> array.array:
    """A float64[] field value without a per-element Python loop."""
    return array.array("d", np.ascontiguousarray(values, dtype=np.float64).tobytes())


class RobotIO:
    """Topics, commands and accounting of one robot of a simulator node.

    ``namespace``: "" for the node's own (one robot), else e.g. "robot2" (no slashes).
    ``frame_prefix``: put before the frame ids (REP-105 ``odom``, ``base_link``,
    ``imu_link``), e.g. "robot2/" (robot_state_publisher's convention), "" for one robot.
    """

    def __init__(self, node: SimulatorNode, robot: SimRobot, namespace: str,
                 frame_prefix: str, urdf_text: str) -> None:
        self.node = node
        self.robot = robot
        self.namespace = namespace
        c = node.config
        self.config = c
        prefix = f"{namespace}/" if namespace else ""
        #: How log lines and diagnostics name this robot ("" for the only one).
        self.label = f"/{namespace}" if namespace else ""
        self.period_ns = node.period_ns
        self.gate = CommandGate(c.gate_config)
        self.monitor = DeadlineMonitor(c.deadline)
        # Creation order = publish order: the controller's inputs first. History of
        # publisher_depth: a reliable subscriber (the recorder) may stall that long.
        out = QoSProfile(depth=c.publisher_depth, reliability=ReliabilityPolicy.RELIABLE)
        self.pub_joints = node.create_publisher(JointState, prefix + "joint_states", out)
        self.pub_imu = node.create_publisher(Imu, prefix + "imu/data", out)
        self.pub_odom = node.create_publisher(Odometry, prefix + "ground_truth/odom", out)
        self.pub_diag = node.create_publisher(DiagnosticArray, prefix + "diagnostics", out)
        self.pub_description = node.create_publisher(String, prefix + "robot_description",
                                                     LATCHED)
        self.pub_description.publish(String(data=urdf_text))
        # joint_commands: taken by the main loop itself, with each message's publisher.
        self.command_topic = prefix + COMMAND_TOPIC
        self.inbox = CommandInbox(node, JointState, self.command_topic, RELIABLE,
                                  attribute=c.attribute_commands)
        self.commander = CommanderWatch(self.command_topic, self.inbox.attributable)
        self.faults = InputFaults()
        self.clamps = ClampCounter(robot.model.effort_limits)
        hold_periods = c.gate_config.hold_time * c.control_rate
        self.escalation = Escalation(
            c.gate_config.hold_time, c.gate_config.safe_damping,
            held_report=1 if c.lockstep else max(2, round(hold_periods / 2)))
        self._init_messages(frame_prefix)

        self.started = False  # a first valid command arrived
        self.answered = False  # lockstep: an answer (valid or not) to the current state
        self.answer: np.ndarray | None = None  # lockstep: its torques, None if invalid
        self.newest_stamp_ns = -1  # stamp of the newest valid command
        self.commands_received = 0  # valid commands accepted
        self.rejected = 0  # refused as malformed (stamp, size, names, non-finite, ...)
        self.stale = 0  # answers to a state already stepped
        self.last_problem = ""
        self.heard_wall = -np.inf  # when the commander was last heard [s, monotonic]
        self.silent = False  # lockstep: the commander missed lockstep_timeout
        self.answer_wait_max = 0.0  # lockstep: longest wait for an answer [s wall]
        self.stall_logged = False
        self._last_warn_wall = -np.inf
        self._last_diag_wall = -np.inf
        self._last_deadline_log_wall = -np.inf
        self.next_graph_check = -np.inf
        if not self.inbox.attributable:
            self.warning(
                f"{self.command_topic}: publishers cannot be told apart "
                f"({self.inbox.unattributable_reason}): a second publisher is reported, "
                "its commands cannot be refused")

    def close(self) -> None:
        """Destroy the raw subscription (before the node)."""
        self.inbox.close()

    # -- logging --------------------------------------------------------------------

    def _say(self, line: str) -> str:
        return f"{self.label}: {line}" if self.label else line

    def info(self, line: str) -> None:
        self.node.get_logger().info(self._say(line))

    def warning(self, line: str) -> None:
        self.node.get_logger().warning(self._say(line))

    def log(self, level: int, line: str) -> None:
        """One log line at a diagnostic level (rclpy: one severity per call site)."""
        logger, line = self.node.get_logger(), self._say(line)
        if level >= ERROR:
            logger.error(line)
        elif level == WARN:
            logger.warning(line)
        else:
            logger.info(line)

    # -- input ----------------------------------------------------------------------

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
        self.next_graph_check = time.monotonic() + self.config.graph_check_period
        try:
            infos = self.node.get_publishers_info_by_topic(self.command_topic)
        except Exception as exc:  # the context is going down
            self.warning(f"graph check failed: {exc}")
            return
        publishers = [Publisher(_node_name(i.node_namespace, i.node_name),
                                gid_bytes(i.endpoint_gid)) for i in infos]
        lines = self.commander.update(publishers)
        for level, line in lines:
            self.log(level, line)
        if lines:
            self.publish_diagnostics(force=True)

    def commander_alive(self, now: float) -> bool:
        """The commander is in the graph, or was heard since the last graph check
        (discovery may lag its first messages)."""
        return (self.commander.commander_present()
                or now - self.heard_wall < self.config.graph_check_period)

    def _on_command(self, msg: JointState, gid: bytes | None) -> None:
        """One joint_commands message of the publisher ``gid`` (None: unknown)."""
        commander = self.commander
        if commander.is_foreign(gid):
            commander.foreign += 1
            if not commander.in_graph(gid):  # a new publisher: look at the graph soon
                self.next_graph_check = min(self.next_graph_check,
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
        now = self.node.now_ns
        lockstep = self.config.lockstep
        if stamp_ns > now or stamp_ns % self.period_ns:
            self._refuse("stamp", f"stamp {stamp_ns * 1e-9:.9g} s answers no published "
                                  f"state (now {now * 1e-9:.3f} s)")
            return
        if stamp_ns < (now if lockstep else self.newest_stamp_ns) or (lockstep and self.answered):
            self.stale += 1  # lockstep: the first answer to a state is the answer
            line = self.faults.refuse(
                self.command_topic, "stale",
                f"stamp {stamp_ns * 1e-9:.3f} s answers a state already "
                f"{'answered' if stamp_ns == now else 'stepped'} (now {now * 1e-9:.3f} s): "
                "a late answer")
            if line:
                self.info(line)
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
            self.warning(line)
        self.gate.accept(tau, stamp_ns * 1e-9)
        self.newest_stamp_ns = stamp_ns
        self.commands_received += 1
        if not self.started:
            self.started = True
            if gid is not None:
                self.check_graph()  # name the commander (discovery may lag the message)
            claim = commander.claim(gid, stamp_ns * 1e-9)
            if claim:
                self.info(claim)
        if lockstep:
            self.answered, self.answer = True, tau

    def _refuse(self, kind: str, reason: str) -> None:
        """A refused joint_commands message: counted, logged (throttled), reported."""
        if kind != "foreign":
            self.rejected += 1
        line = self.faults.refuse(self.command_topic, kind, reason)
        self.problem(f"{self.command_topic}: refused ({kind}): {reason}", line)

    def problem(self, text: str, line: str | None = None) -> None:
        """Remember ``text`` for diagnostics (WARN for 2 s); log ``line`` (already
        throttled) and publish diagnostics with it."""
        self.last_problem = text
        self._last_warn_wall = time.monotonic()
        if line:
            self.warning(line)
            self.publish_diagnostics(force=True)

    # -- the command of a period ----------------------------------------------------

    def fallback(self) -> tuple[np.ndarray, Deadline, int | None, CommandSource]:
        """The held (LATE) or safe command for the current period, with its age."""
        now_ns = self.node.now_ns
        tau, source = self.gate.fallback(now_ns * 1e-9, self.robot.state().dq)
        if source is CommandSource.HELD:
            age = (now_ns - self.newest_stamp_ns) // self.period_ns
            return tau, Deadline.LATE, age, source
        return tau, Deadline.SAFE, None, source

    def newest(self) -> tuple[np.ndarray, Deadline, int | None, CommandSource]:
        """Free-running: the newest valid command, graded against the newest state."""
        if self.newest_stamp_ns == self.node.now_ns and self.gate.last is not None:
            return self.gate.last, Deadline.FRESH, 0, CommandSource.COMMAND
        return self.fallback()

    def lockstep_command(self) -> tuple[np.ndarray, Deadline, int | None, CommandSource]:
        """Lockstep: the answer to the current state, else the held or safe command."""
        if self.answered and self.answer is not None:
            return self.answer, Deadline.FRESH, 0, CommandSource.COMMAND
        return self.fallback()

    def apply(self, tau: np.ndarray, grade: Deadline, age: int | None,
              source: CommandSource, wall: float) -> None:
        """Account for and apply ``tau`` for the coming control period."""
        self.monitor.record(grade, age, wall)
        said = self.escalation.record(source, self.node.now_ns * 1e-9, self.gate.last_time,
                                      wall)
        if said is not None:
            self.log(*said)
            self.publish_diagnostics(force=True)
        self.robot.apply_torques(tau)
        self.answered, self.answer = False, None
        self.stall_logged = False

    # -- output ---------------------------------------------------------------------

    def publish_state(self, stamp: TimeMsg) -> None:
        """Publish the sensor messages and ground truth of the current state."""
        state = self.robot.state()
        self.pub_joints.publish(self._joint_state(state, stamp))
        self.pub_imu.publish(self._imu(state, stamp))
        self.pub_odom.publish(self._odometry(state, stamp))

    # Messages are built once and refilled (publish serialises at once).

    def _init_messages(self, frame_prefix: str) -> None:
        c = self.config
        self._js_msg = JointState()
        self._js_msg.name = list(JOINT_NAMES)
        self._imu_msg = Imu()
        self._imu_msg.header.frame_id = frame_prefix + c.imu_frame
        gyro, accel, tilt = self.robot.world.imu_noise_std(1.0 / c.control_rate)
        for cov, std in (
            (self._imu_msg.orientation_covariance, tilt),  # roll, pitch (yaw drifts)
            (self._imu_msg.angular_velocity_covariance, gyro),
            (self._imu_msg.linear_acceleration_covariance, accel),
        ):
            cov[0] = cov[4] = cov[8] = std * std
        self._odom_msg = Odometry()
        self._odom_msg.header.frame_id = frame_prefix + c.odom_frame
        self._odom_msg.child_frame_id = frame_prefix + c.base_frame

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
        node = self.node
        if not (self.config.lockstep and node.started) or self.answered:
            return 0.0
        return time.monotonic() - node.waiting_since

    def problems(self, wall: float) -> list[tuple[int, str]]:
        """Everything not OK now, as (level, text), most severe first."""
        out: list[tuple[int, str]] = []
        if not self.started:
            out.append((WARN, "waiting for the first joint command"))
        elif not self.node.started:
            out.append((WARN, "sim time waits for the first joint command of "
                              + ", ".join(self.node.waiting_robots())))
        else:
            window = self.monitor.window(wall)
            deadline_level = self.monitor.level(window)
            if deadline_level != OK:
                out.append((deadline_level, self._deadline_text(window)))
        for status in (self.escalation.status() if self.node.started else None,
                       self.commander.status(self.started)):
            if status is not None:
                out.append(status)
        waited = self.waiting_for()
        if waited >= STALL_REPORT:
            out.append((WARN, f"lockstep: waiting {waited:.1f} s for the answer to t = "
                              f"{self.node.now_ns * 1e-9:.3f} s (the commander "
                              f"{self.commander.commander_label} is in the graph)"))
        if self.node.other_clocks:
            out.append((ERROR, f"/clock is also published by {', '.join(self.node.other_clocks)}"
                               ": another simulator on this domain"))
        if wall - self._last_warn_wall < RECENT:
            out.append((WARN, self.last_problem))
        if wall - self.clamps.last_wall < RECENT:
            out.append((WARN, self.clamps.text()))
        out.sort(key=lambda p: -p[0])
        return out

    def publish_diagnostics(self, force: bool = False, final: bool = False) -> None:
        """This robot's status on its ``diagnostics`` (once a wall second, or now)."""
        wall = time.monotonic()
        if not force and wall - self._last_diag_wall < 1.0:
            return
        self._last_diag_wall = wall
        node, c = self.node, self.config
        window = self.monitor.window(wall)
        status = DiagnosticStatus()
        mode = "lockstep" if c.lockstep else "free-running"
        status.name = f"{node.get_name()}{' ' + self.label if self.label else ''}: {mode}"
        status.hardware_id = "wheelleg_sim"
        problems = self.problems(wall)
        level = problems[0][0] if problems else OK
        message = "; ".join(text for _, text in problems) if problems else "running"
        if final:
            message = "finished: " + message
        status.level = bytes([level])
        status.message = message
        deadline_level = self.monitor.level(window) if node.started else OK
        if (deadline_level != OK and not final
                and wall - self._last_deadline_log_wall >= 1.0):
            self._last_deadline_log_wall = wall
            self.log(deadline_level, self._deadline_text(window))
        total = self.monitor.totals()

        def ratio(x: float) -> str:
            return "nan" if x != x else f"{x:.4f}"

        def age(x: float) -> str:
            return "nan" if x != x else f"{x:g}"

        def since(t: float | None) -> str:
            return "-" if t is None else f"{t:.3f}"

        esc = self.escalation
        values = {
            "sim_time": f"{node.now_ns * 1e-9:.3f}",
            "mode": mode,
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
            "window": f"{c.deadline.window:g}",  # [s wall]
            "window_periods": window.periods,
            "window_fresh": window.fresh,
            "window_late": window.late,
            "window_safe": window.safe,
            "window_fresh_ratio": ratio(window.fresh_ratio),
            "window_command_age_median": age(window.age_median),
            "window_command_age_max": window.age_max,
            "window_real_time_factor": ratio(self.achieved_rtf(window=True)),
            "warn_ratio": f"{c.deadline.warn_ratio:g}",
            "error_ratio": f"{c.deadline.error_ratio:g}",
            "clock_rate": f"{1e9 / node.clock_period_ns:g}" if node.clock_period_ns
            else f"{c.control_rate:g}",  # [Hz sim]
            # Robots this simulator steps together (one world, one /clock).
            "robots": len(node.robots),
            # What the robot runs on now: command, held (the last valid one, WARN) or
            # safe (ERROR); since when [s sim] ("-" when not).
            "command_source": esc.source.value,
            "held_since": since(esc.held_since),
            "safe_since": since(esc.safe_since),
            "safe_stretches": esc.safe_stretches,
            # Lockstep: the longest wait for an answer and the time-out [s wall].
            "answer_wait_max": f"{self.answer_wait_max:.3f}",
            "lockstep_timeout": f"{c.lockstep_timeout:g}",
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
        msg.header.stamp = Time(nanoseconds=node.now_ns).to_msg()
        self.pub_diag.publish(msg)

    def input_summary(self) -> str:
        """The one-line summary of the commands taken (logged at exit)."""
        refused = ", ".join(f"{k.split(' ', 1)[1]} {v}" for k, v in self.faults.totals().items())
        clamped = ", ".join(f"{k} {v}" for k, v in self.clamps.counts().items())
        wait = (f"; longest lockstep wait for an answer {self.answer_wait_max:.3f} s "
                f"(time-out {self.config.lockstep_timeout:g} s)" if self.config.lockstep
                else "")
        return (f"command summary: {self.commands_received} applied, refused "
                f"{refused or 'none'}; clamped {self.clamps.commands}"
                + (f" ({clamped})" if clamped else "")
                + f"; most publishers at once {self.commander.max_publishers}, commander "
                f"{self.commander.commander_label}" + wait)

    def finish(self) -> None:
        """At exit: the summary lines and one last diagnostics message with the totals."""
        self.info(self.monitor.summary(self.achieved_rtf()))
        self.info(self.input_summary())
        try:
            self.publish_diagnostics(force=True, final=True)
            # Give the recorder and other readers the totals before the node goes.
            self.pub_diag.wait_for_all_acked(Duration(seconds=1.0))
        except Exception as exc:  # context already shut down (e.g. a second signal)
            self.warning(f"last diagnostics not published: {exc}")
