"""Simulator node: steps the PyBullet world and puts it on DDS.

Publishes ``/clock``, ``joint_states``, ``imu/data``, ``ground_truth/odom``,
``robot_description`` (transient local) and ``diagnostics``; takes torques on
``joint_commands`` (sensor_msgs/JointState, effort by joint name).

Lockstep (default): the node publishes the state of step k stamped with sim time t_k
and steps only when the command stamped t_k arrives. Sim time starts once the first
command arrives; after that, a command missing for ``lockstep_timeout`` seconds of wall
time is replaced by the held or safe command (see :mod:`wheelleg_sim.command_gate`),
with a warning.

Free-running (``lockstep: false``): sim time also starts with the first valid command
(the start state is republished every ``lockstep_timeout`` s until then: the robot
would fold under the safe command before a controller is up); then at each wall tick
(control_rate x real_time_factor) the node takes the newest valid command, steps one
control period and publishes the new state. A command is held for ``gate.hold_time``
(sim time after the stamp of the state it answers), then the safe command applies. The
node never steps faster to catch up: a tick missed by more than a period counts as an
overrun and the schedule is re-anchored.

Deadline accounting (both modes): every period is FRESH (the command answers the newest
published state), LATE (an older valid command, held) or SAFE; totals and a sliding
window of ``deadline.window`` s (wall) are published on ``diagnostics`` (1 Hz wall),
WARN/ERROR by ``deadline.warn_ratio`` / ``deadline.error_ratio``, logged when not OK,
and summarised in one ``deadline summary:`` line at exit.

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

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.node_runner import run_node
from wheelleg_common.params import dataclass_from_params, node_parameters
from wheelleg_common.rotations import quat_to_matrix
from wheelleg_sim.command_gate import (
    ERROR,
    OK,
    WARN,
    CommandGate,
    CommandSource,
    Deadline,
    DeadlineConfig,
    DeadlineMonitor,
    DeadlineStats,
    GateConfig,
    parse_command,
)
from wheelleg_sim.description_files import urdf_path
from wheelleg_sim.world import SimConfig, SimState, SimWorld

# Deep enough that a subscriber (e.g. the recorder) may pause ~0.2 s without losing data.
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


@dataclass(frozen=True)
class SimNodeConfig:
    """Parameters of the simulator node (``config/sim.yaml``).

    control_rate: command/state exchange rate [Hz]; physics_rate must be a multiple.
    lockstep: True = step only when the answer to the last state arrives.
    lockstep_timeout: wall time to wait for that answer before going on without it [s].
    real_time_factor: free-running mode only: sim seconds per wall second.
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
    real_time_factor: float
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
        if not self.lockstep_timeout > 0:
            raise ValueError(f"lockstep_timeout must be > 0 s, got {self.lockstep_timeout}")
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
        urdf = urdf_path()
        self.world = SimWorld(self.config.world, str(urdf), gui=self.config.gui)
        self.gate = CommandGate(self.config.gate)
        self.monitor = DeadlineMonitor(self.config.deadline)
        self.period_ns = round(1e9 / self.config.control_rate)
        rate = self.config.clock_rate
        # 0 = /clock every period; else only when sim time crosses a multiple of this.
        self.clock_period_ns = (round(1e9 / rate)
                                if 0 < rate < self.config.control_rate else 0)

        # Creation order = publish order: the controller's inputs first.
        self.pub_joints = self.create_publisher(JointState, "joint_states", RELIABLE)
        self.pub_imu = self.create_publisher(Imu, "imu/data", RELIABLE)
        self.pub_odom = self.create_publisher(Odometry, "ground_truth/odom", RELIABLE)
        self.pub_clock = self.create_publisher(Clock, "/clock", RELIABLE)
        self.pub_diag = self.create_publisher(DiagnosticArray, "diagnostics", RELIABLE)
        self.pub_description = self.create_publisher(String, "robot_description", LATCHED)
        self.pub_description.publish(String(data=urdf.read_text()))
        self.create_subscription(JointState, "joint_commands", self._on_command, RELIABLE)
        self._init_messages()

        self.step_index = 0  # control periods stepped so far
        self.started = False  # a first valid command arrived (sim time runs)
        self.answered = False  # lockstep: an answer (valid or not) to the current state
        self.answer: np.ndarray | None = None  # lockstep: its torques, None if invalid
        self.newest_stamp_ns = -1  # stamp of the newest valid command
        self.commands_received = 0  # valid commands accepted
        self.rejected = 0
        self.stop_requested = False
        self.last_problem = ""
        self._last_warn_wall = -np.inf
        self._last_diag_wall = -np.inf
        self._last_deadline_log_wall = -np.inf
        self.get_logger().info(
            f"world ready: {urdf.name}, physics {self.config.world.physics_rate:g} Hz, "
            f"control {self.config.control_rate:g} Hz, "
            f"{'lockstep' if self.config.lockstep else 'free-running'}, /clock "
            + (f"{1e9 / self.clock_period_ns:g} Hz" if self.clock_period_ns
               else "every period")
        )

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

    # -- commands -------------------------------------------------------------------

    def _on_command(self, msg: JointState) -> None:
        stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        now = self.now_ns
        lockstep = self.config.lockstep
        if lockstep and stamp_ns < now:
            return  # answers an earlier state (e.g. a republished start state): stale
        if not lockstep and stamp_ns < self.newest_stamp_ns:
            return  # older than the newest command already taken (out of order)
        try:
            if lockstep and stamp_ns != now:
                raise ValueError(
                    f"stamp {stamp_ns * 1e-9:.3f} s answers no published state "
                    f"(now {now * 1e-9:.3f} s)"
                )
            if not lockstep and (stamp_ns > now or stamp_ns % self.period_ns):
                raise ValueError(
                    f"stamp {stamp_ns * 1e-9:.4f} s answers no published state "
                    f"(now {now * 1e-9:.3f} s)"
                )
            tau = parse_command(msg.name, msg.effort)
        except ValueError as exc:
            self.rejected += 1
            self._problem(f"rejected joint command: {exc}")
            if lockstep and stamp_ns == now:
                self.answered, self.answer = True, None  # a bad answer is still an answer
            return
        self.gate.accept(tau, stamp_ns * 1e-9)
        self.newest_stamp_ns = stamp_ns
        self.commands_received += 1
        self.started = True
        if lockstep:
            self.answered, self.answer = True, tau

    def _fallback(self) -> tuple[np.ndarray, Deadline, int | None]:
        """The held (LATE) or safe command for the current period, with its age."""
        tau, source = self.gate.fallback(self.now_ns * 1e-9, self.world.state().dq)
        if source is CommandSource.HELD:
            return tau, Deadline.LATE, (self.now_ns - self.newest_stamp_ns) // self.period_ns
        return tau, Deadline.SAFE, None

    def _newest(self) -> tuple[np.ndarray, Deadline, int | None]:
        """Free-running: the newest valid command, graded against the newest state."""
        if self.newest_stamp_ns == self.now_ns and self.gate.last is not None:
            return self.gate.last, Deadline.FRESH, 0
        return self._fallback()

    def _problem(self, text: str) -> None:
        """Log a warning at most once per wall second and report it in diagnostics."""
        self.last_problem = text
        wall = time.monotonic()
        if wall - self._last_warn_wall >= 1.0:
            self._last_warn_wall = wall
            self.get_logger().warning(text)
            self._publish_diagnostics(force=True)

    # -- stepping -------------------------------------------------------------------

    def advance(self, tau: np.ndarray, grade: Deadline, age: int | None) -> None:
        """Apply ``tau`` for one control period, step, publish the new state."""
        self.monitor.record(grade, age, time.monotonic())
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
        recent_problem = wall - self._last_warn_wall < 2.0
        deadline_level = self.monitor.level(window) if self.started else OK
        if not self.started:
            level, message = WARN, "waiting for the first joint command"
        elif deadline_level != OK:
            level, message = deadline_level, self._deadline_text(window)
        elif recent_problem:
            level, message = WARN, self.last_problem
        else:
            level, message = OK, "running"
        if final:
            message = "finished: " + message
        status.level = bytes([level])
        status.message = message
        if (self.started and deadline_level != OK and not final
                and wall - self._last_deadline_log_wall >= 1.0):
            self._last_deadline_log_wall = wall
            if deadline_level >= ERROR:  # rclpy: one severity per call site
                self.get_logger().error(message)
            else:
                self.get_logger().warning(message)
        total = self.monitor.totals()

        def ratio(x: float) -> str:
            return "nan" if x != x else f"{x:.4f}"

        def age(x: float) -> str:
            return "nan" if x != x else f"{x:g}"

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
            # Earlier names, kept for existing readers.
            "commands_applied": self.commands_received,  # valid commands received
            "commands_held": total.late,
            "safe_commands": total.safe,
            "commands_rejected": self.rejected,
            "last_problem": self.last_problem,
        }
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = Time(nanoseconds=self.now_ns).to_msg()
        self.pub_diag.publish(msg)

    def finish(self) -> None:
        """At exit: the summary line and one last diagnostics message with the totals."""
        if self.done:
            self.get_logger().info(f"reached duration {self.config.duration:g} s: exiting")
        self.get_logger().info(self.monitor.summary(self.achieved_rtf()))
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

    def run_lockstep(self, executor: EventsExecutor) -> None:
        """Publish state k, wait for its answer (bounded), step; until done."""
        timeout = self.config.lockstep_timeout
        self.publish_state()
        waiting_since = time.monotonic()
        while self._running():
            remaining = waiting_since + timeout - time.monotonic()
            executor.spin_once(timeout_sec=max(remaining, 0.0))
            if self.stop_requested:
                break  # no more step with a held command after SIGINT
            if self.answered:
                self.answered = False
                if self.answer is not None:
                    tau, grade, age = self.answer, Deadline.FRESH, 0
                    self.answer = None
                else:
                    tau, grade, age = self._fallback()  # rejected answer
            elif time.monotonic() - waiting_since < timeout:
                continue
            elif not self.started:
                self.publish_state()  # sim time waits for the first controller answer
                waiting_since = time.monotonic()
                continue
            else:
                self._problem(
                    f"no joint command for {timeout:g} s at t = {self.now_ns * 1e-9:.3f} s: "
                    "stepping with the held or safe command"
                )
                tau, grade, age = self._fallback()
            self.advance(tau, grade, age)
            waiting_since = time.monotonic()

    def run_free(self, executor: EventsExecutor) -> None:
        """Step at control_rate x real_time_factor on the wall clock with the newest
        command; until done. Sim time starts with the first valid command."""
        period = 1.0 / (self.config.control_rate * self.config.real_time_factor)
        republish = self.config.lockstep_timeout
        self.publish_state()
        published = time.monotonic()
        while self._running() and not self.started:
            executor.spin_once(timeout_sec=max(published + republish - time.monotonic(), 0.0))
            if not self.started and time.monotonic() - published >= republish:
                self.publish_state()  # the start state again, until a controller answers
                published = time.monotonic()
        next_tick = time.monotonic()  # the first command answers the start state: step
        while self._running():
            now = time.monotonic()
            if now < next_tick:
                executor.spin_once(timeout_sec=next_tick - now)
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
        try:
            if node.config.lockstep:
                node.run_lockstep(executor)
            else:
                node.run_free(executor)
        finally:
            node.finish()

    return run_node(SimulatorNode, "simulator", __doc__, args, run=run)


if __name__ == "__main__":
    sys.exit(main())
