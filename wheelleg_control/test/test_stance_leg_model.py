"""Eq. 15: the stance leg as a planar chain rooted at the wheel axle (stance_leg_model.py).

Chain coordinates: shank pitch theta_c = pitch + hip + knee, knee, hip. The hip point's
pitch is theta_c - knee - hip = the torso pitch. Returned torques: hip and knee are the
chain's generalized forces, the wheel is tau_wheel = -f_c (the motor's reaction on the shank).
"""

from __future__ import annotations

import numpy as np
import pytest

from wheelleg_description.robot_model import RobotModel
from wheelleg_control.stance_leg_model import StanceLegModel
from wheelleg_description.files import urdf_path

G = 9.81
M_SHANK, M_THIGH = 1.5, 2.0  # URDF [kg]

_STANCE = RobotModel.from_urdf(urdf_path().read_text()).stance_joint_angles(0.85, 0.032)

#: (pitch, hip, knee) configurations: the simulator's start (level, 0.85 m, axle 0.032 m
#: ahead of the hip), bent and pitched ones.
CONFIGS = [
    (0.0, _STANCE[0], _STANCE[1]),
    (0.05, -0.9, 1.6),
    (-0.12, -0.2, 0.5),
    (0.3, -1.3, 2.4),
]


@pytest.fixture(scope="module")
def leg() -> StanceLegModel:
    return StanceLegModel(urdf_path().read_text())


def chain_torques(leg, pitch, hip, knee, wrench, dq=(0.0, 0.0, 0.0), accel=0.0):
    """(f_c, tau_knee, tau_hip) in chain coordinates from the returned LegTorques."""
    t = leg.torques(pitch=pitch, q_hip=hip, q_knee=knee, pitch_rate=dq[0], dq_hip=dq[1],
                    dq_knee=dq[2], axle_acceleration=accel, wrench=np.asarray(wrench, float))
    return np.array([-t.wheel, t.knee, t.hip])


def hip_pose(leg, theta_c, knee, hip):
    """(x, z, pitch) of the hip point from chain coordinates, via hip_position."""
    pitch = theta_c - knee - hip
    x, z = leg.hip_position(pitch, hip, knee)
    return np.array([x, z, pitch])


def fd_jacobian(leg, pitch, hip, knee, eps=1e-6):
    """d(hip x, z, pitch)/d(theta_c, knee, hip) by central differences of hip_position."""
    q0 = np.array([pitch + hip + knee, knee, hip])
    jac = np.zeros((3, 3))
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = eps
        jac[:, k] = (hip_pose(leg, *(q0 + dq)) - hip_pose(leg, *(q0 - dq))) / (2 * eps)
    return jac


def test_hip_position_hand_geometry(leg):
    """Axle-rooted robot_model: hip = 0.5 (sin th_c + sin(th_c - knee), cos th_c + cos(th_c - knee))
    with th_c = pitch + hip + knee; at pitch 0, hip = -knee/2 it is straight above the axle at
    height 0.5 * 2 cos(knee/2) (knee 1.0: 0.5 * 2 * 0.8775826 = 0.8775826 m)."""
    np.testing.assert_allclose(leg.hip_position(0.0, -0.5, 1.0), [0.0, 0.8775826], atol=1e-7)
    for pitch, hip, knee in CONFIGS:
        th = pitch + hip + knee
        expected = 0.5 * np.array([np.sin(th) + np.sin(th - knee), np.cos(th) + np.cos(th - knee)])
        np.testing.assert_allclose(leg.hip_position(pitch, hip, knee), expected, atol=1e-12)


@pytest.mark.parametrize("pitch, hip, knee", CONFIGS)
def test_hip_jacobian_matches_finite_differences(leg, pitch, hip, knee):
    """hip_jacobian's (theta_c, knee, hip) columns equal the finite differences of
    hip_position and pitch; the pitch row is (1, -1, -1)."""
    q = np.array([0.0, 0.0, pitch + hip + knee, knee, hip])
    jac = leg.hip_jacobian(q)[:, 2:5]
    np.testing.assert_allclose(jac, fd_jacobian(leg, pitch, hip, knee), atol=1e-8)
    np.testing.assert_allclose(jac[2], [1.0, -1.0, -1.0], atol=1e-12)


@pytest.mark.parametrize("pitch, hip, knee", CONFIGS)
def test_statics_are_jacobian_transpose_of_wrench(leg, pitch, hip, knee):
    """Zero velocities and axle acceleration: torques(W) - torques(0) = J^T W with J from
    finite differences of hip_position, in URDF signs: hip = J[:, hip] W, knee = J[:, knee] W,
    wheel = -J[:, theta_c] W."""
    rng = np.random.default_rng(11)
    jac = fd_jacobian(leg, pitch, hip, knee)
    for _ in range(5):
        w = rng.normal(0.0, [50.0, 200.0, 10.0])
        t_w = leg.torques(pitch, hip, knee, 0.0, 0.0, 0.0, 0.0, w)
        t_0 = leg.torques(pitch, hip, knee, 0.0, 0.0, 0.0, 0.0, np.zeros(3))
        jtw = jac.T @ w  # (theta_c, knee, hip)
        assert t_w.hip - t_0.hip == pytest.approx(jtw[2], abs=1e-6)
        assert t_w.knee - t_0.knee == pytest.approx(jtw[1], abs=1e-6)
        assert t_w.wheel - t_0.wheel == pytest.approx(-jtw[0], abs=1e-6)


