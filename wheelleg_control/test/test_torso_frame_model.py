"""The legs rooted at the torso (torso_frame_model.py): kinematics, Jacobians, bias, CoM.

Joint order JOINT_NAMES: left_hip, left_knee, left_wheel, right_hip, right_knee, right_wheel;
side 0 = left (y = +0.15), side 1 = right.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from wheelleg_description.robot_model import RobotModel
from wheelleg_control.torso_frame_model import TorsoFrameModel

G = 9.81
REST = np.array([0.0, 0.0, G])  # IMU specific force at rest, torso level [m/s^2]
R_WHEEL = 0.15

#: joint configurations (JOINT_NAMES order) to check derivatives at
CONFIGS = [
    np.zeros(6),
    np.array([-0.4653, 0.8737, 0.3, -0.4653, 0.8737, -1.2]),
    np.array([-1.2, 2.2, 2.0, -0.3, 0.6, 0.4]),
    np.array([0.5, 0.1, -3.0, -1.8, 2.6, 5.0]),
]


@pytest.fixture(scope="module")
def body(urdf) -> TorsoFrameModel:
    return TorsoFrameModel(urdf, R_WHEEL)


def axle(body, q, side):
    body.update(q, np.zeros(6), REST)
    return body.axle_position(side)


def pin_q(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Pinocchio configuration of ``model`` (fixed base or free flyer) from six joint angles."""
    out = pin.neutral(model)
    for i, name in enumerate(("left_hip", "left_knee", "left_wheel",
                              "right_hip", "right_knee", "right_wheel")):
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 2:
            out[joint.idx_q], out[joint.idx_q + 1] = np.cos(q[i]), np.sin(q[i])
        else:
            out[joint.idx_q] = q[i]
    return out


def test_axle_positions_at_zero_joints(body):
    """All joints zero (legs hanging straight): axles at (0, +-0.15, -1.1) from the torso CoM
    (hip 0.1 + thigh 0.5 + shank 0.5 below it), left at +y."""
    np.testing.assert_allclose(axle(body, np.zeros(6), 0), [0.0, 0.15, -1.1], atol=1e-12)
    np.testing.assert_allclose(axle(body, np.zeros(6), 1), [0.0, -0.15, -1.1], atol=1e-12)


def test_axle_position_hand_geometry(body):
    """Hip -0.5, knee 1.0 on the left: thigh 0.5 rad forward, shank 0.5 rad back, so the axle
    is straight below the hip at 0.1 + 2 * 0.5 cos 0.5 = 0.1 + 0.8775826 = 0.9775826 m; the
    right leg hip 0.3 (back), knee 0: axle at x = -sin 0.3 = -0.2955202, z = -0.1 - cos 0.3 =
    -1.0553365. Wheel angles do not move the axle."""
    q = np.array([-0.5, 1.0, 2.0, 0.3, 0.0, -1.0])
    np.testing.assert_allclose(axle(body, q, 0), [0.0, 0.15, -0.9775826], atol=1e-7)
    np.testing.assert_allclose(axle(body, q, 1), [-0.2955202, -0.15, -1.0553365], atol=1e-7)


@pytest.mark.parametrize("q", CONFIGS, ids=range(len(CONFIGS)))
def test_axle_jacobian_matches_finite_differences(body, q):
    """axle_jacobian(side) (3 x 6, torso frame) = central differences of axle_position."""
    eps = 1e-6
    for side in (0, 1):
        fd = np.zeros((3, 6))
        for k in range(6):
            dq = np.zeros(6)
            dq[k] = eps
            fd[:, k] = (axle(body, q + dq, side) - axle(body, q - dq, side)) / (2 * eps)
        body.update(q, np.zeros(6), REST)
        np.testing.assert_allclose(body.axle_jacobian(side), fd, atol=1e-8)


