"""Tests of the command, speed, reach and torque checks."""

from __future__ import annotations

import dataclasses
import math

import pytest

from wheelleg_planner.jump_plan import JumpPlan
from wheelleg_planner.validation import (
    clearance_range,
    command_problem,
    grip_acceleration_limit,
    grip_problem,
    wheel_load,
    knee_torque,
    leg_loads,
    load_problem,
    reach_problem,
    speed_problem,
)

# Torque rule by hand (m = 40 kg, g = 9.81, L = 0.5 m, R = 0.15 m, h = 0.2 m; buffer dip
# 0.17 m ending at a_end = 0.7 g = 6.867 m/s^2, massless legs):
#   takeoff: z'' = v1²/0.3, F = 40 (9.81 + z'')/2, at H0: d = 0.85 - 0.1 - 0.15 = 0.60,
#            cos α = 0.6, sin α = 0.8, τ = F·0.5·0.8 = 0.4 F
#   buffer:  t_c = (sqrt(v3² + 6 a_end 0.17) - v3) / a_end, z''(p3) = 2 v3 / t_c - a_end;
#            the peak along the buffer is at touchdown (at H0, τ = 0.4 F) for 0.35 and
#            0.45 m; for 0.25 m it is 14 ms later (188.3 N·m, 187.8 at touchdown)
HAND = {
    # z'' = 0.981/0.3 = 3.27; F = 20·13.08 = 261.6; τ = 104.64
    # v3 = 1.98091, t_c = (sqrt(3.924 + 7.00434) - 1.98091)/6.867 = 0.192937,
    # z''(p3) = 3.96182/0.192937 - 6.867 = 13.667; at p3 τ = 0.4·20·23.477 = 187.82
    0.25: dict(takeoff=104.64, buffer=188.27, lowest=0.68),
    # z'' = 9.81; F = 392.4; τ = 156.96
    # v3 = 2.42611, t_c = (sqrt(5.886 + 7.00434) - 2.42611)/6.867 = 0.169536,
    # z''(p3) = 4.85222/0.169536 - 6.867 = 21.7536; τ = 0.4·20·31.5636 = 252.51
    0.35: dict(takeoff=156.96, buffer=252.51, lowest=0.68),
    # z'' = 16.35; F = 523.2; τ = 209.28
    # v3 = 2.80143, t_c = 0.153262, z''(p3) = 29.6905; τ = 0.4·20·39.5005 = 316.00
    0.45: dict(takeoff=209.28, buffer=316.00, lowest=0.68),
}


def plan_for(H_pt: float, dip: float = 0.17, end_deceleration: float = 0.7 * 9.81) -> JumpPlan:
    return JumpPlan.create(0.85, 1.00, 0.80, H_pt, 9.81, dip, end_deceleration, 0.0, 0.0)


@pytest.mark.parametrize("H_pt", sorted(HAND))
def test_leg_loads_match_hand_numbers(H_pt, robot):
    """Worst-case knee torques and the buffer's lowest torso height equal the hand values."""
    loads = leg_loads(plan_for(H_pt), robot)
    hand = HAND[H_pt]
    assert loads.takeoff_knee_torque == pytest.approx(hand["takeoff"], abs=0.05)
    assert loads.buffer_knee_torque == pytest.approx(hand["buffer"], abs=0.1)
    assert loads.buffer_lowest_height == pytest.approx(hand["lowest"], abs=1e-5)


def test_knee_torque_is_virtual_work(robot):
    """τ = F·|∂d/∂q| for unequal links too, and F·L·sin α for equal ones (d = 2L cos α)."""
    assert knee_torque(100.0, 0.85, robot) == pytest.approx(100.0 * 0.5 * 0.8)
    uneven = dataclasses.replace(robot, thigh_length=0.45, shank_length=0.55)
    L1, L2, F, z = 0.45, 0.55, 300.0, 0.80
    d = z - 0.1 - 0.15
    q = math.acos((d * d - L1 * L1 - L2 * L2) / (2 * L1 * L2))
    h = 1e-7

    def distance(angle: float) -> float:
        return math.sqrt(L1 * L1 + L2 * L2 + 2 * L1 * L2 * math.cos(angle))

    dd_dq = (distance(q + h) - distance(q - h)) / (2 * h)
    assert knee_torque(F, z, uneven) == pytest.approx(F * abs(dd_dq), rel=1e-6)


