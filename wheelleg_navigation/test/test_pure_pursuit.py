"""Regulated pure pursuit: the arc to the lookahead point (curvature 2 y / L^2, Coulter
1992), Nav2's regulation laws, the stop at the goal."""

import dataclasses
import math

import pytest

from wheelleg_navigation.path import PlanarPath
from wheelleg_navigation.pure_pursuit import PursuitParams, RegulatedPurePursuit

PARAMS = PursuitParams(desired_speed=1.5, lookahead_time=1.0, min_lookahead=0.6,
                       max_lookahead=2.0, min_radius=0.9, max_yaw_rate=1.0,
                       max_lateral_acceleration=2.0, approach_deceleration=0.5,
                       goal_tolerance=0.1, search_window=2.0)
STRAIGHT = PlanarPath([(0.0, 0.0), (50.0, 0.0)])


def test_beside_a_straight_path_it_steers_back_on_the_arc_through_the_lookahead_point():
    """0.3 m right of the path, heading along it, at 1.5 m/s: lookahead 1.5 m, the point
    (1.5, 0.3) in the robot's frame (moved along by the foot), curvature 2 y / (x^2 + y^2),
    a left turn; yaw rate = v x curvature."""
    pursuit = RegulatedPurePursuit(STRAIGHT, PARAMS)
    c = pursuit.step(10.0, -0.3, 0.0, 1.5)
    assert c.lookahead == pytest.approx(1.5)
    assert c.curvature == pytest.approx(2 * 0.3 / (1.5 ** 2 + 0.3 ** 2))
    assert c.yaw_rate == pytest.approx(c.forward_speed * c.curvature) and c.yaw_rate > 0
    assert c.projection.cross_track == pytest.approx(-0.3)


def test_on_the_path_it_drives_straight_at_the_desired_speed():
    c = RegulatedPurePursuit(STRAIGHT, PARAMS).step(5.0, 0.0, 0.0, 1.5)
    assert c.forward_speed == pytest.approx(1.5) and c.yaw_rate == pytest.approx(0.0)


def test_a_tight_arc_lowers_the_speed_within_the_yaw_and_lateral_limits():
    """A path turning on a 0.5 m radius: radius < min_radius scales v by r / r_min, then
    v <= max_yaw_rate / kappa and v <= sqrt(a_lat / kappa)."""
    r = 0.5
    arc = PlanarPath([(r * math.sin(a), r - r * math.cos(a))
                      for a in [i * math.pi / 200 for i in range(201)]])
    c = RegulatedPurePursuit(arc, dataclasses.replace(PARAMS, min_lookahead=0.3)).step(
        0.0, 0.0, 0.0, 0.0)
    k = abs(c.curvature)
    assert k > 1 / PARAMS.min_radius
    expected = min(1.5 / (k * PARAMS.min_radius), 1.0 / k, math.sqrt(2.0 / k))
    assert c.forward_speed == pytest.approx(expected)
    assert abs(c.yaw_rate) <= PARAMS.max_yaw_rate + 1e-12
    assert c.forward_speed * abs(c.yaw_rate) <= PARAMS.max_lateral_acceleration + 1e-12


def test_towards_the_goal_it_slows_to_the_approach_deceleration_and_stops_within_tolerance():
    """v <= sqrt(2 a d) with d the distance left; within goal_tolerance: zero, reached."""
    pursuit = RegulatedPurePursuit(STRAIGHT, PARAMS)
    c = pursuit.step(49.0, 0.0, 0.0, 1.0)
    assert c.forward_speed == pytest.approx(math.sqrt(2 * 0.5 * 1.0))
    c = pursuit.step(49.95, 0.0, 0.0, 0.2)
    assert c.goal_reached and c.forward_speed == 0.0 and c.yaw_rate == 0.0


def test_progress_never_goes_back():
    """The nearest point is searched ahead of the last progress: a pose that falls back
    keeps the progress (a path passing a place twice is followed lap by lap)."""
    pursuit = RegulatedPurePursuit(STRAIGHT, PARAMS)
    pursuit.step(10.0, 0.0, 0.0, 1.5)
    pursuit.step(9.0, 0.0, 0.0, 1.5)
    assert pursuit.progress == pytest.approx(10.0)


def test_lookahead_bounds_must_be_ordered():
    with pytest.raises(ValueError, match="min_lookahead"):
        dataclasses.replace(PARAMS, min_lookahead=3.0)
