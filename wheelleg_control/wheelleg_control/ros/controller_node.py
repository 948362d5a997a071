"""Controller node: the whole-body torque controller on DDS.

Subscribes ``joint_states`` and ``imu/data`` (the sensors), ``body_plan`` (the planner's
references as piecewise cubics, transient local), ``body_reference`` (the planner's
sampled references: only as its sign of life) and ``robot_description`` (the URDF,
transient local). For the newest state whose joint state and IMU sample (same stamp)
are both in, it samples the tracked reference at that stamp, runs one tick and
publishes one ``joint_commands`` (sensor_msgs/JointState, effort by name, stamped with
the state it answers: what the simulator's lockstep waits for, and what a free-running
simulator counts as fresh) and one ``wbc/status`` (wheelleg_msgs/WbcStatus, with the
reference it tracked and a level and message); optionally ``effort_commands``
(std_msgs/Float64MultiArray, JOINT_NAMES order) for ros2_control-style drivers.
``diagnostics`` (diagnostic_msgs/DiagnosticArray, status named after the node, every
``diagnostics_period`` s of wall time, and at once when its level changes) carries the
refused-input counts, the reference mode and the publishers seen.

The sensor subscriptions keep only the newest sample (keep-last 1): the node never works
through a backlog of old states; states it had no time for are skipped. The per-tick
loop is simulator <-> controller only: the planner is not in it. With
``require_reference`` the node answers no state before the first plan (a lockstep
simulator waits meanwhile); without, it balances in place at its height of the first
tick until a planner speaks. With no joint state for ``stale_timeout`` s (wall), the
node publishes the safe command and an error status.

No message content raises out of a callback. A refused input (a stamp that is not a ROS
time or jumps by more than ``max_clock_jump`` from the sensor's timeline, NaN/inf,
sizes, missing joints, a non-unit quaternion, a plan that fails plan_message /
plan_check / the planner's identity) is counted per topic and kind
(wheelleg_common.input_faults), logged in one throttled line with the reason, reported
on ``diagnostics`` and in ``wbc/status`` (level WARN, or ERROR where a sensor state was
answered with the safe command), and the node goes on. Which plans are tracked, the
controlled stop when the planner is silent for ``planner_timeout`` and the resume
without a step: reference_supervisor.py. More than one publisher on ``body_plan``,
``body_reference``, ``joint_states`` or ``imu/data`` (the ROS graph, checked every
``graph_period`` s of wall time) is an ERROR naming the nodes. With ``use_sim_time``
the node's /clock goes through wheelleg_ros.sim_clock (the controller itself works
from the states' stamps). Parameters: ``config/controller.yaml``.

With ``publish_tf``: ``/tf`` (tf2_msgs/TFMessage, at ``tf_rate`` of sim time, stamped
with the state's stamp) carries REP-105's ``odom -> base_link`` from the robot's own
estimate (x, y dead-reckoned, the estimated height and attitude; ground truth stays on
the simulator's ``ground_truth/odom``) and each moving joint's link transform from the
joint states (robot_state_publisher's job); ``/tf_static`` (transient local, depth 1,
as tf2_ros's StaticTransformBroadcaster) the fixed joints', once the description is
known. Every frame gets ``frame_prefix`` (tf_publisher.py, wheelleg_description.tf_tree).
"""

from __future__ import annotations

import array
import math
import sys
import time
from dataclasses import dataclass

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock as SteadyClock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray, String
from wheelleg_msgs.msg import BodyPlan, BodyReference, WbcStatus

from wheelleg_common.input_faults import InputFaults, non_finite, stamp_problem
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_ros.node_runner import run_node
from wheelleg_common.settings import EnvelopeSettings, shared_field
from wheelleg_description.robot_model import RobotModel
from wheelleg_ros.parameters import declare_config
from wheelleg_ros.plan_message import origin_ns, plan_from_message, reference_message
from wheelleg_common.reference import BodyReferenceSample, Phase
from wheelleg_common.safety import safe_torques
from wheelleg_common.clock_guard import ClockGate, SimClockConfig
from wheelleg_ros.sim_clock import SimClock
from wheelleg_description.tf_tree import TfTree
from wheelleg_control.controller_parameters import (ControllerParameters, PlanLimitsParameters,
                                                    StopParameters, controller_configs_for)
from wheelleg_control.estimator import Measurements
from wheelleg_control.plan_check import PlanLimits
from wheelleg_control.reference_supervisor import (ERROR, OK, WARN, Endpoint, Mode,
                                                   ReferenceSupervisor)