def test_reach(robot):
    """The leg reaches hip-to-axle distances in (0, 1.0] m: torso heights (0.25, 1.25] m."""
    assert reach_problem(1.25, robot) is None
    assert "outside the leg's reach" in reach_problem(1.26, robot)
    assert "outside the leg's reach" in reach_problem(0.25, robot)
    with pytest.raises(ValueError, match="reach"):
        knee_torque(100.0, 1.3, robot)


@pytest.mark.parametrize(
    "fields, message",
    [
        ((math.nan, 0.0, False, 0.0, 0.0), "obstacle_height is not a finite number"),
        ((0.0, math.inf, False, 0.0, 0.0), "wheel_clearance is not a finite number"),
        ((0.35, 0.0, True, math.inf, 0.0), "distance_to_obstacle is not a finite number"),
        ((0.35, 0.0, False, 0.0, -math.inf), "obstacle_depth is not a finite number"),
        ((0.0, 0.0, False, 0.0, 0.0), "give obstacle_height (the obstacle's top) or "
                                      "wheel_clearance (H_pt) > 0: both are 0"),
        ((-0.3, 0.0, False, 0.0, 0.0), "obstacle_height must be >= 0"),
        ((0.0, -0.3, False, 0.0, 0.0), "wheel_clearance must be >= 0"),
        ((0.0, 0.20, False, 0.0, 0.0), "wheel_clearance 0.2 m is outside the accepted range "
                                       "[0.25, 0.515]"),
        ((0.0, 0.52, False, 0.0, 0.0), "outside the accepted range [0.25, 0.515]"),
        ((0.35, 0.0, True, -0.1, 0.0), "distance_to_obstacle must be >= 0"),
        ((0.35, 0.0, True, 1.0, -0.2), "obstacle_depth must be >= 0"),
    ],
)
def test_command_problems(fields, message, config):
    """Each malformed or out-of-range command field is rejected with its own reason."""
    problem = command_problem(*fields, config)
    assert problem is not None and message in problem


@pytest.mark.parametrize("H_pt", [0.25, 0.515])
def test_command_accepted_at_range_ends(H_pt, config):
    """The range ends are accepted; a negative distance is ignored without has_distance;
    an obstacle top alone is any height > 0 (the margin is checked by clearance_range)."""
    assert command_problem(0.0, H_pt, False, -1.0, 0.0, config) is None
    assert command_problem(0.6, 0.0, False, 0.0, 0.0, config) is None


def test_clearance_range(config):
    """H_pt from the command (margin 0.013 + 0.03 = 0.043 m): an explicit wheel_clearance as
    given; a top alone top + 0.043 (at least min_jump_height 0.25), up to max_jump_height
    0.515 with a distance (a 0.45 m top: 0.493 m); an explicit H_pt below top + 0.043 or a
    top above 0.515 - 0.043 = 0.472 m without one are refused, naming the numbers."""
    assert clearance_range(0.0, 0.515, False, config) == (0.515, 0.515)
    assert clearance_range(0.30, 0.0, False, config) == pytest.approx((0.343, 0.343))
    assert clearance_range(0.30, 0.0, True, config) == pytest.approx((0.343, 0.515))
    assert clearance_range(0.45, 0.0, True, config) == pytest.approx((0.493, 0.515))
    assert clearance_range(0.10, 0.0, False, config) == (0.25, 0.25)
    assert clearance_range(0.30, 0.40, True, config) == (0.40, 0.40)
    assert clearance_range(0.30, 0.343, False, config) == (0.343, 0.343)
    low = clearance_range(0.30, 0.34, False, config)
    assert low == ("wheel_clearance 0.34 m is below obstacle_height 0.3 m + margin 0.043 m = "
                   "wheel_height_tracking_error 0.013 + required_obstacle_clearance 0.03: at "
                   "least 0.343 m")
    high = clearance_range(0.50, 0.0, True, config)
    assert high == ("obstacle top 0.5 m needs H_pt 0.543 m > max_jump_height 0.515 m (margin "
                    "0.043 m = wheel_height_tracking_error 0.013 + required_obstacle_clearance "
                    "0.03); max obstacle at this margin 0.472 m")


def test_speed_problem(config):
    """A jump is refused above max_jump_speed (2.5 m/s), now or as the ramp's target."""
    assert speed_problem(2.0, 2.0, config) is None
    assert "above max_jump_speed" in speed_problem(2.6, 2.0, config)
    assert "above max_jump_speed" in speed_problem(2.0, -2.7, config)


