"""Controller node: the whole-body torque controller on DDS.

Subscribes ``joint_states`` and ``imu/data`` (the sensors), ``body_plan`` (the planner's
references as piecewise cubics, transient local), ``body_reference`` (the planner's
sampled references: only as its sign of life) and ``robot_description`` (the URDF,
transient local). For the newest state whose joint state and IMU sample (same stamp)
are both in, it samples the tracked reference at that stamp, runs one tick and
publishes one ``joint_commands`` (sensor_msgs/JointState, effort by name, stamped with
the state it answers: what the simulator's lockstep waits for, and what a free-running
simulator counts as fresh) and one ``wbc/status`` (wheelleg_msgs/WbcStatus, with the
reference it tracked and a level and message); ``odom`` (nav_msgs/Odometry, frame
``odom_frame``, child ``base_frame``, at ``odom_rate`` of sim time: the robot's own
dead-reckoned pose and its twist in base_link, with the covariances of the ``odom.*``
error model, as diff_drive_controller's odom); optionally ``effort_commands``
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
sizes, missing joints, a non-unit quaternion, a plan that fails decoding / plan_check /
the planner's identity) is counted per topic and kind (wheelleg_common.input_faults),
logged in one throttled line with the reason, reported on ``diagnostics`` and in
``wbc/status`` (level WARN, or ERROR where a sensor state was answered with the safe
command), and the node goes on. Which plans are tracked, the controlled stop when the
planner is silent for ``planner_timeout`` and the resume without a step:
reference_supervisor.py. More than one publisher on ``body_plan``, ``body_reference``,
``joint_states`` or ``imu/data`` (the ROS graph, checked every ``graph_period`` s of
wall time) is an ERROR naming the nodes. With ``use_sim_time`` the node's /clock goes
through wheelleg_ros.sim_clock (the controller itself works from the states' stamps).
Every decision is wheelleg_control.controller_session's; this node converts and
publishes. Parameters: ``config/controller.yaml``.

With ``publish_tf``: ``/tf`` (tf2_msgs/TFMessage, at ``tf_rate`` of sim time, stamped
with the state's stamp) carries REP-105's ``odom -> base_link`` from the robot's own
estimate (x, y dead-reckoned, the estimated height and attitude; ground truth stays on
the simulator's ``ground_truth/odom``) and each moving joint's link transform from the
joint states (robot_state_publisher's job); ``/tf_static`` (transient local, depth 1,
as tf2_ros's StaticTransformBroadcaster) the fixed joints', once the description is
known. Every frame gets ``frame_prefix`` (tf_frames.py, wheelleg_description.tf_tree).
"""

from __future__ import annotations

import sys
from typing import Iterator

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.clock import Clock as SteadyClock, ClockType
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64, Float64MultiArray, String
from wheelleg_msgs.msg import BodyPlan, BodyReference, WbcStatus

from wheelleg_common.levels import ERROR, WARN
from wheelleg_control.controller_session import ControllerSession
from wheelleg_control.controller_status import DiagnosticsReport, TickStatus
from wheelleg_control.node_config import ControllerNodeConfig  # noqa: F401 (declared here)
from wheelleg_common.plan_reading import PlanReading
from wheelleg_control.reference_supervisor import Endpoint
from wheelleg_control.robot_odometry import OdomSample
from wheelleg_control.ros.messages import (command_message, endpoints, imu_reading,
                                           joint_reading, odom_message, reference_reading,
                                           status_message)
from wheelleg_ros.plan_message import plan_reading
from wheelleg_description.tf_tree import Transform
from wheelleg_ros import qos
from wheelleg_ros.diagnostics import diagnostic_array
from wheelleg_ros.node_runner import run_node
from wheelleg_ros.parameters import declare_config
from wheelleg_ros.sim_clock import SimClock

try:  # tf2_msgs: a full install's, or built into the venv by scripts/bootstrap.sh
    from tf2_msgs.msg import TFMessage

    from wheelleg_control.ros.tf_publisher import TfMessages
except ImportError as _tf_error:  # the node runs on without /tf and says why
    TFMessage = TfMessages = None
    TF_MISSING = f"{_tf_error}"
else:
    TF_MISSING = ""

#: Sensors: reliable (a lockstep simulator waits for every answer) but only the newest
#: sample is kept, so that a slow tick never leaves a queue of old states behind it.
NEWEST = qos.reliable(1)
#: body_reference: only its arrival matters (best effort, newest only).
LATEST = qos.best_effort(1)
LATCHED = qos.transient_local(1)


