"""The estimator's sensor filters on synthetic samples: gyro bias (AHRS and odometry),
roll from the axle line, pitch from the balance, the vertical accelerometer bias in a
flight, the forward speed's complementary filter, and slip detection.

The robot stands (or rolls) in the simulator's start pose, 250 N on each wheel; every
sample is built from a known truth plus a known sensor error."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_control.estimator import EstimatorConfig, Measurements, StateEstimator
from wheelleg_control.controller_parameters import load_controller_config
from wheelleg_control.torso_frame_model import TorsoFrameModel

G = 9.81
DT = 0.002  # 500 Hz
R = 0.15  # wheel radius [m]
LEVEL = np.array([0.0, 0.0, 0.0, 1.0])


@pytest.fixture
def config() -> EstimatorConfig:
    """The project's estimator configuration, without the standstill start (so that the
    filters are seen learning); test_standstill_start has it on."""
    return dataclasses.replace(load_controller_config().estimator, standstill_rate=0.0)


@pytest.fixture
def make(urdf, robot_model):
    def make(config: EstimatorConfig) -> StateEstimator:
        return StateEstimator(config, TorsoFrameModel(urdf, robot_model.wheel_radius), G,
                              robot_model.torso_mass)
    return make


@pytest.fixture
def pose(robot_model) -> list[float]:
    hip, knee, _ = robot_model.stance_joint_angles(0.85, 0.032)
    return [hip, knee, 0.0, hip, knee, 0.0]


def quaternion(axis: int, angle: float) -> np.ndarray:
    q = np.zeros(4)
    q[axis], q[3] = np.sin(angle / 2), np.cos(angle / 2)
    return q


def loads_tau(urdf, q, load, specific_force=np.array([0.0, 0.0, G])):
    """Joint torques that make the wheel-load estimate ``load`` [N] per wheel, still."""
    model = TorsoFrameModel(urdf, R)
    model.update(np.asarray(q, float), np.zeros(6), specific_force)
    tau = model.bias_torques()
    for side, idx in ((0, [0, 1, 2]), (1, [3, 4, 5])):
        jac = model.contact_jacobian(side)[[0, 2]][:, idx]
        tau[idx] -= jac.T @ np.array([0.0, load[side]])
    return tau


def sample(t, q, tau, spin=(0.0, 0.0), orientation=LEVEL, gyro=np.zeros(3),
           specific_force=np.array([0.0, 0.0, G])) -> Measurements:
    dq = np.zeros(6)
    dq[2], dq[5] = spin
    return Measurements(time=t, q=np.asarray(q, float), dq=dq, tau=np.asarray(tau, float),
                        orientation=np.asarray(orientation, float),
                        angular_velocity=np.asarray(gyro, float),
                        specific_force=np.asarray(specific_force, float))


def test_gyro_bias_is_learnt_on_all_three_axes(make, config, urdf, pose) -> None:
    """Standing still, level, with a gyro reading a constant (0.01, -0.02, 0.03) rad/s:
    the roll and pitch axes' bias comes from the still AHRS orientation, the yaw axis'
    from the two wheels, which do not turn (odometry). After 10 s (5 time constants) the
    estimate is within 1 % of the bias and the rates the controller gets are within
    3e-4 rad/s of zero (raw: 0.03)."""
    estimator = make(config)
    bias = np.array([0.01, -0.02, 0.03])
    tau = loads_tau(urdf, pose, (250.0, 250.0))
    for k in range(5000):
        est = estimator.update(sample(k * DT, pose, tau, gyro=bias))
    np.testing.assert_allclose(est.gyro_bias, bias, rtol=0.01)
    for rate in (est.roll_rate, est.pitch_rate, est.yaw_rate):
        assert abs(rate) < 3e-4
    assert abs(est.forward_speed) < 1e-3  # the pitch-rate bias on the 0.85 m lever: gone
    assert est.contact == (True, True) and est.slip == (False, False)


def test_roll_from_the_axle_line(make, config, urdf, pose, robot_model) -> None:
    """Both wheels on flat ground with symmetric legs: the torso is level whatever the IMU
    says. An AHRS roll error of 0.03 rad (an accelerometer bias of 30 mg) decays with
    roll_ground_time (1 s): below 5e-4 rad after 5 s. Legs whose axles differ in height
    by more than roll_ground_limit (a wheel on a step) leave the IMU's roll alone."""
    estimator = make(config)
    tau = loads_tau(urdf, pose, (250.0, 250.0))
    tilted = quaternion(0, 0.03)
    force = np.array([0.0, 0.0, G])  # the AHRS's roll error comes from the accelerometer
    first = estimator.update(sample(0.0, pose, tau, orientation=tilted, specific_force=force))
    assert first.roll == pytest.approx(0.03)
    for k in range(1, 2500):
        est = estimator.update(sample(k * DT, pose, tau, orientation=tilted,
                                      specific_force=force))
    print(f"roll after 5 s: {est.roll:.2e} rad (offset {est.roll_offset:.4f})")
    assert abs(est.roll) < 5e-4 and est.roll_offset == pytest.approx(0.03, abs=5e-4)

    step = list(pose)
    step[0] -= 0.3
    step[1] += 0.6  # left knee bent: its axle ~0.1 m higher than the right one
    estimator = make(config)
    tau = loads_tau(urdf, step, (250.0, 250.0))
    for k in range(500):
        est = estimator.update(sample(k * DT, step, tau, orientation=tilted))
    assert est.contact == (True, True)
    assert est.roll_offset == 0.0 and est.roll == pytest.approx(0.03)