@pytest.mark.parametrize("q", CONFIGS, ids=range(len(CONFIGS)))
def test_contact_jacobian_matches_material_point(body, urdf, q):
    """contact_jacobian(side) = derivative of the wheel's material point that is, at q, R below
    the axle along the torso's -z: its wheel-frame coordinates fixed, moved with the wheel's
    pose by an independent Pinocchio model (finite differences, all 3 rows, all 6 columns)."""
    model = pin.buildModelFromXML(urdf)
    data = model.createData()

    def wheel_pose(qq, side):
        pin.forwardKinematics(model, data, pin_q(model, qq))
        return data.oMi[model.getJointId(("left", "right")[side] + "_wheel")].copy()

    eps = 1e-6
    for side in (0, 1):
        pose = wheel_pose(q, side)
        point = pose.translation + np.array([0.0, 0.0, -R_WHEEL])
        local = pose.rotation.T @ (point - pose.translation)
        fd = np.zeros((3, 6))
        for k in range(6):
            dq = np.zeros(6)
            dq[k] = eps
            plus, minus = wheel_pose(q + dq, side), wheel_pose(q - dq, side)
            fd[:, k] = ((plus.rotation @ local + plus.translation)
                        - (minus.rotation @ local + minus.translation)) / (2 * eps)
        body.update(q, np.zeros(6), REST)
        np.testing.assert_allclose(body.contact_jacobian(side), fd, atol=1e-8)


def test_contact_jacobian_hand_values(body):
    """Straight legs: the contact point is 1.25 m below the torso CoM, 1.15 m below the hip:
    d x/d hip = -1.15 (positive hip swings the leg back), d x/d knee = -0.65 (0.5 + R), and the
    wheel turning forward moves its bottom point back: d x/d wheel = -R = -0.15; no z motion."""
    body.update(np.zeros(6), np.zeros(6), REST)
    jac = body.contact_jacobian(0)
    np.testing.assert_allclose(jac[0, :3], [-1.15, -0.65, -0.15], atol=1e-12)
    np.testing.assert_allclose(jac[2], np.zeros(6), atol=1e-12)
    np.testing.assert_allclose(jac[:, 3:], np.zeros((3, 3)), atol=1e-12)


def test_axle_velocity_and_wheel_spin(body):
    """axle_velocity = J dq; wheel_spin_rate = hip + knee + wheel rate of that side (all about
    +y): left 0.1 + 0.2 + 0.3 = 0.6 rad/s, right -0.4 + 0.5 + 3.0 = 3.1 rad/s."""
    q = CONFIGS[1]
    dq = np.array([0.1, 0.2, 0.3, -0.4, 0.5, 3.0])
    body.update(q, dq, REST)
    for side in (0, 1):
        np.testing.assert_allclose(body.axle_velocity(side), body.axle_jacobian(side) @ dq,
                                   atol=1e-12)
    assert body.wheel_spin_rate(0) == pytest.approx(0.6)
    assert body.wheel_spin_rate(1) == pytest.approx(3.1)


def test_bias_is_effective_gravity_hand_values(body):
    """Zero rates. Hip -0.5, knee 1.0 (axle under the hip), torso at rest (f = +g z):
    G_hip = -g (2.0 * 0.25 + 1.5 * 0.25 + 2.0 * 0) sin 0.5 = -0.875 * 9.81 * 0.4794255 = -4.1153,
    G_knee = -g (1.5 * (-0.25) + 2.0 * (-0.5)) sin 0.5 = 1.375 * 9.81 * 0.4794255 = 6.4669 N m,
    G_wheel = 0. Free fall (f = 0): no bias. Straight legs with the torso accelerating forward at
    2 m/s^2 (f = (2, 0, g), g_eff = -f): G_hip = 2 * (2.0 * -0.25 + 1.5 * -0.75 + 2.0 * -1.0)
    = 2 * -3.625 = -7.25, G_knee = 2 * (1.5 * -0.25 + 2.0 * -0.5) = -2.75 N m."""
    q = np.array([-0.5, 1.0, 0.0, -0.5, 1.0, 0.0])
    body.update(q, np.zeros(6), REST)
    np.testing.assert_allclose(body.bias_torques(), [-4.1153, 6.4669, 0.0] * 2, atol=1e-3)
    body.update(q, np.zeros(6), np.zeros(3))
    np.testing.assert_allclose(body.bias_torques(), np.zeros(6), atol=1e-12)
    body.update(np.zeros(6), np.zeros(6), np.array([2.0, 0.0, G]))
    np.testing.assert_allclose(body.bias_torques(), [-7.25, -2.75, 0.0] * 2, atol=1e-9)


