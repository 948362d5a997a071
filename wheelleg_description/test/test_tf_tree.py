"""wheelleg_description.tf_tree against PyBullet's forward kinematics: the link frames that
chaining the tree's transforms from the base gives are PyBullet's URDF link frames."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet
import pytest

from wheelleg_common.rotations import quat_to_matrix
from wheelleg_description.tf_tree import TfTree, Transform

URDF_PATH = Path(__file__).resolve().parents[2] / "wheelleg_description" / "urdf" / "wheelleg.urdf"

#: A tree with what the wheelleg URDF lacks: rotated joint origins, axes off the
#: coordinate axes, a fixed link between two moving joints, a prismatic joint, and link
#: frames off their inertial frames.
TWISTED_URDF = """<?xml version="1.0"?>
<robot name="twisted">
  <link name="base"><inertial><origin xyz="0.05 -0.02 0.01" rpy="0.1 0 0"/><mass value="2"/>
    <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0.2 -0.3" rpy="0.3 -0.2 0.5"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
  <link name="l1"><inertial><origin xyz="0 0.1 0" rpy="0 0.2 0"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="fix" type="fixed"><parent link="l1"/><child link="mount"/>
    <origin xyz="0 0 0.25" rpy="1.0 0.4 -0.7"/></joint>
  <link name="mount"><inertial><mass value="0.5"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j2" type="continuous"><parent link="mount"/><child link="l2"/>
    <origin xyz="0.2 0 0" rpy="0 0.9 0"/><axis xyz="1 0 0"/></joint>
  <link name="l2"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0.1 0" rpy="-0.4 0 0.2"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l3"><inertial><mass value="0.3"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>
"""


def _matrix(t: Transform) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = quat_to_matrix(np.array(t.rotation))
    m[:3, 3] = t.translation
    return m


def _pose(position, orientation) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = quat_to_matrix(np.array(orientation))
    m[:3, 3] = position
    return m


def _world_frames(start: str, transforms: list[Transform]) -> dict:
    """Each frame's pose in frame ``start``, chaining ``transforms`` from it."""
    poses = {start: np.eye(4)}
    pending = list(transforms)
    while pending:
        ready = [t for t in pending if t.parent in poses]
        assert ready, f"transforms not connected to the root: {pending}"
        for t in ready:
            poses[t.child] = poses[t.parent] @ _matrix(t)
            pending.remove(t)
    return poses


def _check_against_pybullet(urdf_text: str, tmp_path: Path, configurations: int,
                            prefix: str = "") -> None:
    path = tmp_path / "robot.urdf"
    path.write_text(urdf_text)
    tree = TfTree(urdf_text, frame_prefix=prefix)
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(path), physicsClientId=client)
        rng = np.random.default_rng(3)
        infos = [pybullet.getJointInfo(body, i, physicsClientId=client)
                 for i in range(pybullet.getNumJoints(body, physicsClientId=client))]
        names = {info[1].decode(): info[0] for info in infos}  # joint -> index
        links = {info[12].decode(): info[0] for info in infos}  # its child link -> index
        for _ in range(configurations):
            position = rng.uniform(-1.0, 1.0, 3)
            roll, pitch, yaw = rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-3, 3)
            odom = tree.odom_transform("odom", tuple(position), roll, pitch, yaw)
            # PyBullet's base pose is its inertial frame: set it so that the URDF link
            # frame of the root is at the odom transform's pose
            local = pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[3:5]
            inertial = pybullet.multiplyTransforms(odom.translation, odom.rotation, *local)
            pybullet.resetBasePositionAndOrientation(body, *inertial, physicsClientId=client)
            positions = {name: float(rng.uniform(-1.2, 1.2)) for name in tree.moving_joints}
            for name, value in positions.items():
                pybullet.resetJointState(body, names[name], value, physicsClientId=client)
            frames = _world_frames(tree.frame("odom"), [odom] + tree.fixed_transforms()
                                   + tree.moving_transforms(positions))
            frames.pop(tree.frame("odom"))
            assert len(frames) == len(links) + 1  # every link, the root too
            for link, index in links.items():
                state = pybullet.getLinkState(body, index, computeForwardKinematics=True,
                                              physicsClientId=client)
                expected = _pose(state[4], state[5])  # the URDF link frame
                got = frames[tree.frame(link)]
                # 1e-6: PyBullet gives the URDF link frame in single precision (0.1 m
                # comes back as 0.10000000149); measured here at most 6.2e-7
                np.testing.assert_allclose(got, expected, rtol=0, atol=1e-6, err_msg=link)
    finally:
        pybullet.disconnect(client)


