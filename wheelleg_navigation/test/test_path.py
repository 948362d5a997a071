"""The path: arc length, the rounded square's geometry, the windowed nearest point."""

import math

import pytest

from wheelleg_navigation.path import PlanarPath, rounded_square


def test_the_rounded_square_has_the_length_of_its_sides_and_arcs():
    """One lap: 4 straights (side - 2 r) and a full circle of radius r (the quarter
    circles' chords lose < 1e-4 of it at 5 cm spacing); it ends where it starts."""
    side, r = 10.0, 2.0
    path = rounded_square(side, r, 2)
    lap = 4 * (side - 2 * r) + 2 * math.pi * r
    assert path.length == pytest.approx(2 * lap, rel=1e-4)
    assert path.xy[-1] == pytest.approx([0.0, 0.0], abs=1e-9)
    assert path.xy[:, 0].max() == pytest.approx(side - r, abs=1e-9)  # first corner at x 8
    assert path.xy[:, 1].max() == pytest.approx(side, abs=1e-9)
    assert path.xy[:, 0].min() == pytest.approx(-r, abs=1e-9)


def test_a_point_is_projected_on_the_window_of_arc_length_it_is_looked_for_in():
    """A point beside the first side projects on lap 1 or on lap 2, as the window says;
    the cross-track sign is + on the left of the path."""
    path = rounded_square(10.0, 2.0, 2)
    lap = path.length / 2
    first = path.closest(3.0, 0.4)
    assert first.s == pytest.approx(3.0) and first.cross_track == pytest.approx(0.4)
    second = path.closest(3.0, -0.4, lap - 1.0, lap + 5.0)
    assert second.s == pytest.approx(lap + 3.0, abs=1e-6)
    assert second.cross_track == pytest.approx(-0.4)


def test_beyond_its_end_the_path_goes_on_straight():
    """at(s) past the end extends the last segment (a lookahead past the goal)."""
    path = PlanarPath([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)])
    end = path.at(path.length + 0.5)
    assert (end.x, end.y) == pytest.approx((1.0, 1.5)) and end.heading == pytest.approx(math.pi / 2)


@pytest.mark.parametrize("points", [[(0.0, 0.0)], [(0.0, 0.0), (0.0, 0.0)],
                                    [(0.0, 0.0), (math.nan, 1.0)]])
def test_a_path_without_two_distinct_finite_points_is_refused(points):
    with pytest.raises(ValueError):
        PlanarPath(points)


def test_a_square_that_cannot_be_drawn_is_refused():
    with pytest.raises(ValueError, match="corner_radius"):
        rounded_square(2.0, 1.5, 1)
