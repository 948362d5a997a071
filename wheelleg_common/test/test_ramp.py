"""The jerk-limited speed ramp (ramp.py): the time-optimal profile within the
acceleration and jerk bounds, ending exactly on its target."""

from __future__ import annotations

import numpy as np
import pytest

from wheelleg_common.ramp import ramp_pieces, ramp_sample, ramp_segments

A, J = 0.8, 1.6  # [m/s^2], [m/s^3]: the default robot's envelope


def test_zero_to_two_takes_three_seconds_within_the_bounds():
    """0 -> 2 m/s: 2/0.8 + 0.8/1.6 = 3.0 s (Xin et al. 2023, sec. 4.1), |a| <= A, |j| <= J."""
    segments = ramp_segments(0.0, 0.0, 2.0, A, J)
    assert sum(d for d, _ in segments) == pytest.approx(3.0)
    assert all(abs(j) <= J for _, j in segments)
    times = np.linspace(0.0, 3.5, 3501)
    samples = np.array([ramp_sample(0.0, 0.0, 0.0, segments, 2.0, t) for t in times])
    assert np.all(np.abs(samples[:, 1]) <= A + 1e-12)
    assert np.all(np.diff(samples[:, 0]) >= -1e-12)  # monotone: no overshoot
    assert ramp_sample(0.0, 0.0, 0.0, segments, 2.0, 3.0) == (2.0, 0.0)


def test_the_pieces_end_on_the_target_and_agree_with_the_samples():
    """The piecewise cubic's last constant is the target itself (0 -> 2.5 m/s, whose
    summed increments are off by rounding), and it equals the sampled ramp."""
    segments = ramp_segments(0.0, 0.0, 2.5, A, J)
    pieces = ramp_pieces(1.0, 0.0, 0.0, segments, 2.5)
    assert pieces.coefficients[-4:] == (2.5, 0.0, 0.0, 0.0)
    for t in np.linspace(1.0, 5.0, 41):
        v, a = ramp_sample(1.0, 0.0, 0.0, segments, 2.5, t)
        assert pieces.sample(t)[:2] == pytest.approx((v, a), abs=1e-12)


@pytest.mark.parametrize("v0, a0, target", [(0.0, 1.5, 3.0), (2.0, -1.2, 0.0),
                                             (1.0, 0.4, 1.0), (1.0, -0.3, 1.5)])
def test_any_start_ends_at_rest_on_the_target(v0, a0, target):
    """From any (v0, a0), a0 beyond the bound included (first brought to it at full
    jerk), the ramp ends on the target with a = 0, its acceleration within the bound
    after that first segment."""
    segments = ramp_segments(v0, a0, target, A, J)
    if abs(a0) > A:
        assert segments[0] == pytest.approx(((abs(a0) - A) / J, -J if a0 > 0 else J))
    start = segments[0][0] if abs(a0) > A else 0.0
    end = sum(d for d, _ in segments)
    for t in np.linspace(start, end, 200):
        assert abs(ramp_sample(0.0, v0, a0, segments, target, t)[1]) <= A + 1e-9
    v, a = ramp_sample(0.0, v0, a0, segments, target, end - 1e-12)
    assert (v, a) == pytest.approx((target, 0.0), abs=1e-9)


def test_bounds_must_be_positive():
    with pytest.raises(ValueError, match="max_acceleration > 0"):
        ramp_segments(0.0, 0.0, 1.0, 0.0, J)