def test_wheelleg_links_match_pybullet(tmp_path):
    """For 20 random base poses and joint configurations of the wheelleg URDF, odom ->
    base_link then the fixed and moving transforms put every link where PyBullet's
    forward kinematics puts its URDF link frame (within 1e-6 m and 1e-6 in each rotation
    matrix entry)."""
    _check_against_pybullet(URDF_PATH.read_text(), tmp_path, 20)


def test_rotated_origins_axes_prismatic_match_pybullet(tmp_path):
    """Same check on a URDF with rotated joint origins, oblique axes, a fixed link
    between moving joints, a prismatic joint and offset inertial frames, prefixed."""
    _check_against_pybullet(TWISTED_URDF, tmp_path, 20, prefix="robot1/")


def test_wheelleg_frames():
    """The wheelleg tree as robot_state_publisher names it: base_link root, imu_link on
    /tf_static, the six joints' links on /tf, every frame with the prefix."""
    tree = TfTree(URDF_PATH.read_text(), frame_prefix="robot2/")
    assert tree.root_link == "base_link"
    assert tree.moving_joints == ("left_hip", "left_knee", "left_wheel", "right_hip",
                                  "right_knee", "right_wheel")
    assert [(t.parent, t.child) for t in tree.fixed_transforms()] == [
        ("robot2/base_link", "robot2/imu_link")]
    pairs = [(t.parent, t.child) for t in tree.moving_transforms(
        dict.fromkeys(tree.moving_joints, 0.0))]
    assert pairs == [("robot2/base_link", "robot2/left_thigh"),
                     ("robot2/left_thigh", "robot2/left_shank"),
                     ("robot2/left_shank", "robot2/left_wheel_link"),
                     ("robot2/base_link", "robot2/right_thigh"),
                     ("robot2/right_thigh", "robot2/right_shank"),
                     ("robot2/right_shank", "robot2/right_wheel_link")]
    odom = tree.odom_transform("odom", (1.0, 2.0, 0.85), 0.0, 0.0, math.pi / 2)
    assert (odom.parent, odom.child) == ("robot2/odom", "robot2/base_link")
    assert odom.rotation == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))


def test_continuous_joint_wraps():
    """A continuous joint (the wheel) at q and q + 2 pi gives the same transform; the
    hip at q turns the thigh about +y by q (x towards -z for q > 0)."""
    tree = TfTree(URDF_PATH.read_text())
    zero = dict.fromkeys(tree.moving_joints, 0.0)
    a = tree.moving_transforms({**zero, "left_wheel": 0.7})[2]
    b = tree.moving_transforms({**zero, "left_wheel": 0.7 + 2 * math.pi})[2]
    np.testing.assert_allclose(a.rotation, b.rotation, atol=1e-12)
    hip = tree.moving_transforms({**zero, "left_hip": 0.4})[0]
    assert hip.translation == pytest.approx((0.0, 0.15, -0.10))
    assert hip.rotation == pytest.approx((0.0, math.sin(0.2), 0.0, math.cos(0.2)))


def test_bad_input_is_a_clear_error():
    """A missing joint position, a NaN one, text that is no XML and a floating joint
    are ValueError / KeyError naming the problem (a node logs it, no traceback)."""
    tree = TfTree(URDF_PATH.read_text())
    with pytest.raises(KeyError, match="right_wheel"):
        tree.moving_transforms(dict.fromkeys(tree.moving_joints[:-1], 0.0))
    with pytest.raises(ValueError, match="left_knee"):
        tree.moving_transforms({**dict.fromkeys(tree.moving_joints, 0.0), "left_knee": math.nan})
    with pytest.raises(ValueError, match="not XML"):
        TfTree("<robot")
    floating = TWISTED_URDF.replace('name="fix" type="fixed"', 'name="fix" type="floating"')
    with pytest.raises(ValueError, match="floating"):
        TfTree(floating)
