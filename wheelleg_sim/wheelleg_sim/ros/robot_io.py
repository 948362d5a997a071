"""The DDS side of one simulated robot: its sensor topics, its ``joint_commands`` and its
``diagnostics``, around its :class:`wheelleg_sim.command_intake.CommandIntake` (what is
accepted, which command each period gets) and :class:`wheelleg_sim.robot_report.RobotReport`
(what its diagnostics say).

It also takes the robot's ``lockstep_progress`` (std_msgs/Header: the sim time the
robot's planner and scenario player have processed) into the simulator's
:class:`wheelleg_sim.lockstep_peers.PeerBarrier`.

A simulator node hosts one :class:`RobotIO` per robot of its world. Topic names are
``<namespace>/joint_states`` etc., relative to the node's namespace: with the namespace
"" (one robot) exactly the names of a single-robot graph, so that ``--namespace`` (or
``-r __ns:=``) still moves a whole robot; with ``robot1`` ... ``robotN`` one node in the
root namespace serves ``/robot1/joint_states`` ... ``/robotN/joint_states``.
"""

from __future__ import annotations

import array
import time
from typing import Callable

import numpy as np
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Header, String

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.lockstep import PROGRESS_TOPIC
from wheelleg_common.levels import ERROR, OK, WARN
from wheelleg_common.publisher_id import gid_bytes
from wheelleg_common.rotations import quat_to_matrix
from wheelleg_ros.diagnostics import diagnostic_array
from wheelleg_ros.gid_inbox import CommandInbox
from wheelleg_ros.qos import reliable, transient_local
from wheelleg_sim.command_intake import CommandIntake, PeriodCommand, Receipt
from wheelleg_sim.depth_camera import DepthCamera
from wheelleg_sim.ros.camera_io import CameraIO
from wheelleg_sim.commander import Publisher
from wheelleg_sim.lockstep_peers import PeerBarrier
from wheelleg_sim.robot_report import HARDWARE_ID, RobotReport, SimStatus
from wheelleg_sim.sim_config import SimNodeConfig
from wheelleg_sim.world import SimRobot, SimState

#: joint_commands: the main loop takes every waiting command at each turn.
COMMAND_DEPTH = 100
COMMAND_TOPIC = "joint_commands"
#: lockstep_progress: two peers at 100 Hz, taken at each turn of the main loop.
PROGRESS_DEPTH = 100


def _node_name(namespace: str, name: str) -> str:
    return f"{namespace.rstrip('/')}/{name}"


def _f64(values: np.ndarray) -> array.array:
    """A float64[] field value without a per-element Python loop."""
    return array.array("d", np.ascontiguousarray(values, dtype=np.float64).tobytes())


