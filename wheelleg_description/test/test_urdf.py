"""The URDF against the robot of the paper (sec. 1: 40 kg torso, 0.5 m links, 0.15 m
wheels, 1.35 m fully extended), read with Pinocchio."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio
import pybullet as pb
import pytest

from wheelleg_description.robot_model import RobotModel
from wheelleg_common.joints import JOINT_NAMES, LEG_SIDES
from wheelleg_description.files import urdf_path


@pytest.fixture(scope="module")
def model(urdf_xml: str) -> pinocchio.Model:
    """Pinocchio model of the URDF on a free-flyer base."""
    return pinocchio.buildModelFromXML(urdf_xml, pinocchio.JointModelFreeFlyer())


def _frame(model: pinocchio.Model, name: str) -> int:
    return model.getFrameId(name, pinocchio.FrameType.BODY)


def _configuration(model: pinocchio.Model, angles: dict[str, float]) -> np.ndarray:
    """Neutral configuration (base at the origin, level) with some revolute angles set."""
    q = pinocchio.neutral(model)
    for name, angle in angles.items():
        q[model.idx_qs[model.getJointId(name)]] = angle
    return q


def test_urdf_path_is_the_source_tree_copy() -> None:
    """urdf_path() finds wheelleg_description/urdf/wheelleg.urdf of this checkout."""
    path = urdf_path()
    assert path.is_file()
    assert path.parent.name == "urdf" and path.parent.parent.name == "wheelleg_description"


def test_torso_mass_and_box(robot_model: RobotModel, model: pinocchio.Model) -> None:
    """Torso: 40 kg box 0.20 x 0.30 x 0.20 m with its CoM at the base_link origin."""
    assert robot_model.torso_mass == pytest.approx(40.0)
    assert robot_model.torso_size == pytest.approx((0.20, 0.30, 0.20))
    base = model.inertias[model.getJointId("root_joint")]
    # The IMU link (1 g) is fixed to the torso: Pinocchio lumps it into the base body.
    assert base.mass == pytest.approx(40.0, abs=2e-3)
    assert np.allclose(base.lever, 0.0)


def test_link_masses_and_total(robot_model: RobotModel, model: pinocchio.Model) -> None:
    """Thigh 2 kg, shank 1.5 kg, wheel 2 kg; the total agrees with Pinocchio's."""
    assert (robot_model.thigh_mass, robot_model.shank_mass, robot_model.wheel_mass) == pytest.approx(
        (2.0, 1.5, 2.0)
    )
    assert robot_model.total_mass == pytest.approx(pinocchio.computeTotalMass(model))
    assert robot_model.total_mass == pytest.approx(40.0 + 2 * (2.0 + 1.5 + 2.0), abs=2e-3)
    assert robot_model.wheel_inertia == pytest.approx(0.5 * 2.0 * 0.15**2)


def test_leg_lengths_and_wheel_radius(robot_model: RobotModel, model: pinocchio.Model) -> None:
    """L1 = L2 = 0.5 m along -z of the parent link (Pinocchio joint placements), R = 0.15 m."""
    assert robot_model.thigh_length == pytest.approx(0.5)
    assert robot_model.shank_length == pytest.approx(0.5)
    assert robot_model.wheel_radius == pytest.approx(0.15)
    for side in LEG_SIDES:
        knee = model.jointPlacements[model.getJointId(f"{side}_knee")].translation
        axle = model.jointPlacements[model.getJointId(f"{side}_wheel")].translation
        assert np.allclose(knee, (0.0, 0.0, -0.5)) and np.allclose(axle, (0.0, 0.0, -0.5))


def test_hips_at_the_torso_bottom_edges(robot_model: RobotModel, model: pinocchio.Model) -> None:
    """Hips at (0, +-w/2, -h/2) from the torso CoM, left at y > 0 (forward kinematics)."""
    data = model.createData()
    pinocchio.forwardKinematics(model, data, pinocchio.neutral(model))
    _, w, h = robot_model.torso_size
    for side, sign in zip(LEG_SIDES, (1.0, -1.0)):
        hip = data.oMi[model.getJointId(f"{side}_hip")].translation
        assert np.allclose(hip, (0.0, sign * w / 2, -h / 2))
    assert robot_model.hip_offsets == (
        pytest.approx((0.0, w / 2, -h / 2)),
        pytest.approx((0.0, -w / 2, -h / 2)),
    )


def test_fully_extended_torso_top_at_1_35_m(
    robot_model: RobotModel, model: pinocchio.Model
) -> None:
    """All joints at 0, wheels on the ground: the top of the torso is 1.35 m high.

    Pinocchio places the wheel frames; the ground is R below the axles, the torso top
    h/2 above the base frame.
    """
    data = model.createData()
    pinocchio.framesForwardKinematics(model, data, pinocchio.neutral(model))
    axles = [data.oMf[_frame(model, f"{s}_wheel_link")].translation for s in LEG_SIDES]
    base = data.oMf[_frame(model, "base_link")].translation
    ground = min(axle[2] for axle in axles) - robot_model.wheel_radius
    top = base[2] + robot_model.torso_size[2] / 2
    assert top - ground == pytest.approx(1.35)
    assert all(abs(axle[0]) < 1e-12 for axle in axles)  # straight down


