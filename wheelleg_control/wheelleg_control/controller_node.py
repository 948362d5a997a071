"""Controller node: the whole-body torque controller on DDS.

Subscribes ``joint_states`` and ``imu/data`` (the sensors), ``body_reference`` (the
planner) and ``robot_description`` (the URDF, transient local). Answers every joint
state with one ``joint_commands`` message (sensor_msgs/JointState, effort by name,
stamped with the state it answers: what the simulator's lockstep waits for) and one
``wbc/status`` (wheelleg_msgs/WbcStatus); optionally ``effort_commands``
(std_msgs/Float64MultiArray, JOINT_NAMES order) for ros2_control-style drivers.

A tick needs the joint state and the IMU sample of the same stamp and the planner's
reference of that stamp (waited for at most ``reference_wait`` s wall; then the newest
is used, with a warning). With ``require_reference`` the node answers no state before
the first reference (a lockstep simulator waits meanwhile); without, it balances in
place at its height of the first tick until a planner speaks. With no joint state for ``stale_timeout`` s
(wall), the node publishes the safe command and an error status.
Parameters: ``config/controller.yaml``.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

import numpy as np
from rclpy.clock import Clock as SteadyClock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray, String
from wheelleg_msgs.msg import BodyReference, WbcStatus

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.node_runner import run_node
from wheelleg_common.params import dataclass_from_params, node_parameters
from wheelleg_common.reference import BodyReferenceSample, Phase
from wheelleg_common.safety import safe_torques
from wheelleg_control.estimator import Measurements
from wheelleg_control.whole_body_controller import ControlOutput, ControllerConfig, WholeBodyController

_MAX_PENDING = 50  # states kept while waiting for their IMU sample
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


@dataclass(frozen=True)
class ControllerNodeConfig:
    """Parameters of the controller node (``config/controller.yaml``).

    reference_wait: wall time to wait for the reference of a state's stamp [s].
    require_reference: answer no state before the first body_reference.
    stale_timeout: wall time without joint states that makes inputs stale [s].
    safe_damping: hip/knee damping of the safe command [N m s/rad].
    publish_effort_array: also publish std_msgs/Float64MultiArray on effort_commands.
    controller: the controller core's parameters, see ControllerConfig.
    """

    reference_wait: float
    require_reference: bool
    stale_timeout: float
    safe_damping: float
    publish_effort_array: bool
    controller: ControllerConfig

    def __post_init__(self) -> None:
        for name in ("reference_wait", "stale_timeout", "safe_damping"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")


def reference_from_message(msg: BodyReference) -> BodyReferenceSample:
    """The controller's reference type from a BodyReference message."""
    return BodyReferenceSample(
        phase=Phase(msg.phase), phase_elapsed=msg.phase_elapsed,
        torso_height=msg.torso_height, torso_vertical_velocity=msg.torso_vertical_velocity,
        torso_vertical_acceleration=msg.torso_vertical_acceleration,
        forward_speed=msg.forward_speed, forward_acceleration=msg.forward_acceleration,
        roll=msg.roll, pitch=msg.pitch, yaw_rate=msg.yaw_rate,
        wheel_x=msg.wheel_position.x, wheel_z=msg.wheel_position.z,
        wheel_vx=msg.wheel_velocity.x, wheel_vz=msg.wheel_velocity.z,
    )


def reference_problem(msg: BodyReference, geometry) -> str | None:
    """Why a body reference cannot be tracked, if so: a non-finite field, an unknown phase,
    or (on the ground) a torso height outside the legs' reach. An all-zero message is
    refused here (height 0)."""
    values = [msg.phase_elapsed, msg.torso_height, msg.torso_vertical_velocity,
              msg.torso_vertical_acceleration, msg.forward_speed, msg.forward_acceleration,
              msg.roll, msg.pitch, msg.yaw_rate, msg.wheel_position.x, msg.wheel_position.z,
              msg.wheel_velocity.x, msg.wheel_velocity.z]
    if not all(np.isfinite(values)):
        return "non-finite field"
    if msg.phase not in tuple(Phase):
        return f"unknown phase {msg.phase}"
    legs = geometry.thigh_length + geometry.shank_length
    low = geometry.wheel_radius + geometry.torso_size[2] / 2 + 0.2 * legs  # deep crouch
    high = geometry.wheel_radius + geometry.torso_size[2] / 2 + legs  # legs straight
    if msg.phase != Phase.FLIGHT and not low <= msg.torso_height <= high:
        return (f"torso_height {msg.torso_height:.3f} m outside the legs' reach "
                f"[{low:.2f}, {high:.2f}] m")
    return None


