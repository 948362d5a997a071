"""wheelleg_control.robot_odometry: odom's content from the estimate: rate, frames of the
twist, the covariance layout of nav_msgs/Odometry, and bad estimates."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from wheelleg_common.rotations import quat_to_matrix
from wheelleg_control.odometry import OdometryNoise
from wheelleg_control.robot_odometry import RobotOdometry

NOISE = OdometryNoise(1e-4, 1e-3, 2e-7, 3e-7, 4e-5, 5e-5)


def _estimate(t: float, **values) -> SimpleNamespace:
    """What RobotOdometry reads of an EstimatedState."""
    fields = dict(time=t, forward_speed=1.0, yaw_rate=0.0, yaw=0.0, height=0.85, roll=0.0,
                  pitch=0.0, roll_rate=0.0, pitch_rate=0.0, vertical_velocity=0.0)
    fields.update(values)
    return SimpleNamespace(**fields)


def test_samples_at_the_rate_with_the_message_layout():
    """50 Hz of 2 ms ticks: samples at 0, 20, 40 ms; the pose is the integrated x, the
    estimate's height; pose covariance (x, y, z, rx, ry, rz) has the planar x-y-heading
    block in its corners and height / tilt variances on the diagonal; the twist's diagonal
    is speed then rate variance; both symmetric."""
    odo = RobotOdometry(NOISE, 50.0)
    samples = []
    for k in range(25):
        odo.update(_estimate(k * 0.002))
        sample = odo.sample(k * 2_000_000)
        if sample is not None:
            samples.append(sample)
    assert [s.stamp_ns for s in samples] == [0, 20_000_000, 40_000_000]
    last = samples[-1]
    assert last.position == pytest.approx((0.04, 0.0, 0.85))
    pose = np.array(last.pose_covariance).reshape(6, 6)
    twist = np.array(last.twist_covariance).reshape(6, 6)
    assert np.array_equal(pose, pose.T) and np.array_equal(twist, twist.T)
    assert pose[0, 0] == pytest.approx(NOISE.distance_variance_rate * 0.04)
    assert pose[5, 5] == pytest.approx(NOISE.heading_variance_rate * 0.04)
    assert pose[1, 5] == pytest.approx(NOISE.heading_variance_rate * 0.04 ** 2 / 2, rel=0.05)
    assert (pose[2, 2], pose[3, 3], pose[4, 4]) == (2e-7, 3e-7, 3e-7)
    assert list(np.diag(twist)) == [4e-5] * 3 + [5e-5] * 3
    assert np.count_nonzero(twist) == 6


def test_twist_is_in_base_link():
    """Pitched 0.3 rad and rolled -0.2 rad: the twist rotated back by the orientation the
    sample carries gives the heading frame's (v, 0, vz) and (roll rate, pitch rate, yaw
    rate): the twist is in base_link, as nav_msgs/Odometry says."""
    odo = RobotOdometry(NOISE, 50.0)
    e = _estimate(0.0, forward_speed=1.5, vertical_velocity=-0.4, roll=-0.2, pitch=0.3,
                  roll_rate=0.1, pitch_rate=-0.7, yaw_rate=0.25, yaw=1.0)
    odo.update(e)
    s = odo.sample(0)
    r = quat_to_matrix(np.array(s.orientation))
    heading = np.array([[math.cos(1.0), -math.sin(1.0), 0], [math.sin(1.0), math.cos(1.0), 0],
                        [0, 0, 1]])
    assert heading.T @ r @ np.array(s.linear) == pytest.approx([1.5, 0.0, -0.4])
    assert heading.T @ r @ np.array(s.angular) == pytest.approx([0.1, -0.7, 0.25])
    assert odo.pose == pytest.approx((0.0, 0.0, 0.85, -0.2, 0.3, 1.0))


def test_bad_values_and_reset():
    """No sample before an estimate; a NaN height is a ValueError naming the pose; reset
    starts at (0, 0) with a zero covariance; a rate of 0 is refused."""
    odo = RobotOdometry(NOISE, 50.0)
    assert odo.sample(0) is None and odo.pose is None
    odo.update(_estimate(0.0, height=math.nan))
    with pytest.raises(ValueError, match="non-finite odometry pose"):
        odo.sample(0)
    for k in range(100):
        odo.update(_estimate(k * 0.002))
    odo.reset()
    odo.update(_estimate(1.0))
    s = odo.sample(1_000_000_000)
    assert s.position[:2] == (0.0, 0.0) and s.pose_covariance[0] == 0.0
    with pytest.raises(ValueError, match="odom_rate"):
        RobotOdometry(NOISE, 0.0)