from wheelleg_control.stop_plan import StopConfig
from wheelleg_control.whole_body_controller import ControlOutput, ControllerConfig, WholeBodyController

#: Sensors: reliable (a lockstep simulator waits for every answer) but only the newest
#: sample is kept, so that a slow tick never leaves a queue of old states behind it.
NEWEST = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                    reliability=ReliabilityPolicy.RELIABLE)
#: body_reference: only its arrival matters (best effort, newest only).
LATEST = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                    reliability=ReliabilityPolicy.BEST_EFFORT)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
_NAMES = list(JOINT_NAMES)
#: Topics whose publishers the graph check counts (body_plan's go to the supervisor).
WATCHED = ("body_plan", "body_reference", "joint_states", "imu/data")
_LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR"}
try:  # tf2_msgs: a full install's, or built into the venv by scripts/bootstrap.sh
    from tf2_msgs.msg import TFMessage

    from wheelleg_control.ros.tf_publisher import TfMessages
except ImportError as _tf_error:  # the node runs on without /tf and says why
    TFMessage = TfMessages = None
    TF_MISSING = f"{_tf_error}"
else:
    TF_MISSING = ""
#: /tf as tf2_ros's TransformBroadcaster offers it; /tf_static as its
#: StaticTransformBroadcaster: the last message to any later subscriber.
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
TF_STATIC_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)


