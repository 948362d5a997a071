"""wheelleg_control.odometry: dead reckoning of the estimate's forward speed and yaw rate,
and the covariance of its error model, on synthetic motions (against the simulator's
ground truth in the closed loop: wheelleg_eval's test_odometry_closed_loop.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelleg_control.odometry import NO_NOISE, OdometryNoise, PlanarOdometry

NOISE = OdometryNoise(distance_variance_rate=1e-4, heading_variance_rate=1e-3,
                      height_variance=0.0, tilt_variance=0.0, speed_variance=0.0,
                      rate_variance=0.0)


def test_straight_line_and_circle():
    """1 m/s with the first yaw 0.3 rad and no turn for 2 s goes 2 m that way; 1 m/s at
    0.5 rad/s for one full turn (4 pi s at 500 Hz) closes a circle of radius 2 m to
    1e-5 m, through the +-pi wrap of the heading (second-order integration); the yaw
    given after the first update does not move the heading (the rate does)."""
    odo = PlanarOdometry()
    for k in range(1001):
        x, y = odo.update(k * 0.002, 1.0, 0.0, 0.3 if k == 0 else 2.0)
    assert (x, y) == pytest.approx((2 * math.cos(0.3), 2 * math.sin(0.3)), abs=1e-12)
    assert odo.heading == pytest.approx(0.3)
    odo.reset()
    period = 2 * math.pi / 0.5
    n = round(period / 0.002)
    far = 0.0
    for k in range(n + 1):
        x, y = odo.update(k * period / n, 1.0, 0.5, 0.0)
        far = max(far, math.hypot(x, y))
    assert far == pytest.approx(4.0, abs=1e-4)  # the diameter
    assert math.hypot(x, y) < 1e-5
    assert abs(math.remainder(odo.heading, math.tau)) < 1e-9


def test_bad_estimates_move_nothing():
    """A stamp not after the last one and NaN / inf values leave the position as it was;
    the next good estimate integrates from the last good one."""
    odo = PlanarOdometry()
    odo.update(0.0, 1.0, 0.0, 0.0)
    assert odo.update(0.1, 1.0, 0.0, 0.0) == pytest.approx((0.1, 0.0))
    assert odo.update(0.1, 5.0, 1.0, 0.0) == pytest.approx((0.1, 0.0))
    assert odo.update(0.05, 1.0, 0.0, 0.0) == pytest.approx((0.1, 0.0))
    assert odo.update(0.2, math.nan, 0.0, 0.0) == pytest.approx((0.1, 0.0))
    assert odo.update(0.2, 1.0, math.inf, 0.0) == pytest.approx((0.1, 0.0))
    assert odo.update(0.2, 1.0, 0.0, 0.0) == pytest.approx((0.2, 0.0))


def test_covariance_of_a_straight_drive_matches_its_closed_form():
    """Driving d = v t straight along x: var(x) = k_s d (the distance noise), var(heading)
    = k_h t, and the heading error's lever sideways gives var(y) = k_h v^2 t^3 / 3 (the
    integral of (v tau)^2 k_h d tau) and cov(y, heading) = k_h v t^2 / 2; all within 0.5 %
    at 500 Hz. Without noise it stays zero."""
    v, t_end, dt = 2.0, 3.0, 0.002
    odo, quiet = PlanarOdometry(NOISE), PlanarOdometry(NO_NOISE)
    for k in range(round(t_end / dt) + 1):
        odo.update(k * dt, v, 0.0, 0.0)
        quiet.update(k * dt, v, 0.0, 0.0)
    p = np.array(odo.covariance)
    k_s, k_h = NOISE.distance_variance_rate, NOISE.heading_variance_rate
    assert p[0, 0] == pytest.approx(k_s * v * t_end, rel=5e-3)
    assert p[2, 2] == pytest.approx(k_h * t_end, rel=5e-3)
    assert p[1, 1] == pytest.approx(k_h * v * v * t_end ** 3 / 3, rel=5e-3)
    assert p[1, 2] == pytest.approx(k_h * v * t_end ** 2 / 2, rel=5e-3)
    assert p[0, 1] == pytest.approx(0.0, abs=1e-12) and p[0, 2] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.linalg.eigvalsh(p) > -1e-15), "a covariance"
    assert not np.any(np.array(quiet.covariance))


def test_covariance_turns_with_the_heading():
    """The same straight drive along heading 90 deg: var(x) and var(y) swap (the
    covariance is the frame's, not the robot's); standing still, only the heading's grows."""
    odo = PlanarOdometry(NOISE)
    for k in range(1501):
        odo.update(k * 0.002, 2.0, 0.0, math.pi / 2)
    p = np.array(odo.covariance)
    assert p[1, 1] == pytest.approx(NOISE.distance_variance_rate * 6.0, rel=5e-3)
    assert p[0, 0] == pytest.approx(NOISE.heading_variance_rate * 4 * 27 / 3, rel=5e-3)
    still = PlanarOdometry(NOISE)
    for k in range(501):
        still.update(k * 0.002, 0.0, 0.0, 0.0)
    q = np.array(still.covariance)
    assert q[2, 2] == pytest.approx(NOISE.heading_variance_rate * 1.0)
    assert q[0, 0] == q[1, 1] == 0.0


def test_noise_model_refuses_negative_or_non_finite_values():
    """A variance below zero or NaN is a ValueError naming the key."""
    with pytest.raises(ValueError, match="odom.tilt_variance"):
        OdometryNoise(0.0, 0.0, 0.0, -1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="odom.speed_variance"):
        OdometryNoise(0.0, 0.0, 0.0, 0.0, math.nan, 0.0)