class ControllerNode(Node):
    """ROS glue around :class:`ControllerSession` (its :class:`SessionOutputs`)."""

    def __init__(self, **node_options: object) -> None:
        super().__init__("controller", **node_options)  # options: a container's cli_args
        self.config = declare_config(self, ControllerNodeConfig, "controller parameters")
        c = self.config
        depth = qos.reliable(c.publisher_depth)
        self.pub_cmd = self.create_publisher(JointState, "joint_commands", depth)
        self.pub_status = self.create_publisher(WbcStatus, "wbc/status", depth)
        self.pub_array = (self.create_publisher(Float64MultiArray, "effort_commands", depth)
                          if c.publish_effort_array else None)
        self.pub_diag = self.create_publisher(DiagnosticArray, "diagnostics", qos.reliable(10))
        self.pub_odom = self.create_publisher(Odometry, "odom", qos.reliable(10))
        self.pub_payload = self.create_publisher(Float64, "payload_estimate",
                                                 qos.transient_local(1))
        self.odom_msg = Odometry()
        self.odom_msg.header.frame_id = c.frame_prefix + c.odom_frame
        self.odom_msg.child_frame_id = c.frame_prefix + c.base_frame
        self.pub_tf = self.pub_tf_static = None
        self.tf = TfMessages() if TfMessages is not None else None
        if c.publish_tf and TFMessage is None:
            self.get_logger().error(f"publish_tf: tf2_msgs cannot be imported ({TF_MISSING}; "
                                    "scripts/bootstrap.sh builds it into the venv): no /tf")
        elif c.publish_tf:
            self.pub_tf = self.create_publisher(TFMessage, "/tf", qos.TF)
            self.pub_tf_static = self.create_publisher(TFMessage, "/tf_static", qos.TF_STATIC)
        # body_plan with each message's publisher GID where this rclpy allows it (rclpy
        # jazzy's message info has none: wheelleg_ros.gid_inbox takes it through rcl;
        # the session polls it before each tick); else a plain subscription (identity by
        # content, reference_supervisor.py)
        self.plan_inbox = _plan_inbox(self) if c.attribute_plans else None
        self.session = ControllerSession(c, self, attributed=self.plan_inbox is not None,
                                         publish_tf=self.pub_tf is not None)
        self.sim_clock = SimClock(self, c.sim_clock, self.session.faults)
        self.create_subscription(String, "robot_description", self._on_description, LATCHED)
        self.create_subscription(JointState, "joint_states", self._on_state, NEWEST)
        self.create_subscription(Imu, "imu/data", self._on_imu, NEWEST)
        if self.plan_inbox is None:
            self.create_subscription(BodyPlan, "body_plan", self._on_plan, LATCHED)
            self.get_logger().warning(
                "body_plan: publishers cannot be told apart per message (no GID): plans "
                "are attributed by content")
        self.create_subscription(BodyReference, "body_reference", self._on_reference, LATEST,
                                 raw=True)
        # wall-clock watchdog (stale inputs, graph, diagnostics): not on the sim clock,
        # which stops when the simulator does
        self.create_timer(0.05, self.session.on_timer,
                          clock=SteadyClock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info("waiting for robot_description")

    # -- inputs -----------------------------------------------------------------------

    def _on_description(self, msg: String) -> None:
        self.session.on_description(msg.data)

    def _on_state(self, msg: JointState) -> None:
        stamp = msg.header.stamp
        self.session.on_state(stamp.sec, stamp.nanosec, joint_reading(msg))

    def _on_imu(self, msg: Imu) -> None:
        stamp = msg.header.stamp
        self.session.on_imu(stamp.sec, stamp.nanosec, imu_reading(msg))

    def _on_plan(self, msg: BodyPlan) -> None:
        self.session.on_plan(plan_reading(msg))

    def _on_reference(self, data: bytes) -> None:
        """The planner's body_reference: its sign of life (decoded only while stopping)."""
        try:
            if not self.session.wants_reference_content:
                self.session.on_reference()
                return
            self.session.on_reference(reference_reading(deserialize_message(data, BodyReference)))
        except Exception as exc:
            self.session.internal("body_reference", exc)

    def take_plans(self) -> Iterator[tuple[PlanReading | None, str]]:
        """The plans waiting in the body_plan inbox, with their publisher GIDs."""
        if self.plan_inbox is None:
            return
        for msg, gid, error in self.plan_inbox.take():
            yield (plan_reading(msg, gid) if msg is not None else None), error or ""

    def graph_publishers(self, topic: str) -> list[Endpoint]:
        return endpoints(self.get_publishers_info_by_topic(topic))

    # -- outputs ----------------------------------------------------------------------

    def publish_command(self, stamp_ns: int, torques: np.ndarray) -> None:
        cmd = command_message(stamp_ns, torques)
        self.pub_cmd.publish(cmd)
        if self.pub_array is not None:
            self.pub_array.publish(Float64MultiArray(data=cmd.effort))

    def publish_transforms(self, transforms: list[Transform], stamp_ns: int) -> None:
        self.pub_tf.publish(self.tf.message(transforms, stamp_ns))

    def publish_static_transforms(self, transforms: list[Transform], stamp_ns: int) -> None:
        self.pub_tf_static.publish(self.tf.static_message(transforms, stamp_ns))

    def publish_odom(self, sample: OdomSample) -> None:
        self.pub_odom.publish(odom_message(self.odom_msg, sample))

    def publish_payload(self, mass: float) -> None:
        self.pub_payload.publish(Float64(data=float(mass)))

    def publish_status(self, status: TickStatus) -> None:
        self.pub_status.publish(status_message(status, self.config.reference_frame))

    def publish_diagnostics(self, report: DiagnosticsReport) -> None:
        self.pub_diag.publish(diagnostic_array(self.get_name(), "wheelleg_control",
                                               report.level, report.message, report.values,
                                               report.stamp_ns))

    def say(self, level: int, text: str) -> None:
        logger = self.get_logger()
        if level >= ERROR:
            logger.error(text)
        elif level == WARN:
            logger.warning(text)
        else:
            logger.info(text)

    def destroy_node(self) -> None:
        if self.plan_inbox is not None:
            self.plan_inbox.close()  # the raw subscription goes before its node
            self.plan_inbox = None
        super().destroy_node()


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


def main(args: list[str] | None = None) -> int:
    """Entry point: ``controller_node --ros-args --params-file config/controller.yaml``."""
    return run_node(ControllerNode, "controller", __doc__, args)


if __name__ == "__main__":
    sys.exit(main())