def hold_reference(height: float) -> BodyReferenceSample:
    """Stand still at ``height`` [m]: the reference used before any planner speaks."""
    return BodyReferenceSample(Phase.STANCE, 0.0, height, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, -height, 0.0, 0.0)


def status_message(out: ControlOutput, stamp, level: int, text: str,
                   gravity_support: float) -> WbcStatus:
    """WbcStatus of one controller tick; ``gravity_support`` = m_b g [N], added to F_z in
    stance (the message carries the wrench the legs must apply, as the paper's Fig. 8)."""
    msg = WbcStatus()
    msg.header.stamp = stamp
    msg.level = level
    msg.message = text
    msg.phase = int(out.mode)
    e = out.estimate
    msg.left_contact, msg.right_contact = bool(e.contact[0]), bool(e.contact[1])
    w = np.array(out.virtual_wrench, dtype=float)
    if out.mode != Phase.FLIGHT:
        w[2] += gravity_support
    else:
        w[:] = 0.0
    f, n = msg.virtual_wrench.force, msg.virtual_wrench.torque
    f.x, f.y, f.z, n.x, n.y, n.z = (float(v) for v in w)
    msg.right_leg_wrench = out.leg_wrenches[0:3].tolist()
    msg.left_leg_wrench = out.leg_wrenches[3:6].tolist()
    if out.qp is not None:
        msg.qp_status = out.qp.status
        msg.qp_iterations = out.qp.iterations
        msg.qp_solve_time = out.qp.solve_time
    msg.qp_failures = out.qp_failures
    msg.torso_height = e.height
    msg.torso_vertical_velocity = e.vertical_velocity
    msg.forward_speed = e.forward_speed
    msg.roll, msg.pitch, msg.yaw = e.roll, e.pitch, e.yaw
    msg.pitch_rate, msg.yaw_rate = e.pitch_rate, e.yaw_rate
    msg.joint_names = list(JOINT_NAMES)
    msg.joint_torques = out.torques.tolist()
    return msg


