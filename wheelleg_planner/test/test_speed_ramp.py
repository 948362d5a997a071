"""Tests of the jerk-limited forward-speed ramp."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelleg_planner.speed_ramp import SpeedRamp

A_MAX, J_MAX = 0.8, 1.6  # config/planner.yaml


def trace(ramp: SpeedRamp, t0: float, t1: float, dt: float = 1e-3) -> tuple[np.ndarray, ...]:
    times = np.arange(t0, t1, dt)
    values = np.array([ramp.sample(t) for t in times])
    return times, values[:, 0], values[:, 1]


def assert_bounded(times: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
    """|a| <= a_max, |da/dt| <= j_max, and a is the derivative of v."""
    dt = times[1] - times[0]
    assert np.abs(a).max() <= A_MAX + 1e-9
    assert np.abs(np.diff(a)).max() <= J_MAX * dt + 1e-9
    assert np.allclose(np.diff(v) / dt, 0.5 * (a[1:] + a[:-1]), atol=J_MAX * dt)


def test_zero_to_two_takes_three_seconds(config):
    """The paper's run: 0 -> 2 m/s takes 2/0.8 + 0.8/1.6 = 3.0 s within the bounds."""
    assert (config.max_forward_acceleration, config.max_forward_jerk) == (A_MAX, J_MAX)
    ramp = SpeedRamp(A_MAX, J_MAX, t0=0.0, v0=0.0)
    ramp.set_target(2.0, 0.0)
    assert not ramp.settled_at(2.999)
    assert ramp.settled_at(3.0 + 1e-12)
    assert ramp.sample(3.0) == pytest.approx((2.0, 0.0), abs=1e-12)
    assert ramp.sample(1.5)[0] == pytest.approx(1.0)  # symmetric profile
    assert ramp.sample(1.0) == pytest.approx((0.6, 0.8))  # 0.5 s of jerk, then 0.8 m/s²
    assert_bounded(*trace(ramp, 0.0, 4.0))


def test_small_step_has_no_cruise():
    """0 -> 0.1 m/s never reaches a_max and takes 2 sqrt(dv/J) = 2 sqrt(0.1/1.6) = 0.5 s."""
    ramp = SpeedRamp(A_MAX, J_MAX, t0=0.0, v0=0.0)
    ramp.set_target(0.1, 0.0)
    times, v, a = trace(ramp, 0.0, 1.0)
    assert np.abs(a).max() == pytest.approx(math.sqrt(0.1 * J_MAX), abs=2e-3)  # 0.4 m/s²
    assert ramp.settled_at(0.5 + 1e-9) and not ramp.settled_at(0.499)
    assert v[-1] == pytest.approx(0.1)


@pytest.mark.parametrize("new_target, t_switch", [(0.5, 1.2), (3.0, 0.3), (-1.0, 2.0), (1.0, 0.2)])
def test_retarget_mid_ramp_is_continuous(new_target, t_switch):
    """A new target mid-ramp starts from the current v and a; the bounds hold and it settles."""
    ramp = SpeedRamp(A_MAX, J_MAX, t0=0.0, v0=0.0)
    ramp.set_target(2.0, 0.0)
    before = ramp.sample(t_switch)
    ramp.set_target(new_target, t_switch)
    assert ramp.sample(t_switch) == pytest.approx(before, abs=1e-12)
    times, v, a = trace(ramp, t_switch, 12.0)
    assert_bounded(times, v, a)
    assert ramp.settled_at(12.0)
    assert ramp.sample(12.0) == pytest.approx((new_target, 0.0), abs=1e-9)


def test_overshoot_only_while_braking_the_acceleration():
    """Re-targeted below the speed reached while accelerating, v peaks once, then falls to it."""
    ramp = SpeedRamp(A_MAX, J_MAX, t0=0.0, v0=0.0)
    ramp.set_target(2.0, 0.0)
    ramp.set_target(0.5, 1.2)  # v = 0.76 m/s, a = 0.8 m/s² at the switch
    times, v, _ = trace(ramp, 1.2, 6.0)
    peak = int(np.argmax(v))
    assert v[peak] == pytest.approx(0.76 + 0.8**2 / (2 * J_MAX), abs=1e-3)  # 0.96 m/s
    assert np.all(np.diff(v[peak:]) <= 1e-12)
    assert v[-1] == pytest.approx(0.5)


def test_rejects_nonpositive_bounds():
    """Acceleration and jerk bounds must be > 0."""
    with pytest.raises(ValueError, match="max_jerk"):
        SpeedRamp(A_MAX, 0.0, t0=0.0, v0=0.0)


@pytest.mark.parametrize("target", [2.5, 0.1, 1.3, 2.9, -0.7, 3.0])
@pytest.mark.parametrize("t0", [0.0, 0.37, 3.35])
def test_lands_exactly_on_its_target(target, t0):
    """After the ramp the speed is the target itself, bit for bit, in sample() and in the
    published pieces (summing the segments gave 0 -> 2.5 m/s = 2.5000000000000004)."""
    ramp = SpeedRamp(A_MAX, J_MAX, t0=t0, v0=0.0)
    ramp.set_target(0.9, t0)
    ramp.set_target(target, t0 + 0.8)  # from a state with a != 0
    assert ramp.sample(t0 + 20.0) == (target, 0.0)
    pieces = ramp.pieces()
    assert pieces.coefficients[-4:] == (target, 0.0, 0.0, 0.0)
    assert pieces.sample(t0 + 20.0) == (target, 0.0, 0.0)
    end = pieces.knots[-1]
    assert pieces.sample(end - 1e-12)[0] == pytest.approx(target, abs=1e-9)  # continuous
