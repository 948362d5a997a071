"""Controller node: the whole-body torque controller on DDS.

Subscribes ``joint_states`` and ``imu/data`` (the sensors), ``body_plan`` (the planner's
references as piecewise cubics, transient local) and ``robot_description`` (the URDF,
transient local). For the newest state whose joint state and IMU sample (same stamp)
are both in, it samples the plan at that stamp, runs one tick and publishes one
``joint_commands`` (sensor_msgs/JointState, effort by name, stamped with the state it
answers: what the simulator's lockstep waits for, and what a free-running simulator
counts as fresh) and one ``wbc/status`` (wheelleg_msgs/WbcStatus, with the reference it
tracked); optionally ``effort_commands`` (std_msgs/Float64MultiArray, JOINT_NAMES order)
for ros2_control-style drivers.

The sensor subscriptions keep only the newest sample (keep-last 1): the node never works
through a backlog of old states; states it had no time for are skipped. The per-tick
loop is simulator <-> controller only: the planner is not in it. With
``require_reference`` the node answers no state before the first plan (a lockstep
simulator waits meanwhile); without, it balances in place at its height of the first
tick until a planner speaks. A plan that cannot be tracked (plan_check.py) is refused
with a log line; the previous one stays. With no joint state for ``stale_timeout`` s
(wall), the node publishes the safe command and an error status.
Parameters: ``config/controller.yaml``.
"""

from __future__ import annotations

import array
import math
import sys
import time
from dataclasses import dataclass

import numpy as np
from rclpy.clock import Clock as SteadyClock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray, String
from wheelleg_msgs.msg import BodyPlan, WbcStatus

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.node_runner import run_node
from wheelleg_common.params import dataclass_from_params, node_parameters
from wheelleg_common.plan import ReferencePlan
from wheelleg_common.plan_message import origin_ns, plan_from_message, reference_message
from wheelleg_common.reference import BodyReferenceSample, Phase
from wheelleg_common.safety import safe_torques
from wheelleg_control.estimator import Measurements
from wheelleg_control.plan_check import PlanLimits, plan_problem
from wheelleg_control.whole_body_controller import ControlOutput, ControllerConfig, WholeBodyController

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
#: Sensors: reliable (a lockstep simulator waits for every answer) but only the newest
#: sample is kept, so that a slow tick never leaves a queue of old states behind it.
NEWEST = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                    reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
_NAMES = list(JOINT_NAMES)


