"""Small rotation helpers on (x, y, z, w) quaternions, the order of ROS, PyBullet and
Pinocchio's coefficients. Angles in rad; REP-103 roll-pitch-yaw (about x, y, z).

The ``*_rows`` variants work on plain floats (row-major tuples of 9): per control tick
they cost a fraction of the numpy versions, whose small-array overhead dominates."""

from __future__ import annotations

import math

import numpy as np

Rows = tuple[float, float, float, float, float, float, float, float, float]


def quat_to_rows(q_xyzw) -> Rows:
    """R of a quaternion (normalized here) as (r00, r01, r02, r10, ..., r22):
    v_parent = R @ v_child."""
    x, y, z, w = np.asarray(q_xyzw, dtype=float).tolist()
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if norm == 0.0:  # as numpy's 0 / 0: NaN, no exception
        x = y = z = w = math.nan
    else:
        x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return (
        1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
        2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
        2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y),
    )


def quat_to_matrix(q_xyzw: np.ndarray) -> np.ndarray:
    """Rotation matrix R (3x3) of a unit quaternion: v_parent = R @ v_child."""
    return np.array(quat_to_rows(q_xyzw)).reshape(3, 3)


def quat_to_rpy(q_xyzw: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw [rad] with R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return rows_to_rpy(quat_to_rows(q_xyzw))


def rows_to_rpy(r: Rows) -> tuple[float, float, float]:
    """Roll, pitch, yaw [rad] of R = Rz(yaw) Ry(pitch) Rx(roll) given as
    :func:`quat_to_rows` returns it."""
    pitch = math.asin(min(max(-r[6], -1.0), 1.0))
    roll = math.atan2(r[7], r[8])
    yaw = math.atan2(r[3], r[0])
    return roll, pitch, yaw


def matrix_to_rpy(r: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw [rad] of a rotation matrix R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return rows_to_rpy(tuple(np.asarray(r, dtype=float).ravel().tolist()))


def rpy_to_quat_xyzw(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of R = Rz(yaw) Ry(pitch) Rx(roll), plain floats (what /tf
    and odom carry: one function, so that they agree to the last digit)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def rpy_to_quat(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Quaternion (x, y, z, w) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.array(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ]
    )
