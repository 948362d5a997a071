"""Tests of the command, speed, reach and torque checks."""

from __future__ import annotations

import dataclasses
import math

import pytest

from wheelleg_planner.jump_plan import JumpPlan
from wheelleg_planner.validation import (
    command_problem,
    knee_torque,
    leg_loads,
    load_problem,
    reach_problem,
    speed_problem,
)

# Torque rule by hand (m = 40 kg, g = 9.81, L = 0.5 m, R = 0.15 m, h = 0.2 m, buffer 0.4 s):
#   takeoff: z'' = v1²/0.3, F = 40 (9.81 + z'')/2, at H0: d = 0.85 - 0.1 - 0.15 = 0.60,
#            cos α = 0.6, sin α = 0.8, τ = F·0.5·0.8 = 0.4 F
#   buffer:  peak z'' = 4 v3/T (at t = 0), lowest z = H0 - v3 T·4/27 (at t = T/3),
#            d = z - 0.25, τ = F·0.5·sqrt(1 - d²)
HAND = {
    # z'' = 0.981/0.3 = 3.27; F = 20·13.08 = 261.6; τ = 104.64
    # z''_b = 4·1.98091/0.4 = 19.809; F = 20·29.619 = 592.4; z = 0.85 - 0.11738 = 0.73262
    # d = 0.48262, τ = 592.4·0.5·0.87582 = 259.4
    0.25: dict(takeoff=104.64, buffer=259.4, lowest=0.73262),
    # z'' = 9.81; F = 392.4; τ = 156.96
    # z''_b = 24.261; F = 681.4; z = 0.85 - 0.14377 = 0.70623; d = 0.45623; τ = 303.2
    0.35: dict(takeoff=156.96, buffer=303.2, lowest=0.70623),
    # z'' = 16.35; F = 523.2; τ = 209.28
    # z''_b = 28.014; F = 756.5; z = 0.85 - 0.16601 = 0.68399; d = 0.43399; τ = 340.8
    0.45: dict(takeoff=209.28, buffer=340.8, lowest=0.68399),
}


def plan_for(H_pt: float) -> JumpPlan:
    return JumpPlan.create(0.85, 1.00, 0.80, H_pt, 9.81, 0.4, 0.0, 0.0)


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
        ((math.nan, False, 0.0, 0.0), "obstacle_height is not a finite number"),
        ((0.35, True, math.inf, 0.0), "distance_to_obstacle is not a finite number"),
        ((0.35, False, 0.0, -math.inf), "obstacle_depth is not a finite number"),
        ((0.0, False, 0.0, 0.0), "obstacle_height must be > 0"),
        ((-0.3, False, 0.0, 0.0), "obstacle_height must be > 0"),
        ((0.20, False, 0.0, 0.0), "outside the accepted range [0.25, 0.45]"),
        ((0.46, False, 0.0, 0.0), "outside the accepted range [0.25, 0.45]"),
        ((0.35, True, -0.1, 0.0), "distance_to_obstacle must be >= 0"),
        ((0.35, True, 1.0, -0.2), "obstacle_depth must be >= 0"),
    ],
)
def test_command_problems(fields, message, config):
    """Each malformed or out-of-range command field is rejected with its own reason."""
    problem = command_problem(*fields, config)
    assert problem is not None and message in problem


@pytest.mark.parametrize("H_pt", [0.25, 0.45])
def test_command_accepted_at_range_ends(H_pt, config):
    """The range ends are accepted; a negative distance is ignored without has_distance."""
    assert command_problem(H_pt, False, -1.0, 0.0, config) is None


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
    """A 300 N·m knee (270 allowed) refuses the 0.45 m buffer (340.8 N·m), allows 0.25 m (259.4)."""
    weak = dataclasses.replace(robot, knee_torque_limit=300.0)
    problem = load_problem(plan_for(0.45), config, weak)
    assert problem is not None and "buffer needs 340.8 N·m" in problem
    assert "above what the torque limits allow" in problem
    assert load_problem(plan_for(0.25), config, weak) is None
    weaker = dataclasses.replace(robot, knee_torque_limit=200.0)  # 180 allowed < 209.3
    assert "takeoff needs 209.3 N·m" in load_problem(plan_for(0.45), config, weaker)


def test_buffer_depth_rejects(config, robot):
    """min_buffer_torso_height 0.70 m refuses the 0.45 m jump (dips to 0.684 m), not 0.25 m."""
    strict = dataclasses.replace(config, min_buffer_torso_height=0.70)
    problem = load_problem(plan_for(0.45), strict, robot)
    assert problem is not None and "buffer dips the torso to 0.684 m" in problem
    assert load_problem(plan_for(0.25), strict, robot) is None
