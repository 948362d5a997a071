"""Bags of one or several synthetic robots standing and driving, as a start.sh run
records them (no DDS): per robot ``<ns>/ground_truth/odom``, ``joint_states``,
``imu/data``, ``joint_commands``, ``wbc/status`` (with its tracked reference),
``body_reference``, ``jump_status``, ``robot_description``; global ``/clock`` and a root
``/diagnostics`` with the simulator's deadline totals (one status per robot, named after
it). Each robot has its own speed, height and jump so that a tool that reads another
robot's topic gives another number."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from wheelleg_bag.dict_bag import LATCHED, stamp, write_bag
from wheelleg_description.robot_model import RobotModel
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_description.files import urdf_path

HEIGHT = 0.85  # torso CoM reference [m]
WHEEL_X = 0.032  # axle ahead of the hip [m]
PERIOD_NS = 2_000_000  # 500 Hz
REF_SPEED = 0.5  # [m/s]


@dataclass(frozen=True)
class Robot:
    """One synthetic robot: namespace ("/" = root), its measured forward speed [m/s]
    (the reference is REF_SPEED), its torso height above HEIGHT [m], the H_pt of its one
    accepted jump [m] (0: none), its simulator's fresh periods, the ticks dropped from its
    joint_commands (a recording gap), the topics (relative names) it does not publish."""

    ns: str
    speed: float = REF_SPEED
    height_offset: float = 0.0
    jump: float = 0.0
    fresh: int = 400
    dropped: tuple[int, ...] = ()
    without: tuple[str, ...] = ()


def topic(ns: str, name: str) -> str:
    return ("" if ns == "/" else ns) + "/" + name


def write_robots(folder: Path, robots: list[Robot], ticks: int = 400) -> Path:
    """A bag of ``robots`` over ``ticks`` control periods (0.8 s: the metrics' settling
    is 0.5 s); returns ``folder``."""
    urdf = urdf_path().read_text()
    hip, knee, _ = RobotModel.from_urdf(urdf).stance_joint_angles(HEIGHT, WHEEL_X)
    angles = {"left_hip": hip, "right_hip": hip, "left_knee": knee, "right_knee": knee}
    rows: list = []
    latched = {}
    for r in robots:
        latched[topic(r.ns, "robot_description")] = LATCHED
        rows.append((topic(r.ns, "robot_description"), "std_msgs/msg/String", 1, {"data": urdf}))
        if r.jump:
            rows.append((topic(r.ns, "jump_status"), "wheelleg_msgs/msg/JumpStatus", 2, {
                "header": {"stamp": stamp(0)}, "event": 0, "accepted": True, "jump_id": 1,
                "obstacle_height": r.jump}))
    for k in range(ticks):
        t, header = 10 + k * 10, {"header": {"stamp": stamp(k * PERIOD_NS)}}
        if k % 5 == 0:
            rows.append(("/clock", "rosgraph_msgs/msg/Clock", t, {"clock": stamp(k * PERIOD_NS)}))
        for i, r in enumerate(robots):
            z = HEIGHT + r.height_offset
            rows.append((topic(r.ns, "ground_truth/odom"), "nav_msgs/msg/Odometry", t + i, {
                **header, "pose": {"pose": {"position": {"z": z}, "orientation": {"w": 1.0}}},
                "twist": {"twist": {"linear": {"x": r.speed}}}}))
            rows.append((topic(r.ns, "joint_states"), "sensor_msgs/msg/JointState", t + i, {
                **header, "name": list(JOINT_NAMES),
                "position": [angles.get(n, 0.0) for n in JOINT_NAMES], "velocity": [0.0] * 6,
                "effort": [float(j + 10 * i) for j in range(6)]}))
            rows.append((topic(r.ns, "imu/data"), "sensor_msgs/msg/Imu", t + i,
                         {**header, "orientation": {"w": 1.0}}))
            if k not in r.dropped:
                rows.append((topic(r.ns, "joint_commands"), "sensor_msgs/msg/JointState", t + i,
                             {**header, "name": list(JOINT_NAMES), "effort": [0.0] * 6}))
            reference = {**header, "phase": 0, "torso_height": HEIGHT, "forward_speed": REF_SPEED}
            rows.append((topic(r.ns, "body_reference"), "wheelleg_msgs/msg/BodyReference", t + i,
                         reference))
            rows.append((topic(r.ns, "wbc/status"), "wheelleg_msgs/msg/WbcStatus", t + i, {
                **header, "phase": 0, "virtual_wrench": {"force": {"z": 400.0 + 10 * i}},
                "right_leg_wrench": [0.0, 200.0, 0.0], "left_leg_wrench": [0.0, 200.0, 0.0],
                "qp_iterations": 3, "qp_solve_time": 2e-5 * (i + 1), "reference": reference}))
    rows.append(("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", 10 + ticks * 10, {
        "header": {"stamp": stamp(ticks * PERIOD_NS)},
        "status": [{"name": f"simulator {r.ns}", "hardware_id": "wheelleg_sim", "values": [
            {"key": "periods", "value": str(ticks)}, {"key": "fresh", "value": str(r.fresh)},
            {"key": "late", "value": "0"}, {"key": "safe", "value": str(ticks - r.fresh)},
            {"key": "fresh_ratio", "value": str(r.fresh / ticks)}]} for r in robots]}))
    left_out = {topic(r.ns, name) for r in robots for name in r.without}
    rows = [row for row in rows if row[0] not in left_out]
    rows.sort(key=lambda row: row[2])
    write_bag(folder, rows, qos=latched)
    return folder
