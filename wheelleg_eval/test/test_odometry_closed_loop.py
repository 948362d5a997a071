"""The controller's odometry (wheelleg_control.robot_odometry, what odom and /tf carry)
against the simulator's ground truth in the in-process loop (wheelleg_eval.odometry_drift):
the paper scenario with ideal and with noisy IMUs, and a turn."""

from __future__ import annotations

from wheelleg_common.scenario import Scenario
from wheelleg_common.settings import load_node_config
from wheelleg_control.node_config import ControllerNodeConfig
from wheelleg_eval.in_process_loop import LoopConfig, load_scenario
from wheelleg_eval.odometry_drift import measure, with_imu


def test_follows_ground_truth_through_the_paper_scenario():
    """The paper scenario (0 -> 2 m/s, two 0.45 m jumps, 9 s: ~14.9 m straight ahead),
    ideal sensors: the odometry ends within 5 mm of the torso's true position (measured
    1.2 mm: the flights' IMU-integrated speed included) and each jump adds < 5 mm."""
    d = measure(load_scenario())
    print(f"paper scenario: {d}")
    assert d.travelled > 14.0
    assert d.max_error < 0.005
    assert len(d.jump_errors) == 2 and max(map(abs, d.jump_errors)) < 0.005


def test_heading_from_the_bias_corrected_rate_and_a_covariance_that_covers_the_error():
    """The same scenario with the simulator's BMI088 IMU (seed 3): the heading integrates
    the estimator's bias-corrected yaw rate, within 0.04 rad of the truth at the end (the
    AHRS's own yaw drifts with the uncorrected gyro bias: 0.23 rad off after 9 s); the
    position error is within 3 sigma of what the odom covariance (config/controller.yaml
    odom.*) says, and that sigma is not 10x the error (a covariance a filter can use)."""
    noise = load_node_config(ControllerNodeConfig, "controller").odom
    d = measure(load_scenario(), with_imu(LoopConfig.from_files(), "bmi088", 3), noise=noise)
    print(f"paper scenario, bmi088: {d}")
    assert abs(d.heading_error) < 0.04
    assert abs(d.heading_error) < 3 * d.heading_sigma
    assert d.final_error < 3 * d.final_sigma
    assert d.final_sigma < 10 * max(d.final_error, 0.01)


def test_follows_ground_truth_while_turning():
    """Turning at 0.5 rad/s while the speed ramps to 1 m/s (4 s; the torso ends 2.8 m from
    its start): within 0.12 m of the true path. It drifts (REP-105's odom): while the
    yaw rate ramps up the torso slides sideways at up to 0.08 m/s (ground truth), which
    the forward speed along the heading does not see (measured 81 mm; a wrong-signed
    heading or speed would be metres off)."""
    d = measure(Scenario(4.0, (), ()), speed=1.0, yaw_rate=0.5)
    print(f"turning: {d}")
    assert d.travelled > 1.5
    assert d.max_error < 0.12
    assert abs(d.heading_error) < 0.01
