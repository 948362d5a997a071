"""Tests of the piecewise-cubic reference plan (wheelleg_common.plan) and its message."""

from __future__ import annotations


import pytest

from wheelleg_common.plan import PiecewiseCubic, ReferencePlan, cubic_from_ends
from wheelleg_common.reference import Phase


def test_piecewise_cubic_values_rates_and_ends():
    """Each segment is c0 + c1 tau + c2 tau^2 + c3 tau^3 from its knot; before the first
    knot the first value holds with zero rates; the last segment extends for ever."""
    p = PiecewiseCubic((1.0, 2.0), (1.0, 2.0, 3.0, 4.0, 5.0, 0.0, 0.0, 0.0))
    assert p.sample(0.0) == (1.0, 0.0, 0.0)
    y, dy, ddy = p.sample(1.5)
    assert y == pytest.approx(1 + 2 * 0.5 + 3 * 0.25 + 4 * 0.125)
    assert dy == pytest.approx(2 + 6 * 0.5 + 12 * 0.25)
    assert ddy == pytest.approx(6 + 24 * 0.5)
    assert p.sample(2.0) == (5.0, 0.0, 0.0)
    assert p.sample(1e6) == (5.0, 0.0, 0.0)


def test_cubic_from_ends_meets_its_four_end_conditions():
    """Eq. 9: the cubic from (y0, v0) to (y1, v1) over T meets all four."""
    c = cubic_from_ends(0.0, 0.4, 0.85, -2.8, 0.85, 0.0)
    p = PiecewiseCubic((0.0,), c)
    y0, v0, _ = p.sample(0.0)
    t = 0.4
    y1 = ((c[3] * t + c[2]) * t + c[1]) * t + c[0]
    v1 = (3 * c[3] * t + 2 * c[2]) * t + c[1]
    assert (y0, v0) == pytest.approx((0.85, -2.8))
    assert (y1, v1) == pytest.approx((0.85, 0.0), abs=1e-12)


def test_splice_keeps_the_past_and_prune_keeps_the_future():
    """A splice at t replaces everything from t on and nothing before; pruning at t
    drops only segments that end before t: samples at and after t are unchanged."""
    p = PiecewiseCubic((0.0, 1.0, 2.0), (0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
                                         2.0, 0.0, 0.0, 0.0))
    q = p.spliced(1.5, PiecewiseCubic.constant(1.5, 9.0))
    assert q.knots == (0.0, 1.0, 1.5)
    assert [q.sample(t)[0] for t in (0.5, 1.2, 1.5, 3.0)] == [0.5, 1.0, 9.0, 9.0]
    r = p.spliced(1.0, PiecewiseCubic.constant(1.0, 7.0))
    assert r.knots == (0.0, 1.0) and r.sample(1.0)[0] == 7.0 and r.sample(0.999)[0] < 1.0
    pruned = q.pruned(1.2)
    assert pruned.knots == (1.0, 1.5)
    assert all(pruned.sample(t) == q.sample(t) for t in (1.2, 1.4, 1.5, 5.0))


def test_plan_phases_elapsed_and_pruning():
    """phase_at gives the phase holding at t (start included) and the time since it
    began; with_phases replaces the phases from t; pruning keeps the current phase."""
    plan = ReferencePlan.standing(0.0, 0.85, 0.03, 0.0)
    plan = plan.with_phases(2.0, (2.0, 2.1, 2.6, 3.0),
                            (Phase.TAKEOFF, Phase.FLIGHT, Phase.BUFFER, Phase.STANCE),
                            (1, 1, 1, 0))
    assert plan.phase_at(1.0) == (Phase.STANCE, 1.0, 0)
    assert plan.phase_at(2.1)[0] == Phase.FLIGHT and plan.phase_at(2.1)[2] == 1
    assert plan.phase_at(3.5) == (Phase.STANCE, 0.5, 0)
    sample = plan.sample(1.0)
    assert (sample.torso_height, sample.wheel_z, sample.wheel_x) == (0.85, -0.85, 0.03)
    assert plan.pruned(2.3).phase_starts == (2.1, 2.6, 3.0)
    assert plan.pruned(2.3).sample(2.3) == plan.sample(2.3)
