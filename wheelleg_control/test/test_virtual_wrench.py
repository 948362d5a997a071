"""Eq. 12 (virtual torso wrench) and the gravity term G_b of Eq. 11 (virtual_wrench.py)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_control.controller_parameters import load_controller_config
from wheelleg_control.virtual_wrench import (
    VirtualWrenchLaw,
    WrenchGains,
    WrenchTargets,
    torso_frame_b,
)

M_B = 40.0  # torso mass [kg] (URDF base_link)
G = 9.81  # [m/s^2]

GAINS = WrenchGains(
    speed_lambda=2.0, speed_gain=3.0, switching_gain=5.0, switching_gain_max=8.0,
    switching_rate=10.0, boundary=0.5,
    height_kp=100.0, height_kd=10.0, roll_kp=30.0, roll_kd=2.0,
    pitch_kp=40.0, pitch_kd=4.0,
)


def targets(**changes) -> WrenchTargets:
    """All references and estimates zero except ``changes``."""
    zero = {f.name: 0.0 for f in dataclasses.fields(WrenchTargets)}
    zero.update(changes)
    return WrenchTargets(**zero)


def rot_y(angle: float) -> np.ndarray:
    """Rotation about +y by ``angle`` from Rodrigues' formula (independent of the code)."""
    k = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])  # skew(e_y)
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


# -- gravity term (Eq. 11 / 13) --------------------------------------------------------


def test_b_at_zero_pitch_adds_weight_to_fz_only():
    """At pitch 0, b = wrench + (0, 0, m_b g, 0, 0, 0): 40 kg * 9.81 = 392.4 N on F_z only."""
    w = np.array([12.0, 0.0, -30.0, 1.5, -2.5, 0.7])
    b = torso_frame_b(w, 0.0, M_B, G)
    expected = np.array([12.0, 0.0, -30.0 + 392.4, 1.5, -2.5, 0.7])
    np.testing.assert_allclose(b, expected, atol=1e-12)


def test_b_hand_value_nose_down():
    """Pitch 0.1 rad (REP-103: nose down), no wrench: the legs must push along world up, which
    in the torso frame is (-sin 0.1, 0, cos 0.1): b_x = -392.4 * 0.0998334 = -39.1746 N,
    b_z = 392.4 * 0.9950042 = 390.4396 N (the paper's +m g sin(beta) with its pitch sign)."""
    b = torso_frame_b(np.zeros(6), 0.1, M_B, G)
    np.testing.assert_allclose(b[:3], [-39.1746, 0.0, 390.4396], atol=1e-3)
    # REP-103 check of the rotation used: positive pitch tips the torso's x axis down.
    assert (rot_y(0.1) @ [1.0, 0.0, 0.0])[2] < 0.0


