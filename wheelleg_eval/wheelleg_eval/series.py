"""Time series of a wheelleg run, decoded from its bag (no rclpy, no matplotlib).

Times are the messages' header stamps in sim time [s]. Each loader takes the robot's
``namespace`` (``robot2`` or ``/robot2``; None: the bag's only robot, see
:func:`wheelleg_bag.robots.choose_namespace`, which raises NamespaceError for a bag of
several robots) and reads exactly ``<namespace>/<topic>`` (``/robot2/ground_truth/odom``;
``/ground_truth/odom`` for a robot in the root namespace): never another robot's topic.
Each loader returns None when its topic is not in the bag.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wheelleg_bag import robots
from wheelleg_bag.reader import Bag
from wheelleg_description.robot_model import RobotModel
from wheelleg_common.joints import LEG_SIDES
from wheelleg_common.rotations import quat_to_matrix, quat_to_rpy

ODOM = "ground_truth/odom"
JOINTS = "joint_states"
REFERENCE = "body_reference"
WBC = "wbc/status"
DESCRIPTION = "robot_description"
LEVEL_ERROR = 2  # wheelleg_msgs/WbcStatus.LEVEL_ERROR (decoded messages carry no constants)


@dataclass(frozen=True)
class Series:
    """Samples of named quantities at times ``t`` [s]; ``columns[name]`` has len(t) rows."""

    topic: str
    t: np.ndarray
    columns: dict[str, np.ndarray]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]


def namespace(bag: Bag, ns: str | None = None) -> str:
    """The robot namespace the loaders read for ``ns`` (see the module docstring)."""
    return robots.choose_namespace(bag.topics, ns)


def find_topic(bag: Bag, name: str, ns: str | None = None, root_fallback: bool = False
               ) -> str | None:
    """The bag topic ``name`` (relative) of the robot in ``ns`` (None: the bag's only
    robot), exactly ``<ns>/<name>``, else None; ``root_fallback``: the root ``/<name>``
    when the robot has none (the simulator's ``/diagnostics``)."""
    topic = robots.join(namespace(bag, ns), name)
    if topic in bag.topics:
        return topic
    root = robots.join(robots.ROOT, name)
    return root if root_fallback and root in bag.topics else None


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _load(bag: Bag, name: str, row, keep=None, ns: str | None = None) -> Series | None:
    """The messages of the robot's topic ``name`` (those ``keep(msg)`` accepts)."""
    topic = find_topic(bag, name, ns)
    if topic is None:
        return None
    times, rows = [], []
    for _, _, msg in bag.decoded([topic]):
        if keep is not None and not keep(msg):
            continue
        times.append(_stamp(msg))
        rows.append(row(msg))
    if not rows:
        return None
    columns = {name: np.array([r[name] for r in rows]) for name in rows[0]}
    return Series(topic, np.array(times), columns)


def odometry(bag: Bag, ns: str | None = None) -> Series | None:
    """Ground truth: position x/y/z [m], quaternion qx..qw, roll/pitch/yaw [rad],
    forward speed along the heading [m/s], base-frame velocity vx/vy/vz [m/s]."""

    def row(msg) -> dict[str, float]:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        quat = np.array([q.x, q.y, q.z, q.w])
        roll, pitch, yaw = quat_to_rpy(quat)
        v = msg.twist.twist.linear
        world = quat_to_matrix(quat) @ np.array([v.x, v.y, v.z])
        return {
            "x": p.x, "y": p.y, "z": p.z, "qx": q.x, "qy": q.y, "qz": q.z, "qw": q.w,
            "roll": roll, "pitch": pitch, "yaw": yaw,
            "forward_speed": float(world[0] * np.cos(yaw) + world[1] * np.sin(yaw)),
        }

    return _load(bag, ODOM, row, ns=ns)


def joint_states(bag: Bag, ns: str | None = None) -> Series | None:
    """``<joint>.position`` [rad] and ``<joint>.effort`` [N m] of every joint."""

    def row(msg) -> dict[str, float]:
        out = {}
        for i, name in enumerate(msg.name):
            out[f"{name}.position"] = msg.position[i] if i < len(msg.position) else np.nan
            out[f"{name}.effort"] = msg.effort[i] if i < len(msg.effort) else np.nan
        return out

    return _load(bag, JOINTS, row, ns=ns)


def body_reference(bag: Bag, ns: str | None = None) -> Series | None:
    """Planner reference: phase, torso_height [m], forward_speed [m/s], pitch [rad]."""
    return _load(bag, REFERENCE, lambda m: {
        "phase": m.phase, "torso_height": m.torso_height,
        "forward_speed": m.forward_speed, "pitch": m.pitch,
    }, ns=ns)


def wbc_status(bag: Bag, ns: str | None = None) -> Series | None:
    """Controller: virtual wrench Fx..Nz [N, N m], leg wrenches right_/left_ fx, fz,
    ny [N, N m], QP status, iterations, solve time [s], phase, estimated pitch [rad]."""

    def row(m) -> dict[str, float]:
        f, n = m.virtual_wrench.force, m.virtual_wrench.torque
        out = {"Fx": f.x, "Fy": f.y, "Fz": f.z, "Nx": n.x, "Ny": n.y, "Nz": n.z,
               "qp_status": m.qp_status, "qp_iterations": m.qp_iterations,
               "qp_solve_time": m.qp_solve_time, "phase": m.phase, "pitch": m.pitch}
        for side, w in (("right", m.right_leg_wrench), ("left", m.left_leg_wrench)):
            for key, value in zip(("fx", "fz", "ny"), w):
                out[f"{side}_{key}"] = value
        return out

    return _load(bag, WBC, row, keep=tick_status(), ns=ns)


def tick_status():
    """A ``keep`` for wbc/status: the statuses of controller ticks only. A safe-command
    status sent because the inputs stopped (stale: at the end of every run the simulator
    stops first) answers no state: it is stamped 0, or with the last state answered,
    whose own status came first; so a stamp 0 error and any repeated stamp are left out.
    A safe-command status carries no estimate and no torques (the controller computed
    none): left out too (at status_rate 100 Hz the last state answered may have had no
    status of its own: a stale status then came with a new stamp, mid-flight, and read as
    a stance tick)."""
    seen: set[float] = set()

    def keep(m) -> bool:
        stamp = _stamp(m)
        if stamp in seen or (m.level == LEVEL_ERROR
                             and (stamp <= 0 or len(m.joint_torques) == 0)):
            return False
        seen.add(stamp)
        return True

    return keep


def robot_description(bag: Bag, ns: str | None = None) -> str | None:
    """The URDF text the simulator published for the robot (the root one if the robot
    has none of its own), if recorded."""
    topic = find_topic(bag, DESCRIPTION, ns, root_fallback=True)
    if topic is None:
        return None
    return next((msg.data for _, _, msg in bag.decoded([topic])), None)


def wheel_heights(odom: Series, joints: Series, geometry: RobotModel) -> Series:
    """Height of the lowest point of each wheel above z = 0 [m] (``left``, ``right``) at
    the odometry stamps that also have a joint state: torso pose + planar leg chain
    (every joint a pitch joint about the link's y axis, links along -z at zero angle)."""
    index = {round(t * 1e9): i for i, t in enumerate(joints.t)}
    rows = [(i, index[round(t * 1e9)]) for i, t in enumerate(odom.t) if round(t * 1e9) in index]
    t = np.array([odom.t[i] for i, _ in rows])
    columns = {}
    for k, side in enumerate(LEG_SIDES):
        heights = []
        for i, j in rows:
            axle = np.array(geometry.axle_in_torso(
                k, joints[f"{side}_hip.position"][j], joints[f"{side}_knee.position"][j]))
            rotation = quat_to_matrix([odom["qx"][i], odom["qy"][i], odom["qz"][i], odom["qw"][i]])
            heights.append(odom["z"][i] + (rotation @ axle)[2] - geometry.wheel_radius)
        columns[side] = np.array(heights)
    return Series(joints.topic, t, columns)

