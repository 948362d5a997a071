"""Tests of the takeoff timing and the H_pt choice for a box ahead."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelleg_common.plan import PiecewiseCubic
from wheelleg_planner.jump_plan import JumpPlan
from wheelleg_planner.obstacle_timing import (
    Box,
    ClearanceMargins,
    FlightProfile,
    GroundMotion,
    choose_clearance,
    clearances,
    minimum_clearance,
    time_takeoff,
)

R = 0.15  # wheel radius [m]
STEP = 1e-3  # grid of the planner's search [s]
MIN_SPEED, MAX_DELAY = 0.3, 5.0
MARGINS = ClearanceMargins(height_error=0.013, x_error=0.0, clearance=0.03)
KAPPA = 7.25 / 51.0  # the URDF robot's legs


def plan_for(H_pt: float, kappa: float = KAPPA) -> JumpPlan:
    """The config/planner.yaml jump (H0 0.85, H1 1.00, H_s 0.80, buffer dip 0.17 m ending
    at 8.0 m/s^2) from t = 0."""
    return JumpPlan.create(0.85, 1.00, 0.80, H_pt, 9.81, 0.17, 8.0, 0.0, 0.0, kappa)


def timing(H_pt, speed, box, robot, margins=MARGINS):
    plan = plan_for(H_pt)
    profile = FlightProfile.from_plan(plan, robot, STEP)
    ground = GroundMotion.constant(speed, MAX_DELAY + 2.0)
    return plan, time_takeoff(profile, ground, box, R, margins, MIN_SPEED, MAX_DELAY, STEP)


def disc_distance(plan: JumpPlan, robot, speed: float, delay: float, box: Box) -> float:
    """Independent of the planner's formula: the wheel disc against the box's boundary
    (near face, top, far face sampled every 1 mm) on a 0.2 ms grid of the flight from
    plan.sample (wheel bottom) and the whole CoM (x_com at a constant speed, wheel x =
    x_com - c_x(t)), the wheel x at liftoff = speed x (delay + t01). Smallest distance
    from the disc to the box [m] (negative: they overlap)."""
    from wheelleg_planner.whole_body import com_offset

    k = plan.keys
    tau = np.arange(0.0, k.flight_duration, 2e-4)
    samples = [plan.sample(plan.liftoff_time + u) for u in tau]
    bottom = np.array([s.wheel_bottom_height for s in samples])
    wz = np.array([s.wheel_z for s in samples])
    c_x = com_offset(robot, 0.0, wz)[0]
    h = 1e-6
    rate = (com_offset(robot, 0.0, -k.liftoff_height + h)[0]
            - com_offset(robot, 0.0, -k.liftoff_height - h)[0]) / (2 * h) * -k.liftoff_speed
    x_lo = speed * (delay + k.takeoff_duration)
    x_com = x_lo + c_x[0] + (speed + rate) * tau  # the whole CoM's speed at liftoff
    axle = np.stack([x_com - c_x, bottom + R], axis=1)
    heights = np.linspace(0.0, box.top, max(int(box.top / 0.001), 2))
    top_x = np.linspace(box.distance, box.distance + box.depth, max(int(box.depth / 0.001), 2))
    boundary = np.concatenate([
        np.stack([np.full_like(heights, box.distance), heights], axis=1),
        np.stack([top_x, np.full_like(top_x, box.top)], axis=1),
        np.stack([np.full_like(heights, box.distance + box.depth), heights], axis=1),
    ])
    gaps = np.linalg.norm(axle[:, None, :] - boundary[None, :, :], axis=2)
    return float(gaps.min() - R)


def test_minimum_clearance_by_hand():
    """H_pt >= top + height error + clearance: 0.30 + 0.013 + 0.03 = 0.343 m."""
    assert minimum_clearance(0.30, MARGINS) == pytest.approx(0.343)
    assert MARGINS.vertical == pytest.approx(0.043)


def test_clears_a_box_by_the_margin(urdf_robot):
    """A 0.30 m high, 0.1 m deep box 1.5 m ahead at 2 m/s with H_pt 0.40: the takeoff
    chosen keeps the disc >= 3 cm from the box after losing 1.3 cm of height, checked
    independently on a fine grid (whole-CoM x, plan.sample heights)."""
    box = Box(1.5, 0.1, 0.30)
    plan, result = timing(0.40, 2.0, box, urdf_robot)
    assert result.accepted, result.reason
    assert result.clearance >= 0.03
    lowered = Box(box.distance, box.depth, box.top + MARGINS.height_error)
    assert disc_distance(plan, urdf_robot, 2.0, result.delay, lowered) == pytest.approx(
        result.clearance, abs=2e-3)


def test_whole_body_x_moves_the_best_takeoff(urdf_robot):
    """With the legs' mass the wheels fly ~5 cm less far than at a constant 2 m/s (the
    whole CoM is 0.106 m/s slower than the torso at liftoff; test_whole_body): the
    takeoff for the same box comes later than with massless legs."""
    box = Box(1.5, 0.1, 0.30)
    ground = GroundMotion.constant(2.0, MAX_DELAY + 2.0)
    plan = plan_for(0.40)
    legs = time_takeoff(FlightProfile.from_plan(plan, urdf_robot, STEP), ground, box, R,
                        MARGINS, MIN_SPEED, MAX_DELAY, STEP)
    massless = time_takeoff(FlightProfile.from_plan(plan, None, STEP), ground, box, R,
                            MARGINS, MIN_SPEED, MAX_DELAY, STEP)
    assert legs.accepted and massless.accepted
    assert legs.delay > massless.delay + 0.005


def test_profile_covers_the_flight(urdf_robot):
    """The profile runs from liftoff to touchdown with 0 m at both ends and H_pt at the
    apex; its x shift is 0 at liftoff."""
    plan = plan_for(0.35)
    profile = FlightProfile.from_plan(plan, urdf_robot, STEP)
    assert profile.times[0] == 0.0
    assert profile.times[-1] == pytest.approx(plan.keys.flight_duration)
    assert np.diff(profile.times).max() <= STEP
    assert profile.heights[[0, -1]] == pytest.approx([0.0, 0.0], abs=1e-12)
    apex = np.interp(plan.keys.rise_duration, profile.times, profile.heights)
    assert apex == pytest.approx(0.35, abs=1e-5)
    assert profile.shift[0] == 0.0


def test_ground_motion_integrates_the_speed_reference():
    """x(u) of a 0 -> 2 m/s ramp (constant 0.8 m/s^2 after 0.5 s of jerk 1.6) by the
    trapezoid rule: at 1 s, 1.6/6 0.5^3 + (0.2 0.5 + 0.4 0.5^2) = 0.1333 m; before the
    command, extrapolated at the command's speed."""
    ramp = PiecewiseCubic((0.0, 0.5, 2.5, 3.0),
                          (0.0, 0.0, 0.8, 0.0, 0.2, 0.8, 0.0, 0.0,
                           1.8, 0.8, -0.8, 0.0, 2.0, 0.0, 0.0, 0.0))
    ground = GroundMotion.from_reference(ramp, 0.0, 5.0, 1e-3)
    x, v = ground.at(np.array([1.0, 3.0]))
    assert x[0] == pytest.approx(1.6 / 6 * 0.5**3 + 0.2 * 0.5 + 0.4 * 0.5**2, abs=1e-6)
    assert v[1] == pytest.approx(2.0)
    back, speed = ground.at(np.array([-0.5]))
    assert back[0] == 0.0 and speed[0] == 0.0


