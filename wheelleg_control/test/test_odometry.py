"""wheelleg_control.odometry: dead reckoning of the estimate's forward speed along its
yaw, on synthetic motions (against the simulator's ground truth in the closed loop:
wheelleg_eval's test_odometry_closed_loop.py)."""

from __future__ import annotations

import math

import pytest

from wheelleg_control.odometry import PlanarOdometry


def test_straight_line_and_circle():
    """1 m/s along yaw 0.3 rad for 2 s goes 2 m that way; 1 m/s at 0.5 rad/s for one
    full turn (4 pi s at 500 Hz) closes a circle of radius 2 m to 1e-5 m, through the
    +-pi wrap of the yaw (second-order integration)."""
    odo = PlanarOdometry()
    for k in range(1001):
        x, y = odo.update(k * 0.002, 1.0, 0.3)
    assert (x, y) == pytest.approx((2 * math.cos(0.3), 2 * math.sin(0.3)), abs=1e-12)
    odo.reset()
    period = 2 * math.pi / 0.5
    n = round(period / 0.002)
    far = 0.0
    for k in range(n + 1):
        t = k * period / n
        yaw = math.remainder(0.5 * t, math.tau)  # as the estimate gives it, in (-pi, pi]
        x, y = odo.update(t, 1.0, yaw)
        far = max(far, math.hypot(x, y))
    assert far == pytest.approx(4.0, abs=1e-4)  # the diameter
    assert math.hypot(x, y) < 1e-5


def test_bad_estimates_move_nothing():
    """A stamp not after the last one and NaN / inf values leave the position as it was;
    the next good estimate integrates from the last good one."""
    odo = PlanarOdometry()
    odo.update(0.0, 1.0, 0.0)
    assert odo.update(0.1, 1.0, 0.0) == pytest.approx((0.1, 0.0))
    assert odo.update(0.1, 5.0, 1.0) == pytest.approx((0.1, 0.0))
    assert odo.update(0.05, 1.0, 0.0) == pytest.approx((0.1, 0.0))
    assert odo.update(0.2, math.nan, 0.0) == pytest.approx((0.1, 0.0))
    assert odo.update(0.2, 1.0, math.inf) == pytest.approx((0.1, 0.0))
    assert odo.update(0.2, 1.0, 0.0) == pytest.approx((0.2, 0.0))
