"""Tests of the takeoff timing for an obstacle ahead."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_planner.jump_plan import JumpPlan
from wheelleg_planner.obstacle_timing import WheelHeightProfile, clearances, time_takeoff

R = 0.15  # wheel radius [m]
STEP = 1e-3  # grid of the planner's search [s]
MIN_SPEED, MAX_DELAY = 0.3, 5.0


def plan_for(H_pt: float) -> JumpPlan:
    """The config/planner.yaml jump (H0 0.85, H1 1.00, H_s 0.80, buffer dip 0.17 m ending
    at 0.7 g) from t = 0."""
    return JumpPlan.create(0.85, 1.00, 0.80, H_pt, 9.81, 0.17, 0.7 * 9.81, 0.0, 0.0)


def timing(H_pt, speed, distance, depth, top):
    plan = plan_for(H_pt)
    profile = WheelHeightProfile.from_plan(plan, STEP)
    return plan, time_takeoff(profile, speed, distance, depth, R, top, MIN_SPEED, MAX_DELAY, STEP)


def box_hit(plan: JumpPlan, speed: float, distance: float, depth: float, top: float) -> bool:
    """Pure kinematics on a 0.1 ms grid from t = 0: does the wheel disc ever contain a box point?

    The axle moves at x = speed·t, height = wheel bottom + R; the box boundary (near
    face, top, far face) is sampled every 2 mm. Independent of the planner's formula.
    """
    times = np.arange(0.0, plan.end_time + 0.5, 1e-4)  # from the command at t = 0
    near = (speed * times > distance - R) & (speed * times < distance + depth + R)
    times = times[near]  # elsewhere the disc is horizontally clear of the box
    bottom = np.array([plan.sample(t).wheel_bottom_height for t in times])
    axle = np.stack([speed * times, bottom + R], axis=1)
    heights = np.linspace(0.0, top, max(int(top / 0.002), 2))
    top_x = np.linspace(distance, distance + depth, max(int(depth / 0.002), 2))
    boundary = np.concatenate([
        np.stack([np.full_like(heights, distance), heights], axis=1),
        np.stack([top_x, np.full_like(top_x, top)], axis=1),
        np.stack([np.full_like(heights, distance + depth), heights], axis=1),
    ])
    gaps = np.linalg.norm(axle[:, None, :] - boundary[None, :, :], axis=2)
    return bool((gaps < R).any())


def test_clears_a_deep_box_at_two_metres_per_second():
    """A 0.30 m high, 0.3 m deep box 1.5 m ahead at 2 m/s (H_pt 0.45): cleared on a fine grid."""
    plan, result = timing(0.45, 2.0, 1.5, 0.3, 0.30)
    assert result.accepted, result.reason
    assert 0.0 <= result.delay < (1.5 + 0.15) / 2.0  # apex a little before the box middle
    assert result.clearance >= 0.0
    shifted = dataclasses.replace(plan, t_start=result.delay)
    assert not box_hit(shifted, 2.0, 1.5, 0.3, 0.30)
    # The check can fail: the apex centred on the box middle lands on the far edge.
    centred = dataclasses.replace(plan, t_start=(1.5 + 0.15) / 2.0 - plan.apex_time)
    assert box_hit(centred, 2.0, 1.5, 0.3, 0.30)


def test_clears_a_thin_obstacle_with_margin():
    """A thin 0.40 m obstacle (H_pt 0.45 - 0.05 margin) 1.5 m ahead at 2 m/s is cleared."""
    plan, result = timing(0.45, 2.0, 1.5, 0.0, 0.40)
    assert result.accepted, result.reason
    assert not box_hit(dataclasses.replace(plan, t_start=result.delay), 2.0, 1.5, 0.0, 0.40)


def test_too_close_is_rejected():
    """0.2 m ahead at 2 m/s the takeoff would have had to start in the past."""
    _, result = timing(0.45, 2.0, 0.2, 0.0, 0.40)
    assert not result.accepted
    assert "too close to take off in time" in result.reason


def test_too_deep_is_rejected():
    """A 1 m deep box at 2 m/s: the edge alone could be cleared, the depth not."""
    _, result = timing(0.45, 2.0, 1.5, 1.0, 0.30)
    assert not result.accepted
    assert "obstacle too deep to clear at this speed" in result.reason


@pytest.mark.parametrize("speed", [0.1, 0.5])
def test_speed_too_low_is_rejected(speed):
    """Below min_speed, or too slow for the wheel to pass over even a thin edge."""
    _, result = timing(0.45, speed, 1.5, 0.0, 0.40)
    assert not result.accepted
    assert "speed too low" in result.reason


def test_too_far_is_rejected():
    """An obstacle 20 m ahead at 2 m/s would need a ~10 s wait, above max_delay."""
    _, result = timing(0.45, 2.0, 20.0, 0.0, 0.40)
    assert not result.accepted
    assert "obstacle too far" in result.reason


def test_reaching_the_box_on_the_ground_is_minus_infinity():
    """A takeoff so late that the axle is past the box at liftoff gives −inf clearance."""
    profile = WheelHeightProfile.from_plan(plan_for(0.45), STEP)
    late = np.array([2.0])  # axle at liftoff: 2·(2.0 + 0.135) = 4.3 m, past a box at 1.5 m
    early = np.array([-1.0])  # touchdown before the box: wheel drives into it afterwards
    for delays in (late, early):
        assert clearances(profile, 2.0, delays, 1.5, 0.3, R, 0.30)[0] == -np.inf


def test_profile_covers_the_flight():
    """The profile runs from liftoff to touchdown with 0 m at both ends and H_pt at the apex."""
    plan = plan_for(0.35)
    profile = WheelHeightProfile.from_plan(plan, STEP)
    assert profile.times[0] == pytest.approx(plan.keys.takeoff_duration)
    assert profile.times[-1] - profile.times[0] == pytest.approx(plan.keys.flight_duration)
    assert np.diff(profile.times).max() <= STEP
    assert profile.heights[[0, -1]] == pytest.approx([0.0, 0.0], abs=1e-12)
    apex = np.interp(profile.apex_time, profile.times, profile.heights)
    assert apex == pytest.approx(0.35, abs=1e-5)