def test_limits_present_and_positive(robot_model: RobotModel, urdf_xml: str) -> None:
    """Every joint has positive effort and speed limits; hip/knee ranges hold the crouch."""
    assert robot_model.effort_limits == (250.0, 400.0, 60.0, 250.0, 400.0, 60.0)
    assert robot_model.velocity_limits == (20.0, 20.0, 60.0, 20.0, 20.0, 60.0)
    for i, name in enumerate(JOINT_NAMES):
        assert robot_model.effort_limits[i] > 0 and robot_model.velocity_limits[i] > 0
        assert robot_model.position_lower[i] < robot_model.position_upper[i]
        if name.endswith("wheel"):
            assert math.isinf(robot_model.position_lower[i]) and math.isinf(robot_model.position_upper[i])
        else:
            assert robot_model.position_lower[i] <= 0.0 <= robot_model.position_upper[i]
    knee = JOINT_NAMES.index("left_knee")
    assert robot_model.position_upper[knee] >= 2.6  # the crouch bends the knee to ~2.6 rad
    crouch_hip = -2.6 / 2  # wheel under the hip, L1 = L2
    assert robot_model.position_lower[JOINT_NAMES.index("left_hip")] <= crouch_hip
    root = ET.fromstring(urdf_xml)
    links = {e.get("name") for e in root.iter("link")}
    joints = {e.get("name") for e in root.iter("joint")}
    assert not links & joints, "links and joints must not share names"


@pytest.mark.parametrize("height", [0.85, 1.0, 0.70])
@pytest.mark.parametrize("wheel_x", [0.0, 0.05, -0.04])
def test_stance_ik_places_the_axle(
    robot_model: RobotModel, model: pinocchio.Model, height: float, wheel_x: float
) -> None:
    """stance_joint_angles puts the axle wheel_x ahead of the hip and the torso CoM at the
    requested height above the ground, with the knee forward of the hip-axle line."""
    hip, knee, wheel = robot_model.stance_joint_angles(height, wheel_x)
    assert wheel == 0.0 and hip < 0.0 < knee
    angles = {f"{s}_{j}": a for s in LEG_SIDES for j, a in (("hip", hip), ("knee", knee))}
    data = model.createData()
    pinocchio.framesForwardKinematics(model, data, _configuration(model, angles))
    for side in LEG_SIDES:
        hip_pos = data.oMi[model.getJointId(f"{side}_hip")].translation
        knee_pos = data.oMi[model.getJointId(f"{side}_knee")].translation
        axle = data.oMf[_frame(model, f"{side}_wheel_link")].translation
        assert axle[0] - hip_pos[0] == pytest.approx(wheel_x, abs=1e-9)
        assert 0.0 - (axle[2] - robot_model.wheel_radius) == pytest.approx(height, abs=1e-9)
        # The knee lies ahead (+x) of the hip-axle line, at the knee's height.
        line_x = hip_pos[0] + (axle[0] - hip_pos[0]) * (knee_pos[2] - hip_pos[2]) / (
            axle[2] - hip_pos[2]
        )
        assert knee_pos[0] > line_x + 0.1
    assert robot_model.leg_length_for_torso_height(height, wheel_x) == pytest.approx(
        np.linalg.norm(axle - hip_pos)
    )


def test_stance_ik_rejects_unreachable_heights(robot_model: RobotModel) -> None:
    """A torso higher than the extended leg, or below the crouch limit, is a ValueError."""
    with pytest.raises(ValueError, match="reaches"):
        robot_model.stance_joint_angles(1.30)
    with pytest.raises(ValueError, match="limits"):
        robot_model.stance_joint_angles(0.26)


def test_pybullet_reads_the_same_inertials(robot_model: RobotModel) -> None:
    """PyBullet (URDF_USE_INERTIA_FROM_FILE) sees the URDF masses; the IMU link is light."""
    client = pb.connect(pb.DIRECT)
    try:
        robot = pb.loadURDF(
            str(urdf_path()), flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
        )
        masses = {
            pb.getJointInfo(robot, j, physicsClientId=client)[12].decode():
            pb.getDynamicsInfo(robot, j, physicsClientId=client)[0]
            for j in range(pb.getNumJoints(robot, physicsClientId=client))
        }
        masses["base_link"] = pb.getDynamicsInfo(robot, -1, physicsClientId=client)[0]
    finally:
        pb.disconnect(physicsClientId=client)
    assert masses["base_link"] == pytest.approx(robot_model.torso_mass)
    assert masses["imu_link"] < 0.01
    for side in LEG_SIDES:
        assert masses[f"{side}_thigh"] == pytest.approx(robot_model.thigh_mass)
        assert masses[f"{side}_shank"] == pytest.approx(robot_model.shank_mass)
        assert masses[f"{side}_wheel_link"] == pytest.approx(robot_model.wheel_mass)
    assert sum(masses.values()) == pytest.approx(robot_model.total_mass)
