"""Planner node: jump commands and velocity commands in, body references out.

Subscribes ``jump_command`` (wheelleg_msgs/JumpCommand), ``cmd_vel``
(geometry_msgs/Twist, or TwistStamped with ``cmd_vel_stamped``) and
``robot_description`` (the URDF: torso mass, link lengths, wheel radius and knee torque
limit for the planner's torque rule). Publishes ``body_reference``
(wheelleg_msgs/BodyReference) at ``rate`` in sim time and ``jump_status``
(wheelleg_msgs/JumpStatus) for every accepted or rejected command and phase change.

With ``use_sim_time`` the references follow ``/clock``: one sample per clock tick (the
simulator publishes one per control period), stamped with the tick's time, so a
lockstep controller gets the reference of exactly the state it answers. Commands are
planned at the latest tick this node has received (not at the node clock, which rclpy
updates from a second, best-effort /clock subscription in no fixed order with ours), and
commands that arrive before the first tick are rejected. Without sim time a wall-clock
timer publishes at ``rate``. Parameters: ``config/planner.yaml``.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

from geometry_msgs.msg import Twist, TwistStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from wheelleg_msgs.msg import BodyReference, JumpCommand, JumpStatus

from wheelleg_common.description import RobotGeometry
from wheelleg_common.node_runner import run_node
from wheelleg_common.params import dataclass_from_params, node_parameters
from wheelleg_planner.config import PlannerConfig, PlannerRobot
from wheelleg_planner.jump_plan import Phase
from wheelleg_planner.planner import BodyReferenceSample, JumpDecision, JumpPlanner, JumpRequest

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


@dataclass(frozen=True)
class PlannerNodeConfig:
    """Parameters of the planner node (``config/planner.yaml``).

    rate: body_reference rate without sim time [Hz]; with sim time, one per /clock tick.
    cmd_vel_stamped: take geometry_msgs/TwistStamped on cmd_vel instead of Twist.
    frame_id: frame_id of the references (the natural frame's name).
    planner: the planner core's parameters, see PlannerConfig.
    """

    rate: float
    cmd_vel_stamped: bool
    frame_id: str
    planner: PlannerConfig

    def __post_init__(self) -> None:
        if not self.rate > 0:
            raise ValueError(f"rate must be > 0 Hz, got {self.rate}")


def reference_message(sample: BodyReferenceSample, stamp_ns: int, frame_id: str) -> BodyReference:
    """A BodyReference message of a planner sample."""
    msg = BodyReference()
    msg.header.stamp = Time(nanoseconds=stamp_ns).to_msg()
    msg.header.frame_id = frame_id
    msg.phase = int(sample.phase)
    msg.phase_elapsed = sample.phase_elapsed
    msg.torso_height = sample.torso_height
    msg.torso_vertical_velocity = sample.torso_vertical_velocity
    msg.torso_vertical_acceleration = sample.torso_vertical_acceleration
    msg.forward_speed = sample.forward_speed
    msg.forward_acceleration = sample.forward_acceleration
    msg.roll = sample.roll
    msg.pitch = sample.pitch
    msg.yaw_rate = sample.yaw_rate
    msg.wheel_position.x = sample.wheel_x
    msg.wheel_position.z = sample.wheel_z
    msg.wheel_velocity.x = sample.wheel_vx
    msg.wheel_velocity.z = sample.wheel_vz
    return msg


class PlannerNode(Node):
    """Thin ROS glue around :class:`wheelleg_planner.planner.JumpPlanner`."""

    def __init__(self) -> None:
        super().__init__("planner", automatically_declare_parameters_from_overrides=True)
        self.config = dataclass_from_params(
            PlannerNodeConfig, node_parameters(self), source="planner parameters"
        )
        self.planner: JumpPlanner | None = None
        self.last_sample_ns: int | None = None
        self.scheduled: list[tuple[int, JumpCommand]] = []  # future-stamped jumps, by stamp
        self.pending_twist: Twist | None = None  # cmd_vel that came before the first tick
        self.last_reference: BodyReference | None = None
        self.clock_ns: int | None = None  # latest /clock tick (use_sim_time)
        self.jump_heights: dict[int, float] = {}  # H_pt of accepted jumps not yet over
        self.pub_reference = self.create_publisher(BodyReference, "body_reference", RELIABLE)
        self.pub_status = self.create_publisher(JumpStatus, "jump_status", RELIABLE)
        self.create_subscription(String, "robot_description", self._on_description, LATCHED)
        self.create_subscription(JumpCommand, "jump_command", self._on_jump, RELIABLE)
        twist_type = TwistStamped if self.config.cmd_vel_stamped else Twist
        self.create_subscription(twist_type, "cmd_vel", self._on_cmd_vel, RELIABLE)
        self.sim_time = bool(self.get_parameter("use_sim_time").value)
        if self.sim_time:
            self.create_subscription(Clock, "/clock", self._on_clock, RELIABLE)
        else:
            self.create_timer(1.0 / self.config.rate, self._on_timer)
        self.get_logger().info("waiting for robot_description")

    def now_ns(self) -> int:
        """Current time [ns]: the latest /clock tick with sim time (0 before the first)."""
        if self.sim_time:
            return self.clock_ns if self.clock_ns is not None else 0
        return self.get_clock().now().nanoseconds

    def now_s(self) -> float:
        """Current (sim) time [s]."""
        return self.now_ns() * 1e-9

    def not_ready(self) -> str | None:
        """Why commands cannot be planned yet, if so."""
        if self.planner is None:
            return "no robot_description yet"
        if self.sim_time and self.clock_ns is None:
            return "no /clock yet (use_sim_time is true)"
        return None

    def _on_description(self, msg: String) -> None:
        try:
            robot = PlannerRobot.from_geometry(RobotGeometry.from_urdf(msg.data))
            planner = JumpPlanner(self.config.planner, robot, start_time=self.now_s())
        except (ValueError, KeyError) as exc:
            self.get_logger().error(f"cannot use robot_description: {exc}")
            return
        if self.planner is None:
            self.get_logger().info(
                f"planning with knee torque limit {robot.knee_torque_limit:g} N m, torso "
                f"{robot.torso_mass:g} kg; jumps {self.config.planner.min_jump_height:g}-"
                f"{self.config.planner.max_jump_height:g} m"
            )
            self.planner = planner

    # -- references -----------------------------------------------------------------

    def _on_clock(self, msg: Clock) -> None:
        t_ns = Time.from_msg(msg.clock).nanoseconds
        self.clock_ns = t_ns if self.clock_ns is None else max(self.clock_ns, t_ns)
        self._publish_at(t_ns)

    def _on_timer(self) -> None:
        self._publish_at(self.get_clock().now().nanoseconds)

    def _publish_at(self, t_ns: int) -> None:
        if self.planner is None:
            return
        if self.last_sample_ns is not None and t_ns <= self.last_sample_ns:
            # A repeated tick (the simulator republishes its start state until a
            # controller answers): repeat the reference, for late subscribers.
            if t_ns == self.last_sample_ns and self.last_reference is not None:
                self.pub_reference.publish(self.last_reference)
            return
        self.last_sample_ns = t_ns
        if self.pending_twist is not None:
            self._apply_twist(self.pending_twist, t_ns * 1e-9)
            self.pending_twist = None
        while self.scheduled and self.scheduled[0][0] <= t_ns:
            self._handle_jump(self.scheduled.pop(0)[1], t_ns * 1e-9)
        sample = self.planner.sample(t_ns * 1e-9)
        for change in self.planner.poll_phase_changes():
            self._publish_phase_change(change.jump_id, int(change.phase), change.time)
        self.last_reference = reference_message(sample, t_ns, self.config.frame_id)
        self.pub_reference.publish(self.last_reference)

    # -- commands -------------------------------------------------------------------

    def _on_jump(self, msg: JumpCommand) -> None:
        stamp_ns = Time.from_msg(msg.header.stamp).nanoseconds
        if self.planner is not None and stamp_ns > self.now_ns():
            # Stamped in the future: a scheduled jump, planned on the tick it is due.
            self.scheduled.append((stamp_ns, msg))
            self.scheduled.sort(key=lambda item: item[0])
            return
        self._handle_jump(msg, self.now_s())

    def _handle_jump(self, msg: JumpCommand, now: float) -> None:
        problem = self.not_ready()
        if problem is not None:
            self.get_logger().warning(f"jump {msg.obstacle_height:g} m rejected: {problem}")
            self._publish_decision(msg, JumpDecision(False, problem, None, 0))
            return
        distance = msg.distance_to_obstacle
        stamp = Time.from_msg(msg.header.stamp).nanoseconds * 1e-9
        if msg.has_distance and 0.0 < stamp < now and math.isfinite(distance):
            # The distance was measured at the stamp: the robot has driven on since.
            distance -= self.planner.sample(now).forward_speed * (now - stamp)
        request = JumpRequest(
            obstacle_height=msg.obstacle_height,
            has_distance=msg.has_distance,
            distance_to_obstacle=distance,
            obstacle_depth=msg.obstacle_depth,
        )
        decision = self.planner.request_jump(request, now)
        # One call site per severity: rclpy refuses a call site whose severity changes.
        if decision.accepted:
            self.get_logger().info(f"jump {msg.obstacle_height:g} m accepted: {decision.reason}")
            self.jump_heights[decision.jump_id] = msg.obstacle_height
        else:
            self.get_logger().warning(
                f"jump {msg.obstacle_height:g} m rejected: {decision.reason}"
            )
        self._publish_decision(msg, decision)

    def _publish_decision(self, cmd: JumpCommand, decision: JumpDecision) -> None:
        status = JumpStatus()
        status.header.stamp = Time(nanoseconds=self.now_ns()).to_msg()
        status.event = JumpStatus.EVENT_ACCEPTED if decision.accepted else JumpStatus.EVENT_REJECTED
        status.accepted = decision.accepted
        status.reason = decision.reason
        status.jump_id = decision.jump_id
        status.phase = int(self.planner.phase) if self.planner is not None else 0
        status.obstacle_height = cmd.obstacle_height  # as sent, NaN too: users match on it
        plan = decision.plan
        if plan is not None:
            keys = plan.keys
            status.takeoff_time = Time(nanoseconds=round(plan.t_start * 1e9)).to_msg()
            status.takeoff_duration = keys.takeoff_duration
            status.rise_duration = keys.rise_duration
            status.fall_duration = keys.fall_duration
            status.buffer_duration = plan.buffer_duration
            status.liftoff_speed = keys.liftoff_speed
            status.touchdown_speed = keys.touchdown_speed
            status.apex_height = keys.apex_height
        self.pub_status.publish(status)

    def _publish_phase_change(self, jump_id: int, phase: int, time_s: float) -> None:
        status = JumpStatus()
        status.header.stamp = Time(nanoseconds=round(time_s * 1e9)).to_msg()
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

    def _on_cmd_vel(self, msg: Twist | TwistStamped) -> None:
        twist = msg.twist if isinstance(msg, TwistStamped) else msg
        problem = self.not_ready()
        if problem is not None:
            self.get_logger().info(f"cmd_vel held until the first tick: {problem}")
            self.pending_twist = twist
            return
        self._apply_twist(twist, self.now_s())

    def _apply_twist(self, twist: Twist, now: float) -> None:
        decision = self.planner.set_velocity_command(twist.linear.x, twist.angular.z, now)
        if not decision.accepted:
            self.get_logger().warning(f"cmd_vel rejected: {decision.reason}")
        elif decision.reason:
            self.get_logger().info(f"cmd_vel: {decision.reason}")


def main(args: list[str] | None = None) -> int:
    """Entry point: ``planner_node --ros-args --params-file config/planner.yaml``."""
    return run_node(PlannerNode, "planner", __doc__, args)


if __name__ == "__main__":
    sys.exit(main())