@pytest.mark.parametrize("pitch, hip, knee", CONFIGS)
def test_virtual_work(leg, pitch, hip, knee):
    """For a small joint motion dq = (d theta_c, d knee, d hip), the work of the wrench part
    of the torques equals W . d(hip x, z, pitch) (gravity cancels between two calls that
    differ only in W)."""
    rng = np.random.default_rng(5)
    q0 = np.array([pitch + hip + knee, knee, hip])
    for _ in range(5):
        w = rng.normal(0.0, [50.0, 200.0, 10.0])
        dq = rng.normal(0.0, 1e-5, 3)
        tau = chain_torques(leg, pitch, hip, knee, w) - chain_torques(leg, pitch, hip, knee,
                                                                     np.zeros(3))
        d_pose = hip_pose(leg, *(q0 + dq / 2)) - hip_pose(leg, *(q0 - dq / 2))
        assert tau @ dq == pytest.approx(w @ d_pose, rel=1e-6, abs=1e-12)


def test_pure_moment_and_force_hand_signs(leg):
    """Level, knee 0.8 rad, hip -0.4 rad (= -knee/2: the hip straight above the axle).
    A pure n_y = 10 N m (about +y, nose down) needs tau_hip = tau_knee = tau_wheel = -10 N m
    (pitch row (1, -1, -1), wheel = -f_c): the hip motor's reaction on the torso is -tau_hip.
    A pure f_z = 100 N up has no arm about the axle (wheel 0) nor about the hip (hip 0); the
    knee, 0.5 sin(0.4) = 0.5 * 0.3894183 = 0.1947 m ahead of the hip-axle line, carries
    tau_knee = f_z dz/dknee = 100 * (-0.1947) = -19.47 N m (it must straighten the leg)."""
    pitch, hip, knee = 0.0, -0.4, 0.8
    t0 = chain_torques(leg, pitch, hip, knee, np.zeros(3))
    t = chain_torques(leg, pitch, hip, knee, [0.0, 0.0, 10.0]) - t0
    np.testing.assert_allclose([-t[0], t[1], t[2]], [-10.0, -10.0, -10.0], atol=1e-9)
    t = chain_torques(leg, pitch, hip, knee, [0.0, 100.0, 0.0]) - t0
    np.testing.assert_allclose(t, [0.0, -19.4709, 0.0], atol=1e-4)


def test_gravity_and_axle_acceleration_hand_values(leg):
    """W = 0, zero rates. Level stance with hip = -knee/2 (hip above the axle), knee k = 1.0:
    shank CoM 0.25 sin(k/2) ahead of the axle, thigh CoM 0.5 sin(k/2) - 0.25 sin(k/2) ahead:
    f_c = dV/d theta_c = -g (1.5 * 0.25 + 2.0 * 0.25) sin(k/2) = -0.875 g sin 0.5
        = -0.875 * 9.81 * 0.4794255 = -4.1153 N m  ->  wheel = +4.1153 N m;
    knee = dV/d knee = g * 2.0 * 0.25 sin(-k/2) = -0.5 * 9.81 * 0.4794255 = -2.3516 N m; hip 0.
    Straight vertical leg (all zero), axle acceleration a = 2 m/s^2: f_c = sum m z a =
    (1.5 * 0.25 + 2.0 * 0.75) * 2 = 3.75 -> wheel = -3.75 N m; knee = 2.0 * 2 * (-0.25) = -1.0."""
    t = leg.torques(0.0, -0.5, 1.0, 0.0, 0.0, 0.0, 0.0, np.zeros(3))
    assert t.wheel == pytest.approx(4.1153, abs=1e-3)
    assert t.knee == pytest.approx(-2.3516, abs=1e-3)
    assert t.hip == pytest.approx(0.0, abs=1e-9)
    t = leg.torques(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, np.zeros(3))
    assert t.wheel == pytest.approx(-3.75, abs=1e-9)
    assert t.knee == pytest.approx(-1.0, abs=1e-9)
    assert t.hip == pytest.approx(0.0, abs=1e-9)
    assert leg.gravity == pytest.approx(G)
    assert M_SHANK * 0.25 + M_THIGH * 0.25 == pytest.approx(0.875)


def test_velocity_terms_are_centrifugal(leg):
    """The leg turning rigidly about the axle at w = 2 rad/s (pitch rate only, no joint rates).
    Straight and vertical: every CoM on the axis, so the velocity terms vanish. Bent
    (knee k = 1, hip -0.5, th_c = 0.5): the knee's generalized force gains
    m_t w^2 (r_x d_z - r_z d_x), r the thigh CoM from the axle = 0.25 (s, 3c), d = r - knee =
    0.25 (-s, c) (s, c = sin, cos 0.5): r_x d_z - r_z d_x = 0.0625 sc + 0.1875 sc = 0.125 sin 1;
    2.0 * 4 * 0.125 * 0.841471 = 0.841471 N m. The axle term f_c is unchanged (rigid rotation
    about one axis has no Coriolis term)."""
    static = chain_torques(leg, 0.0, 0.0, 0.0, np.zeros(3))
    moving = chain_torques(leg, 0.0, 0.0, 0.0, np.zeros(3), dq=(2.0, 0.0, 0.0))
    np.testing.assert_allclose(moving, static, atol=1e-9)
    static = chain_torques(leg, 0.0, -0.5, 1.0, np.zeros(3))
    moving = chain_torques(leg, 0.0, -0.5, 1.0, np.zeros(3), dq=(2.0, 0.0, 0.0))
    np.testing.assert_allclose(moving - static, [0.0, 0.841471, 0.0], atol=1e-5)
