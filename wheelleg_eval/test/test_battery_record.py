"""The record of a played battery case (wheelleg_eval.battery.record)."""

from __future__ import annotations

import numpy as np
import pytest

from battery_traces import R, cruising_run
from wheelleg_eval.battery.record import JumpRecord


def test_series_views_of_the_run():
    """z, roll, pitch are columns; the lowest wheel point is the lower axle's z - R."""
    run = cruising_run(10)
    run.rpy[:, 0], run.rpy[:, 1] = 0.1, -0.2
    run.wheel_centers[:, 1, 2] = R + 0.05
    assert np.all(run.z == 0.85)
    assert np.all(run.roll == 0.1) and np.all(run.pitch == -0.2)
    assert run.wheel_bottom == pytest.approx(np.zeros(10))
    run.wheel_centers[:, 0, 2] = R + 0.1
    assert run.wheel_bottom == pytest.approx(np.full(10, 0.05))


def test_accepted_jumps_in_command_order():
    jumps = [JumpRecord(1.0, 0.3, True, ""), JumpRecord(2.0, 0.9, False, "too high"),
             JumpRecord(3.0, 0.3, True, "")]
    assert [j.t for j in cruising_run(10, jumps=jumps).accepted_jumps()] == [1.0, 3.0]