def test_pitch_from_the_balance(make, config, urdf, pose) -> None:
    """Standing still, balanced (the whole CoM 0.1 mm ahead of the axles), with an AHRS
    pitch error of -0.02 rad from an accelerometer x bias of 0.02 g (the AHRS aligns the
    biased specific force with the vertical): the estimated lean is off by 0.02 h
    (12 mm), which the balance says cannot be; pitch_balance_time (1 s) later the error
    has shrunk by e, after 8 s the lean is within the deadband (1 mm) of the truth and
    the pitch within 1 mm / h = 1.7e-3 rad of level."""
    estimator = make(config)
    tau = loads_tau(urdf, pose, (250.0, 250.0))
    orientation = quaternion(1, -0.02)
    force = np.array([0.02 * G, 0.0, G])
    first = estimator.update(sample(0.0, pose, tau, orientation=orientation,
                                    specific_force=force))
    assert first.pitch == pytest.approx(-0.02)
    assert first.lean == pytest.approx(-0.02 * first.com_height, abs=3e-4)
    pitch = []
    for k in range(1, 4000):
        est = estimator.update(sample(k * DT, pose, tau, orientation=orientation,
                                      specific_force=force))
        pitch.append(est.pitch)
    print(f"pitch after 1 s {pitch[499]:+.2e}, 8 s {est.pitch:+.2e} rad; lean {est.lean:.2e} m")
    band = config.pitch_balance_deadband
    assert abs(pitch[499]) < 0.02 / np.e
    assert abs(est.lean) < band + 1e-4
    assert abs(est.pitch) < (band + 1e-4) / est.com_height


def test_vertical_accelerometer_bias_is_removed_in_flight(make, config, urdf, pose) -> None:
    """5 s standing with an accelerometer reading 0.3 m/s^2 too much along z: the bias is
    learnt against the still leg kinematics. Then 0.3 s of free fall (the accelerometer
    reads its bias alone, the wheels carry nothing): the integrated vertical speed is
    -g t within 5 mm/s and the height within 1 mm of 0.85 - g t^2 / 2 (without the bias
    estimate: 0.09 m/s and 1.4 cm off)."""
    for filters_on in (True, False):
        estimator = make(config if filters_on else dataclasses.replace(config,
                                                                       vertical_crossover=0.0))
        biased = np.array([0.0, 0.0, G + 0.3])
        tau = loads_tau(urdf, pose, (250.0, 250.0), biased)
        t = 0.0
        for _ in range(2500):
            est = estimator.update(sample(t, pose, tau, specific_force=biased))
            t += DT
        falling = np.array([0.0, 0.0, 0.3])
        tau = loads_tau(urdf, pose, (0.0, 0.0), falling)
        start = t
        for _ in range(150):
            est = estimator.update(sample(t, pose, tau, specific_force=falling))
            t += DT
        flight = t - start  # each flight sample integrates one tick
        assert est.contact == (False, False)
        vz_error = est.vertical_velocity + G * flight
        height_error = est.height - (0.85 - 0.5 * G * flight ** 2)
        print(f"filters {'on' if filters_on else 'off'}: after {flight:.3f} s of flight "
              f"vz error {vz_error:+.4f} m/s, height error {height_error:+.4f} m")
        if filters_on:
            assert est.accel_bias[1] == pytest.approx(0.3, abs=1e-3)
            assert abs(vz_error) < 5e-3 and abs(height_error) < 1e-3
        else:
            assert abs(vz_error) > 0.08


