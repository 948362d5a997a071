"""wheelleg_planner.plan_clock: ROS times and core times, when a command takes effect, and
which ticks publish a body_reference."""

from __future__ import annotations

import pytest

from wheelleg_planner.plan_clock import PlanClock, ReferenceSchedule

S = 1_000_000_000


def sim_clock(lead: float = 0.03) -> PlanClock:
    return PlanClock(sim_time=True, origin_ns=0, command_lead=lead, wall_ns=lambda: 123 * S)


def test_sim_time_is_the_latest_clock_and_core_time_is_sim_time():
    """With sim time: now is the latest /clock (0 before the first), core time is sim
    time (origin 0); a repeated or older tick is not new; not ready before a /clock."""
    clock = sim_clock()
    assert clock.now_ns() == 0 and clock.not_ready() == "no /clock yet (use_sim_time is true)"
    assert clock.on_clock(2 * S)
    assert not clock.on_clock(2 * S) and not clock.on_clock(S)
    assert clock.now_ns() == 2 * S and clock.now() == 2.0 and clock.not_ready() is None
    assert clock.first_clock_ns == 2 * S
    assert clock.ros_ns(1.5) == 1_500_000_000 and clock.plan_time(1_500_000_000) == 1.5


def test_a_command_takes_effect_after_the_lead_once_sim_time_runs():
    """On the first tick (sim time has not started) a command takes effect at once; once
    the clock has moved, command_lead after it; a restart starts over."""
    clock = sim_clock(lead=0.03)
    clock.on_clock(S)
    assert clock.effective_time() == 1.0
    clock.on_clock(S + 10_000_000)
    assert clock.effective_time() == pytest.approx(1.04, abs=1e-12)
    clock.restart()
    assert clock.clock_ns is None and clock.first_clock_ns is None
    clock.on_clock(5 * S)
    assert clock.effective_time() == 5.0


def test_wall_clock_times_are_from_the_start():
    """Without sim time: now is the wall clock, core times count from the origin (the
    node's start) and a command takes effect command_lead after now."""
    wall = [10 * S]
    clock = PlanClock(sim_time=False, origin_ns=10 * S, command_lead=0.5,
                      wall_ns=lambda: wall[0])
    wall[0] = 12 * S
    assert clock.now_ns() == 12 * S and clock.now() == 2.0
    assert clock.effective_time() == 2.5 and clock.not_ready() is None
    assert clock.ros_ns(2.0) == 12 * S


def test_reference_schedule():
    """Sim time: one reference per tick that crosses a multiple of the period (10 ms),
    the first tick always, again after a restart; wall clock: every tick."""
    schedule = ReferenceSchedule(period_ns=10_000_000, every_tick=False)
    ticks = range(2_000_000, 40_000_000, 2_000_000)  # 2 ms ticks
    due = [t for t in ticks if schedule.due(t)]
    assert due == [2_000_000, 10_000_000, 20_000_000, 30_000_000]
    assert not schedule.due(30_000_000)
    schedule.restart()
    assert schedule.due(4_000_000)
    every = ReferenceSchedule(period_ns=10_000_000, every_tick=True)
    assert all(every.due(t) for t in (1, 1, 2))
