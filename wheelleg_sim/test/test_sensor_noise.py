"""Sensor errors of the simulated world: the IMU model (white noise, turn-on bias, bias
random walk, full scale, AHRS orientation) with its BMI088 preset, and the joint encoders.

Each error is measured against the simulator's ground truth; a noisy world and an ideal
one given the same torques move identically (the noise never reaches the physics)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import pybullet as pb
import pytest

from wheelleg_common.rotations import quat_to_rpy
from wheelleg_sim.world import ImuNoise, SimConfig, SimState, SimWorld

MakeWorld = Callable[..., SimWorld]
DEG = math.pi / 180.0
G0 = 9.80665  # standard gravity, the data sheet's g [m/s^2]
QUIET = dict(gyro_noise_density=0.0, gyro_bias=0.0, gyro_bias_walk=0.0,
             accel_noise_density=0.0, accel_bias=0.0, accel_bias_walk=0.0)


def with_imu(config: SimConfig, **changes) -> SimConfig:
    """``config`` with the BMI088 model on, its fields changed by ``changes``."""
    return dataclasses.replace(config, imu_noise_model="bmi088",
                               imu_bmi088=dataclasses.replace(config.imu_bmi088, **changes))


def rotation(state: SimState) -> np.ndarray:
    return np.array(pb.getMatrixFromQuaternion(state.base_orientation.tolist())).reshape(3, 3)


def lie_still(world: SimWorld, ticks: int, n: int = 1):
    """Let the unpowered robot fold and lie still on the ground (3.5 s), then step(n)
    ``ticks`` times; yields (previous, state) of each."""
    world.step(3500)
    for _ in range(ticks):
        previous = world.state()
        world.step(n)
        yield previous, world.state()


def imu_errors(world: SimWorld, ticks: int, n: int = 1):
    """(gyro, accelerometer) reading minus the truth, ticks x 3 each, lying still."""
    gyro, accel = [], []
    for previous, state in lie_still(world, ticks, n):
        r = rotation(state)
        gyro.append(state.imu_angular_velocity - r.T @ state.base_angular_velocity)
        mean_accel = (state.base_linear_velocity - previous.base_linear_velocity) / (n * world.dt)
        accel.append(state.imu_linear_acceleration
                     - r.T @ (mean_accel + [0.0, 0.0, world.config.gravity]))
    return np.array(gyro), np.array(accel)


def test_bmi088_preset_holds_the_data_sheet_values(sim_config: SimConfig,
                                                   make_world: MakeWorld) -> None:
    """config/sim.yaml's imu_bmi088 is the BMI088 data sheet in SI units: 0.014 deg/s/sqrt(Hz)
    and 175 ug/sqrt(Hz) noise densities, 1 deg/s and 20 mg turn-on offsets, 2000 deg/s and
    24 g full scale; at the 500 Hz control rate a sample's white noise is
    density * sqrt(500 Hz): 5.46e-3 rad/s (0.31 deg/s) and 0.0384 m/s^2."""
    b = sim_config.imu_bmi088
    assert b.gyro_noise_density == pytest.approx(0.014 * DEG, rel=1e-3)
    assert b.accel_noise_density == pytest.approx(175e-6 * G0, rel=1e-3)
    assert b.gyro_bias == pytest.approx(1.0 * DEG, rel=1e-3)
    assert b.accel_bias == pytest.approx(0.020 * G0, rel=1e-3)
    assert b.gyro_range == pytest.approx(2000 * DEG, rel=1e-3)
    assert b.accel_range == pytest.approx(24 * G0, rel=1e-3)
    assert b.gyro_noise_density * math.sqrt(500.0) == pytest.approx(5.46e-3, rel=1e-3)
    assert b.accel_noise_density * math.sqrt(500.0) == pytest.approx(0.0384, rel=1e-3)
    world = make_world(dataclasses.replace(sim_config, imu_noise_model="bmi088"))
    gyro, accel, tilt = world.imu_noise_std(0.002)  # the sim node's covariances
    assert gyro == pytest.approx(math.hypot(5.46e-3, b.gyro_bias), rel=1e-3)
    assert accel == pytest.approx(math.hypot(0.0384, b.accel_bias), rel=1e-3)
    assert tilt == pytest.approx(b.accel_bias / sim_config.gravity)
    assert make_world().imu_noise_std(0.002) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("n", [1, 2])
def test_white_noise_and_turn_on_bias(make_world: MakeWorld, sim_config: SimConfig,
                                      n: int) -> None:
    """BMI088 without the walk, sampled every n ms: the reading minus the truth has the
    run's turn-on bias as its mean and density / sqrt(n dt) as its spread (5.46e-3 rad/s
    and 0.0384 m/s^2 at 2 ms), independent from sample to sample; ground truth exact."""
    world = make_world(with_imu(sim_config, gyro_bias_walk=0.0, accel_bias_walk=0.0))
    gyro_bias, accel_bias = world.imu_bias
    gyro, accel = imu_errors(world, 3000, n)
    noise = sim_config.imu_bmi088
    interval = n * world.dt
    for error, bias, density in ((gyro, gyro_bias, noise.gyro_noise_density),
                                 (accel, accel_bias, noise.accel_noise_density)):
        sigma = density / math.sqrt(interval)
        np.testing.assert_allclose(np.mean(error, axis=0), bias, atol=5 * sigma / math.sqrt(3000))
        np.testing.assert_allclose(np.std(error, axis=0), sigma, rtol=0.08)
        white = error - bias
        lag1 = np.mean(white[1:] * white[:-1]) / sigma ** 2
        assert abs(lag1) < 0.08  # white: no correlation between neighbours
    assert np.any(np.abs(gyro_bias) > 0.1 * noise.gyro_bias)  # there is a bias


def test_turn_on_bias_spread_over_seeds(sim_config: SimConfig, make_world: MakeWorld) -> None:
    """The turn-on biases of 100 seeds (300 axis values each) spread as configured:
    std 1 deg/s and 20 mg within 12 %, mean zero; reset() of a seed draws them again."""
    config = with_imu(sim_config)
    gyro, accel = [], []
    for seed in range(100):
        world = make_world(dataclasses.replace(config, noise_seed=seed))
        bias = world.imu_bias
        gyro.extend(bias[0]), accel.extend(bias[1])
        if seed == 0:
            world.step(5)
            world.reset()
            np.testing.assert_array_equal(world.imu_bias[0], bias[0])
        world.close()
    for values, sigma in ((gyro, config.imu_bmi088.gyro_bias),
                          (accel, config.imu_bmi088.accel_bias)):
        assert np.std(values) == pytest.approx(sigma, rel=0.12)
        assert abs(np.mean(values)) < 3 * sigma / math.sqrt(len(values))


def test_bias_random_walk(make_world: MakeWorld, sim_config: SimConfig) -> None:
    """The in-run bias is a random walk from the turn-on bias: increments of std
    bias_walk sqrt(T) per sample of interval T (here a walk of 0.01 rad/s/sqrt(s) and
    0.1 m/s^2/sqrt(s), 100x the preset's, sampled every 2 ms), uncorrelated."""
    world = make_world(with_imu(sim_config, **{**QUIET, "gyro_bias_walk": 0.01,
                                               "accel_bias_walk": 0.1}))
    biases = []
    for _ in lie_still(world, 4000, 2):
        biases.append(np.concatenate(world.imu_bias))
    steps = np.diff(np.array(biases), axis=0)
    root = math.sqrt(0.002)
    np.testing.assert_allclose(np.std(steps[:, :3], axis=0), 0.01 * root, rtol=0.08)
    np.testing.assert_allclose(np.std(steps[:, 3:], axis=0), 0.1 * root, rtol=0.08)
    assert np.all(np.abs(np.mean(steps, axis=0)) < 5 * np.std(steps, axis=0) / math.sqrt(4000))


def test_readings_clip_at_full_scale(make_world: MakeWorld, sim_config: SimConfig) -> None:
    """An accelerometer of 0.5 g full scale lying still (|f| = g: one axis at least
    g / sqrt(3) = 0.58 g) reads no axis beyond 4.9 m/s^2, and at least one at it."""
    world = make_world(with_imu(sim_config, **QUIET, accel_range=0.5 * 9.81))
    for _ in lie_still(world, 1):
        pass
    reading = np.abs(world.state().imu_linear_acceleration)
    assert np.max(reading) == pytest.approx(0.5 * 9.81) and np.all(reading <= 0.5 * 9.81)


def test_ahrs_orientation_from_the_sensor_errors(make_world: MakeWorld,
                                                 sim_config: SimConfig) -> None:
    """The orientation reading is the true attitude turned by the AHRS's error. Without
    white noise, standing still at the start: roll and pitch err by the tilt the
    accelerometer's bias makes (+b_y / g, -b_x / g: 0.02 rad for 20 mg); yaw drifts at the
    gyro's z bias (a 6-axis AHRS cannot see it): after 0.1 s, 0.1 s x b_z. Lying still
    (tilted, after the fall, once the AHRS has re-estimated the gyro bias the tilt moved
    into its horizontal axes) roll/pitch err by the same tilt in the world frame. With
    only white noise (the preset's), roll and pitch stay within 1e-3 rad of the truth."""
    world = make_world(with_imu(sim_config, gyro_noise_density=0.0, accel_noise_density=0.0,
                                gyro_bias_walk=0.0, accel_bias_walk=0.0))
    gyro_bias, accel_bias = world.imu_bias
    g = sim_config.gravity
    world.step(100)
    state = world.state()
    roll, pitch, yaw = quat_to_rpy(state.base_orientation)
    roll_m, pitch_m, yaw_m = quat_to_rpy(state.imu_orientation)
    assert abs(pitch) < 0.05  # still nearly upright
    assert roll_m - roll == pytest.approx(accel_bias[1] / g, abs=2e-4)
    assert pitch_m - pitch == pytest.approx(-accel_bias[0] / g, abs=1e-3)
    assert yaw_m - yaw == pytest.approx(gyro_bias[2] * state.time, rel=0.05, abs=2e-4)
    assert np.linalg.norm(state.imu_orientation) == pytest.approx(1.0)
    for _, state in lie_still(world, 4000, 2):  # 8 s: the AHRS has re-converged
        pass
    tilt = rotation(state) @ accel_bias / g
    np.testing.assert_allclose(world.imu_orientation_error[:2], [tilt[1], -tilt[0]], atol=2e-4)

    world = make_world(with_imu(sim_config, gyro_bias=0.0, accel_bias=0.0))
    worst = 0.0
    for _ in range(2500):
        world.step(2)
        error = world.imu_orientation_error
        worst = max(worst, abs(error[0]), abs(error[1]))
    print(f"AHRS with white noise only: max |roll/pitch error| {worst:.2e} rad, "
          f"yaw error after 5 s {error[2]:+.2e} rad")
    assert worst < 1e-3
    assert abs(error[2]) > 1e-5  # yaw walks


def test_noise_never_reaches_the_physics(make_world: MakeWorld, sim_config: SimConfig) -> None:
    """The same torques give the same motion with or without sensor errors."""
    ideal = make_world()
    noisy = make_world(dataclasses.replace(sim_config, imu_noise_model="bmi088",
                                           encoder_bits=14))
    for world in (ideal, noisy):
        world.apply_torques(np.array([5.0, -20.0, 1.0, 5.0, -20.0, 1.0]))
        world.step(300)
    a, b = ideal.state(), noisy.state()
    for name in ("base_position", "base_orientation", "base_linear_velocity",
                 "base_angular_velocity", "wheel_contact_force", "wheel_centers", "tau"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert not np.array_equal(a.imu_angular_velocity, b.imu_angular_velocity)


def test_encoder_quantization(make_world: MakeWorld, sim_config: SimConfig) -> None:
    """14-bit encoders: every angle reads as a multiple of 2 pi / 2^14 (3.8e-4 rad), within
    half a step of the truth (an ideal world given the same torques); velocities are the
    true rate plus the change of the rounding error over the sample interval, so within
    one step / T (0.19 rad/s at 2 ms) of the truth."""
    step = 2 * math.pi / 2 ** 14
    ideal = make_world()
    coded = make_world(dataclasses.replace(sim_config, encoder_bits=14))
    previous_error = coded.state().q - ideal.state().q
    np.testing.assert_array_equal(coded.state().dq, ideal.state().dq)
    for k in range(200):
        for world in (ideal, coded):
            world.apply_torques(np.array([2.0, -10.0, 0.5, 2.0, -10.0, 0.5]))
            world.step(2)
        a, b = ideal.state(), coded.state()
        error = b.q - a.q
        np.testing.assert_allclose(b.q / step, np.round(b.q / step), atol=1e-6)
        assert np.all(np.abs(error) <= step / 2 + 1e-12)
        np.testing.assert_allclose(b.dq - a.dq, (error - previous_error) / 0.002, atol=1e-9)
        previous_error = error
    assert np.max(np.abs(b.dq - a.dq)) > 0.01  # it does make velocity noise


def test_imu_noise_config_validation() -> None:
    """A negative noise figure or a zero full scale is a ValueError naming the field."""
    good = dict(gyro_noise_density=1e-4, gyro_bias=0.01, gyro_bias_walk=1e-5, gyro_range=30.0,
                accel_noise_density=1e-3, accel_bias=0.1, accel_bias_walk=1e-4,
                accel_range=200.0, ahrs_time_constant=1.0)
    ImuNoise(**good)
    for name, value in (("gyro_bias", -0.1), ("accel_range", 0.0),
                        ("ahrs_time_constant", 0.0), ("accel_noise_density", float("nan"))):
        with pytest.raises(ValueError, match=name):
            ImuNoise(**{**good, name: value})
