"""The controller node's message conversions: messages in -> the session's plain values,
the session's outputs -> messages (joint_commands, wbc/status, odom)."""

from __future__ import annotations

import array

import numpy as np
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState
from wheelleg_msgs.msg import BodyReference, WbcStatus

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.reference import Phase
from wheelleg_control.controller_status import TickStatus
from wheelleg_control.planner_inputs import ReferenceReading
from wheelleg_control.reference_supervisor import Endpoint
from wheelleg_control.robot_odometry import OdomSample
from wheelleg_control.sensor_check import ImuReading, JointReading
from wheelleg_ros.plan_message import reference_message

_NAMES = list(JOINT_NAMES)


def joint_reading(msg: JointState) -> JointReading:
    """A joint state's names, positions, velocities and efforts (not copied)."""
    return JointReading(list(msg.name), msg.position, msg.velocity, msg.effort)


def imu_reading(msg: Imu) -> ImuReading:
    """An IMU sample's orientation, its covariance's first entry, rate and specific force."""
    o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
    return ImuReading((o.x, o.y, o.z, o.w), msg.orientation_covariance[0], (w.x, w.y, w.z),
                      (a.x, a.y, a.z))


def reference_reading(msg: BodyReference) -> ReferenceReading:
    """A body_reference's stamp, phase value and the sample's other fields."""
    return ReferenceReading(msg.header.stamp.sec, msg.header.stamp.nanosec, msg.phase, (
        msg.phase_elapsed, msg.torso_height, msg.torso_vertical_velocity,
        msg.torso_vertical_acceleration, msg.forward_speed, msg.forward_acceleration,
        msg.roll, msg.pitch, msg.yaw_rate, msg.wheel_position.x, msg.wheel_position.z,
        msg.wheel_velocity.x, msg.wheel_velocity.z))


def endpoints(infos) -> list[Endpoint]:
    """The graph's TopicEndpointInfo list as Endpoints."""
    return [Endpoint.of(i.node_namespace, i.node_name, i.endpoint_gid) for i in infos]


def command_message(stamp_ns: int, torques: np.ndarray) -> JointState:
    """joint_commands: effort by name, stamped with the state it answers."""
    cmd = JointState()
    cmd.header.stamp.sec, cmd.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    cmd.name = _NAMES
    cmd.effort = array.array("d", torques)
    return cmd


def status_message(status: TickStatus, frame_id: str) -> WbcStatus:
    """WbcStatus of one tick (the tracked reference in ``frame_id``), or the safe
    command's (header, level and message only)."""
    msg = WbcStatus()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(status.stamp_ns, 1_000_000_000)
    msg.level = status.level
    msg.message = status.message
    out = status.output
    if out is None:
        return msg
    msg.phase = int(out.mode)
    e = out.estimate
    msg.left_contact, msg.right_contact = bool(e.contact[0]), bool(e.contact[1])
    w = out.virtual_wrench
    f, n = msg.virtual_wrench.force, msg.virtual_wrench.torque
    if out.mode != Phase.FLIGHT:
        f.x, f.y, f.z = float(w[0]), float(w[1]), float(w[2]) + status.gravity_support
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
    msg.wheel_clearance = float(status.wheel_clearance)
    msg.payload_mass = float(out.payload_mass)
    reference_message(status.reference, status.stamp_ns, frame_id, msg.reference)
    msg.joint_names = _NAMES
    msg.joint_torques = array.array("d", out.torques)
    return msg


def odom_message(msg: Odometry, sample: OdomSample) -> Odometry:
    """``msg`` (its frame ids set once by the node) filled with ``sample``."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(sample.stamp_ns, 1_000_000_000)
    pose, twist = msg.pose, msg.twist
    p, q = pose.pose.position, pose.pose.orientation
    p.x, p.y, p.z = sample.position
    q.x, q.y, q.z, q.w = sample.orientation
    v, w = twist.twist.linear, twist.twist.angular
    v.x, v.y, v.z = sample.linear
    w.x, w.y, w.z = sample.angular
    pose.covariance = sample.pose_covariance
    twist.covariance = sample.twist_covariance
    return msg