class RobotIO:
    """Topics, commands and diagnostics of one robot of the simulator ``node``.

    ``namespace``: "" for the node's own (one robot), else e.g. "robot2" (no slashes).
    ``frame_prefix``: put before the frame ids (REP-105 ``odom``, ``base_link``,
    ``imu_link``), e.g. "robot2/" (robot_state_publisher's convention), "" for one robot.
    ``sim_status``: the simulator's status now, for the diagnostics; ``peers``: the
    simulator's lockstep peers, this robot's reported as robot ``index``.
    """

    def __init__(self, node: Node, config: SimNodeConfig, robot: SimRobot, namespace: str,
                 frame_prefix: str, urdf_text: str,
                 sim_status: Callable[[], SimStatus], peers: PeerBarrier, index: int) -> None:
        self.node = node
        self.peers, self.index = peers, index
        self.robot = robot
        self.namespace = namespace
        self.config = c = config
        self._sim_status = sim_status
        prefix = f"{namespace}/" if namespace else ""
        #: How log lines and diagnostics name this robot ("" for the only one).
        self.label = f"/{namespace}" if namespace else ""
        # Creation order = publish order: the controller's inputs first. History of
        # publisher_depth: a reliable subscriber (the recorder) may stall that long.
        out = reliable(c.publisher_depth)
        self.pub_joints = node.create_publisher(JointState, prefix + "joint_states", out)
        self.pub_imu = node.create_publisher(Imu, prefix + "imu/data", out)
        self.pub_odom = node.create_publisher(Odometry, prefix + "ground_truth/odom", out)
        self.pub_diag = node.create_publisher(DiagnosticArray, prefix + "diagnostics", out)
        self.pub_description = node.create_publisher(String, prefix + "robot_description",
                                                     transient_local(1))
        self.pub_description.publish(String(data=urdf_text))
        # joint_commands: taken by the main loop itself, with each message's publisher.
        self.command_topic = prefix + COMMAND_TOPIC
        self.inbox = CommandInbox(node, JointState, self.command_topic,
                                  reliable(COMMAND_DEPTH), attribute=c.attribute_commands)
        self.commands = CommandIntake(c, self.command_topic, self.inbox.attributable,
                                      robot.model.effort_limits, self.label)
        self.report = RobotReport(self.commands)
        self.progress_topic = prefix + PROGRESS_TOPIC
        self.progress_inbox = CommandInbox(node, Header, self.progress_topic,
                                           reliable(PROGRESS_DEPTH), attribute=False)
        if c.lockstep:
            base = node.get_namespace().rstrip("/") + (f"/{namespace}" if namespace else "")
            for name in c.expected_peers:
                peers.expect(index, f"{base}/{name}")
        self._init_messages(frame_prefix)
        self.camera: CameraIO | None = None
        if c.camera.enabled:  # the seed: the world's noise seed, one stream per robot
            self.camera = CameraIO(node, DepthCamera(
                c.camera, robot.world.client_id, robot.robot_id,
                seed=robot.world.config.noise_seed * 1000 + index,
                ground_body=None if c.gui else robot.world.ground_id), prefix, frame_prefix,
                c.base_frame)
        if not self.inbox.attributable:
            self.log(WARN, f"{self.command_topic}: publishers cannot be told apart "
                           f"({self.inbox.unattributable_reason}): a second publisher is "
                           "reported, its commands cannot be refused")

    def close(self) -> None:
        """Destroy the raw subscriptions (before the node)."""
        self.inbox.close()
        self.progress_inbox.close()

    # -- logging --------------------------------------------------------------------

    def log(self, level: int, line: str) -> None:
        """One log line at a diagnostic level (rclpy: one severity per call site)."""
        logger = self.node.get_logger()
        line = f"{self.label}: {line}" if self.label else line
        if level >= ERROR:
            logger.error(line)
        elif level == WARN:
            logger.warning(line)
        else:
            logger.info(line)

    def problem(self, text: str, line: str | None = None) -> None:
        """Remember ``text`` for diagnostics; log ``line`` (WARN) and report at once."""
        self.commands.remember(text, time.monotonic())
        if line:
            self.log(WARN, line)
            self.publish_diagnostics(force=True)

    # -- input ----------------------------------------------------------------------

    def take_commands(self, now_ns: int) -> int:
        """Handle every waiting joint_commands message, the current state being of sim
        time ``now_ns`` [ns]; how many."""
        n = 0
        for msg, gid, error in self.inbox.take():
            n += 1
            wall = time.monotonic()
            try:
                if error is not None:
                    self._carry_out(self.commands.refuse("malformed", error, wall), gid)
                else:
                    stamp = msg.header.stamp
                    self._carry_out(self.commands.receive(
                        gid, stamp.sec, stamp.nanosec, msg.name, msg.effort, now_ns, wall), gid)
            except Exception as exc:  # the last line of defence: never raise on input
                self._carry_out(self.commands.refuse(
                    "internal", f"{type(exc).__name__}: {exc}", time.monotonic()), None)
        return n

    def doorbells(self) -> list[tuple[type, str, object]]:
        """(type, topic, QoS) of the subscriptions taken by the main loop itself."""
        return [(JointState, self.command_topic, reliable(COMMAND_DEPTH)),
                (Header, self.progress_topic, reliable(PROGRESS_DEPTH))]

    def take_progress(self) -> int:
        """Take every waiting lockstep_progress report into the peers; how many."""
        n = 0
        for msg, _, error in self.progress_inbox.take():
            n += 1
            if msg is None:
                self.log(WARN, f"{self.progress_topic}: {error}")
                continue
            known = (self.index, msg.frame_id) in self.peers.peers
            peer = self.peers.heard(self.index, msg.frame_id, msg.stamp.sec, msg.stamp.nanosec)
            if not known:
                self._peer_line(peer.name)
        return n

    def _peer_line(self, name: str) -> None:
        if self.config.lockstep:
            self.log(OK, f"lockstep peer {name}: sim time runs at most "
                         f"{self.config.peer_lag:g} s ahead of its progress")

    def _carry_out(self, receipt: Receipt, gid: bytes | None) -> None:
        """Log, report, claim and settle as ``receipt`` says."""
        for level, line in receipt.lines:
            self.log(level, line)
        if receipt.report:
            self.publish_diagnostics(force=True)
        if receipt.claim:
            if gid is not None:
                self.check_graph()  # name the commander (discovery may lag the message)
            line = self.commands.claim(gid)
            if line:
                self.log(OK, line)
        self.commands.settle(receipt)

    def check_graph(self) -> None:
        """Look at the publishers of joint_commands (every graph_check_period)."""
        self.commands.graph_checking(time.monotonic())
        try:
            infos = self.node.get_publishers_info_by_topic(self.command_topic)
        except Exception as exc:  # the context is going down
            self.log(WARN, f"graph check failed: {exc}")
            return
        lines = self.commands.graph_seen([Publisher(_node_name(i.node_namespace, i.node_name),
                                                    gid_bytes(i.endpoint_gid)) for i in infos])
        for level, line in lines:
            self.log(level, line)
        if lines:
            self.publish_diagnostics(force=True)
        try:
            infos = self.node.get_publishers_info_by_topic(self.progress_topic)
        except Exception:  # the context is going down
            return
        for peer in self.peers.graph_seen(
                self.index, [_node_name(i.node_namespace, i.node_name) for i in infos]):
            self._peer_line(peer.name)

    # -- the command of a period ----------------------------------------------------

    def period_command(self, now_ns: int) -> PeriodCommand:
        """The command for the period from the current state (sim time ``now_ns``)."""
        return self.commands.period_command(now_ns, self.robot.state().dq)

    def apply(self, command: PeriodCommand, now_ns: int, wall: float) -> None:
        """Account for and apply ``command`` for the coming control period (stepped at
        ``wall`` [s, monotonic])."""
        said = self.commands.record(command, now_ns, wall)
        if said is not None:
            self.log(*said)
            self.publish_diagnostics(force=True)
        self.robot.apply_torques(command.tau)

    # -- output ---------------------------------------------------------------------

    def publish_state(self, stamp: TimeMsg) -> None:
        """Publish the sensor messages and ground truth of the current state."""
        state = self.robot.state()
        self.pub_joints.publish(self._joint_state(state, stamp))
        self.pub_imu.publish(self._imu(state, stamp))
        self.pub_odom.publish(self._odometry(state, stamp))
        if self.camera is not None:  # after the controller's inputs
            self.camera.publish(stamp.sec * 1_000_000_000 + stamp.nanosec, stamp)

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

    # -- diagnostics ----------------------------------------------------------------

    def publish_diagnostics(self, force: bool = False, final: bool = False) -> None:
        """This robot's status on its ``diagnostics`` (once a wall second, or now), and
        the deadline line to log with it."""
        wall = time.monotonic()
        if not self.report.due(wall, force):
            return
        sim = self._sim_status()
        status = self.report.status(sim, wall, final)
        line = self.report.deadline_line(sim, wall, final)
        if line is not None:
            self.log(*line)
        values = {**status.values, "lockstep_peers": self.peers.describe(self.index),
                  "peer_waits": self.peers.waits,
                  "peer_wait_max": f"{self.peers.wait_max:.4f}"}
        self.pub_diag.publish(diagnostic_array(status.name, HARDWARE_ID, status.level,
                                               status.message, values, sim.now_ns))

    def finish(self) -> None:
        """At exit: the summary lines and one last diagnostics message with the totals."""
        self.log(OK, self.report.deadline_summary())
        self.log(OK, self.report.input_summary())
        if self.config.lockstep:
            self.log(OK, f"lockstep peers: {self.peers.describe(self.index)}; the peers held "
                         f"{self.peers.waits} steps, the longest {self.peers.wait_max:.3f} s")
        try:
            self.publish_diagnostics(force=True, final=True)
            # Give the recorder and other readers the totals before the node goes.
            self.pub_diag.wait_for_all_acked(Duration(seconds=1.0))
        except Exception as exc:  # context already shut down (e.g. a second signal)
            self.log(WARN, f"last diagnostics not published: {exc}")