def test_too_close_is_rejected(urdf_robot):
    """0.2 m ahead at 2 m/s the takeoff would have had to start in the past."""
    _, result = timing(0.45, 2.0, Box(0.2, 0.0, 0.30), urdf_robot)
    assert not result.accepted and result.kind == "close"
    assert "too close to take off in time" in result.reason and result.delay < 0.0


def test_too_deep_is_rejected(urdf_robot):
    """A 1 m deep box at 2 m/s: the flight (1.0 m) is shorter than depth + 2 (R + 3 cm)."""
    _, result = timing(0.45, 2.0, Box(1.5, 1.0, 0.30), urdf_robot)
    assert not result.accepted and result.kind == "depth"
    assert "too short for the 1 m deep obstacle" in result.reason


def test_a_0_3_m_deep_box_at_2_m_s_with_0_45_m(urdf_robot):
    """Why a 0.3 m deep box is hard: at 2 m/s the wheels are within 4.3 cm of their apex
    for only ~0.13 s (0.26 m; they drop away quickly as the legs extend), so a 0.35 m top
    does not clear with H_pt 0.45 (0.057 m above the top + margin); a 0.25 m top does."""
    _, high = timing(0.45, 2.0, Box(1.5, 0.3, 0.35), urdf_robot)
    assert not high.accepted and high.kind == "depth"
    _, low = timing(0.45, 2.0, Box(1.5, 0.3, 0.25), urdf_robot)
    assert low.accepted, low.reason


