"""The schedule of a battery script (wheelleg_eval.battery.events.Schedule): events
due in time order, pushes anchored to a jump's touchdown, the end of a push."""

from __future__ import annotations

import pytest

from wheelleg_eval.battery.events import Jump, Payload, Push, Schedule, Velocity


def _due(schedule: Schedule, t: float) -> list:
    out = []
    while (event := schedule.next_due(t)) is not None:
        out.append(event)
    return out


def test_events_come_in_time_order_when_due():
    """Sorted by time whatever the script's order (ties: the script's order); due at
    their time within round-off."""
    jump, velocity, payload = Jump(1.0, 0.35), Velocity(0.0, 1.5), Payload(0.0, 8.0)
    schedule = Schedule((jump, velocity, payload))
    assert _due(schedule, 0.0) == [velocity, payload]
    assert _due(schedule, 1.0 - 1e-13) == [jump], "round-off of the tick time"
    assert _due(schedule, 5.0) == []


def test_a_push_after_a_touchdown_waits_for_its_jump():
    """A push anchored to the 2nd accepted jump joins the schedule at that jump's planned
    touchdown + its t, not before, and once."""
    push = Push(0.05, (0.0, 50.0, 0.0), 0.2, after_touchdown=2)
    schedule = Schedule((Velocity(0.0, 1.0), push))
    assert _due(schedule, 10.0) == [Velocity(0.0, 1.0)]
    assert schedule.waiting == (push,)
    schedule.jump_accepted(1, touchdown=3.0)
    assert _due(schedule, 10.0) == [] and schedule.waiting == (push,)
    schedule.jump_accepted(2, touchdown=6.0)
    assert schedule.waiting == ()
    assert _due(schedule, 6.0) == []
    (released,) = _due(schedule, 6.05)
    assert released.t == pytest.approx(6.05) and released.after_touchdown == 0
    assert released.force == push.force and released.duration == push.duration


def test_a_push_is_over_once_at_its_end():
    schedule = Schedule(())
    assert not schedule.push_over(0.0)
    schedule.push_started(1.0, 0.2)
    assert not schedule.push_over(1.1)
    assert schedule.push_over(1.2)
    assert not schedule.push_over(1.3), "reported once"
