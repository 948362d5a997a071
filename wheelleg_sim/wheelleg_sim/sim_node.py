"""Simulator node: steps the PyBullet world and puts it on DDS.

Publishes ``/clock``, ``joint_states``, ``imu/data``, ``ground_truth/odom``,
``robot_description`` (transient local) and ``diagnostics``; takes torques on
``joint_commands`` (sensor_msgs/JointState, effort by joint name).

Lockstep (default): the node publishes the state of step k stamped with sim time t_k
and steps only when the command stamped t_k arrives. Sim time starts once the first
command arrives; after that, a command missing for ``lockstep_timeout`` seconds of wall
time is replaced by the held or safe command (see :mod:`wheelleg_sim.command_gate`),
with a warning. In free-running mode the world steps at ``real_time_factor`` times wall
time with the latest command.

Parameters: ``config/sim.yaml`` via ``--ros-args --params-file``.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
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
from wheelleg_sim.command_gate import CommandGate, CommandSource, GateConfig, parse_command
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
    duration: sim time after which the node exits [s]; 0 = run until stopped.
    gui: open the PyBullet GUI (needs a display).
    odom_frame, base_frame, imu_frame: frame ids (REP-105 odom -> base_link).
    gate: command hold time and safe damping, see GateConfig.
    world: the PyBullet world, see SimConfig.
    """

    control_rate: float
    lockstep: bool
    lockstep_timeout: float
    real_time_factor: float
    duration: float
    gui: bool
    odom_frame: str
    base_frame: str
    imu_frame: str
    gate: GateConfig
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
        if not self.duration >= 0:
            raise ValueError(f"duration must be >= 0 s, got {self.duration}")

    @property
    def steps_per_command(self) -> int:
        """Physics steps per control period."""
        return round(self.world.physics_rate / self.control_rate)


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
        self.period_ns = round(1e9 / self.config.control_rate)

        self.pub_clock = self.create_publisher(Clock, "/clock", RELIABLE)
        self.pub_joints = self.create_publisher(JointState, "joint_states", RELIABLE)
        self.pub_imu = self.create_publisher(Imu, "imu/data", RELIABLE)
        self.pub_odom = self.create_publisher(Odometry, "ground_truth/odom", RELIABLE)
        self.pub_diag = self.create_publisher(DiagnosticArray, "diagnostics", RELIABLE)
        self.pub_description = self.create_publisher(String, "robot_description", LATCHED)
        self.pub_description.publish(String(data=urdf.read_text()))
        self.create_subscription(JointState, "joint_commands", self._on_command, RELIABLE)

        self.step_index = 0  # control periods stepped so far
        self.started = not self.config.lockstep
        self.answer: np.ndarray | None = None  # valid command for the current period
        self.latest: np.ndarray | None = None  # free-running: latest valid command
        self.counts = {source: 0 for source in CommandSource}
        self.rejected = 0
        self.last_problem = ""
        self._last_warn_wall = -np.inf
        self._last_diag_wall = -np.inf
        self.get_logger().info(
            f"world ready: {urdf.name}, physics {self.config.world.physics_rate:g} Hz, "
            f"control {self.config.control_rate:g} Hz, "
            f"{'lockstep' if self.config.lockstep else 'free-running'}"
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

    # -- commands -------------------------------------------------------------------

    def _on_command(self, msg: JointState) -> None:
        stamp_ns = Time.from_msg(msg.header.stamp).nanoseconds
        if self.config.lockstep and stamp_ns < self.now_ns:
            return  # answers an earlier state (e.g. a republished start state): stale
        try:
            if self.config.lockstep and stamp_ns != self.now_ns:
                raise ValueError(
                    f"stamp {stamp_ns * 1e-9:.3f} s answers no published state "
                    f"(now {self.now_ns * 1e-9:.3f} s)"
                )
            tau = parse_command(msg.name, msg.effort)
        except ValueError as exc:
            self.rejected += 1
            self._problem(f"rejected joint command: {exc}")
            if self.config.lockstep and stamp_ns == self.now_ns:
                self.answer = self._fallback()  # a bad answer is still an answer
            return
        self.gate.accept(tau, self.now_ns * 1e-9)
        self.counts[CommandSource.COMMAND] += 1
        self.started = True
        if self.config.lockstep:
            self.answer = tau
        else:
            self.latest = tau

    def _fallback(self) -> np.ndarray:
        tau, source = self.gate.fallback(self.now_ns * 1e-9, self.world.state().dq)
        self.counts[source] += 1
        return tau

    def _problem(self, text: str) -> None:
        """Log a warning at most once per wall second and report it in diagnostics."""
        self.last_problem = text
        wall = time.monotonic()
        if wall - self._last_warn_wall >= 1.0:
            self._last_warn_wall = wall
            self.get_logger().warning(text)
            self._publish_diagnostics(force=True)

    # -- stepping -------------------------------------------------------------------

    def advance(self, tau: np.ndarray) -> None:
        """Apply ``tau`` for one control period, step, publish the new state."""
        self.world.apply_torques(tau)
        self.world.step(self.config.steps_per_command)
        self.step_index += 1
        self.publish_state()

    def publish_state(self) -> None:
        """Publish /clock and the sensor and ground-truth messages of the current state."""
        stamp = Time(nanoseconds=self.now_ns).to_msg()
        state = self.world.state()
        self.pub_clock.publish(Clock(clock=stamp))
        self.pub_joints.publish(self._joint_state(state, stamp))
        self.pub_imu.publish(self._imu(state, stamp))
        self.pub_odom.publish(self._odometry(state, stamp))
        self._publish_diagnostics()

    def _joint_state(self, s: SimState, stamp) -> JointState:
        msg = JointState()
        msg.header.stamp = stamp
        msg.name = list(JOINT_NAMES)
        msg.position = s.q.tolist()
        msg.velocity = s.dq.tolist()
        msg.effort = s.tau.tolist()
        return msg

    def _imu(self, s: SimState, stamp) -> Imu:
        w = self.config.world
        msg = Imu()
        msg.header.stamp = stamp
        msg.header.frame_id = self.config.imu_frame
        (msg.orientation.x, msg.orientation.y, msg.orientation.z,
         msg.orientation.w) = s.imu_orientation.tolist()
        (msg.angular_velocity.x, msg.angular_velocity.y,
         msg.angular_velocity.z) = s.imu_angular_velocity.tolist()
        (msg.linear_acceleration.x, msg.linear_acceleration.y,
         msg.linear_acceleration.z) = s.imu_linear_acceleration.tolist()
        for cov, std in (
            (msg.orientation_covariance, w.imu_orientation_noise),
            (msg.angular_velocity_covariance, w.imu_gyro_noise),
            (msg.linear_acceleration_covariance, w.imu_accel_noise),
        ):
            cov[0] = cov[4] = cov[8] = std * std
        return msg

    def _odometry(self, s: SimState, stamp) -> Odometry:
        msg = Odometry()
        msg.header.stamp = stamp
        msg.header.frame_id = self.config.odom_frame
        msg.child_frame_id = self.config.base_frame
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        p.x, p.y, p.z = s.base_position.tolist()
        q.x, q.y, q.z, q.w = s.base_orientation.tolist()
        # nav_msgs/Odometry: the twist is in the child frame (base_link).
        r_t = quat_to_matrix(s.base_orientation).T
        v, w = msg.twist.twist.linear, msg.twist.twist.angular
        v.x, v.y, v.z = (r_t @ s.base_linear_velocity).tolist()
        w.x, w.y, w.z = (r_t @ s.base_angular_velocity).tolist()
        return msg

    def _publish_diagnostics(self, force: bool = False) -> None:
        wall = time.monotonic()
        if not force and wall - self._last_diag_wall < 1.0:
            return
        self._last_diag_wall = wall
        status = DiagnosticStatus()
        status.name = f"{self.get_name()}: lockstep" if self.config.lockstep else self.get_name()
        status.hardware_id = "wheelleg_sim"
        recent_problem = wall - self._last_warn_wall < 2.0
        if not self.started:
            status.level, status.message = DiagnosticStatus.WARN, "waiting for the first joint command"
        elif recent_problem:
            status.level, status.message = DiagnosticStatus.WARN, self.last_problem
        else:
            status.level, status.message = DiagnosticStatus.OK, "running"
        values = {
            "sim_time": f"{self.now_ns * 1e-9:.3f}",
            "commands_applied": self.counts[CommandSource.COMMAND],
            "commands_held": self.counts[CommandSource.HELD],
            "safe_commands": self.counts[CommandSource.SAFE],
            "commands_rejected": self.rejected,
            "last_problem": self.last_problem,
        }
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = Time(nanoseconds=self.now_ns).to_msg()
        self.pub_diag.publish(msg)

    # -- main loops -----------------------------------------------------------------

    def run_lockstep(self, executor: EventsExecutor) -> None:
        """Publish state k, wait for its answer (bounded), step; until done."""
        timeout = self.config.lockstep_timeout
        self.publish_state()
        waiting_since = time.monotonic()
        while rclpy.ok() and not self.done:
            remaining = waiting_since + timeout - time.monotonic()
            executor.spin_once(timeout_sec=max(remaining, 0.0))
            if self.answer is not None:
                tau, self.answer = self.answer, None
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
                tau = self._fallback()
            self.advance(tau)
            waiting_since = time.monotonic()

    def run_free(self, executor: EventsExecutor) -> None:
        """Step at real_time_factor x wall time with the latest command; until done."""
        period = 1.0 / (self.config.control_rate * self.config.real_time_factor)
        self.publish_state()
        next_tick = time.monotonic() + period
        while rclpy.ok() and not self.done:
            executor.spin_once(timeout_sec=max(next_tick - time.monotonic(), 0.0))
            if time.monotonic() < next_tick:
                continue
            if self.latest is not None:
                tau, self.latest = self.latest, None
            else:
                tau = self._fallback()
            self.advance(tau)
            next_tick += period


def main(args: list[str] | None = None) -> int:
    """Entry point: ``sim_node --ros-args --params-file config/sim.yaml``."""

    def run(node: SimulatorNode, executor: EventsExecutor) -> None:
        if node.config.lockstep:
            node.run_lockstep(executor)
        else:
            node.run_free(executor)
        if node.done:
            node.get_logger().info(f"reached duration {node.config.duration:g} s: exiting")
            node._publish_diagnostics(force=True)

    return run_node(SimulatorNode, "simulator", __doc__, args, run=run)


if __name__ == "__main__":
    sys.exit(main())
