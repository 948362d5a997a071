"""The controller's sensor check (sensor_check.py): measurements in JOINT_NAMES order, or
a SensorFault with the topic and the kind (no DDS)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_control.sensor_check import (ImuReading, JointReading, SensorFault, measurements,
                                           safe_velocities)

Q = [0.1, -0.2, 0.3, 0.4, -0.5, 0.6]


def _joints(**change) -> JointReading:
    values = dict(names=list(JOINT_NAMES), position=list(Q), velocity=[0.0] * 6,
                  effort=[1.0] * 6)
    values.update(change)
    return JointReading(**values)


def _imu(**change) -> ImuReading:
    values = dict(orientation=(0.0, 0.0, 0.0, 1.0), orientation_covariance0=0.0,
                  angular_velocity=(0.0, 0.1, 0.0), linear_acceleration=(0.0, 0.0, 9.81))
    values.update(change)
    return ImuReading(**values)


def test_measurements_in_joint_order_at_the_stamp():
    """Time in s from the stamp in ns; joints picked by name when they come in another
    order; no efforts: zeros."""
    m = measurements(1_500_000_000, _joints(), _imu())
    assert m.time == 1.5 and m.q.tolist() == Q and m.tau.tolist() == [1.0] * 6
    assert m.orientation.tolist() == [0.0, 0.0, 0.0, 1.0]
    assert m.specific_force.tolist() == [0.0, 0.0, 9.81]
    order = [5, 4, 3, 2, 1, 0]
    shuffled = _joints(names=[JOINT_NAMES[i] for i in order], position=[Q[i] for i in order],
                       effort=[])
    m = measurements(0, shuffled, _imu())
    assert m.q.tolist() == Q and m.tau.tolist() == [0.0] * 6


@pytest.mark.parametrize("joints, imu, topic, kind, reason", [
    (dict(position=Q[:5]), {}, "joint_states", "size", "5 positions"),
    (dict(effort=[0.0] * 3), {}, "joint_states", "size", "3 efforts"),
    (dict(names=list(JOINT_NAMES[:5]) + ["tail"]), {}, "joint_states", "names",
     "missing or repeated"),
    (dict(position=[math.nan] + Q[1:]), {}, "joint_states", "non_finite",
     "joint position is not finite"),
    (dict(velocity=[0.0, math.inf, 0, 0, 0, 0]), {}, "joint_states", "non_finite",
     "joint velocity is not finite"),
    (dict(effort=[0.0] * 5 + [math.nan]), {}, "joint_states", "non_finite",
     "joint effort is not finite"),
    ({}, dict(orientation=(math.nan, 0.0, 0.0, 1.0)), "imu/data", "non_finite",
     "IMU orientation is not finite"),
    ({}, dict(linear_acceleration=(0.0, math.inf, 0.0)), "imu/data", "non_finite",
     "IMU linear acceleration is not finite"),
    ({}, dict(orientation_covariance0=-1.0), "imu/data", "orientation", "no orientation"),
    ({}, dict(orientation=(0.0, 0.0, 0.0, 2.0)), "imu/data", "quaternion",
     "not a unit quaternion (norm 2)"),
])
def test_each_fault_has_its_topic_and_kind(joints, imu, topic, kind, reason):
    with pytest.raises(SensorFault, match=re.escape(reason)) as caught:
        measurements(0, _joints(**joints), _imu(**imu))
    assert (caught.value.topic, caught.value.kind) == (topic, kind)


def test_safe_velocities_only_from_a_usable_reading():
    """The reading's velocities when there is one per joint and all are finite, else 0."""
    assert safe_velocities(_joints(velocity=[1.0] * 6)).tolist() == [1.0] * 6
    assert safe_velocities(None).tolist() == [0.0] * 6
    assert safe_velocities(_joints(velocity=[1.0] * 5)).tolist() == [0.0] * 6
    assert np.all(safe_velocities(_joints(velocity=[math.nan] * 6)) == 0.0)
