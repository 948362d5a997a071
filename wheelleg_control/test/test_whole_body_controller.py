"""The whole-body controller (whole_body_controller.py) on synthetic sensor samples: stance
statics against an independent whole-body model, the W1 = right / W2 = left wiring, the
flight laws (Eqs. 16-17, 19), phase switching and torque clamping."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_common.reference import BodyReferenceSample, Phase
from wheelleg_control.estimator import Measurements
from wheelleg_control.controller_parameters import load_controller_config
from wheelleg_control.torso_frame_model import TorsoFrameModel
from wheelleg_control.whole_body_controller import WholeBodyController
from wheelleg_description.robot_model import RobotModel

G = 9.81
DT = 0.002
LEVEL = np.array([0.0, 0.0, 0.0, 1.0])
REST = np.array([0.0, 0.0, G])
FREE_FALL = np.zeros(3)
BENT = np.array([-0.5, 1.0, 0.0, -0.5, 1.0, 0.0])  # axle straight below each hip


@pytest.fixture(scope="module")
def stance_q(robot_model) -> np.ndarray:
    hip, knee, _ = robot_model.stance_joint_angles(0.85, 0.032)
    return np.array([hip, knee, 0.0, hip, knee, 0.0])


def make_controller(urdf, **flight_changes) -> WholeBodyController:
    config = load_controller_config()
    if flight_changes:
        config = dataclasses.replace(config,
                                     flight=dataclasses.replace(config.flight, **flight_changes))
    return WholeBodyController(config, RobotModel.from_urdf(urdf))


def reference(phase=Phase.STANCE, height=0.85, vz=0.0, wheel_x=0.0, wheel_z=-0.85, speed=0.0):
    return BodyReferenceSample(
        phase=phase, phase_elapsed=0.0, torso_height=height, torso_vertical_velocity=vz,
        torso_vertical_acceleration=0.0, forward_speed=speed, forward_acceleration=0.0,
        roll=0.0, pitch=0.0, yaw_rate=0.0, wheel_x=wheel_x, wheel_z=wheel_z, wheel_vx=0.0,
        wheel_vz=0.0)


def sample(t, q, tau=np.zeros(6), orientation=LEVEL, specific_force=REST, dq=np.zeros(6)):
    return Measurements(time=t, q=np.asarray(q, float), dq=np.asarray(dq, float),
                        tau=np.asarray(tau, float), orientation=np.asarray(orientation, float),
                        angular_velocity=np.zeros(3),
                        specific_force=np.asarray(specific_force, float))


def whole_body_static_torques(urdf, q, wheel_load, specific_force=REST):
    """Joint torques that hold the legs with the torso fixed and the ground pushing up
    ``wheel_load`` [N] on each wheel: tau = G_eff - J_c^T (0, F_z) (torso level)."""
    model = TorsoFrameModel(urdf, 0.15)
    model.update(np.asarray(q, float), np.zeros(6), specific_force)
    tau = model.bias_torques()
    for side, idx in ((0, [0, 1, 2]), (1, [3, 4, 5])):
        tau[idx] -= model.contact_jacobian(side)[[0, 2]][:, idx].T @ np.array([0.0, wheel_load])
    return tau


def test_standing_torques_match_whole_body_statics(urdf, robot_model, stance_q):
    """Standing still at the simulator's start pose (balanced: whole CoM over the axles), the
    controller's stance torques (QP + axle-rooted Eq. 15) equal the torques of the independent
    torso-rooted statics with half the weight on each wheel, 51.001 * 9.81 / 2 = 250.16 N:
    knee -85.504 N m, hip 0.015, wheel 0 (within 0.1 N m); the legs carry the torso's
    40 * 9.81 = 392.4 N (f_1z + f_2z), with no F_x, the two sides alike."""
    controller = make_controller(urdf)
    static = whole_body_static_torques(urdf, stance_q, robot_model.total_mass * G / 2)
    assert static[1] == pytest.approx(-85.504, abs=1e-3)
    for k in range(3):
        out = controller.update(sample(k * DT, stance_q, tau=static), reference())
    assert out.mode == Phase.STANCE and out.qp is not None and out.qp.ok
    print(f"stance torques {np.round(out.torques, 4)} vs statics {np.round(static, 4)}")
    np.testing.assert_allclose(out.torques, static, atol=0.1)
    x = out.leg_wrenches
    assert x[1] + x[4] == pytest.approx(392.4, abs=0.5)
    assert abs(x[0]) < 1e-6 and abs(x[3]) < 1e-6
    np.testing.assert_allclose(out.torques[:3], out.torques[3:], atol=1e-9)
    assert out.estimate.contact == (True, True) and not out.saturated


def test_roll_loads_the_right_leg_w1(urdf, stance_q):
    """Roll +0.05 rad (REP-103: left side up) -> the PD's N_x = 300 * (0 - 0.05) = -15 N m,
    plus the moment that holds the whole CoM, now h sin(0.05) to the right of the axles
    (h ~ 0.6 m: the whole CoM above the axles), against gravity: M g y_c ~ 51 * 9.81 *
    -0.03 = -15 N m (roll_balance.py). Only the right leg (W1, at y = -0.15) pushing harder gives a
    negative N_x = 0.15 (f_2z - f_1z); the harder-working knee is right_knee (index 4)."""
    controller = make_controller(urdf)
    roll = 0.05
    quat = np.array([np.sin(roll / 2), 0.0, 0.0, np.cos(roll / 2)])
    c, s = np.cos(roll), np.sin(roll)
    f = np.array([[1, 0, 0], [0, c, -s], [0, s, c]]).T @ REST
    out = controller.update(sample(0.0, stance_q, orientation=quat, specific_force=f),
                            reference())
    x = out.leg_wrenches
    gravity_share = out.virtual_wrench[3] + 15.0
    mass = controller.robot.total_mass
    assert -mass * G * 0.7 * s < gravity_share < -mass * G * 0.5 * s
    assert x[1] - x[4] == pytest.approx(-out.virtual_wrench[3] / 0.15, rel=0.01)
    assert abs(out.torques[4]) > abs(out.torques[1]) + 10.0


def test_pitch_error_in_stance_moves_the_hips(urdf, stance_q):
    """Pitch +0.05 rad nose down: N_y = 200 * (0 - 0.05) = -10 N m (plus the gravity term of
    the rotated support); the legs push the torso's nose up through the hips: both hips get
    the same torque, of opposite sign to the nose-down case."""
    outs = {}
    for pitch in (0.05, -0.05):
        controller = make_controller(urdf)
        quat = np.array([0.0, np.sin(pitch / 2), 0.0, np.cos(pitch / 2)])
        f = np.array([-G * np.sin(pitch), 0.0, G * np.cos(pitch)])
        outs[pitch] = controller.update(sample(0.0, stance_q, orientation=quat,
                                               specific_force=f), reference())
    assert outs[0.05].virtual_wrench[4] == pytest.approx(-10.0)
    assert outs[-0.05].virtual_wrench[4] == pytest.approx(10.0)
    for out in outs.values():
        assert out.torques[0] == pytest.approx(out.torques[3], abs=1e-9)
    assert np.sign(outs[0.05].torques[0]) == -np.sign(outs[-0.05].torques[0])


def test_flywheel_law_eq19(urdf):
    """Flight, torso pitched 0.1 rad nose down and not turning: N_y = 200 * (0 - 0.1) = -20 N m,
    so tau_w = -k N_y = +20 N m on both wheels (k = 1: the wheels spin up forward, the torso
    turns back); with flight.flywheel false the wheels get 0 N m; k = 0.5 gives +10 N m."""
    quat = np.array([0.0, np.sin(0.05), 0.0, np.cos(0.05)])
    for changes, expected in (({}, 20.0), ({"flywheel": False}, 0.0),
                              ({"flywheel_gain": 0.5}, 10.0)):
        controller = make_controller(urdf, **changes)
        out = controller.update(sample(0.0, BENT, orientation=quat, specific_force=FREE_FALL),
                                reference(Phase.FLIGHT, vz=1.0))
        assert out.mode == Phase.FLIGHT and out.qp is None
        assert out.flight_pitch_moment == pytest.approx(-20.0)
        assert out.torques[2] == pytest.approx(expected)
        assert out.torques[5] == pytest.approx(expected)


def test_swing_leg_pd_eq16_17(urdf):
    """Flight in free fall (no bias torques) with hip -0.5, knee 1.0: foot straight below the
    hip, 0.1 + cos 0.5 + 0.15 = 1.1275826 m below the torso CoM. First tick on the reference:
    no hip/knee torque. Then the reference moves the foot 1 cm forward and 1 cm up: F =
    (kp_x * 0.01, kp_z * 0.01) (config: 2000, 4000 N/m -> 20, 40 N) and tau = J^T F with
    d x/d hip = -0.8775826 (= -0.5 * 2 cos 0.5), d z/d hip = 0, d x/d knee = -0.5 cos 0.5 =
    -0.4387913, d z/d knee = 0.5 sin 0.5 = 0.2397128: tau_hip = 20 * -0.8775826 = -17.5517 N m,
    tau_knee = 20 * -0.4387913 + 40 * 0.2397128 = 0.8127 N m."""
    controller = make_controller(urdf)
    foot_z = -1.1275826
    out = controller.update(sample(0.0, BENT, specific_force=FREE_FALL),
                            reference(Phase.FLIGHT, vz=1.0, wheel_x=0.0, wheel_z=foot_z))
    np.testing.assert_allclose(out.torques[[0, 1, 3, 4]], np.zeros(4), atol=1e-3)
    out = controller.update(sample(DT, BENT, specific_force=FREE_FALL),
                            reference(Phase.FLIGHT, vz=1.0, wheel_x=0.01, wheel_z=foot_z + 0.01))
    assert out.mode == Phase.FLIGHT
    gains = controller.config.flight
    fx, fz = gains.foot_kp_x * 0.01, gains.foot_kp_z * 0.01
    expected = [fx * -0.8775826, fx * -0.4387913 + fz * 0.2397128]
    assert (fx, fz) == pytest.approx((20.0, 40.0)), "config/controller.yaml gains changed"
    np.testing.assert_allclose(out.torques[[0, 1]], expected, atol=1e-3)
    np.testing.assert_allclose(out.torques[[3, 4]], expected, atol=1e-3)


def loaded_free_fall_torques(urdf, load):
    """Torques that make the estimator see ``load`` [N] on each wheel in free fall (sf = 0)."""
    return whole_body_static_torques(urdf, BENT, load, specific_force=FREE_FALL)


def test_touchdown_switches_to_buffer_only_after_min_flight_time(urdf):
    """Liftoff at t = 0 (planner phase FLIGHT): flight mode. A wheel load of 100 N at 20 ms is
    not believed (min_flight_time 0.05 s); at 60 ms, with the planned torso descending, the
    controller switches to stance control in the BUFFER phase (early touchdown: the planner
    still says FLIGHT) and runs the QP again."""
    controller = make_controller(urdf)
    loaded = loaded_free_fall_torques(urdf, 100.0)
    modes = {}
    for k in range(31):
        t = k * DT
        tau = loaded if t >= 0.02 - 1e-9 else np.zeros(6)
        ref = reference(Phase.FLIGHT, vz=1.0 if t < 0.01 else -0.5, wheel_z=-1.1275826)
        out = controller.update(sample(t, BENT, tau=tau, specific_force=FREE_FALL), ref)
        modes[round(t, 3)] = (out.mode, out.estimate.contact)
    assert modes[0.0][0] == Phase.FLIGHT
    assert modes[0.02] == (Phase.FLIGHT, (True, True))  # contact seen, not yet believed
    assert modes[0.048][0] == Phase.FLIGHT
    assert modes[0.05][0] == Phase.BUFFER and out.mode == Phase.BUFFER
    assert out.qp is not None and out.qp.ok


def test_late_touchdown_keeps_flight_control(urdf):
    """The planner moves on to BUFFER and STANCE but no wheel is down: the controller stays in
    flight mode (swing legs + flywheel) until a wheel load appears, then follows the planner's
    phase (STANCE)."""
    controller = make_controller(urdf)
    loaded = loaded_free_fall_torques(urdf, 100.0)
    t = 0.0
    for phase, n in ((Phase.FLIGHT, 30), (Phase.BUFFER, 10), (Phase.STANCE, 10)):
        for _ in range(n):
            out = controller.update(sample(t, BENT, specific_force=FREE_FALL),
                                    reference(phase, vz=-0.5, wheel_z=-1.1275826))
            assert out.mode == Phase.FLIGHT, (phase, t)
            t += DT
    out = controller.update(sample(t, BENT, tau=loaded, specific_force=FREE_FALL),
                            reference(Phase.STANCE))
    assert out.mode == Phase.STANCE and out.qp is not None


def test_takeoff_phase_is_stance_control(urdf, stance_q):
    """The planner's TAKEOFF (and BUFFER) phases are stance control: the QP runs, the mode is
    the planner's phase."""
    for phase in (Phase.TAKEOFF, Phase.BUFFER):
        controller = make_controller(urdf)
        out = controller.update(sample(0.0, stance_q), reference(phase))
        assert out.mode == phase and out.qp is not None and out.qp.ok


def test_torques_are_clamped_to_urdf_limits(urdf, robot_model, stance_q):
    """A 0.25 m height error asks F_z = 8000 * 0.25 = 2000 N on top of the 392.4 N weight, a
    knee torque of ~ -85.5 * 2392 / 392 = -522 N m: the command is clamped to the knee's
    400 N m and flagged as saturated."""
    controller = make_controller(urdf)
    out = controller.update(sample(0.0, stance_q), reference(height=1.1))
    limits = np.asarray(robot_model.effort_limits)
    assert limits.tolist() == [250.0, 400.0, 60.0, 250.0, 400.0, 60.0]
    assert out.saturated
    assert np.all(np.abs(out.torques) <= limits)
    assert out.torques[1] == pytest.approx(-400.0) and out.torques[4] == pytest.approx(-400.0)
