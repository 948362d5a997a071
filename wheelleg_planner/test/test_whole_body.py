"""Tests of the whole-body CoM model: leg poses, kappa, the flight's horizontal motion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelleg_planner.jump_plan import JumpPlan
from wheelleg_planner.whole_body import (
    com_offset,
    flight_horizontal,
    flight_speed_pieces,
    stance_com_height,
)


def plan_for(H_pt: float, kappa: float) -> JumpPlan:
    return JumpPlan.create(0.85, 1.00, 0.80, H_pt, 9.81, 0.17, 8.0, 1.0, 0.0, kappa)


def test_com_offset_by_hand(urdf_robot):
    """Torso at 0.85 m, wheel under the hip: hip-to-axle d = 0.85 - 0.1 - 0.15 = 0.6 m, knee
    sqrt(0.5^2 - 0.3^2) = 0.4 m ahead, half-way down. Thigh CoM (0.2, -0.25), shank CoM
    (0.2, -0.55), wheel (0, -0.7) [m, relative to the torso CoM]; two legs of 2 / 1.5 / 2 kg
    in 51 kg: c = (2 (2 0.2 + 1.5 0.2) / 51, 2 (2 (-0.25) + 1.5 (-0.55) + 2 (-0.7)) / 51)
    = (0.027451, -0.106863) m; the whole CoM 0.743137 m above the ground."""
    x, z = com_offset(urdf_robot, 0.0, -0.85)
    assert (float(x), float(z)) == pytest.approx((1.4 / 51, -5.45 / 51), abs=1e-12)
    assert stance_com_height(urdf_robot, 0.85, 0.0) == pytest.approx(0.85 - 5.45 / 51, abs=1e-12)
    with pytest.raises(ValueError, match="reach"):
        com_offset(urdf_robot, 0.0, -1.3)


@pytest.mark.parametrize("wheel_z", [-1.0, -0.85, -0.8, -0.7])
def test_vertical_share_is_kappa(urdf_robot, wheel_z):
    """dc_z / dwheel_z = kappa = 2 (m_thigh/4 + 3 m_shank/4 + m_wheel) / M for L1 = L2, at
    every leg length (the whole CoM moves with kappa of the wheel's motion relative to
    the torso): what Eq. 8 with the legs' mass assumes."""
    h = 1e-6
    slope = (com_offset(urdf_robot, 0.0, wheel_z + h)[1]
             - com_offset(urdf_robot, 0.0, wheel_z - h)[1]) / (2 * h)
    assert float(slope) == pytest.approx(urdf_robot.leg_momentum_factor, rel=1e-7)


def test_liftoff_com_speed_by_hand(urdf_robot):
    """0.45 m jump, liftoff: d = 1.0 - 0.25 = 0.75 m, knee x K = sqrt(0.25 - 0.75^2/4)
    = 0.330719 m, c_x = 3.5 K / 51, dK/dwheel_z = d / (4 K) = 0.566947, so dc_x/dwheel_z
    = 3.5 / 51 x 0.566947 = 0.0389081; the wheel moves at -v1 = -2.72458 m/s relative to
    the torso: the whole CoM is 0.106009 m/s slower than the torso at liftoff. At
    touchdown (the leg's extension stopped) the torso moves with the CoM again."""
    plan = plan_for(0.45, urdf_robot.leg_momentum_factor)
    v1 = plan.keys.liftoff_speed
    assert v1 == pytest.approx(2.72458, abs=1e-5)
    motion = flight_horizontal(plan, urdf_robot, np.array([0.0, plan.keys.flight_duration]))
    expected = -3.5 / 51 * 0.75 / (4 * math.sqrt(0.25 - 0.75**2 / 4)) * v1
    assert motion.com_speed_offset == pytest.approx(expected, rel=1e-7)
    assert motion.com_speed_offset == pytest.approx(-0.106009, abs=2e-6)
    assert motion.torso_speed_drop[-1] == pytest.approx(-motion.com_speed_offset, abs=1e-9)
    assert flight_horizontal(plan, None, np.array([0.0, 0.3])).com_speed_offset == 0.0


@pytest.mark.parametrize("H_pt", [0.25, 0.35, 0.45, 0.515])
def test_flight_speed_pieces(urdf_robot, H_pt):
    """The flight's torso speed reference (8 Hermite cubics per flight half) is within
    1e-4 m/s of v_lo - (dc_x/dt - dc_x/dt(lo)) and continuous at liftoff; it ends on
    the whole CoM's speed, constant after touchdown; and the whole CoM (torso x from
    integrating the reference, plus c_x) moves at exactly that constant speed."""
    plan = plan_for(H_pt, urdf_robot.leg_momentum_factor)
    pieces, landing = flight_speed_pieces(plan, urdf_robot, 2.0)
    tau = np.linspace(0.0, plan.keys.flight_duration, 4001)
    motion = flight_horizontal(plan, urdf_robot, tau)
    got = np.array([pieces.sample(plan.liftoff_time + t)[0] for t in tau[:-1]])
    assert np.abs(got - (2.0 - motion.torso_speed_drop[:-1])).max() < 1e-4
    assert got[0] == pytest.approx(2.0, abs=1e-12)
    assert landing == pytest.approx(2.0 + motion.com_speed_offset, abs=1e-12)
    assert pieces.sample(plan.touchdown_time + 0.5) == (landing, 0.0, 0.0)
    # x_torso by the trapezoid rule, x_com = x_torso + c_x
    x_torso = np.concatenate([[0.0], np.cumsum(0.5 * (got[1:] + got[:-1]) * np.diff(tau[:-1]))])
    wz = plan.flight_wheel(tau[:-1])[0]
    c_x = com_offset(urdf_robot, 0.0, wz)[0]
    x_com = x_torso + c_x - c_x[0]
    assert np.abs(x_com - landing * tau[:-1]).max() < 1e-5


def test_wheel_x_shift(urdf_robot):
    """wheel x = x_lo + v_lo tau + shift: shift is 0 at liftoff and, at touchdown, the
    CoM's speed offset x the flight time minus the change of c_x (for 0.45 m the wheels
    land (0.106 x 0.526 + ...) ~ 5 cm behind a constant-speed guess)."""
    plan = plan_for(0.45, urdf_robot.leg_momentum_factor)
    tau = np.array([0.0, plan.keys.flight_duration])
    motion = flight_horizontal(plan, urdf_robot, tau)
    c0 = com_offset(urdf_robot, 0.0, -1.0)[0]
    c1 = com_offset(urdf_robot, 0.0, -0.85)[0]
    assert motion.shift[0] == 0.0
    assert motion.shift[1] == pytest.approx(motion.com_speed_offset * tau[1] - (c1 - c0),
                                            abs=1e-12)
    assert -0.07 < motion.shift[1] < -0.05
