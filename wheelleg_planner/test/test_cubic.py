"""Tests of the Eq. 9 cubic segment."""

from __future__ import annotations

import numpy as np
import pytest

from wheelleg_planner.cubic import CubicSegment

CASES = [
    (0.85, 0.0, 1.00, 2.2147, 0.1355),  # takeoff of the 0.45 m jump
    (-1.00, -2.2147, -0.80, 0.0, 0.2258),  # retract
    (-0.80, 0.0, -0.85, 0.0, 0.2856),  # extend
    (0.85, -2.8014, 0.85, 0.0, 0.4),  # buffer
    (1.3, 0.7, -0.4, -2.0, 1.7),  # arbitrary
]


@pytest.mark.parametrize("y0, v0, y1, v1, T", CASES)
def test_meets_end_conditions(y0, v0, y1, v1, T):
    """Eq. 9 as printed (b with T) gives y(0)=y_init, y'(0)=v_init, y(T)=y_end, y'(T)=v_end."""
    segment = CubicSegment(y0, v0, y1, v1, T)
    y_start, dy_start, _ = segment.sample(0.0)
    y_end, dy_end, _ = segment.sample(T)
    assert (y_start, dy_start) == pytest.approx((y0, v0), abs=1e-12)
    assert (y_end, dy_end) == pytest.approx((y1, v1), abs=1e-12)


def test_coefficients_are_eq9():
    """a, b, c, d equal Eq. 9 evaluated by hand for (0, 1) -> (2, 0) over T = 2."""
    # a = (0*2 - 2*2 + 1*2 + 2*0) / 2^3 = -2/8 = -0.25
    # b = (0 - 3*(-0.25)*4 - 1) / (2*2) = (3 - 1)/4 = 0.5
    assert CubicSegment(0.0, 1.0, 2.0, 0.0, 2.0).coefficients == pytest.approx(
        (-0.25, 0.5, 1.0, 0.0)
    )


def test_derivatives_and_clamping():
    """dy and ddy match finite differences; times outside [0, T] clamp to the ends."""
    segment = CubicSegment(1.3, 0.7, -0.4, -2.0, 1.7)
    h = 1e-6
    for t in (0.2, 0.9, 1.5):
        y, dy, ddy = segment.sample(t)
        assert dy == pytest.approx((segment.sample(t + h)[0] - segment.sample(t - h)[0]) / (2 * h))
        assert ddy == pytest.approx((segment.sample(t + h)[1] - segment.sample(t - h)[1]) / (2 * h))
    assert segment.sample(-1.0) == segment.sample(0.0)
    assert segment.sample(9.0) == segment.sample(1.7)


@pytest.mark.parametrize("y0, v0, y1, v1, T", CASES)
def test_value_range_and_peak_acceleration(y0, v0, y1, v1, T):
    """value_range and peak_acceleration agree with a dense sampling of the segment."""
    segment = CubicSegment(y0, v0, y1, v1, T)
    samples = np.array([segment.sample(t) for t in np.linspace(0.0, T, 20001)])
    low, high = segment.value_range()
    assert low == pytest.approx(samples[:, 0].min(), abs=1e-8)
    assert high == pytest.approx(samples[:, 0].max(), abs=1e-8)
    assert segment.peak_acceleration() == pytest.approx(np.abs(samples[:, 2]).max())


@pytest.mark.parametrize("T", [0.0, -0.1, float("nan")])
def test_rejects_bad_duration(T):
    """A segment needs a finite duration > 0."""
    with pytest.raises(ValueError, match="duration"):
        CubicSegment(0.0, 0.0, 1.0, 0.0, T)
