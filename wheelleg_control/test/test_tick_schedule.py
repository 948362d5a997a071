"""Periodic outputs of the control ticks (tick_schedule.py, no DDS)."""

from __future__ import annotations

import pytest

from wheelleg_control.tick_schedule import TickSchedule

TICK = 2_000_000  # 500 Hz [ns]


def test_first_tick_of_each_period():
    """100 Hz on 2 ms ticks: ticks 0, 5, 10, ... are due; 0 Hz: every tick."""
    schedule = TickSchedule(100.0)
    assert [k for k in range(25) if schedule.due(k * TICK)] == [0, 5, 10, 15, 20]
    every = TickSchedule(0.0)
    assert all(every.due(k * TICK) for k in range(10))


def test_a_late_tick_and_a_new_timeline():
    """A tick that skips a period is due; after reset the next tick is due, even in the
    same period; a negative rate is refused."""
    schedule = TickSchedule(100.0)
    assert schedule.due(3 * TICK) and not schedule.due(4 * TICK)
    assert schedule.due(17 * TICK)
    schedule.reset()
    assert schedule.due(18 * TICK)
    with pytest.raises(ValueError):
        TickSchedule(-1.0)