@pytest.mark.parametrize("pitch", [-0.4, -0.05, 0.2, 0.7])
def test_b_is_rotated_force_plus_weight(pitch):
    """b[:3] = R_y(beta)^T (F + m_b g e_z), R_y from Rodrigues; moments pass through."""
    rng = np.random.default_rng(int(1000 * (pitch + 1)))
    w = rng.normal(0.0, 50.0, 6)
    w[1] = 0.0  # Eq. 12 never commands F_y
    b = torso_frame_b(w, pitch, M_B, G)
    expected_force = rot_y(pitch).T @ (w[:3] + np.array([0.0, 0.0, M_B * G]))
    np.testing.assert_allclose(b[:3], expected_force, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(b[3:], w[3:], atol=1e-12)


# -- Eq. 12 -----------------------------------------------------------------------------


def test_height_pd_with_feed_forward():
    """F_z = kp (z_d - z) + kd (dz_d - dz) + m_b ddz_d:
    100 * (0.9 - 0.85) + 10 * (0.2 - (-0.1)) + 40 * 1.5 = 5 + 3 + 60 = 68 N."""
    law = VirtualWrenchLaw(GAINS, M_B)
    w = law.wrench(targets(height_ref=0.9, height=0.85, height_rate_ref=0.2, height_rate=-0.1,
                           height_accel_ref=1.5), dt=0.0)
    assert w[2] == pytest.approx(68.0)
    assert w[1] == 0.0


def test_roll_pitch_pd_and_no_yaw():
    """N_x = 30 * (0.1 - 0.04) - 2 * 0.5 = 1.8 - 1.0 = 0.8 N m;
    N_y = 40 * (0.0 - 0.05) - 4 * (-0.25) = -2.0 + 1.0 = -1.0 N m;
    N_z = 0 whatever the yaw-rate error (it is yaw_control.py's, through the wheels)."""
    law = VirtualWrenchLaw(GAINS, M_B)
    w = law.wrench(targets(roll_ref=0.1, roll=0.04, roll_rate=0.5, pitch=0.05,
                           pitch_rate=-0.25, yaw_rate_ref=0.3, yaw_rate=0.1), dt=0.0)
    np.testing.assert_allclose(w[3:], [0.8, -1.0, 0.0], atol=1e-12)


def test_sliding_mode_outside_boundary_and_adaptation():
    """e = 1.0 - 0.5 = 0.5, de = 0.1 - 0 = 0.1, s = 0.1 + 2 * 0.5 = 1.1 > phi = 0.5:
    without adaptation F_x = k_s s + c sat(s/phi) = 3 * 1.1 + 5 * 1 = 8.3 N; one adapting
    tick of 0.01 s raises c to 5 + 10 * (1.1 - 0.5) * 0.01 = 5.06 N: F_x = 3.3 + 5.06 = 8.36 N."""
    t = targets(speed_ref=1.0, speed=0.5, accel_ref=0.1, accel=0.0)
    law = VirtualWrenchLaw(GAINS, M_B)
    assert law.wrench(t, dt=0.01, adapt=False)[0] == pytest.approx(8.3)
    assert law.switching_gain == pytest.approx(5.0)
    assert law.wrench(t, dt=0.01)[0] == pytest.approx(8.36)
    assert law.switching_gain == pytest.approx(5.06)


def test_sliding_mode_inside_boundary_and_negative():
    """Inside the boundary sat is linear: e = 0.1, de = 0.05, s = 0.05 + 0.2 = 0.25:
    F_x = 3 * 0.25 + 5 * (0.25 / 0.5) = 0.75 + 2.5 = 3.25 N. Mirrored error gives -3.25 N, and
    far outside (s = 2 * (-3) = -6) sat = -1: F_x = 3 * (-6) - 5 = -23 N."""
    law = VirtualWrenchLaw(GAINS, M_B)
    assert law.wrench(targets(speed_ref=0.1, accel_ref=0.05), 0.0, adapt=False)[0] == \
        pytest.approx(3.25)
    assert law.wrench(targets(speed=0.1, accel=0.05), 0.0, adapt=False)[0] == \
        pytest.approx(-3.25)
    assert law.wrench(targets(speed=3.0), 0.0, adapt=False)[0] == pytest.approx(-23.0)


def test_switching_gain_adapts_up_and_stays_bounded():
    """While |s| > phi, c grows (by gamma (|s| - phi) dt per tick) up to c_max = 8 N and stays
    there; while |s| < phi it shrinks to 0 and stays >= 0. s = 2 * 2 = 4: +10 * 3.5 * 0.01 =
    +0.35 N per tick, so from 5 N it reaches 8 N in 9 ticks."""
    law = VirtualWrenchLaw(GAINS, M_B)
    far = targets(speed_ref=2.0)
    history = []
    for _ in range(200):
        law.wrench(far, dt=0.01)
        history.append(law.switching_gain)
    assert history[0] == pytest.approx(5.35)
    assert np.all(np.diff(history) >= 0.0)
    assert max(history) == pytest.approx(8.0) and history[-1] == pytest.approx(8.0)
    assert history[8] == pytest.approx(8.0) and history[7] < 8.0  # 5 + 8 * 0.35 = 7.8
    near = targets(speed_ref=0.01)  # s = 0.02 < phi: dc = 10 * (0.02 - 0.5) * 0.01 = -0.048
    for _ in range(400):
        law.wrench(near, dt=0.01)
        assert 0.0 <= law.switching_gain <= 8.0
    assert law.switching_gain == 0.0


def test_configured_gains_load_and_hold_at_rest():
    """config/controller.yaml's gains give a zero wrench at zero error (the weight is only
    in G_b), and c starts at switching_gain within [0, switching_gain_max]."""
    gains = load_controller_config().wrench
    law = VirtualWrenchLaw(gains, M_B)
    w = law.wrench(targets(height_ref=0.85, height=0.85), dt=0.002)
    np.testing.assert_allclose(w, np.zeros(6), atol=1e-12)
    assert 0.0 <= gains.switching_gain <= gains.switching_gain_max


def test_gains_reject_negative_and_zero_boundary():
    """A negative gain or a zero boundary layer is refused at construction."""
    with pytest.raises(ValueError):
        dataclasses.replace(GAINS, height_kp=-1.0)
    with pytest.raises(ValueError):
        dataclasses.replace(GAINS, boundary=0.0)