class ControllerNode(Node):
    """Thin ROS glue around :class:`WholeBodyController`."""

    def __init__(self) -> None:
        super().__init__("controller", automatically_declare_parameters_from_overrides=True)
        self.config = dataclass_from_params(
            ControllerNodeConfig, node_parameters(self), source="controller parameters")
        self.controller: WholeBodyController | None = None
        self.states: dict[int, JointState] = {}
        self.imus: dict[int, Imu] = {}
        self.references: dict[int, BodyReference] = {}
        self.latest_reference: BodyReference | None = None
        self.hold: BodyReferenceSample | None = None
        self.pending_since: float | None = None
        self.last_state_wall = time.monotonic()
        self.seen_state = False
        self.stale = False
        self.reference_misses = 0
        self.rejected_references = 0
        self._last_warn = -np.inf
        self.pub_cmd = self.create_publisher(JointState, "joint_commands", RELIABLE)
        self.pub_status = self.create_publisher(WbcStatus, "wbc/status", RELIABLE)
        self.pub_array = (self.create_publisher(Float64MultiArray, "effort_commands", RELIABLE)
                          if self.config.publish_effort_array else None)
        self.create_subscription(String, "robot_description", self._on_description, LATCHED)
        self.create_subscription(JointState, "joint_states", self._on_state, RELIABLE)
        self.create_subscription(Imu, "imu/data", self._on_imu, RELIABLE)
        self.create_subscription(BodyReference, "body_reference", self._on_reference, RELIABLE)
        # wall-clock watchdog (reference wait, stale inputs): not on the sim clock, which
        # stops when the simulator does
        self.create_timer(0.01, self._on_timer,
                          clock=SteadyClock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info("waiting for robot_description")

    # -- inputs ---------------------------------------------------------------------

    def _on_description(self, msg: String) -> None:
        if self.controller is not None:
            return
        try:
            self.controller = WholeBodyController(self.config.controller, msg.data)
        except (ValueError, KeyError, RuntimeError) as exc:
            self.get_logger().error(f"cannot use robot_description: {exc}")
            return
        self.get_logger().info("robot_description received: controlling")
        self._try_tick()

    def _on_state(self, msg: JointState) -> None:
        self.states[_ns(msg.header.stamp)] = msg
        if len(self.states) > _MAX_PENDING:  # IMU samples are not arriving
            self._warn("joint states without IMU samples: dropping the oldest")
            del self.states[min(self.states)]
        self.last_state_wall = time.monotonic()
        self.seen_state = True
        if self.stale:
            self.stale = False
            self.get_logger().info("joint states back: controlling again")
        self._try_tick()

    def _on_imu(self, msg: Imu) -> None:
        self.imus[_ns(msg.header.stamp)] = msg
        self._try_tick()

    def _on_reference(self, msg: BodyReference) -> None:
        if self.controller is not None:
            problem = reference_problem(msg, self.controller.geometry)
            if problem is not None:
                self.rejected_references += 1
                self._warn(f"body_reference ignored: {problem} "
                           f"({self.rejected_references} so far)")
                return
        self.references[_ns(msg.header.stamp)] = msg
        self.latest_reference = msg
        self._try_tick()

    def _on_timer(self) -> None:
        now = time.monotonic()
        if self.pending_since is not None and now - self.pending_since > self.config.reference_wait:
            self._try_tick(give_up_waiting=True)
        if (self.seen_state and not self.stale
                and now - self.last_state_wall > self.config.stale_timeout):
            self.stale = True
            self._publish_safe()

    # -- ticks ----------------------------------------------------------------------

    def _try_tick(self, give_up_waiting: bool = False) -> None:
        """Run the controller for the oldest state whose IMU sample is in."""
        if self.controller is None or not self.states:
            return
        stamp = min(self.states)
        if stamp not in self.imus:
            return
        reference_msg = self.references.get(stamp)
        if self.latest_reference is None and self.config.require_reference:
            return  # no reference yet: the lockstep simulator waits with us
        if reference_msg is None and self.latest_reference is not None and not give_up_waiting:
            if self.pending_since is None:
                self.pending_since = time.monotonic()
            return  # the planner's reference for this stamp is probably on its way
        self.pending_since = None
        state = self.states.pop(stamp)
        imu = self.imus.pop(stamp)
        self._tick(stamp, state, imu, reference_msg, missed=give_up_waiting)
        # forget what is older than the tick just made
        for store in (self.states, self.imus, self.references):
            for key in [k for k in store if k <= stamp]:
                del store[key]
        if self.states:
            self._try_tick()

    def _tick(self, stamp: int, state: JointState, imu: Imu, reference_msg: BodyReference | None,
              missed: bool) -> None:
        try:
            m = measurements(stamp, state, imu)
        except ValueError as exc:
            self._warn(f"bad sensor message: {exc}; sending the safe command")
            self._publish_safe(stamp_ns=stamp)
            return
        level, text = WbcStatus.LEVEL_OK, "ok"
        if reference_msg is not None:
            reference = reference_from_message(reference_msg)
        elif self.latest_reference is not None:
            reference = reference_from_message(self.latest_reference)
            self.reference_misses += 1
            level, text = WbcStatus.LEVEL_WARN, "reference of this stamp missing: newest used"
            self._warn(f"{text} ({self.reference_misses} so far)")
        else:
            if self.hold is None:
                self.hold = hold_reference(self.controller.estimator.update(m).height)
                self.controller.estimator.reset()
                self.get_logger().info(
                    f"no body_reference: balancing in place at {self.hold.torso_height:.3f} m")
            reference = self.hold
        out = self.controller.update(m, reference)
        if out.qp is not None and not out.qp.ok:
            level, text = WbcStatus.LEVEL_WARN, f"QP failed (status {out.qp.status}): last solution"
        header_stamp = Time(nanoseconds=stamp).to_msg()
        self._publish_torques(out.torques, header_stamp)
        support = self.controller.geometry.torso_mass * self.config.controller.gravity
        self.pub_status.publish(status_message(out, header_stamp, level, text, support))

    def _publish_torques(self, torques: np.ndarray, stamp) -> None:
        cmd = JointState()
        cmd.header.stamp = stamp
        cmd.name = list(JOINT_NAMES)
        cmd.effort = [float(t) for t in torques]
        self.pub_cmd.publish(cmd)
        if self.pub_array is not None:
            self.pub_array.publish(Float64MultiArray(data=cmd.effort))

    def _publish_safe(self, stamp_ns: int | None = None) -> None:
        """Safe command (zero wheels, hip/knee damping) and an error status."""
        text = (f"no joint_states for {self.config.stale_timeout:g} s: safe command"
                if stamp_ns is None else "bad sensor input: safe command")
        self.get_logger().error(text)
        last = None
        if stamp_ns is None and self.states:
            last = self.states[max(self.states)]
        dq = np.zeros(len(JOINT_NAMES))
        if last is not None and len(last.velocity) == len(JOINT_NAMES):
            dq = np.asarray(last.velocity)
        stamp = Time(nanoseconds=stamp_ns if stamp_ns is not None else 0).to_msg()
        self._publish_torques(safe_torques(dq, self.config.safe_damping), stamp)
        status = WbcStatus()
        status.header.stamp = stamp
        status.level = WbcStatus.LEVEL_ERROR
        status.message = text
        self.pub_status.publish(status)

    def _warn(self, text: str) -> None:
        now = time.monotonic()
        if now - self._last_warn > 1.0:
            self._last_warn = now
            self.get_logger().warning(text)


def _ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def measurements(stamp_ns: int, state: JointState, imu: Imu) -> Measurements:
    """Measurements in JOINT_NAMES order; ValueError if joints are missing or not finite."""
    try:
        index = [list(state.name).index(name) for name in JOINT_NAMES]
    except ValueError:
        raise ValueError(f"joint_states lacks one of {list(JOINT_NAMES)}") from None
    n = len(state.name)
    if not (len(state.position) == len(state.velocity) == n):
        raise ValueError("joint_states position/velocity sizes differ from name")
    effort = np.asarray(state.effort)[index] if len(state.effort) == n else np.zeros(len(index))
    o, w, a = imu.orientation, imu.angular_velocity, imu.linear_acceleration
    m = Measurements(
        time=stamp_ns * 1e-9,
        q=np.asarray(state.position)[index], dq=np.asarray(state.velocity)[index], tau=effort,
        orientation=np.array([o.x, o.y, o.z, o.w]),
        angular_velocity=np.array([w.x, w.y, w.z]),
        specific_force=np.array([a.x, a.y, a.z]),
    )
    values = np.concatenate([m.q, m.dq, m.tau, m.orientation, m.angular_velocity, m.specific_force])
    if not np.all(np.isfinite(values)):
        raise ValueError("non-finite value in joint_states or imu/data")
    if abs(np.linalg.norm(m.orientation) - 1.0) > 1e-3:
        raise ValueError("IMU orientation is not a unit quaternion")
    return m


def main(args: list[str] | None = None) -> int:
    """Entry point: ``controller_node --ros-args --params-file config/controller.yaml``."""
    return run_node(ControllerNode, "controller", __doc__, args)


if __name__ == "__main__":
    sys.exit(main())
