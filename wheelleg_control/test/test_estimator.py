"""The state estimator (estimator.py): hand cases from synthetic sensor samples.

They check the kinematics and the IMU alone: the sensor filters (gyro bias, roll from the
ground, pitch from the balance, forward speed and vertical bias filters) are off here
(SENSOR_FILTERS_OFF), so that each number follows from one sample; the filters have
their own tests (test_estimator_filters.py), the estimate against the simulator's ground
truth in the in-process loop is wheelleg_eval's test_estimator_closed_loop.py."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_control.estimator import Measurements, StateEstimator
from wheelleg_control.controller_parameters import load_controller_config
from wheelleg_control.torso_frame_model import TorsoFrameModel
from wheelleg_description.files import urdf_path

G = 9.81
DT = 0.002  # 500 Hz
LEVEL = np.array([0.0, 0.0, 0.0, 1.0])


#: EstimatorConfig changes that turn every sensor filter off: the estimate of one sample.
SENSOR_FILTERS_OFF = dict(gyro_bias_time=0.0, roll_ground_time=0.0, pitch_balance_time=0.0,
                          speed_crossover=0.0, vertical_crossover=0.0)


@pytest.fixture
def estimator(urdf, robot_model) -> StateEstimator:
    config = load_controller_config()
    return StateEstimator(dataclasses.replace(config.estimator, **SENSOR_FILTERS_OFF),
                          TorsoFrameModel(urdf, robot_model.wheel_radius), config.gravity,
                          robot_model.torso_mass)


def sample(t, q, dq=np.zeros(6), tau=np.zeros(6), orientation=LEVEL, gyro=np.zeros(3),
           specific_force=np.array([0.0, 0.0, G])) -> Measurements:
    return Measurements(time=t, q=np.asarray(q, float), dq=np.asarray(dq, float),
                        tau=np.asarray(tau, float), orientation=np.asarray(orientation, float),
                        angular_velocity=np.asarray(gyro, float),
                        specific_force=np.asarray(specific_force, float))


def pitch_quaternion(beta):
    return np.array([0.0, np.sin(beta / 2), 0.0, np.cos(beta / 2)])


def rot_y(beta):
    c, s = np.cos(beta), np.sin(beta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def loaded_torques(model: TorsoFrameModel, q, load, specific_force=np.array([0.0, 0.0, G]),
                   pitch=0.0):
    """Joint torques that make the wheel load estimate ``load`` [N] per wheel at rest:
    tau = bias - J_c^T (0, load), J_c the x, z rows (natural frame) of the contact Jacobian."""
    model.update(np.asarray(q, float), np.zeros(6), specific_force)
    tau = model.bias_torques()
    for side, idx in ((0, [0, 1, 2]), (1, [3, 4, 5])):
        jac = (rot_y(pitch) @ model.contact_jacobian(side))[[0, 2]][:, idx]
        tau[idx] -= jac.T @ np.array([0.0, load[side]])
    return tau


def test_standing_height_from_leg_kinematics(estimator, robot_model):
    """The simulator's start pose (0.85 m, axle 0.032 m ahead of the hip), level and still:
    height 0.85 m (axle 0.85 - 0.15 = 0.70 m below the CoM), zero speeds, both in contact."""
    hip, knee, _ = robot_model.stance_joint_angles(0.85, 0.032)
    q = [hip, knee, 0.0, hip, knee, 0.0]
    tau = loaded_torques(TorsoFrameModel(urdf_path().read_text(), 0.15), q, (250.0, 250.0))
    for k in range(3):
        est = estimator.update(sample(k * DT, q, tau=tau))
    assert est.height == pytest.approx(0.85, abs=1e-9)
    assert est.vertical_velocity == pytest.approx(0.0, abs=1e-12)
    assert est.forward_speed == pytest.approx(0.0, abs=1e-12)
    assert est.contact == (True, True)


BENT = np.array([-0.5, 1.0, 0.0, -0.5, 1.0, 0.0])  # axle straight below the hip


def test_pitched_torso_height_pitch_and_lean(estimator):
    """Hip -0.5, knee 1.0 (axle 0.1 + cos 0.5 = 0.9775826 m below the torso CoM), torso
    pitched 0.1 rad nose down, 250 N per wheel: pitch 0.1 from the IMU; height =
    0.9775826 cos 0.1 + 0.15 = 0.9726987 + 0.15 = 1.1226987 m. The whole CoM (torso 40 kg +
    legs 11 kg) is (0.0164509, 0, -0.1463230) m from the torso CoM (legs: 2 * 0.875 sin 0.5 =
    0.838995 kg m ahead / 51 kg), i.e. (0.0164509, 0.8312596) from the axles in the torso
    frame; rotated by the pitch: lean = 0.9950042 * 0.0164509 + 0.0998334 * 0.8312596 =
    0.0993562 m, CoM height above the axles = -0.0016423 + 0.8271069 = 0.8254644 m."""
    f = rot_y(0.1).T @ [0.0, 0.0, G]  # the IMU's specific force, torso at rest
    tau = loaded_torques(TorsoFrameModel(urdf_path().read_text(), 0.15), BENT,
                         (250.0, 250.0), specific_force=f, pitch=0.1)
    est = estimator.update(sample(0.0, BENT, tau=tau, orientation=pitch_quaternion(0.1),
                                  specific_force=f))
    assert est.contact == (True, True)
    np.testing.assert_allclose(est.wheel_load, [250.0, 250.0], atol=1e-6)
    assert est.pitch == pytest.approx(0.1, abs=1e-12)
    assert est.roll == pytest.approx(0.0, abs=1e-12) and est.yaw == pytest.approx(0.0, abs=1e-12)
    assert est.height == pytest.approx(1.1226987, abs=1e-6)
    assert est.lean == pytest.approx(0.0993562, abs=1e-6)
    assert est.com_height == pytest.approx(0.8254644, abs=1e-6)


def test_forward_speed_from_wheel_rolling(estimator):
    """Level, hip -0.5, knee 1.0, 250 N per wheel. Wheels at 2 rad/s: speed = R w = 0.15 * 2 =
    0.3 m/s. Torso pitching at 0.5 rad/s with the wheels held still in the world (joint rate
    -0.5): the torso turns about the axles, 0.9775826 m below its CoM: speed = 0.5 * 0.9775826
    = 0.4887913 m/s."""
    tau = loaded_torques(TorsoFrameModel(urdf_path().read_text(), 0.15), BENT, (250.0, 250.0))
    est = estimator.update(sample(0.0, BENT, dq=[0.0, 0.0, 2.0, 0.0, 0.0, 2.0], tau=tau))
    assert est.contact == (True, True)
    assert est.forward_speed == pytest.approx(0.3, abs=1e-12)
    estimator.reset()
    est = estimator.update(sample(0.0, BENT, dq=[0.0, 0.0, -0.5, 0.0, 0.0, -0.5],
                                  gyro=[0.0, 0.5, 0.0], tau=tau))
    assert est.contact == (True, True)
    assert est.forward_speed == pytest.approx(0.4887913, abs=1e-7)
    assert est.pitch_rate == pytest.approx(0.5, abs=1e-12)


def test_straight_legs_cannot_sense_wheel_load(estimator, urdf, robot_model):
    """With the knees straight (all joints 0) a vertical ground force makes no joint torque
    (the contact Jacobian's z row is zero), so the load estimate is 0 N and contact is lost
    whatever the real load: a documented blind spot of the joint-torque load estimate."""
    model = TorsoFrameModel(urdf, robot_model.wheel_radius)
    model.update(np.zeros(6), np.zeros(6), np.array([0.0, 0.0, G]))
    np.testing.assert_allclose(model.contact_jacobian(0)[2], np.zeros(6), atol=1e-12)
    est = estimator.update(sample(0.0, np.zeros(6), tau=model.bias_torques()))
    np.testing.assert_allclose(est.wheel_load, [0.0, 0.0], atol=1e-9)
    assert est.contact == (False, False)


def test_wheel_load_and_contact_hysteresis(estimator, urdf, robot_model):
    """Loads (both wheels) 250 -> 30 -> 10 -> 50 N with contact_on 60 / contact_off 20:
    contact stays on at 30 N, goes off at 10, stays off at 50. Then 100 N while the flight
    estimate climbs faster than contact_rise_speed 0.05 m/s (IMU specific force
    g + 40 m/s^2: moving up, not a landing): still off; once it slows down (g - 40 m/s^2)
    contact returns within 4 ticks and the height is the leg kinematics' 0.85 m again."""
    model = TorsoFrameModel(urdf, robot_model.wheel_radius)
    hip, knee, _ = robot_model.stance_joint_angles(0.85, 0.032)
    q = [hip, knee, 0.0, hip, knee, 0.0]
    t = 0.0
    seen = []
    for load in (250.0, 30.0, 10.0, 50.0):
        est = estimator.update(sample(t, q, tau=loaded_torques(model, q, (load, load))))
        np.testing.assert_allclose(est.wheel_load, [load, load], atol=1e-6)
        seen.append(est.contact)
        t += DT
    assert seen == [(True, True), (True, True), (False, False), (False, False)]
    rising = np.array([0.0, 0.0, G + 40.0])
    for load in (10.0, 100.0, 100.0):  # lifts off unloaded, then a spurious 100 N
        est = estimator.update(sample(
            t, q, tau=loaded_torques(model, q, (load, load), specific_force=rising),
            specific_force=rising))
        t += DT
        assert est.contact == (False, False)
    assert est.vertical_velocity == pytest.approx(3 * 40.0 * DT)  # +0.24 m/s, climbing
    falling = np.array([0.0, 0.0, G - 40.0])
    tau = loaded_torques(model, q, (100.0, 100.0), specific_force=falling)
    for n in range(1, 6):
        est = estimator.update(sample(t, q, tau=tau, specific_force=falling))
        t += DT
        if est.contact == (True, True):
            break
    print(f"contact regained on falling tick {n}")
    assert est.contact == (True, True) and n <= 4
    assert est.height == pytest.approx(0.85, abs=1e-9)  # back to the leg kinematics


def test_landed_still_wheel_regains_contact(estimator, urdf, robot_model):
    """After a flight (both wheels off: 10 N), a wheel standing still on the ground (lowest
    point estimated at 0 m < contact_height 0.03 m, not moving) with a 300 N load is in
    contact again on that tick."""
    model = TorsoFrameModel(urdf, robot_model.wheel_radius)
    hip, knee, _ = robot_model.stance_joint_angles(0.85, 0.032)
    q = [hip, knee, 0.0, hip, knee, 0.0]
    est = estimator.update(sample(0.0, q, tau=loaded_torques(model, q, (250.0, 250.0))))
    assert est.contact == (True, True) and est.height == pytest.approx(0.85, abs=1e-9)
    est = estimator.update(sample(DT, q, tau=loaded_torques(model, q, (10.0, 10.0))))
    assert est.contact == (False, False)
    est = estimator.update(sample(2 * DT, q, tau=loaded_torques(model, q, (300.0, 300.0))))
    np.testing.assert_allclose(est.wheel_load, [300.0, 300.0], atol=1e-6)
    assert est.contact == (True, True)


def test_sustained_load_regains_contact_whatever_the_flight_estimate(estimator, urdf,
                                                                     robot_model):
    """A contact declared too early (a mode switch's torque step) can leave the flight
    estimate wrong: here it climbs at +0.4 m/s (IMU g + 40 m/s^2 for 5 ticks), so the
    wheel reads as rising and its height test fails. A 300 N load on both wheels is then
    no contact while it lasts less than 3 filter_time (15 ms: a low-pass transient), and
    contact (the height back to the leg kinematics' 0.85 m) once it has lasted that long.
    Measured before this rule in a free-running run (commands 1-5 periods late): the
    estimate stayed in flight for 150 ms with 450 N on the wheels and the robot fell."""
    model = TorsoFrameModel(urdf, robot_model.wheel_radius)
    hip, knee, _ = robot_model.stance_joint_angles(0.85, 0.032)
    q = [hip, knee, 0.0, hip, knee, 0.0]
    est = estimator.update(sample(0.0, q, tau=loaded_torques(model, q, (250.0, 250.0))))
    climbing = np.array([0.0, 0.0, G + 40.0])
    t = DT
    for _ in range(5):
        est = estimator.update(sample(t, q, tau=loaded_torques(model, q, (0.0, 0.0),
                                                               specific_force=climbing),
                                      specific_force=climbing))
        t += DT
    assert est.contact == (False, False) and est.vertical_velocity > 0.3
    sustained = 3.0 * estimator.config.filter_time
    tau = loaded_torques(model, q, (300.0, 300.0))
    first_loaded, contact_at = t, None
    while t < first_loaded + 2 * sustained:
        est = estimator.update(sample(t, q, tau=tau))
        np.testing.assert_allclose(est.wheel_load, [300.0, 300.0], atol=1e-6)
        if est.contact == (True, True):
            contact_at = t
            break
        assert est.contact == (False, False)
        t += DT
    assert contact_at is not None, "no contact while the wheels carried 300 N for 30 ms"
    print(f"contact regained {contact_at - first_loaded:.3f} s after the load came "
          f"(sustained_load_time {sustained:.3f} s)")
    assert sustained - 1e-9 <= contact_at - first_loaded + DT <= sustained + DT + 1e-9
    assert est.height == pytest.approx(0.85, abs=1e-9)


def test_one_wheel_load(estimator, urdf, robot_model):
    """Different loads per side are told apart: left 300 N, right 15 N -> (True, False)."""
    model = TorsoFrameModel(urdf, robot_model.wheel_radius)
    hip, knee, _ = robot_model.stance_joint_angles(0.85, 0.032)
    q = [hip, knee, 0.0, hip, knee, 0.0]
    est = estimator.update(sample(0.0, q, tau=loaded_torques(model, q, (300.0, 15.0))))
    np.testing.assert_allclose(est.wheel_load, [300.0, 15.0], atol=1e-6)
    assert est.contact == (True, False)