def test_mass_matrix_wheel_entry_and_symmetry(body):
    """M(q) is symmetric positive definite; the wheel's diagonal entry is its axle inertia
    I_yy = m R^2 / 2 = 2.0 * 0.0225 / 2 = 0.0225 kg m^2, coupled to hip and knee by the same."""
    body.update(CONFIGS[2], np.zeros(6), REST)
    m = body.mass_matrix()
    np.testing.assert_allclose(m, m.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(m) > 0.0)
    assert m[2, 2] == pytest.approx(0.0225) and m[5, 5] == pytest.approx(0.0225)
    assert m[0, 2] == pytest.approx(0.0225) and m[1, 2] == pytest.approx(0.0225)
    np.testing.assert_allclose(m[:3, 3:], np.zeros((3, 3)), atol=1e-12)


@pytest.mark.parametrize("q", CONFIGS, ids=range(len(CONFIGS)))
def test_com_matches_free_flyer_pinocchio(body, urdf, q):
    """com_position_velocity equals pinocchio.centerOfMass of the URDF with a free flyer
    (base at the origin, at rest; joint rates dq), all masses included. With the torso mass
    of that model (base_link 40 kg + imu_link 0.001 kg lumped = 40.001 kg) it is exact; with
    the controller's RobotModel.torso_mass (40.0 kg, the imu's 1 g left out) it is within
    1e-5 m (the 1 g at the origin moves the CoM by at most 0.5 m * 1.8e-5)."""
    ff = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())
    data = ff.createData()
    dq = np.array([0.3, -0.7, 4.0, 1.1, 0.2, -2.0])
    v = np.zeros(ff.nv)
    for i, name in enumerate(("left_hip", "left_knee", "left_wheel",
                              "right_hip", "right_knee", "right_wheel")):
        v[ff.joints[ff.getJointId(name)].idx_v] = dq[i]
    pin.centerOfMass(ff, data, pin_q(ff, q), v)
    base_mass = ff.inertias[1].mass
    assert base_mass == pytest.approx(40.001)
    assert data.mass[0] == pytest.approx(51.001)  # 40.001 + 2 * (2.0 + 1.5 + 2.0)
    body.update(q, dq, REST)
    com, vcom = body.com_position_velocity(base_mass)
    np.testing.assert_allclose(com, data.com[0], atol=1e-12)
    np.testing.assert_allclose(vcom, data.vcom[0], atol=1e-12)
    geometry_mass = RobotModel.from_urdf(urdf).torso_mass
    com, _ = body.com_position_velocity(geometry_mass)
    np.testing.assert_allclose(com, data.com[0], atol=1e-5)


def test_com_hand_value_straight_legs(body):
    """Straight legs: the legs' CoM is at z = -0.1 - (2.0 * 0.25 + 1.5 * 0.75 + 2.0 * 1.0) / 5.5
    = -0.1 - 3.625 / 5.5 = -0.759091 m; with the 40 kg torso at 0: -0.759091 * 11 / 51 =
    -0.163725 m."""
    body.update(np.zeros(6), np.zeros(6), REST)
    com, vcom = body.com_position_velocity(40.0)
    np.testing.assert_allclose(com, [0.0, 0.0, -0.163725], atol=1e-6)
    np.testing.assert_allclose(vcom, np.zeros(3), atol=1e-12)
