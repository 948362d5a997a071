"""The battery's measures (wheelleg_eval.battery.measures) on synthetic ground-truth
traces: the fall, the axle split, the gap over a box, recovery from a tilt, growth
from jump to jump, lateral drift, the wheel clearance of a flight."""

from __future__ import annotations

import math

import numpy as np
import pytest

from battery_traces import DT, R, cruising_run
from wheelleg_common.rotations import rpy_to_quat
from wheelleg_eval.battery import measures
from wheelleg_eval.battery.record import Box, JumpRecord
from wheelleg_eval.metrics import FALL_HEIGHT, FALL_PITCH


def test_fall_is_the_metrics_definition_with_roll():
    """A fall: |pitch| or |roll| > metrics.FALL_PITCH, or z < metrics.FALL_HEIGHT; the
    first such sample's time."""
    t = np.arange(5) * 0.1
    ok = np.zeros(5)
    z = np.full(5, 0.85)
    assert measures.fall_time(t, z, ok, ok) is None
    tilted = np.array([0.0, 0.0, FALL_PITCH + 0.01, 0.0, 0.0])
    assert measures.fall_time(t, z, tilted, ok) == pytest.approx(0.2)
    assert measures.fall_time(t, z, ok, -tilted) == pytest.approx(0.2)
    low = z.copy()
    low[3:] = FALL_HEIGHT - 0.01
    assert measures.fall_time(t, low, ok, ok) == pytest.approx(0.3)
    assert measures.fall_time(t, low, ok, ok, height=FALL_HEIGHT - 0.02) is None, \
        "the robot's own fall height"


def test_axle_split_is_in_the_torso_frame():
    """Torso yawed by 90 deg (its x = world y): the right axle 3 cm further along world y
    than the left is 3 cm ahead in the torso frame, whatever their world x."""
    q = rpy_to_quat(0.0, 0.0, math.pi / 2)
    centers = np.array([[[-0.15, 0.0, R], [0.15, 0.03, R]]])
    assert measures.axle_split(centers, q[None, :])[0] == pytest.approx(0.03)
    upright = np.array([[0.0, 0.0, 0.0, 1.0]])
    assert measures.axle_split(np.array([[[0.0, 0.15, R], [-0.02, -0.15, R]]]),
                               upright)[0] == pytest.approx(-0.02)


def test_windows_and_their_means():
    """start <= t < end; an empty window's mean and max are NaN."""
    t = np.arange(5) * 1.0
    assert measures.window(t, 1.0, 3.0).tolist() == [False, True, True, False, False]
    assert measures.window_mean(t, t, 3.0) == pytest.approx(3.5)
    assert math.isnan(measures.window_mean(t, t, 10.0))
    assert measures.max_abs(np.array([1.0, -3.0])) == 3.0
    assert math.isnan(measures.max_abs(np.array([])))


def test_box_gap_over_the_top_at_the_edges_and_beside():
    """Over the box: axle z - R - top. Within R outside an edge: the disc's lowest point
    over the edge, axle z - sqrt(R^2 - dx^2) - top. Farther, or beside its width: NaN."""
    box = Box(x0=1.0, depth=0.2, width=1.0, height=0.3)
    z = 0.3 + R + 0.05
    centers = np.array([
        [[1.1, 0.15, z], [1.1, -0.15, z]],  # over the middle: 5 cm
        [[0.91, 0.15, z], [1.29, -0.15, z]],  # 9 cm before / after the edges
        [[0.80, 0.15, z], [1.1, 0.6, z]],  # 20 cm before; beside the 1 m width
    ])
    gaps = measures.box_gaps(centers, R, box)
    assert gaps[0] == pytest.approx([0.05, 0.05])
    expected = z - math.sqrt(R ** 2 - 0.09 ** 2) - 0.3  # 0.08 m
    assert gaps[1] == pytest.approx([expected, expected])
    assert np.isnan(gaps[2]).all()
    inside = measures.box_gaps(np.array([[[1.1, 0.0, 0.3 + R - 0.01]] * 2]), R, box)
    assert inside[0, 0] == pytest.approx(-0.01), "an overlap is a negative gap"


def test_tilt_recovery_against_the_value_before():
    """Baseline = median before; the peak during the disturbance and its settling time,
    and the worst deviation after it."""
    t = np.arange(0, 4.0, DT)
    roll = np.full(t.size, 0.01)
    bump = (t >= 1.0) & (t < 2.5)
    roll[bump] += 0.2 * np.exp(-(t[bump] - 1.0) / 0.2)
    base, peak, after = measures.tilt_recovery(t, roll, (0.5, 1.0), (1.0, 1.2), settle=1.0)
    assert base == pytest.approx(0.01)
    assert peak == pytest.approx(0.2, rel=1e-3)
    assert after == pytest.approx(0.2 * math.exp(-1.2 / 0.2), rel=0.05)


def test_not_growing():
    """Last third's mean <= ratio x first third's + floor."""
    assert measures.not_growing([0.01] * 10, 1.5, 0.0)[2]
    growing = np.linspace(0.01, 0.1, 10)
    first, last, ok = measures.not_growing(growing, 1.5, 0.001)
    assert not ok and first == pytest.approx(0.02) and last == pytest.approx(0.09)
    assert measures.not_growing(growing, 1.5, 0.1)[2], "within the floor"
    assert not measures.not_growing([0.0, 0.0], 1.5, 1.0)[2], "too few jumps to tell"
    assert not measures.not_growing([0.0, math.nan, 0.0], 1.5, 1.0)[2], "not finite"


def test_lateral_drift_in_the_heading_frame():
    """Heading +y (yaw 90 deg): its left is world -x; moving 0.099 m along -x is drifting
    0.099 m to the left (positive), the motion along the heading does not count."""
    run = cruising_run(100)
    run.rpy[:, 2] = math.pi / 2
    run.position[:, 0] = -np.arange(100) * 1e-3
    run.position[:, 1] = np.arange(100) * 1e-2
    assert measures.lateral_drift(run, 0.0, run.t[-1]) == pytest.approx(0.099)
    assert math.isnan(measures.lateral_drift(run, 1.0, 2.0)), "after the run"


def test_clearance_over_the_planned_flight():
    """The highest lowest-wheel point between the planned liftoff and touchdown."""
    run = cruising_run(500)
    flight = (run.t >= 0.4) & (run.t < 0.8)
    run.wheel_centers[flight, 0, 2] += 0.30
    run.wheel_centers[flight, 1, 2] += 0.32
    jump = JumpRecord(0.3, 0.3, True, "", 0.3, 0.3, 0.4, 0.8, 1.0)
    assert measures.flight_clearance(run, jump) == pytest.approx(0.30)
