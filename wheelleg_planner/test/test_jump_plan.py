"""Tests of the Eq. 8 key points and the piecewise jump reference."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from wheelleg_planner.jump_plan import JumpKeyPoints, JumpPlan, Phase

H0, H1, H_S, G = 0.85, 1.00, 0.80, 9.81
DIP, END_DECEL = 0.17, 0.7 * 9.81  # buffer: 0.17 m dip, the massless legs' grip limit 0.7 g

# Eq. 8 by hand, H0 = 0.85, H1 = 1.00, H_s = 0.80, g = 9.81:
#   v1 = sqrt(2 g (H_pt + 0.80 - 1.00)), v3 = sqrt(2 g (H_pt + 0.80 - 0.85)),
#   t01 = 2 * 0.15 / v1, t12 = v1 / g, t23 = v3 / g, H2 = 0.80 + H_pt.
HAND = {
    # v1 = sqrt(2*9.81*0.05) = sqrt(0.981) = 0.99045; v3 = sqrt(2*9.81*0.20) = sqrt(3.924) = 1.98091
    # t01 = 0.30/0.99045 = 0.30289; t12 = 0.99045/9.81 = 0.10096; t23 = 1.98091/9.81 = 0.20193
    0.25: dict(v1=0.99045, v3=1.98091, t01=0.30289, t12=0.10096, t23=0.20193, H2=1.05),
    # v1 = sqrt(2*9.81*0.15) = sqrt(2.943) = 1.71552; v3 = sqrt(2*9.81*0.30) = sqrt(5.886) = 2.42611
    # t01 = 0.30/1.71552 = 0.17487; t12 = 1.71552/9.81 = 0.17487; t23 = 2.42611/9.81 = 0.24731
    0.35: dict(v1=1.71552, v3=2.42611, t01=0.17487, t12=0.17487, t23=0.24731, H2=1.15),
    # v1 = sqrt(2*9.81*0.25) = sqrt(4.905) = 2.21472; v3 = sqrt(2*9.81*0.40) = sqrt(7.848) = 2.80143
    # t01 = 0.30/2.21472 = 0.13546; t12 = 2.21472/9.81 = 0.22576; t23 = 2.80143/9.81 = 0.28557
    0.45: dict(v1=2.21472, v3=2.80143, t01=0.13546, t12=0.22576, t23=0.28557, H2=1.25),
}


def make_plan(H_pt: float, t_start: float = 1.0) -> JumpPlan:
    return JumpPlan.create(H0, H1, H_S, H_pt, G, DIP, END_DECEL, t_start, 0.0)


@pytest.mark.parametrize("H_pt", sorted(HAND))
def test_eq8_numbers(H_pt):
    """v1, v3, t01, t12, t23 and H2 equal the hand-computed Eq. 8 values."""
    keys = JumpKeyPoints.from_heights(H0, H1, H_S, H_pt, G)
    hand = HAND[H_pt]
    got = (keys.liftoff_speed, keys.touchdown_speed, keys.takeoff_duration,
           keys.rise_duration, keys.fall_duration, keys.apex_height)
    want = (hand["v1"], hand["v3"], hand["t01"], hand["t12"], hand["t23"], hand["H2"])
    assert got == pytest.approx(want, abs=6e-5)


@pytest.mark.parametrize("H_pt", sorted(HAND))
def test_flight_time_is_t12_plus_t23(H_pt):
    """Wheels leave the ground at p1 and touch down at p3, t12 + t23 later."""
    plan = make_plan(H_pt)
    hand = HAND[H_pt]
    assert plan.keys.flight_duration == pytest.approx(hand["t12"] + hand["t23"], abs=1e-4)
    assert plan.touchdown_time - plan.liftoff_time == pytest.approx(plan.keys.flight_duration)
    assert plan.sample(plan.liftoff_time - 1e-6).phase is Phase.TAKEOFF
    assert plan.sample(plan.liftoff_time).phase is Phase.FLIGHT
    assert plan.sample(plan.touchdown_time - 1e-6).phase is Phase.FLIGHT
    assert plan.sample(plan.touchdown_time).phase is Phase.BUFFER


@pytest.mark.parametrize("H_pt", sorted(HAND))
def test_segments_meet_their_end_conditions(H_pt):
    """Takeoff, retract, extend and the buffer's two cubics start and end at their key
    points (p3' = the buffer's lowest point, H0 - dip)."""
    plan = make_plan(H_pt)
    k = plan.keys
    v1, v3 = k.liftoff_speed, k.touchdown_speed
    for segment, start, end in (
        (plan.takeoff, (H0, 0.0), (H1, v1)),
        (plan.retract, (-H1, -v1), (-H_S, 0.0)),
        (plan.extend, (-H_S, 0.0), (-H0, 0.0)),
        (plan.compression, (H0, -v3), (H0 - DIP, 0.0)),
        (plan.extension, (H0 - DIP, 0.0), (H0, 0.0)),
    ):
        assert segment.sample(0.0)[:2] == pytest.approx(start, abs=1e-12)
        assert segment.sample(segment.duration)[:2] == pytest.approx(end, abs=1e-12)


@pytest.mark.parametrize("H_pt", sorted(HAND))
def test_takeoff_is_constant_acceleration_with_a_step(H_pt):
    """With t01 of Eq. 8 the takeoff cubic has a = 0: z'' = v1²/(2(H1−H0)) from its start on."""
    plan = make_plan(H_pt)
    a, *_ = plan.takeoff.coefficients
    assert a == pytest.approx(0.0, abs=1e-9)
    expected = HAND[H_pt]["v1"] ** 2 / (2 * 0.15)  # 0.45 m: 2.21472² / 0.3 = 16.35 m/s²
    for t in (plan.t_start, plan.t_start + 0.5 * plan.keys.takeoff_duration):
        assert plan.sample(t).torso_acceleration == pytest.approx(expected, rel=1e-4)
    assert plan.sample(plan.t_start - 1e-9).torso_acceleration == 0.0


@pytest.mark.parametrize("H_pt", sorted(HAND))
def test_continuity_across_phase_boundaries(H_pt):
    """Torso z, ż and wheel z join at p0, p1, p2, p3, p4; wheel ż too except at touchdown.

    At touchdown (p3) the wheel stops on the ground while the torso still falls at v3,
    so the wheel's velocity relative to the torso jumps from 0 to +v3: the impact.
    """
    plan = make_plan(H_pt)
    eps = 1e-9
    v3 = plan.keys.touchdown_speed
    for boundary in (plan.t_start, plan.liftoff_time, plan.apex_time, plan.touchdown_time,
                     plan.bottom_time, plan.end_time):
        before, after = plan.sample(boundary - eps), plan.sample(boundary + eps)
        assert after.torso_height == pytest.approx(before.torso_height, abs=1e-6)
        assert after.torso_velocity == pytest.approx(before.torso_velocity, abs=1e-6)
        assert after.wheel_z == pytest.approx(before.wheel_z, abs=1e-6)
        jump = v3 if boundary == plan.touchdown_time else 0.0
        assert after.wheel_vz - before.wheel_vz == pytest.approx(jump, abs=1e-6)


@pytest.mark.parametrize("H_pt", sorted(HAND))
def test_heights_at_key_points(H_pt):
    """Torso at H1 at liftoff, H2 at the apex, H0 at touchdown; wheel bottom at H_pt at the apex."""
    plan = make_plan(H_pt)
    assert plan.sample(plan.liftoff_time).torso_height == pytest.approx(H1)
    apex = plan.sample(plan.apex_time)
    assert apex.torso_height == pytest.approx(HAND[H_pt]["H2"])
    assert apex.torso_velocity == pytest.approx(0.0, abs=1e-12)
    assert apex.wheel_z == pytest.approx(-H_S)
    assert apex.wheel_bottom_height == pytest.approx(H_pt)
    assert plan.sample(plan.touchdown_time - 1e-12).torso_height == pytest.approx(H0)


def test_wheel_on_the_ground_outside_flight():
    """In stance, takeoff and buffer the wheel bottom is at height 0 (wheel = −torso)."""
    plan = make_plan(0.45)
    for t in (0.0, plan.t_start + 0.05, plan.touchdown_time + 0.1, plan.end_time + 1.0):
        sample = plan.sample(t)
        assert sample.phase in (Phase.STANCE, Phase.TAKEOFF, Phase.BUFFER)
        assert sample.wheel_bottom_height == pytest.approx(0.0, abs=1e-12)
        assert sample.wheel_vz == pytest.approx(-sample.torso_velocity)
    mid_flight = plan.sample(0.5 * (plan.liftoff_time + plan.touchdown_time))
    assert mid_flight.phase is Phase.FLIGHT and mid_flight.wheel_bottom_height > 0.3


def test_phase_elapsed_and_stance_outside_the_plan():
    """phase_elapsed counts from each phase start; outside the plan the reference is stance."""
    plan = make_plan(0.35, t_start=2.0)
    assert plan.sample(1.0).phase is Phase.STANCE
    assert plan.sample(1.0).torso_height == H0
    assert plan.sample(2.1).phase_elapsed == pytest.approx(0.1)
    assert plan.sample(plan.liftoff_time + 0.05).phase_elapsed == pytest.approx(0.05)
    assert plan.sample(plan.touchdown_time + 0.2).phase_elapsed == pytest.approx(0.2)
    assert plan.sample(plan.end_time + 0.3).phase is Phase.STANCE
    assert plan.sample(plan.end_time + 0.3).phase_elapsed == pytest.approx(0.3)


def test_phase_numbers_match_body_reference_msg(repo_root):
    """Phase values equal the PHASE_* constants of wheelleg_msgs/msg/BodyReference.msg."""
    text = (repo_root / "wheelleg_msgs" / "msg" / "BodyReference.msg").read_text()
    constants = dict(re.findall(r"uint8 PHASE_(\w+)=(\d+)", text))
    assert {name: int(value) for name, value in constants.items()} == {
        phase.name: phase.value for phase in Phase
    }


def test_eq8_needs_apex_above_liftoff():
    """H_pt + H_s <= H1 leaves no liftoff speed: ValueError naming the inequality."""
    with pytest.raises(ValueError, match="H0 < H1 < H_s"):
        JumpKeyPoints.from_heights(H0, H1, H_S, 0.20, G)
    assert math.isfinite(JumpKeyPoints.from_heights(H0, H1, H_S, 0.2001, G).liftoff_speed)


def test_whole_body_ballistics_keeps_the_key_points():
    """With legs of mass (kappa = 0.142, this robot's), Eq. 8 generalized: the torso is still
    at H1 with v1 at liftoff (continuous with the takeoff), at H2 = H_s + H_pt with zero speed
    at the apex and at (H0, -v3) at touchdown; z + kappa * wheel_z falls with exactly -g; v1
    is higher than Eq. 8's, by hand: v1 (1 - kappa) = sqrt(2 g (0.25 + kappa 0.2))."""
    kappa = 0.142
    plan = JumpPlan.create(0.85, 1.0, 0.8, 0.45, 9.81, DIP, END_DECEL, 0.0, 0.0, leg_factor=kappa)
    k = plan.keys
    assert k.liftoff_speed == pytest.approx(math.sqrt(2 * 9.81 * (0.25 + kappa * 0.2)) / (1 - kappa))
    assert k.liftoff_speed > JumpKeyPoints.from_heights(0.85, 1.0, 0.8, 0.45, 9.81).liftoff_speed
    eps = 1e-9
    before, after = plan.sample(plan.liftoff_time - eps), plan.sample(plan.liftoff_time + eps)
    assert after.torso_height == pytest.approx(1.0, abs=1e-6)
    assert after.torso_velocity == pytest.approx(before.torso_velocity, abs=1e-5)
    apex = plan.sample(plan.apex_time)
    assert apex.torso_height == pytest.approx(1.25, abs=1e-9)
    assert apex.torso_velocity == pytest.approx(0.0, abs=1e-9)
    assert apex.wheel_bottom_height == pytest.approx(0.45, abs=1e-9)
    down = plan.sample(plan.touchdown_time - eps)
    assert down.torso_height == pytest.approx(0.85, abs=1e-6)
    assert down.torso_velocity == pytest.approx(-k.touchdown_speed, abs=1e-5)
    for t in np.linspace(plan.liftoff_time + 0.01, plan.touchdown_time - 0.01, 7):
        s = plan.sample(t)
        assert s.torso_acceleration + kappa * _wheel_acceleration(plan, t) == pytest.approx(-9.81)


def _wheel_acceleration(plan, t, h=1e-6):
    return (plan.sample(t + h).wheel_vz - plan.sample(t - h).wheel_vz) / (2 * h)


def test_leg_factor_from_the_urdf(urdf_robot):
    """RobotModel.leg_momentum_factor: kappa = 2 (m_thigh/4 + 3 m_shank/4 + m_wheel) / M
    = 2 (0.5 + 1.125 + 2.0) / 51.0 = 0.14216."""
    assert urdf_robot.leg_momentum_factor == pytest.approx(7.25 / 51.0, rel=1e-12)


# Buffer by hand (BufferShape), H_pt 0.45 with the paper's Eq. 8 (v3 = 2.80143 m/s),
# dip 0.17 m, a_end = 0.7 g = 6.867 m/s^2:
#   t_e = sqrt(6 * 0.17 / 6.867) = sqrt(0.148536) = 0.385404 s
#   t_c = (sqrt(2.80143^2 + 6 * 6.867 * 0.17) - 2.80143) / 6.867
#       = (sqrt(7.848010 + 7.004340) - 2.80143) / 6.867 = (3.853875 - 2.80143) / 6.867
#       = 0.153262 s
#   z''(p3) = 2 v3 / t_c - a_end = 5.60286 / 0.153262 - 6.867 = 29.690 m/s^2
BUFFER_HAND = dict(t_e=0.385404, t_c=0.153262, touchdown=29.690)


def test_buffer_shape_by_hand():
    """The two buffer cubics of the 0.45 m jump: t_c, t_e and z'' at p3 as by hand; z'' is
    continuous at the lowest point p3' (+a_end) and ends at -a_end, never below it; the
    torso's lowest height is H0 - dip at p3'."""
    plan = make_plan(0.45)
    shape = plan.buffer_shape
    assert shape.extension_time == pytest.approx(BUFFER_HAND["t_e"], abs=2e-6)
    assert shape.compression_time == pytest.approx(BUFFER_HAND["t_c"], abs=2e-6)
    assert plan.compression.sample(0.0)[2] == pytest.approx(BUFFER_HAND["touchdown"], abs=2e-3)
    assert plan.compression.sample(shape.compression_time)[2] == pytest.approx(END_DECEL)
    assert plan.extension.sample(0.0)[2] == pytest.approx(END_DECEL)
    assert plan.extension.sample(shape.extension_time)[2] == pytest.approx(-END_DECEL)
    times = np.linspace(plan.touchdown_time, plan.end_time - 1e-9, 2001)
    samples = [plan.sample(t) for t in times]
    assert min(s.torso_acceleration for s in samples) >= -END_DECEL * (1 + 1e-9)
    assert min(s.torso_height for s in samples) == pytest.approx(H0 - DIP, abs=1e-7)
    assert plan.sample(plan.bottom_time).torso_height == pytest.approx(H0 - DIP, abs=1e-12)
    assert plan.buffer_duration == pytest.approx(BUFFER_HAND["t_c"] + BUFFER_HAND["t_e"],
                                                 abs=4e-6)


@pytest.mark.parametrize("H_pt", [0.25, 0.35, 0.45, 0.5])
def test_buffer_grip_holds_for_every_height(H_pt):
    """Whatever v3, the buffer's z'' stays >= -a_end (its ends, z'' being linear in each
    cubic), starts positive at touchdown and the compression falls monotonically to p3'."""
    plan = make_plan(H_pt)
    for segment in (plan.compression, plan.extension):
        assert min(segment.sample(0.0)[2], segment.sample(segment.duration)[2]) >= -END_DECEL * (
            1 + 1e-12)
    assert plan.compression.sample(0.0)[2] > 0.0
    velocities = [plan.compression.sample(t)[1] for t in np.linspace(0, plan.compression.duration,
                                                                     101)]
    assert all(v <= 1e-12 for v in velocities)