def test_forward_speed_filter_removes_gyro_noise(make, config, urdf, pose) -> None:
    """Rolling at 1 m/s with the BMI088's white noise (gyro 5.46e-3 rad/s, accelerometer
    0.0384 m/s^2 per 500 Hz sample): wheel odometry alone carries the pitch-rate noise on
    the torso's 0.85 m lever about the axles (4.6e-3 m/s); the complementary filter
    (10 rad/s) leaves less than a fifth of it, without a bias (mean within 1e-3 m/s)."""
    rng = np.random.default_rng(1)
    spin = (1.0 / R, 1.0 / R)
    tau = loads_tau(urdf, pose, (250.0, 250.0))
    gyro = rng.normal(0.0, 5.46e-3, (3000, 3))
    accel = rng.normal(0.0, 0.0384, (3000, 3)) + [0.0, 0.0, G]
    spread = {}
    for name, cfg in (("filter", config), ("odometry", dataclasses.replace(config,
                                                                             speed_crossover=0.0))):
        estimator = make(cfg)
        speeds = [estimator.update(sample(k * DT, pose, tau, spin, gyro=gyro[k],
                                          specific_force=accel[k])).forward_speed
                  for k in range(3000)]
        speeds = np.array(speeds[500:])
        spread[name] = np.std(speeds)
        assert np.mean(speeds) == pytest.approx(1.0, abs=1e-3)
    print(f"forward speed std: odometry {spread['odometry']:.2e}, "
          f"filter {spread['filter']:.2e} m/s")
    assert spread["odometry"] == pytest.approx(5.46e-3 * 0.85, rel=0.15)
    assert spread["filter"] < spread["odometry"] / 5


def test_slip_is_detected_and_left_out_of_the_speed(make, config, urdf, pose) -> None:
    """Rolling at 1 m/s, nothing accelerating (the IMU reads g): no slip. The left wheel
    then spins up to a rolling speed of 2 m/s while the robot keeps its 1 m/s: its
    slip_speed is +1 m/s at once and it is declared slipping slip_time (10 ms) after the
    first sample beyond slip_threshold (0.1 m/s), the right one not; the forward speed
    stays 1 m/s (right wheel and IMU). Both wheels spinning: both slip, the forward speed
    is the IMU-propagated 1 m/s. Back to rolling, the flags clear 10 ms later. A slip
    longer than slip_recovery_time (0.5 s) ends with the speed reset to the odometry.
    (Speeds within 1e-4 m/s: the balance's pitch correction of the pose's 0.1 mm lean
    tilts the accelerometer's reading by 1.7e-4 rad.)"""
    estimator = make(config)
    tau = loads_tau(urdf, pose, (250.0, 250.0))
    t = 0.0

    def run(ticks, spin):
        nonlocal t
        states = []
        for _ in range(ticks):
            states.append(estimator.update(sample(t, pose, tau, spin)))
            t += DT
        return states

    rolling = run(500, (1.0 / R, 1.0 / R))
    assert all(s.slip == (False, False) for s in rolling)
    assert rolling[-1].forward_speed == pytest.approx(1.0, abs=1e-4)
    left = run(50, (2.0 / R, 1.0 / R))
    np.testing.assert_allclose(left[0].slip_speed, [1.0, 0.0], atol=1e-4)
    onset = next(i for i, s in enumerate(left) if s.slip[0])
    assert onset * DT == pytest.approx(config.slip_time - DT)  # the 5th sample beyond
    assert all(not s.slip[1] for s in left)
    assert all(s.contact == (True, True) for s in left)
    assert max(abs(s.forward_speed - 1.0) for s in left) < 1e-4
    both = run(100, (2.0 / R, 2.0 / R))
    assert both[-1].slip == (True, True)
    assert max(abs(s.forward_speed - 1.0) for s in both) < 1e-4
    np.testing.assert_allclose(both[-1].slip_speed, [1.0, 1.0], atol=1e-4)
    back = run(10, (1.0 / R, 1.0 / R))
    assert back[3].slip == (True, True) and back[4].slip == (False, False)
    assert back[-1].forward_speed == pytest.approx(1.0, abs=1e-4)
    long = run(300, (2.0 / R, 2.0 / R))
    reset = next(i for i, s in enumerate(long) if abs(s.forward_speed - 2.0) < 1e-4)
    assert reset * DT == pytest.approx(config.slip_recovery_time, abs=2 * DT)
    print(f"slip declared {onset + 1} samples after the spin-up; speed reset to the "
          f"odometry after {reset * DT:.3f} s of slip on both wheels")