@pytest.mark.parametrize("speed", [0.1, 0.29])
def test_speed_too_low_is_rejected(speed, urdf_robot):
    """Below min_speed no timed jump."""
    _, result = timing(0.45, speed, Box(1.5, 0.0, 0.30), urdf_robot)
    assert not result.accepted and result.kind == "speed"
    assert "speed too low" in result.reason


def test_too_far_is_rejected(urdf_robot):
    """An obstacle 15 m ahead at 2 m/s would need a ~7 s wait, above max_delay (5 s)."""
    _, result = timing(0.45, 2.0, Box(15.0, 0.0, 0.30), urdf_robot)
    assert not result.accepted and result.kind == "far"
    assert "obstacle too far" in result.reason


def test_reaching_the_box_on_the_ground_is_minus_infinity(urdf_robot):
    """A liftoff past the near edge, or a touchdown short of the far one: -inf."""
    profile = FlightProfile.from_plan(plan_for(0.45), urdf_robot, STEP)
    box = Box(1.5, 0.3, 0.30)
    for x_lo in (1.6, 0.0):  # past the near edge / lands (~1 m later) short of 1.8 m
        got = clearances(profile, np.array([x_lo]), np.array([2.0]), box, R, MARGINS)
        assert got[0] == -np.inf


def test_x_error_widens_the_box(urdf_robot):
    """A 3 cm x error costs clearance (the box is taken 3 cm longer at both ends)."""
    profile = FlightProfile.from_plan(plan_for(0.45), urdf_robot, STEP)
    box = Box(1.5, 0.1, 0.30)
    x_lo = np.arange(0.3, 1.2, 0.001)
    v = np.full_like(x_lo, 2.0)
    exact = clearances(profile, x_lo, v, box, R, MARGINS).max()
    wide = clearances(profile, x_lo, v, box, R,
                      ClearanceMargins(0.013, 0.03, 0.03)).max()
    assert wide < exact - 0.005


def test_choose_clearance_bisects_to_the_smallest(urdf_robot):
    """choose_clearance finds the smallest H_pt that clears, within 2 mm: a lower one is
    refused, it is accepted; if even the highest fails, its reason comes back."""
    box = Box(1.5, 0.2, 0.30)

    def attempt(h):
        return timing(h, 2.0, box, urdf_robot)

    h, plan, result = choose_clearance(0.343, 0.45, attempt)
    assert h is not None and result.accepted
    assert not attempt(h - 0.002)[1].accepted
    assert plan.keys.obstacle_height == pytest.approx(h)
    none, reason, failed = choose_clearance(0.343, 0.45,
                                            lambda h: timing(h, 2.0, Box(1.5, 0.2, 0.40),
                                                             urdf_robot))
    assert none is None and not failed.accepted and reason == failed.reason
    assert math.isnan(failed.delay)
