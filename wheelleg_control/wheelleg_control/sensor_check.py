"""The controller's sensor inputs, checked and put in JOINT_NAMES order (no rclpy).

A joint state (:class:`JointReading`) and the IMU sample of the same stamp
(:class:`ImuReading`) become the estimator's :class:`~wheelleg_control.estimator.
Measurements`, or a :class:`SensorFault` that names the topic and the kind of fault
(the InputFaults label) with the reason: sizes, missing or repeated joints, non-finite
values, an IMU without orientation or with a non-unit quaternion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from wheelleg_common.input_faults import non_finite
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_control.estimator import Measurements

_NAMES = list(JOINT_NAMES)
#: Largest | |q| - 1 | of an orientation quaternion taken as a unit one.
UNIT_TOLERANCE = 1e-3


@dataclass(frozen=True)
class JointReading:
    """What a joint state carries: joint names, positions [rad], velocities [rad/s] and
    efforts [N m] (empty: none), each in the names' order."""

    names: list[str]
    position: Sequence[float]
    velocity: Sequence[float]
    effort: Sequence[float]


@dataclass(frozen=True)
class ImuReading:
    """What an IMU sample carries: orientation (x, y, z, w) world <- torso and the first
    entry of its covariance (-1: no orientation, REP-145); angular velocity [rad/s] and
    linear acceleration (specific force, gravity included) [m/s^2], torso frame."""

    orientation: tuple[float, float, float, float]
    orientation_covariance0: float
    angular_velocity: tuple[float, float, float]
    linear_acceleration: tuple[float, float, float]


class SensorFault(ValueError):
    """A sensor sample the controller cannot use: ``topic`` ('joint_states' or
    'imu/data'), ``kind`` ('size', 'names', 'non_finite', 'orientation', 'quaternion')
    and the reason (the message)."""

    def __init__(self, topic: str, kind: str, reason: str) -> None:
        super().__init__(reason)
        self.topic, self.kind = topic, kind


def measurements(stamp_ns: int, joints: JointReading, imu: ImuReading) -> Measurements:
    """The Measurements at ``stamp_ns`` [ns] (time in s) in JOINT_NAMES order; SensorFault
    says which topic and why not."""
    names = joints.names
    n = len(names)
    if (not (len(joints.position) == len(joints.velocity) == n)
            or len(joints.effort) not in (0, n)):
        raise SensorFault("joint_states", "size", (
            f"{n} names, {len(joints.position)} positions, {len(joints.velocity)} velocities, "
            f"{len(joints.effort)} efforts (need as many positions and velocities as names, "
            "efforts too or none)"))
    q, dq = np.array(joints.position, dtype=float), np.array(joints.velocity, dtype=float)
    tau = np.array(joints.effort, dtype=float) if len(joints.effort) == n else np.zeros(n)
    if names != _NAMES:  # not the simulator's order: pick the joints by name
        missing = [name for name in JOINT_NAMES if names.count(name) != 1]
        if missing:
            raise SensorFault("joint_states", "names",
                              f"joint(s) {missing} missing or repeated in {names}")
        index = [names.index(name) for name in JOINT_NAMES]
        q, dq, tau = q[index], dq[index], tau[index]
    problem = (non_finite(q.tolist(), "joint position")
               or non_finite(dq.tolist(), "joint velocity")
               or non_finite(tau.tolist(), "joint effort"))
    if problem is not None:
        raise SensorFault("joint_states", "non_finite", problem)
    quat, rate, force = imu.orientation, imu.angular_velocity, imu.linear_acceleration
    problem = (non_finite(quat, "IMU orientation") or non_finite(rate, "IMU angular velocity")
               or non_finite(force, "IMU linear acceleration"))
    if problem is not None:
        raise SensorFault("imu/data", "non_finite", problem)
    if imu.orientation_covariance0 == -1.0:
        raise SensorFault("imu/data", "orientation",
                          "no orientation (orientation_covariance[0] = -1, REP-145)")
    norm = math.sqrt(sum(c * c for c in quat))
    if abs(norm - 1.0) > UNIT_TOLERANCE:
        raise SensorFault("imu/data", "quaternion",
                          f"orientation is not a unit quaternion (norm {norm:.6g})")
    return Measurements(time=stamp_ns * 1e-9, q=q, dq=dq, tau=tau, orientation=np.array(quat),
                        angular_velocity=np.array(rate), specific_force=np.array(force))


def safe_velocities(joints: JointReading | None) -> np.ndarray:
    """The joint velocities [rad/s] the safe command damps: the reading's as they come
    (one per joint, all finite), else zeros."""
    if joints is not None and len(joints.velocity) == len(JOINT_NAMES) \
            and all(map(math.isfinite, joints.velocity)):
        return np.asarray(joints.velocity, dtype=float)
    return np.zeros(len(JOINT_NAMES))