@dataclass(frozen=True)
class ControllerNodeConfig:
    """Parameters of the controller node (``config/controller.yaml``).

    require_reference: answer no state before the first body_plan.
    stale_timeout: wall time without joint states that makes inputs stale [s].
    safe_damping: hip/knee damping of the safe command [N m s/rad].
    publish_effort_array: also publish std_msgs/Float64MultiArray on effort_commands.
    status_rate: wbc/status rate [Hz of sim time]: the ticks whose stamp crosses a
        multiple of 1 / status_rate; 0 = every tick.
    reference_frame: frame_id of the tracked reference in wbc/status (the natural frame).
    publisher_depth: history of joint_commands and wbc/status [messages].
    attribute_plans: take body_plan with each message's publisher GID (else a plain
        subscription: plans attributed by content).
    planner_timeout: planner silence that starts the controlled stop [s of wall and of
        sim time]; 0 = never.
    graph_period: between two counts of the watched topics' publishers [s wall].
    diagnostics_period: between two diagnostics messages [s wall].
    diagnostics_warn_hold: level WARN this long after a refused input [s wall].
    max_clock_jump, clock_resync_count: the sensor stamps' timeline and /clock
        (wheelleg_ros.sim_clock.SimClockConfig: max_jump, resync_count).
    plan_limits: what a received plan may ask, see PlanLimits.
    stop: the controlled stop and the resume's bounds, see StopConfig.
    publish_tf: publish /tf and /tf_static (module docstring).
    tf_rate: /tf rate [Hz of sim time]: the ticks whose stamp crosses a multiple of
        1 / tf_rate.
    frame_prefix: put before every frame name (e.g. "robot1/"), as robot_state_publisher's.
    odom_frame: REP-105's odometry frame (unprefixed), as the simulator's odom_frame.
    gravity, ground_friction, envelope: the shared settings (config/robot.yaml) the
        controller's derived values come from (controller_parameters.py).
    controller: the controller core's parameters, see ControllerConfig (the file's
        design block and 0 = derived from robot_description: controller_parameters.py).
    """

    require_reference: bool
    stale_timeout: float
    safe_damping: float = shared_field("safe_damping")
    publish_effort_array: bool
    status_rate: float
    reference_frame: str = shared_field("reference_frame")
    publisher_depth: int
    attribute_plans: bool
    planner_timeout: float
    graph_period: float
    diagnostics_period: float
    diagnostics_warn_hold: float
    max_clock_jump: float
    clock_resync_count: int
    plan_limits: PlanLimitsParameters  # type: ignore[valid-type]  (0 = derived)
    stop: StopParameters  # type: ignore[valid-type]
    publish_tf: bool
    tf_rate: float
    frame_prefix: str
    odom_frame: str = shared_field("odom_frame")
    gravity: float = shared_field("gravity")
    ground_friction: float = shared_field("ground_friction")
    envelope: EnvelopeSettings
    controller: ControllerParameters  # type: ignore[valid-type]  (design; 0 = derived)

    def __post_init__(self) -> None:
        for name in ("stale_timeout", "safe_damping", "status_rate", "planner_timeout",
                     "diagnostics_warn_hold"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        for name in ("graph_period", "diagnostics_period"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if not (self.tf_rate > 0.0 and math.isfinite(self.tf_rate)):
            raise ValueError(f"tf_rate must be finite and > 0 Hz, got {self.tf_rate}")
        if not self.odom_frame:
            raise ValueError("odom_frame must not be empty")
        if not self.publisher_depth >= 1:
            raise ValueError(f"publisher_depth must be >= 1, got {self.publisher_depth}")
        _ = self.sim_clock  # its own checks raise ValueError

    @property
    def sim_clock(self) -> SimClockConfig:
        return SimClockConfig(max_jump=self.max_clock_jump, resync_count=self.clock_resync_count)


class SensorFault(ValueError):
    """A sensor message the controller cannot use: ``topic``, ``kind``, reason."""

    def __init__(self, topic: str, kind: str, reason: str) -> None:
        super().__init__(reason)
        self.topic, self.kind = topic, kind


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


def sample_of(msg: BodyReference) -> BodyReferenceSample:
    """The BodyReferenceSample of a BodyReference message (ValueError: unknown phase)."""
    return BodyReferenceSample(
        Phase(msg.phase), msg.phase_elapsed, msg.torso_height, msg.torso_vertical_velocity,
        msg.torso_vertical_acceleration, msg.forward_speed, msg.forward_acceleration,
        msg.roll, msg.pitch, msg.yaw_rate, msg.wheel_position.x, msg.wheel_position.z,
        msg.wheel_velocity.x, msg.wheel_velocity.z)


class ControllerNode(Node):
    """Thin ROS glue around :class:`WholeBodyController` and :class:`ReferenceSupervisor`."""

    def __init__(self) -> None:
        super().__init__("controller")
        self.config = declare_config(self, ControllerNodeConfig, "controller parameters")
        self.controller: WholeBodyController | None = None
        self.supervisor: ReferenceSupervisor | None = None
        self.faults = InputFaults()
        self.state_gate = ClockGate(self.config.sim_clock)  # joint_states stamps
        self.imu_gate = ClockGate(self.config.sim_clock)
        self.state: tuple[int, JointState] | None = None  # newest joint state (stamp, msg)
        self.imu: tuple[int, Imu] | None = None  # newest IMU sample
        self.last_tick_ns = -1  # stamp of the last state answered
        self.skipped_states = 0
        self.held = False  # balancing in place before any plan
        rate = self.config.status_rate
        self.status_period_ns = round(1e9 / rate) if rate > 0 else 0
        self.last_state_wall = time.monotonic()
        self.seen_state = False
        self.stale = False
        self.last_refusal: tuple[float, str] = (-math.inf, "")  # (wall, what)
        self.force_status = False  # the next tick gets a wbc/status whatever the rate
        self.status_note = ""  # a refusal for the next wbc/status
        self.graph_problems: dict[str, str] = {}  # topic -> the publishers, if > 1
        self.publisher_names: dict[str, str] = {}
        self.last_graph_wall = -math.inf
        self.last_diag_wall = -math.inf
        self.last_diag_level = OK
        depth = QoSProfile(depth=self.config.publisher_depth,
                           reliability=ReliabilityPolicy.RELIABLE)
        self.pub_cmd = self.create_publisher(JointState, "joint_commands", depth)
        self.pub_status = self.create_publisher(WbcStatus, "wbc/status", depth)
        self.pub_array = (self.create_publisher(Float64MultiArray, "effort_commands", depth)
                          if self.config.publish_effort_array else None)
        self.pub_diag = self.create_publisher(
            DiagnosticArray, "diagnostics", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self.pub_tf = self.pub_tf_static = None
        self.tf: TfMessages | None = None  # once the description is known
        if self.config.publish_tf and TFMessage is None:
            self.get_logger().error(f"publish_tf: tf2_msgs cannot be imported ({TF_MISSING}; "
                                    "scripts/bootstrap.sh builds it into the venv): no /tf")
        elif self.config.publish_tf:
            self.pub_tf = self.create_publisher(TFMessage, "/tf", TF_QOS)
            self.pub_tf_static = self.create_publisher(TFMessage, "/tf_static", TF_STATIC_QOS)
        self.sim_clock = SimClock(self, self.config.sim_clock, self.faults)
        self.create_subscription(String, "robot_description", self._on_description, LATCHED)
        self.create_subscription(JointState, "joint_states", self._on_state, NEWEST)
        self.create_subscription(Imu, "imu/data", self._on_imu, NEWEST)
        # body_plan with each message's publisher GID where this rclpy allows it (rclpy
        # jazzy's message info has none: wheelleg_ros.gid_inbox takes it through rcl;
        # the node polls it before each tick); else a plain subscription (identity by
        # content, reference_supervisor.py)
        self.plan_inbox = _plan_inbox(self) if self.config.attribute_plans else None
        if self.plan_inbox is None:
            self.create_subscription(BodyPlan, "body_plan", self._on_plan, LATCHED)
            self.get_logger().warning(
                "body_plan: publishers cannot be told apart per message (no GID): plans "
                "are attributed by content")
        self.create_subscription(BodyReference, "body_reference", self._on_reference, LATEST,
                                 raw=True)
        # wall-clock watchdog (stale inputs, graph, diagnostics): not on the sim clock,
        # which stops when the simulator does
        self.create_timer(0.05, self._on_timer,
                          clock=SteadyClock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info("waiting for robot_description")

    # -- refusals -----------------------------------------------------------------------

    def _refuse(self, topic: str, kind: str, reason: str, level: int = WARN,
                note: bool = True) -> None:
        """Count one refused message; one throttled log line; WARN on diagnostics for
        diagnostics_warn_hold and (``note``) on the next wbc/status, with the reason."""
        line = self.faults.refuse(topic, kind, reason)
        self.last_refusal = (time.monotonic(), f"{topic} {kind}: {reason}")
        if note:
            self.status_note = f"refused {topic} ({kind}): {reason}"
            self.force_status = True
        if line is not None:
            if level >= ERROR:
                self.get_logger().error(line)
            else:
                self.get_logger().warning(line)

    def _internal(self, where: str, exc: BaseException) -> None:
        """A callback met something unforeseen: counted as kind 'error', never raised."""
        self._refuse(where, "error", f"{type(exc).__name__}: {exc}", ERROR)

    # -- inputs ---------------------------------------------------------------------

    def _on_description(self, msg: String) -> None:
        if self.controller is not None:
            return
        try:
            c = self.config
            robot = RobotModel.from_urdf(msg.data)
            derived = controller_configs_for(c.controller, c.plan_limits, c.stop, robot,
                                             robot.envelope(c.envelope, c.gravity),
                                             c.ground_friction)
            controller = WholeBodyController(derived.controller, robot)
        except Exception as exc:  # a stranger's text: any parser error
            self._refuse("robot_description", "content", f"cannot use it: {exc}", ERROR)
            return
        self.controller = controller
        self.supervisor = ReferenceSupervisor(derived.plan_limits, derived.stop,
                                              self.config.planner_timeout, controller.robot)
        if self.plan_inbox is not None:
            self.supervisor.crowd_rule = "only the planner's plans (by publisher GID) are taken"
        self.get_logger().info("robot_description received: controlling")
        if self.pub_tf is not None:
            self._start_tf(msg.data)
        self._check_graph(time.monotonic())
        if self._pending_plan is not None:
            self._plan(*self._pending_plan)
        self._try_tick()

    _pending_plan: tuple[BodyPlan, bytes | None] | None = None  # came before the description

    def _start_tf(self, urdf: str) -> None:
        """The URDF's transform tree; /tf_static at once (stamped with the last state
        answered, 0 before any: tf2 takes static transforms at any time)."""
        try:
            self.tf = TfMessages(TfTree(urdf, self.config.frame_prefix),
                                 self.config.odom_frame, self.config.tf_rate, JOINT_NAMES)
        except Exception as exc:  # a URDF the controller uses but tf cannot (a floating joint)
            self.get_logger().error(f"robot_description: no /tf ({exc})")
            return
        static = self.tf.static_message(max(self.last_tick_ns, 0))
        self.pub_tf_static.publish(static)
        names = [t.child_frame_id for t in static.transforms]
        self.get_logger().info(
            f"/tf: {self.tf.tree.frame(self.config.odom_frame)} -> "
            f"{self.tf.tree.frame(self.tf.tree.root_link)} (estimate) and "
            f"{len(self.tf.tree.moving_joints)} joints' links at {self.config.tf_rate:g} Hz "
            f"of sim time; /tf_static: {', '.join(names) or 'none'}")

    def _stamp(self, topic: str, gate: ClockGate, stamp) -> int | None:
        """The stamp [ns] of a sensor message if it is new on that sensor's timeline;
        None (refused and counted, or a repeat) otherwise. An accepted joint state, a
        repeat too (a lockstep simulator republishes its start state while it waits),
        keeps the inputs from going stale."""
        verdict = gate.check(stamp.sec, stamp.nanosec)
        reason = verdict.reason.replace("/clock", f"{topic} stamp").replace(
            "clock moved", "stamps moved").replace("first clock", f"first {topic} stamp")
        if not verdict.accepted:
            self._refuse(topic, verdict.kind, reason)
            return None
        if topic == "joint_states":
            self.last_state_wall = time.monotonic()
            self.seen_state = True
            if self.stale:
                self.stale = False
                self.get_logger().info("joint states back: controlling again")
        if reason:  # a timeline of its own followed
            self.get_logger().warning(f"{topic}: {reason}")
        if verdict.resynced:
            if topic == "joint_states":  # a new timeline: start over on it
                self.last_tick_ns = -1
                if self.controller is not None:
                    self.controller.reset()
                if self.tf is not None:
                    self.tf.reset()
        return verdict.t_ns if verdict.new or verdict.resynced else None

    def _on_state(self, msg: JointState) -> None:
        try:
            stamp = self._stamp("joint_states", self.state_gate, msg.header.stamp)
            if stamp is None or stamp <= self.last_tick_ns:
                return  # answered already (a lockstep simulator republishes its start state)
            if self.state is not None and self.state[0] > self.last_tick_ns:
                self.skipped_states += 1  # newer data came before this one was used
            self.state = (stamp, msg)
            self._try_tick()
        except Exception as exc:
            self._internal("joint_states", exc)

    def _on_imu(self, msg: Imu) -> None:
        try:
            stamp = self._stamp("imu/data", self.imu_gate, msg.header.stamp)
            if stamp is not None and stamp > self.last_tick_ns:
                self.imu = (stamp, msg)
                self._try_tick()
        except Exception as exc:
            self._internal("imu/data", exc)

    def _on_plan(self, msg: BodyPlan) -> None:
        try:
            self._plan(msg)
        except Exception as exc:
            self._internal("body_plan", exc)

    def _poll_plans(self) -> None:
        """Take the plans waiting in the body_plan inbox (with their publisher GIDs)."""
        if self.plan_inbox is None:
            return
        try:
            for msg, gid, error in self.plan_inbox.take():
                if msg is None:
                    self._refuse("body_plan", "structure", error or "not taken")
                    continue
                self._plan(msg, gid)
        except Exception as exc:
            self._internal("body_plan", exc)

    def destroy_node(self) -> None:
        if self.plan_inbox is not None:
            self.plan_inbox.close()  # the raw subscription goes before its node
            self.plan_inbox = None
        super().destroy_node()

    def _plan(self, msg: BodyPlan, gid: bytes | None = None) -> None:
        if self.supervisor is None:
            self._pending_plan = (msg, gid)
            return
        self._pending_plan = None
        sup = self.supervisor
        keeping = (f"keeping revision {sup.planner.revision}" if sup.planner is not None
                   else "no plan yet")
        problem = stamp_problem(msg.header.stamp.sec, msg.header.stamp.nanosec)
        if problem is None:
            problem = non_finite([msg.changed_from], "changed_from")
        if problem is not None:
            self._refuse("body_plan", "stamp", f"revision {msg.revision}: {problem}; {keeping}")
            return
        try:
            plan = plan_from_message(msg)
        except ValueError as exc:
            kind = "non_finite" if "non-finite" in str(exc) else "structure"
            self._refuse("body_plan", kind, f"revision {msg.revision}: {exc}; {keeping}")
            return
        verdict = sup.offer(plan, origin_ns(msg), msg.revision, msg.changed_from,
                            self._graph_publishers("body_plan"), time.monotonic(), gid=gid)
        self._verdict(msg.revision, verdict, keeping)

    def _verdict(self, revision: int, verdict, keeping: str) -> None:
        """Log, count or act on the supervisor's verdict on a plan."""
        if not verdict.accepted:
            if verdict.kind:
                self._refuse("body_plan", verdict.kind,
                             f"revision {revision} refused: {verdict.reason}; {keeping}")
            else:  # kept until the graph names its publisher
                self.get_logger().info(f"body_plan {verdict.reason}")
            return
        if verdict.note:
            self._log(verdict.level, f"body_plan {verdict.note}")
        self._drain()
        self._try_tick()

    def _on_reference(self, data: bytes) -> None:
        """The planner's body_reference: its sign of life (decoded only while stopping)."""
        try:
            sup = self.supervisor
            if sup is None:
                return
            wall = time.monotonic()
            if not sup.needs_reference_content:
                sup.heard(wall)
                return
            msg = deserialize_message(data, BodyReference)
            stamp = msg.header.stamp
            problem = stamp_problem(stamp.sec, stamp.nanosec)
            if problem is not None:
                self._refuse("body_reference", "stamp", problem)
                return
            try:
                sample = sample_of(msg)
            except ValueError as exc:
                self._refuse("body_reference", "content", str(exc))
                return
            sup.heard(wall, sample, stamp.sec * 1_000_000_000 + stamp.nanosec)
        except Exception as exc:
            self._internal("body_reference", exc)

    def _on_timer(self) -> None:
        try:
            self._poll_plans()
            wall = time.monotonic()
            if (self.seen_state and self.last_tick_ns >= 0 and not self.stale
                    and wall - self.last_state_wall > self.config.stale_timeout):
                self.stale = True
                self._publish_safe()
            if wall - self.last_graph_wall >= self.config.graph_period:
                self._check_graph(wall)
            level = self._diagnostics_level(wall)[0]
            if wall - self.last_diag_wall >= self.config.diagnostics_period \
                    or level != self.last_diag_level:
                self._publish_diagnostics(wall)
        except Exception as exc:
            self._internal("timer", exc)

    # -- the ROS graph ------------------------------------------------------------------

    def _graph_publishers(self, topic: str) -> list[Endpoint]:
        return [Endpoint.of(i.node_namespace, i.node_name, i.endpoint_gid)
                for i in self.get_publishers_info_by_topic(topic)]

    def _check_graph(self, wall: float) -> None:
        """Count the watched topics' publishers; more than one is an ERROR (logged when
        the set changes)."""
        self.last_graph_wall = wall
        for topic in WATCHED:
            publishers = self._graph_publishers(topic)
            if any(not p.node for p in publishers):  # look again soon for its name
                self.last_graph_wall = min(self.last_graph_wall,
                                           wall - self.config.graph_period + 0.1)
            names = ", ".join(p.node or "(node not known yet)" for p in publishers)
            self.publisher_names[topic] = f"{len(publishers)}: {names}" if publishers else "0"
            if topic == "body_plan" and self.supervisor is not None:
                sup = self.supervisor
                keeping = f"keeping revision {sup.planner.revision if sup.planner else 0}"
                judged = sup.graph(publishers, wall)
                if judged is not None:
                    self._verdict(*judged, keeping)
            if len(publishers) > 1:
                text = f"{len(publishers)} publishers on {topic}: {names}"
                if self.graph_problems.get(topic) != text:
                    self.graph_problems[topic] = text
                    self.force_status = True
                    self.get_logger().error(
                        text + {"body_plan": ": " + (self.supervisor.crowd_rule
                                                     if self.supervisor is not None else
                                                     "the first plan's publisher is the planner"),
                                "body_reference": ": the planner's liveness cannot be told "
                                                  "from a stranger's",
                                }.get(topic, ": messages cannot be told apart"))
            elif topic in self.graph_problems:
                del self.graph_problems[topic]
                self.get_logger().info(f"{topic}: one publisher again ({names or 'none'})")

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
            self._internal("tick", exc)
            self._publish_safe(stamp_ns=stamp, text=f"controller error ({type(exc).__name__}"
                                                    f": {exc}): safe command")

    def _tick(self, stamp: int, state: JointState, imu: Imu) -> None:
        try:
            m = measurements(stamp, state, imu)
        except SensorFault as fault:
            self._refuse(fault.topic, fault.kind, f"{fault}: safe command", ERROR, note=False)
            self._publish_safe(stamp_ns=stamp, text=f"bad sensor input ({fault.topic}: "
                                                    f"{fault}): safe command")
            return
        sup = self.supervisor
        wall = time.monotonic()
        if sup.active is None and sup.planner is None and not self.held:
            self.held = True
            height = self.controller.estimator.update(m).height
            self.controller.estimator.reset()
            sup.hold(height, stamp)
            self.get_logger().info(f"no body_plan: balancing in place at {height:.3f} m")
        reference = sup.reference(stamp, wall)
        self._drain()
        out = self.controller.update(m, reference)
        level, text = self._status_level()
        if out.qp is not None and not out.qp.ok:
            level = max(level, WARN)
            text = _join(f"QP failed (status {out.qp.status}): last solution", text)
            self.force_status = True
        self._publish_torques(out.torques, stamp)
        if self.tf is not None:  # after the command: the simulator waits for that one
            try:
                transforms = self.tf.update(out.estimate, m.q, stamp)
                if transforms is not None:
                    self.pub_tf.publish(transforms)
            except Exception as exc:  # a non-finite estimate: no /tf this time, said
                self._internal("tf", exc)
        if not self._status_due(stamp) and not self.force_status:
            return
        self.force_status = False
        if self.status_note:
            level, text = max(level, WARN), _join(text, self.status_note)
            self.status_note = ""
        support = self.controller.robot.torso_mass * self.controller.config.gravity
        self.pub_status.publish(status_message(out, stamp, level, text or "ok", support,
                                               reference, self.config.reference_frame))

    def _status_level(self) -> tuple[int, str]:
        """(level, message) of the reference and the graph."""
        level, text = self.supervisor.status() if self.supervisor is not None else (OK, "")
        for topic, problem in self.graph_problems.items():
            if topic != "body_plan":  # the supervisor says that one
                level, text = ERROR, _join(text, problem)
        return level, text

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

    def _publish_safe(self, stamp_ns: int | None = None, text: str | None = None) -> None:
        """Safe command (zero wheels, hip/knee damping) and an error status; without
        ``stamp_ns`` (stale inputs) stamped with the last state answered (it answers no
        new state: a lockstep simulator never takes it for one)."""
        if text is None:
            text = f"no joint_states for {self.config.stale_timeout:g} s: safe command"
            self.get_logger().error(text)
        dq = np.zeros(len(JOINT_NAMES))
        last = self.state[1] if stamp_ns is None and self.state is not None else None
        if last is not None and len(last.velocity) == len(JOINT_NAMES) \
                and all(map(math.isfinite, last.velocity)):
            dq = np.asarray(last.velocity, dtype=float)
        stamp_ns = stamp_ns if stamp_ns is not None else max(self.last_tick_ns, 0)
        self._publish_torques(safe_torques(dq, self.config.safe_damping), stamp_ns)
        status = WbcStatus()
        status.header.stamp.sec, status.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        status.level = WbcStatus.LEVEL_ERROR
        status.message = text
        self.pub_status.publish(status)

    # -- diagnostics ----------------------------------------------------------------------

    def _diagnostics_level(self, wall: float) -> tuple[int, str]:
        """The status level and message, WARN for diagnostics_warn_hold after a refusal,
        ERROR while the inputs are stale."""
        level, text = self._status_level()
        since, what = self.last_refusal
        if wall - since <= self.config.diagnostics_warn_hold:
            level = max(level, WARN)
            text = _join(text, f"refused {what}")
        if self.stale:
            level, text = ERROR, _join(f"no joint_states for {self.config.stale_timeout:g} s: "
                                       "safe command", text)
        if self.controller is None:
            level, text = max(level, WARN), _join("waiting for robot_description", text)
        return level, text

    def _publish_diagnostics(self, wall: float) -> None:
        self.last_diag_wall = wall
        level, text = self._diagnostics_level(wall)
        self.last_diag_level = level
        sup = self.supervisor
        values: dict[str, object] = {
            "level": _LEVEL_NAMES[level],
            "last_tick": f"{max(self.last_tick_ns, 0) * 1e-9:.3f}",  # [s of sim time]
            "mode": sup.mode.name.lower() if sup is not None else "waiting for robot_description",
            "plan_revision": sup.planner.revision if sup is not None and sup.planner else 0,
            "planner": (sup.planner_id.node or "(node not known yet)")
            if sup is not None and sup.planner_id is not None else "",
            "planner_silent": (sup.silence(max(self.last_tick_ns, 0), wall) or "no")
            if sup is not None else "no",
            "body_reference_max_gap": (f"{sup.max_gap[0]:.3f} s wall, {sup.max_gap[1]:.3f} s sim"
                                       if sup is not None else ""),
            "controlled_stops": sup.stops if sup is not None else 0,
            "resumes": sup.resumes if sup is not None else 0,
            "late_plans": sup.late_plans if sup is not None else 0,
            "skipped_states": self.skipped_states,
            "refused_total": self.faults.total,
        }
        values.update({f"{topic} publishers": names
                       for topic, names in self.publisher_names.items()})
        values.update({f"refused {key}": count for key, count in self.faults.totals().items()})
        values.update({f"last refused {key}": reason
                       for key, reason in self.faults.last_reasons().items()})
        status = DiagnosticStatus(name=self.get_name(), hardware_id="wheelleg_control",
                                  level=bytes([level]), message=text or "ok",
                                  values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(max(self.last_tick_ns, 0),
                                                                1_000_000_000)
        self.pub_diag.publish(msg)

    # -- logging ------------------------------------------------------------------------

    def _drain(self) -> None:
        """Log the supervisor's events (mode changes: rare, not throttled)."""
        sup = self.supervisor
        if sup is None or not sup.events:
            return
        for level, text in sup.events:
            self._log(level, text)
        sup.events.clear()
        self.force_status = True

    def _log(self, level: int, text: str) -> None:
        logger = self.get_logger()
        if level >= ERROR:
            logger.error(text)
        elif level == WARN:
            logger.warning(text)
        else:
            logger.info(text)


def _plan_inbox(node: Node):
    """The body_plan subscription with publisher GIDs (wheelleg_ros.gid_inbox), or
    None where it cannot be made (that package absent, another librcl)."""
    try:
        from wheelleg_ros.gid_inbox import CommandInbox
    except ImportError:
        return None
    inbox = CommandInbox(node, BodyPlan, "body_plan", LATCHED)
    if not inbox.attributable:
        inbox.close()
        return None
    return inbox


def _join(*parts: str) -> str:
    return "; ".join(p for p in parts if p)


def measurements(stamp_ns: int, state: JointState, imu: Imu) -> Measurements:
    """Measurements in JOINT_NAMES order; SensorFault says which topic and why not:
    sizes, missing or repeated joints, non-finite values, an IMU without orientation or
    with a non-unit quaternion."""
    names = list(state.name)
    n = len(names)
    if not (len(state.position) == len(state.velocity) == n) or len(state.effort) not in (0, n):
        raise SensorFault("joint_states", "size", (
            f"{n} names, {len(state.position)} positions, {len(state.velocity)} velocities, "
            f"{len(state.effort)} efforts (need as many positions and velocities as names, "
            "efforts too or none)"))
    q, dq = np.array(state.position, dtype=float), np.array(state.velocity, dtype=float)
    tau = np.array(state.effort, dtype=float) if len(state.effort) == n else np.zeros(n)
    if names != _NAMES:  # not the simulator's order: pick the joints by name
        missing = [name for name in JOINT_NAMES if names.count(name) != 1]
        if missing:
            raise SensorFault("joint_states", "names",
                              f"joint(s) {missing} missing or repeated in {names}")
        index = [names.index(name) for name in JOINT_NAMES]
        q, dq, tau = q[index], dq[index], tau[index]
    problem = (non_finite(q.tolist(), "joint position") or non_finite(dq.tolist(), "joint velocity")
               or non_finite(tau.tolist(), "joint effort"))
    if problem is not None:
        raise SensorFault("joint_states", "non_finite", problem)
    o, w, a = imu.orientation, imu.angular_velocity, imu.linear_acceleration
    quat = (o.x, o.y, o.z, o.w)
    rate, force = (w.x, w.y, w.z), (a.x, a.y, a.z)
    problem = (non_finite(quat, "IMU orientation") or non_finite(rate, "IMU angular velocity")
               or non_finite(force, "IMU linear acceleration"))
    if problem is not None:
        raise SensorFault("imu/data", "non_finite", problem)
    if imu.orientation_covariance[0] == -1.0:
        raise SensorFault("imu/data", "orientation",
                          "no orientation (orientation_covariance[0] = -1, REP-145)")
    norm = math.sqrt(sum(c * c for c in quat))
    if abs(norm - 1.0) > 1e-3:
        raise SensorFault("imu/data", "quaternion",
                          f"orientation is not a unit quaternion (norm {norm:.6g})")
    return Measurements(time=stamp_ns * 1e-9, q=q, dq=dq, tau=tau, orientation=np.array(quat),
                        angular_velocity=np.array(rate), specific_force=np.array(force))


def main(args: list[str] | None = None) -> int:
    """Entry point: ``controller_node --ros-args --params-file config/controller.yaml``."""
    return run_node(ControllerNode, "controller", __doc__, args)


if __name__ == "__main__":
    sys.exit(main())