def test_standstill_start(make, urdf, pose) -> None:
    """The project's configuration (standstill start on): a first sample standing still
    gives the gyro bias (its reading, here exact: no white noise), the roll error (the
    axle line) and the pitch error (the balance, to within its 1 mm deadband) at once:
    from the second sample the rates are zero, roll within 2e-4 rad of level and pitch
    within 1.7e-3 rad (1 mm / h), whatever the AHRS says (roll +0.03, pitch -0.02 rad).
    A first sample in motion (joint rates beyond standstill_rate) starts from nothing."""
    config = load_controller_config().estimator
    estimator = make(config)
    tau = loads_tau(urdf, pose, (250.0, 250.0))
    bias = np.array([0.01, -0.02, 0.03])
    orientation = np.array([0.0, 0.0, 0.0, 1.0])
    for axis, angle in ((0, 0.03), (1, -0.02)):
        turn = quaternion(axis, angle)
        x1, y1, z1, w1 = orientation
        x2, y2, z2, w2 = turn
        orientation = np.array([w2 * x1 + x2 * w1 + y2 * z1 - z2 * y1,
                                w2 * y1 - x2 * z1 + y2 * w1 + z2 * x1,
                                w2 * z1 + x2 * y1 - y2 * x1 + z2 * w1,
                                w2 * w1 - x2 * x1 - y2 * y1 - z2 * z1])
    force = np.array([0.02 * G, 0.03 * G, G])
    first = estimator.update(sample(0.0, pose, tau, orientation=orientation, gyro=bias,
                                    specific_force=force))
    second = estimator.update(sample(DT, pose, tau, orientation=orientation, gyro=bias,
                                     specific_force=force))
    assert first.roll == pytest.approx(0.03, abs=1e-3)
    np.testing.assert_allclose(second.gyro_bias, bias)
    for value in (second.roll_rate, second.pitch_rate, second.yaw_rate):
        assert abs(value) < 1e-12
    assert abs(second.roll) < 2e-4
    assert abs(second.pitch) < (config.pitch_balance_deadband + 1e-4) / second.com_height
    moving = make(load_controller_config().estimator)
    spin = (0.5 / R, 0.5 / R)
    est = moving.update(sample(0.0, pose, tau, spin, orientation=orientation, gyro=bias,
                               specific_force=force))
    est = moving.update(sample(DT, pose, tau, spin, orientation=orientation, gyro=bias,
                               specific_force=force))
    assert est.roll_offset < 1e-3 and abs(est.gyro_bias[2]) < 1e-3


def test_sensor_filter_config_validation(config) -> None:
    for name, value in (("gyro_bias_time", -1.0), ("speed_crossover", float("nan")),
                        ("slip_threshold", 0.0), ("pitch_balance_limit", -0.1),
                        ("slip_time", float("inf"))):
        with pytest.raises(ValueError, match=name):
            dataclasses.replace(config, **{name: value})