@pytest.mark.parametrize("H_pt", sorted(HAND))
def test_all_heights_fit_400_nm(H_pt, config, robot):
    """With a 400 N·m knee and safety 0.9 (360 N·m) every jump of 0.25-0.45 m is allowed."""
    assert load_problem(plan_for(H_pt), config, robot) is None


def test_torque_limit_rejects(config, robot):
    """A 300 N·m knee (270 allowed) refuses the 0.45 m buffer (316.0 N·m), allows 0.25 m (188.3)."""
    weak = robot.with_effort_limit("knee", 300.0)
    problem = load_problem(plan_for(0.45), config, weak)
    assert problem is not None and "buffer needs 316.0 N·m" in problem
    assert "above what the torque limits allow" in problem
    assert load_problem(plan_for(0.25), config, weak) is None
    weaker = robot.with_effort_limit("knee", 200.0)  # 180 allowed < 209.3
    assert "takeoff needs 209.3 N·m" in load_problem(plan_for(0.45), config, weaker)


def test_buffer_depth_rejects(config, robot):
    """min_buffer_torso_height 0.70 m refuses the 0.17 m dip (to 0.680 m), not a 0.12 m one."""
    strict = dataclasses.replace(config, min_buffer_torso_height=0.70)
    problem = load_problem(plan_for(0.45), strict, robot)
    assert problem is not None and "buffer dips the torso to 0.680 m" in problem
    assert load_problem(plan_for(0.25, dip=0.12), strict, robot) is None


def test_grip_limit_by_hand(config, robot, urdf_robot):
    """a_grip = (1 - 0.3) g / (1 - kappa): 0.7 x 9.81 = 6.867 m/s^2 with massless legs,
    6.867 / (1 - 7.25/51) = 6.867 / 0.857843 = 8.00496 m/s^2 for the URDF robot; the wheel
    load M (g + (1 - kappa) z'')/2 is then 0.3 of the static 250.155 N (51 kg)."""
    assert grip_acceleration_limit(config, robot) == pytest.approx(6.867, rel=1e-12)
    limit = grip_acceleration_limit(config, urdf_robot)
    assert limit == pytest.approx(6.867 / (1 - 7.25 / 51.0), rel=1e-12)
    assert limit == pytest.approx(8.00496, abs=1e-5)
    assert wheel_load(0.0, config, urdf_robot) == pytest.approx(51.0 * 9.81 / 2)
    assert wheel_load(-limit, config, urdf_robot) == pytest.approx(0.3 * 51.0 * 9.81 / 2)


def test_grip_rule_rejects_a_pulling_buffer(config, robot):
    """A buffer ending at -12 m/s^2 (> 0.7 g) is refused with the numbers: z'' at its end,
    the limit and the wheel load left, 40 (9.81 - 12) / 2 = -43.8 N (off the ground); the
    planner's own buffer (ending at -0.7 g) passes; so does every takeoff (z'' > 0)."""
    problem = grip_problem(plan_for(0.45, end_deceleration=12.0), config, robot)
    assert problem is not None
    assert "buffer extension asks z'' = -12.00 m/s^2" in problem
    assert "below -6.87 m/s^2" in problem and "fall to -44 N of 196 N static" in problem
    assert "buffer extension" in load_problem(plan_for(0.45, end_deceleration=12.0), config,
                                              robot)
    for H_pt in (0.25, 0.35, 0.45):
        assert grip_problem(plan_for(H_pt), config, robot) is None
        assert plan_for(H_pt).takeoff.sample(0.0)[2] > 0.0


def test_the_papers_single_buffer_cubic_pulls(config, urdf_robot):
    """The single Eq. 9 buffer cubic (H0, -v3) -> (H0, 0) over T ends at z'' = -2 v3 / T:
    for 0.45 m with the legs' mass (v3 = 2.8262 m/s) and T = 0.4 s, -14.13 m/s^2, below
    the -8.00 m/s^2 the grip rule allows (each wheel's load would be 51 (9.81 - 0.8578 x
    14.13) / 2 = -59 N): the reason the buffer got its second cubic."""
    from wheelleg_planner.cubic import CubicSegment

    v3 = 2.8262
    single = CubicSegment(0.85, -v3, 0.85, 0.0, 0.4)
    end = single.sample(0.4)[2]
    assert end == pytest.approx(-2 * v3 / 0.4)
    assert end < -grip_acceleration_limit(config, urdf_robot)
    assert wheel_load(end, config, urdf_robot) == pytest.approx(-59.0, abs=1.0)
