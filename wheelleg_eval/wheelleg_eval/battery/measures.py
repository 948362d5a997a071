"""Measures on the ground-truth time series of a battery run: pure functions of arrays
(time [s], positions [m], angles [rad]) or of a :class:`~.record.Run`.

A fall (:func:`fall_time`): |roll| or |pitch| above ``metrics.FALL_PITCH`` (0.8 rad) or
the torso CoM below ``metrics.fall_height`` of the robot (0.45 m on the default robot:
hips 0.2 L above the axles), the definition of the run metrics (metrics.py) with roll
added."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from wheelleg_common.rotations import quat_to_matrix
from wheelleg_eval.battery.record import Box, JumpRecord, Run
from wheelleg_eval.metrics import FALL_HEIGHT, FALL_PITCH

#: A tilt (|roll| or |pitch|) above this is a fall [rad] (metrics.FALL_PITCH).
FALL_TILT = FALL_PITCH


def fall_time(t: np.ndarray, z: np.ndarray, roll: np.ndarray, pitch: np.ndarray,
              height: float = FALL_HEIGHT) -> float | None:
    """First time [s] with |roll| or |pitch| > FALL_TILT or z < ``height`` [m] (the
    robot's metrics.fall_height; default the default robot's FALL_HEIGHT); None if none."""
    fallen = np.flatnonzero((np.abs(roll) > FALL_TILT) | (np.abs(pitch) > FALL_TILT)
                            | (z < height))
    return float(t[fallen[0]]) if fallen.size else None


def axle_split(wheel_centers: np.ndarray, quaternion: np.ndarray) -> np.ndarray:
    """x of the right axle minus x of the left axle in the torso frame [m], per row
    (legs scissoring: one wheel ahead of the other). ``wheel_centers`` N x 2 x 3
    (left, right) [m], world; ``quaternion`` N x 4 (x, y, z, w), world <- torso."""
    out = np.empty(len(quaternion))
    for i, (centers, q) in enumerate(zip(wheel_centers, quaternion)):
        out[i] = (quat_to_matrix(q).T @ (centers[1] - centers[0]))[0]
    return out


def window(t: np.ndarray, start: float, end: float = math.inf) -> np.ndarray:
    """Mask of start <= t < end [s]."""
    return (t >= start) & (t < end)


def window_mean(t: np.ndarray, values: np.ndarray, start: float, end: float = math.inf) -> float:
    """Mean of ``values`` over start <= t < end [s] (NaN if empty)."""
    chosen = values[window(t, start, end)]
    return float(np.mean(chosen)) if chosen.size else math.nan


def max_abs(values: np.ndarray) -> float:
    """max |values| (NaN if empty)."""
    return float(np.max(np.abs(values))) if values.size else math.nan


def box_gaps(wheel_centers: np.ndarray, radius: float, box: Box) -> np.ndarray:
    """Vertical gap [m] between each wheel (a disc of ``radius`` [m] in the x-z plane) and
    the box's top, N x 2 (left, right); NaN where the disc is not above the box.

    Over the box (axle x within [x0, x0 + depth], y within the width) the gap is
    axle z - R - top; with the axle within R outside an edge, the disc's lowest point
    over the box is at the edge: axle z - sqrt(R^2 - dx^2) - top (dx the axle's distance
    from the edge). A negative gap is an overlap: the wheel is in the box."""
    x, y, z = wheel_centers[..., 0], wheel_centers[..., 1], wheel_centers[..., 2]
    dx = np.maximum.reduce([box.x0 - x, np.zeros_like(x), x - (box.x0 + box.depth)])
    near = (dx < radius) & (np.abs(y) <= box.width / 2.0)
    lowest = z - np.sqrt(np.clip(radius ** 2 - dx ** 2, 0.0, None))
    return np.where(near, lowest - box.height, np.nan)


def tilt_recovery(t: np.ndarray, angle: np.ndarray, baseline: tuple[float, float],
                  disturbed: tuple[float, float], settle: float
                  ) -> tuple[float, float, float]:
    """(baseline [rad], peak |angle - baseline| over the disturbance and the ``settle``
    s after it, max |angle - baseline| from then on) for an angle series. The baseline
    is the median over the ``baseline`` window (start, end) [s]; ``disturbed`` the
    (start, end) of the disturbance [s]."""
    before = angle[window(t, *baseline)]
    base = float(np.median(before)) if before.size else math.nan
    start, end = disturbed
    peak = max_abs(angle[window(t, start, end + settle)] - base)
    after = max_abs(angle[window(t, end + settle)] - base)
    return base, peak, after


def not_growing(values: Sequence[float], ratio: float, floor: float
                ) -> tuple[float, float, bool]:
    """(mean of the first third, mean of the last third, ok) of a per-jump sequence:
    ok when the last third's mean <= ratio x the first third's + floor (a sequence that
    does not grow from jump to jump beyond noise of size ``floor``). At least 3 values."""
    array = np.asarray(values, dtype=float)
    if array.size < 3 or not np.all(np.isfinite(array)):
        return math.nan, math.nan, False
    third = max(array.size // 3, 1)
    first, last = float(np.mean(array[:third])), float(np.mean(array[-third:]))
    return first, last, last <= ratio * first + floor


def flight_clearance(run: Run, jump: JumpRecord) -> float:
    """Highest lowest-wheel point above the ground [m] from the planned liftoff to the
    planned touchdown of ``jump`` (ground truth, flat ground)."""
    chosen = window(run.t, jump.liftoff, jump.touchdown)
    return float(np.max(run.wheel_bottom[chosen])) if chosen.any() else math.nan


def lateral_drift(run: Run, start: float, end: float) -> float:
    """Torso displacement [m] sideways (left +) of the heading at ``start`` [s], from
    start to end [s] (ground truth)."""
    i = int(np.searchsorted(run.t, start))
    j = min(int(np.searchsorted(run.t, end)), len(run.t) - 1)
    if i >= len(run.t) or j <= i:
        return math.nan
    yaw = run.rpy[i, 2]
    d = run.position[j, :2] - run.position[i, :2]
    return float(-math.sin(yaw) * d[0] + math.cos(yaw) * d[1])