@dataclass(frozen=True)
class ControllerNodeConfig:
    """Parameters of the controller node (``config/controller.yaml``).

    require_reference: answer no state before the first body_plan.
    stale_timeout: wall time without joint states that makes inputs stale [s].
    safe_damping: hip/knee damping of the safe command [N m s/rad].
    publish_effort_array: also publish std_msgs/Float64MultiArray on effort_commands.
    status_rate: wbc/status rate [Hz of sim time]: the ticks whose stamp crosses a
        multiple of 1 / status_rate; 0 = every tick.
    frame_id: frame_id of the tracked reference in wbc/status (the natural frame).
    plan_limits: what a received plan may ask, see PlanLimits.
    controller: the controller core's parameters, see ControllerConfig.
    """

    require_reference: bool
    stale_timeout: float
    safe_damping: float
    publish_effort_array: bool
    status_rate: float
    frame_id: str
    plan_limits: PlanLimits
    controller: ControllerConfig

    def __post_init__(self) -> None:
        for name in ("stale_timeout", "safe_damping", "status_rate"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")


def hold_reference(height: float) -> BodyReferenceSample:
    """Stand still at ``height`` [m]: the reference used before any planner speaks."""
    return BodyReferenceSample(Phase.STANCE, 0.0, height, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, -height, 0.0, 0.0)


def status_message(out: ControlOutput, stamp_ns: int, level: int, text: str,
                   gravity_support: float, reference: BodyReferenceSample,
                   frame_id: str) -> WbcStatus:
    """WbcStatus of one controller tick; ``gravity_support`` = m_b g [N], added to F_z in
    stance (the message carries the wrench the legs must apply, as the paper's Fig. 8)."""
    msg = WbcStatus()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg.level = level
    msg.message = text
    msg.phase = int(out.mode)
    e = out.estimate
    msg.left_contact, msg.right_contact = bool(e.contact[0]), bool(e.contact[1])
    w = out.virtual_wrench
    f, n = msg.virtual_wrench.force, msg.virtual_wrench.torque
    if out.mode != Phase.FLIGHT:
        f.x, f.y, f.z = float(w[0]), float(w[1]), float(w[2]) + gravity_support
        n.x, n.y, n.z = float(w[3]), float(w[4]), float(w[5])
    x = out.leg_wrenches
    msg.right_leg_wrench = array.array("d", (x[0], x[1], x[2]))
    msg.left_leg_wrench = array.array("d", (x[3], x[4], x[5]))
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
    reference_message(reference, stamp_ns, frame_id, msg.reference)
    msg.joint_names = _NAMES
    msg.joint_torques = array.array("d", out.torques)
    return msg


class ControllerNode(Node):
    """Thin ROS glue around :class:`WholeBodyController`."""

    def __init__(self) -> None:
        super().__init__("controller", automatically_declare_parameters_from_overrides=True)
        self.config = dataclass_from_params(
            ControllerNodeConfig, node_parameters(self), source="controller parameters")
        self.controller: WholeBodyController | None = None
        self.state: tuple[int, JointState] | None = None  # newest joint state (stamp, msg)
        self.imu: tuple[int, Imu] | None = None  # newest IMU sample
        self.last_tick_ns = -1  # stamp of the last state answered
        self.plan: ReferencePlan | None = None
        self.plan_origin_ns = 0
        self.plan_revision = 0
        self.late_plans = 0
        self.rejected_plans = 0
        self.skipped_states = 0
        self.hold: BodyReferenceSample | None = None
        rate = self.config.status_rate
        self.status_period_ns = round(1e9 / rate) if rate > 0 else 0
        self.last_state_wall = time.monotonic()
        self.seen_state = False
        self.stale = False
        self._last_warn = -np.inf
        self.pub_cmd = self.create_publisher(JointState, "joint_commands", RELIABLE)
        self.pub_status = self.create_publisher(WbcStatus, "wbc/status", RELIABLE)
        self.pub_array = (self.create_publisher(Float64MultiArray, "effort_commands", RELIABLE)
                          if self.config.publish_effort_array else None)
        self.create_subscription(String, "robot_description", self._on_description, LATCHED)
        self.create_subscription(JointState, "joint_states", self._on_state, NEWEST)
        self.create_subscription(Imu, "imu/data", self._on_imu, NEWEST)
        self.create_subscription(BodyPlan, "body_plan", self._on_plan, LATCHED)
        # wall-clock watchdog (stale inputs): not on the sim clock, which stops when the
        # simulator does
        self.create_timer(0.05, self._on_timer,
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
        if self._pending_plan is not None:
            self._on_plan(self._pending_plan)
        self._try_tick()

    _pending_plan: BodyPlan | None = None  # a plan that came before the description

    def _on_state(self, msg: JointState) -> None:
        stamp = _ns(msg.header.stamp)
        if stamp <= self.last_tick_ns:
            return  # answered already (a lockstep simulator republishes its start state)
        if self.state is not None and self.state[0] > self.last_tick_ns:
            self.skipped_states += 1  # newer data came before this one was used
        self.state = (stamp, msg)
        self.last_state_wall = time.monotonic()
        self.seen_state = True
        if self.stale:
            self.stale = False
            self.get_logger().info("joint states back: controlling again")
        self._try_tick()

    def _on_imu(self, msg: Imu) -> None:
        stamp = _ns(msg.header.stamp)
        if stamp > self.last_tick_ns:
            self.imu = (stamp, msg)
            self._try_tick()

    def _on_plan(self, msg: BodyPlan) -> None:
        if self.controller is None:
            self._pending_plan = msg
            return
        self._pending_plan = None
        try:
            plan = plan_from_message(msg)
            problem = plan_problem(plan, self.controller.geometry, self.config.plan_limits)
        except ValueError as exc:
            problem = str(exc)
        if problem is not None:
            self.rejected_plans += 1
            self.get_logger().error(f"body_plan revision {msg.revision} refused: {problem} "
                                    f"({self.rejected_plans} refused so far); keeping "
                                    f"revision {self.plan_revision}")
            return
        origin = origin_ns(msg)
        effective_ns = origin + round(msg.changed_from * 1e9)
        if self.plan is not None and effective_ns < self.last_tick_ns:
            self.late_plans += 1
            self._warn(f"body_plan revision {msg.revision} came "
                       f"{(self.last_tick_ns - effective_ns) * 1e-6:.1f} ms (sim time) after "
                       f"it took effect ({self.late_plans} late so far): used from now on")
        self.plan, self.plan_origin_ns, self.plan_revision = plan, origin, msg.revision
        self._try_tick()

    def _on_timer(self) -> None:
        if (self.seen_state and not self.stale
                and time.monotonic() - self.last_state_wall > self.config.stale_timeout):
            self.stale = True
            self._publish_safe()

    # -- ticks ----------------------------------------------------------------------

    def _try_tick(self) -> None:
        """Run the controller for the newest state once its IMU sample is in."""
        if self.controller is None or self.state is None or self.imu is None:
            return
        stamp = self.state[0]
        if self.imu[0] != stamp or stamp <= self.last_tick_ns:
            return
        if self.plan is None and self.config.require_reference:
            return  # no plan yet: the lockstep simulator waits with us
        self.last_tick_ns = stamp
        self._tick(stamp, self.state[1], self.imu[1])

    def _tick(self, stamp: int, state: JointState, imu: Imu) -> None:
        try:
            m = measurements(stamp, state, imu)
        except ValueError as exc:
            self._warn(f"bad sensor message: {exc}; sending the safe command")
            self._publish_safe(stamp_ns=stamp)
            return
        level, text = WbcStatus.LEVEL_OK, "ok"
        if self.plan is not None:
            reference = self.plan.sample((stamp - self.plan_origin_ns) * 1e-9)
        else:
            if self.hold is None:
                self.hold = hold_reference(self.controller.estimator.update(m).height)
                self.controller.estimator.reset()
                self.get_logger().info(
                    f"no body_plan: balancing in place at {self.hold.torso_height:.3f} m")
            reference = self.hold
        out = self.controller.update(m, reference)
        if out.qp is not None and not out.qp.ok:
            level, text = WbcStatus.LEVEL_WARN, f"QP failed (status {out.qp.status}): last solution"
        self._publish_torques(out.torques, stamp)
        if not self._status_due(stamp) and level == WbcStatus.LEVEL_OK:
            return
        support = self.controller.geometry.torso_mass * self.config.controller.gravity
        self.pub_status.publish(status_message(out, stamp, level, text, support, reference,
                                               self.config.frame_id))

    def _status_due(self, stamp: int) -> bool:
        """wbc/status for this tick: every tick with status_rate 0, else the first tick
        at or after each multiple of the status period (and every tick with a problem)."""
        period = self.status_period_ns
        if period == 0 or self.last_status_ns < 0 or stamp // period != self.last_status_ns // period:
            self.last_status_ns = stamp
            return True
        return False

    last_status_ns = -1  # stamp of the last tick with a wbc/status

    def _publish_torques(self, torques: np.ndarray, stamp_ns: int) -> None:
        cmd = JointState()
        cmd.header.stamp.sec, cmd.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        cmd.name = _NAMES
        cmd.effort = array.array("d", torques)
        self.pub_cmd.publish(cmd)
        if self.pub_array is not None:
            self.pub_array.publish(Float64MultiArray(data=cmd.effort))

    def _publish_safe(self, stamp_ns: int | None = None) -> None:
        """Safe command (zero wheels, hip/knee damping) and an error status."""
        text = (f"no joint_states for {self.config.stale_timeout:g} s: safe command"
                if stamp_ns is None else "bad sensor input: safe command")
        self.get_logger().error(text)
        dq = np.zeros(len(JOINT_NAMES))
        last = self.state[1] if stamp_ns is None and self.state is not None else None
        if last is not None and len(last.velocity) == len(JOINT_NAMES):
            dq = np.asarray(last.velocity)
        stamp_ns = stamp_ns if stamp_ns is not None else 0
        self._publish_torques(safe_torques(dq, self.config.safe_damping), stamp_ns)
        status = WbcStatus()
        status.header.stamp.sec, status.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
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
    names = list(state.name)
    n = len(names)
    if not (len(state.position) == len(state.velocity) == n):
        raise ValueError("joint_states position/velocity sizes differ from name")
    q, dq = np.array(state.position, dtype=float), np.array(state.velocity, dtype=float)
    tau = (np.array(state.effort, dtype=float) if len(state.effort) == n
           else np.zeros(n))
    if names != _NAMES:  # not the simulator's order: pick the joints by name
        try:
            index = [names.index(name) for name in JOINT_NAMES]
        except ValueError:
            raise ValueError(f"joint_states lacks one of {_NAMES}") from None
        q, dq, tau = q[index], dq[index], tau[index]
    o, w, a = imu.orientation, imu.angular_velocity, imu.linear_acceleration
    quat = (o.x, o.y, o.z, o.w)
    rate, force = (w.x, w.y, w.z), (a.x, a.y, a.z)
    if not (all(map(math.isfinite, state.position)) and all(map(math.isfinite, state.velocity))
            and all(map(math.isfinite, tau.tolist()))
            and all(map(math.isfinite, quat + rate + force))):
        raise ValueError("non-finite value in joint_states or imu/data")
    if abs(math.sqrt(quat[0] ** 2 + quat[1] ** 2 + quat[2] ** 2 + quat[3] ** 2) - 1.0) > 1e-3:
        raise ValueError("IMU orientation is not a unit quaternion")
    return Measurements(time=stamp_ns * 1e-9, q=q, dq=dq, tau=tau, orientation=np.array(quat),
                        angular_velocity=np.array(rate), specific_force=np.array(force))


def main(args: list[str] | None = None) -> int:
    """Entry point: ``controller_node --ros-args --params-file config/controller.yaml``."""
    return run_node(ControllerNode, "controller", __doc__, args)


if __name__ == "__main__":
    sys.exit(main())
