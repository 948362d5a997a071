"""``plot`` makes the run's figures from a bag, skips (with the reason) those whose
topics are missing, and puts the wheels where the leg kinematics say."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from wheelleg_bag.dict_bag import LATCHED, stamp, write_bag
from wheelleg_eval import series
from wheelleg_eval.bag_cli import main as bag_main
from wheelleg_eval.plot import plot_bag
from wheelleg_bag.reader import Bag
from wheelleg_description.robot_model import RobotModel
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_description.files import urdf_path

ALL = ["fig04_heights", "fig06_attitude", "fig07_speed", "fig08_virtual_wrench",
       "fig09_leg_wrenches", "fig10_qp", "fig11_joint_torques", "fig12_flight_pitch"]
HEIGHT = 0.85  # torso CoM [m]
WHEEL_X = 0.032  # axle ahead of the hip [m]


def _run(folder: Path, with_controller: bool) -> None:
    """200 steps of a robot standing still, level, at HEIGHT, wheels on the ground."""
    urdf = urdf_path().read_text()
    hip, knee, _ = RobotModel.from_urdf(urdf).stance_joint_angles(HEIGHT, WHEEL_X)
    rows = [("/robot_description", "std_msgs/msg/String", 1, {"data": urdf})]
    for k in range(200):
        t, header = 10 + k, {"header": {"stamp": stamp(k * 2_000_000)}}
        rows.append(("/ground_truth/odom", "nav_msgs/msg/Odometry", t, {
            **header, "pose": {"pose": {"position": {"z": HEIGHT}, "orientation": {"w": 1.0}}},
            "twist": {"twist": {"linear": {"x": 0.5}}}}))
        angles = {"left_hip": hip, "right_hip": hip, "left_knee": knee, "right_knee": knee}
        rows.append(("/joint_states", "sensor_msgs/msg/JointState", t, {
            **header, "name": list(JOINT_NAMES), "position": [angles.get(n, 0.0) for n in JOINT_NAMES],
            "velocity": [0.0] * 6, "effort": [float(i) for i in range(6)]}))
        if with_controller:
            phase = 2 if 80 <= k < 120 else 0
            rows.append(("/body_reference", "wheelleg_msgs/msg/BodyReference", t, {
                **header, "phase": phase, "torso_height": HEIGHT, "forward_speed": 0.5}))
            rows.append(("/wbc/status", "wheelleg_msgs/msg/WbcStatus", t, {
                **header, "phase": phase, "virtual_wrench": {"force": {"z": 500.0}},
                "right_leg_wrench": [0.0, 250.0, 0.0], "left_leg_wrench": [0.0, 250.0, 0.0],
                "qp_iterations": 3, "qp_solve_time": 2e-5}))
    write_bag(folder, rows, qos={"/robot_description": LATCHED})


def test_all_figures_from_a_full_run(tmp_path: Path):
    """With odometry, joint states, reference and controller status every figure is drawn."""
    _run(tmp_path / "full", with_controller=True)
    report = plot_bag(tmp_path / "full", tmp_path / "plots")
    assert report.skipped == {}
    assert [p.stem for p in report.written] == ALL
    for path in report.written:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def test_missing_topics_are_skipped_with_a_reason(tmp_path: Path, capsys):
    """Without planner and controller topics, the controller figures are skipped and the
    command line says why; the others are drawn."""
    _run(tmp_path / "sim_only", with_controller=False)
    assert bag_main(["plot", str(tmp_path / "sim_only")]) == 0
    out = capsys.readouterr().out
    assert "skipped fig08_virtual_wrench: not in the bag: wbc/status" in out
    assert "skipped fig12_flight_pitch" in out
    written = sorted(p.stem for p in (tmp_path / "sim_only" / "plots").glob("*.png"))
    assert written == ["fig04_heights", "fig06_attitude", "fig07_speed", "fig11_joint_torques"]


def test_wheel_heights_from_kinematics(tmp_path: Path):
    """Standing at the stance angles for HEIGHT, both wheel bottoms are at z = 0 and the
    forward speed is the body x speed."""
    _run(tmp_path / "stand", with_controller=False)
    with Bag(tmp_path / "stand") as bag:
        odom, joints = series.odometry(bag), series.joint_states(bag)
        robot_model = RobotModel.from_urdf(series.robot_description(bag))
    wheels = series.wheel_heights(odom, joints, robot_model)
    assert len(wheels.t) == 200
    for side in ("left", "right"):
        assert wheels[side] == pytest.approx(0.0, abs=1e-9)
    assert odom["forward_speed"] == pytest.approx(0.5)
    assert math.isclose(odom.t[-1], 199 * 0.002)
