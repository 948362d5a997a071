"""When the simulator steps: the start of sim time, lockstep and free-running
(wheelleg_sim.scheduler, no DDS; wall times given)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_sim.command_intake import CommandIntake
from wheelleg_sim.commander import Publisher
from wheelleg_sim.scheduler import (
    MAX_BEHIND, STALL_REPORT, FreeRunScheduler, LockstepScheduler, Step, Wait, make_scheduler)

LIMITS = [250.0, 400.0, 60.0] * 2
CONTROLLER = Publisher("/controller", bytes(range(16)))
ZERO = [0.0] * 6


def robots_and_scheduler(config, n: int = 1, **changes):
    """``n`` robots and the scheduler of ``config`` with ``changes``; lockstep unpaced
    (real_time_factor 0) unless the changes say otherwise."""
    if changes.get("lockstep", True):
        changes.setdefault("real_time_factor", 0.0)
    config = dataclasses.replace(config, **changes)
    robots = [CommandIntake(config, f"robot{k}/joint_commands", True, LIMITS,
                            f"/robot{k}") for k in range(n)]
    return robots, make_scheduler(config, robots)


def answer(robot: CommandIntake, sched, wall: float = 0.0, gid=CONTROLLER.gid) -> None:
    t = sched.now_ns
    robot.settle(robot.receive(gid, t // 10**9, t % 10**9, list(JOINT_NAMES), ZERO, t,
                               wall))


def waits(action, until: float, republish: tuple[int, ...] = ()) -> bool:
    """``action`` is a Wait until ``until`` [s] (to rounding) naming ``republish``."""
    return (isinstance(action, Wait) and action.until == pytest.approx(until)
            and action.republish == republish)


def step(sched, wall: float) -> None:
    """What the node does for a Step: begins, steps, publishes at ``wall``."""
    sched.step_begins(wall)
    for r in sched.robots:
        r.record(r.period_command(sched.now_ns, np.zeros(6)), sched.now_ns, wall)
    sched.step_ends()
    sched.state_out(wall)


def test_the_mode_picks_the_scheduler(node_config):
    assert isinstance(robots_and_scheduler(node_config)[1], LockstepScheduler)
    assert isinstance(robots_and_scheduler(node_config, lockstep=False)[1], FreeRunScheduler)


@pytest.mark.parametrize("lockstep", [True, False])
def test_sim_time_starts_when_every_robot_commanded_and_republishes_until(node_config,
                                                                          lockstep):
    """Until every robot has sent a valid command the start state goes again, every
    start_state_period, to the robots that have not; then the first step comes at once."""
    robots, sched = robots_and_scheduler(node_config, 2, lockstep=lockstep)
    period = node_config.start_state_period
    sched.begin(0.0)
    assert waits(sched.next(0.0), period)
    assert waits(sched.next(period / 2), period), "nothing to republish yet"
    assert waits(sched.next(period), 2 * period, republish=(0, 1))
    answer(robots[0], sched, wall=period)
    assert waits(sched.next(2.5 * period), 3.5 * period, republish=(1,))
    assert not sched.started and sched.waiting_robots() == [1]
    answer(robots[1], sched, wall=2.6 * period)
    assert sched.next(2.7 * period) == Step() and sched.started
    assert sched.now_ns == 0


def test_lockstep_steps_on_every_answer_and_waits_for_the_last(node_config):
    robots, sched = robots_and_scheduler(node_config, 2)
    sched.begin(0.0)
    for r in robots:
        answer(r, sched)
    assert sched.next(0.0) == Step()
    step(sched, 0.001)
    assert sched.now_ns == node_config.period_ns
    assert not any(r.answered for r in robots), "answers are to the new state"
    answer(robots[0], sched, wall=0.002)
    timeout = node_config.lockstep_timeout
    assert waits(sched.next(0.003), 0.001 + timeout), "robot 1 is awaited"
    assert sched.answers_since == 0.001
    answer(robots[1], sched, wall=0.004)
    assert sched.next(0.004) == Step()
    step(sched, 0.005)
    assert robots[0].answer_wait_max == pytest.approx(0.004), "the first wait is not counted"


def test_lockstep_reports_a_long_wait_once_then_times_out(node_config):
    """An awaited commander that does not answer: one WARN after STALL_REPORT, at
    lockstep_timeout a step without it (a notice kept as the robot's problem), then it
    is silent and the world steps at real time."""
    robots, sched = robots_and_scheduler(node_config, lockstep_timeout=3.0)
    (robot,) = robots
    sched.begin(0.0)
    answer(robot, sched)
    assert sched.next(0.0) == Step()
    step(sched, 0.0)
    assert waits(sched.next(0.5), 3.0)
    stalled = sched.next(STALL_REPORT + 0.2)
    assert isinstance(stalled, Wait) and len(stalled.notices) == 1
    notice = stalled.notices[0]
    assert not notice.remember and notice.text.startswith(
        "lockstep: waiting 1.2 s for the answer to t = 0.002 s (the commander -")
    assert sched.next(1.5).notices == (), "once per state"
    timed_out = sched.next(3.0)
    assert isinstance(timed_out, Step) and timed_out.notices[0].remember
    assert timed_out.notices[0].text.startswith("no joint command for 3 s at t = 0.002 s")
    assert robot.silent
    step(sched, 3.0)
    wall_period = node_config.wall_period
    assert waits(sched.next(3.0), 3.0 + wall_period), "silent: real time"
    assert sched.next(3.0 + wall_period) == Step()


def test_lockstep_without_a_commander_steps_at_real_time(node_config):
    robots, sched = robots_and_scheduler(node_config, real_time_factor=2.0)
    (robot,) = robots
    sched.begin(0.0)
    answer(robot, sched)
    sched.next(0.0)
    step(sched, 10.0)
    robot.graph_seen([])  # the commander left the graph
    robot.heard_wall = -np.inf
    wall_period = node_config.wall_period / 2
    assert waits(sched.next(10.0), 10.0 + wall_period)
    assert sched.next(10.0 + wall_period) == Step(), "no notice: nobody is awaited"


def test_free_running_ticks_on_the_wall_clock_and_counts_overruns(node_config):
    """One step per tick; a tick missed by more than a period is an overrun and the
    schedule starts again from now (no catching up)."""
    robots, sched = robots_and_scheduler(node_config, lockstep=False)
    (robot,) = robots
    p = node_config.wall_period
    sched.begin(0.0)
    answer(robot, sched, wall=1.0)
    assert sched.next(1.0) == Step()
    step(sched, 1.0)
    assert waits(sched.next(1.0 + p / 2), 1.0 + p)
    assert sched.next(1.0 + p) == Step(), "on time"
    assert sched.next(1.0 + 2.5 * p) == Step(), "late by less than a period: no overrun"
    assert robot.monitor.overruns == 0
    assert waits(sched.next(1.0 + 2.8 * p), 1.0 + 3 * p), "the schedule kept"
    assert sched.next(1.0 + 4.5 * p) == Step(), "late by more than a period"
    assert robot.monitor.overruns == 1
    assert waits(sched.next(1.0 + 4.6 * p), 1.0 + 5.5 * p), "re-anchored at the late tick"
    assert sched.answers_since is None, "no lockstep wait when free-running"


def test_duration_ends_the_run(node_config):
    robots, sched = robots_and_scheduler(node_config, duration=0.004)
    sched.begin(0.0)
    for k in range(2):
        assert not sched.done
        answer(robots[0], sched)
        assert sched.next(0.0) == Step()
        step(sched, 0.0)
    assert sched.done and sched.now_ns == 4_000_000
    assert not robots_and_scheduler(node_config, duration=0.0)[1].done


@pytest.mark.parametrize("clock_rate, expected", [
    (100.0, [0, 10, 20]), (250.0, [0, 4, 8, 12, 16, 20]), (0.0, list(range(0, 21, 2))),
    (500.0, list(range(0, 21, 2)))])
def test_clock_goes_out_at_clock_rate_and_with_the_start_state(node_config, clock_rate,
                                                               expected):
    """/clock with the state of t [ms] when sim time crosses a multiple of 1 / clock_rate
    (0 or >= control_rate: every period) and always with the start state."""
    robots, sched = robots_and_scheduler(node_config, clock_rate=clock_rate)
    sent = []
    for _ in range(11):
        if sched.clock_due:
            sent.append(sched.now_ns // 1_000_000)
        sched.step_ends()
    assert sent == expected


def peer_scheduler(node_config, **changes):
    """One robot, lockstep, with the planner as a peer in the graph (peer_lag 0.05 s) that
    has reported the start (sim time 0)."""
    robots, sched = robots_and_scheduler(node_config, **changes)
    sched.peers.graph_seen(0, ["/planner"])
    sched.peers.heard(0, "/planner", 0, 0)
    sched.begin(0.0)
    answer(robots[0], sched)
    return robots[0], sched


def test_lockstep_runs_at_most_peer_lag_ahead_of_a_peer(node_config):
    """Sim time may run peer_lag (0.05 s = 25 periods) ahead of the planner's progress,
    no further: then the step waits for its next report (bounded by lockstep_timeout)."""
    robot, sched = peer_scheduler(node_config)
    lag_periods = round(node_config.peer_lag * node_config.control_rate)
    wall = 0.0
    for _ in range(lag_periods):
        assert sched.next(wall) == Step()
        step(sched, wall)
        answer(robot, sched, wall)
        wall += 0.001
    action = sched.next(wall)
    assert waits(action, wall - 0.001 + node_config.lockstep_timeout), action
    sched.peers.heard(0, "/planner", 0, 10_000_000)  # it handled /clock 0.01 s
    assert sched.next(wall) == Step()


def test_a_peer_that_holds_the_world_for_lockstep_timeout_goes_silent(node_config):
    # /clock every period, peer_lag one period: every step needs the peer's report
    robot, sched = peer_scheduler(node_config, peer_lag=0.002, clock_rate=0.0)
    timeout = node_config.lockstep_timeout
    assert sched.next(0.0) == Step(), "to one period: as far as a peer at 0 lets it"
    step(sched, 0.0)
    answer(robot, sched, 0.0)
    stall = sched.next(STALL_REPORT)
    assert isinstance(stall, Wait) and "waiting 1.0 s" in stall.notices[0].text
    assert sched.next(STALL_REPORT + 0.1).notices == (), "the stall is reported once"
    late = sched.next(timeout)
    assert isinstance(late, Step) and late.notices[0].remember
    assert "/planner reported no progress past 0.000 s" in late.notices[0].text, late
    step(sched, timeout)
    answer(robot, sched, timeout)
    assert sched.next(timeout) == Step(), "silent: it holds nothing"
    assert sched.peers.waits == 1 and sched.peers.wait_max == pytest.approx(timeout)


def test_paced_lockstep_steps_on_wall_ticks_and_catches_up_a_late_one(node_config):
    """real_time_factor 1: one step per 2 ms of wall time; an answer 1 ms late is caught
    up (the average holds), a schedule more than MAX_BEHIND behind is re-anchored."""
    robots, sched = robots_and_scheduler(node_config, real_time_factor=1.0)
    (robot,) = robots
    period = node_config.wall_period
    sched.begin(0.0)
    answer(robot, sched)
    assert sched.next(0.0) == Step()
    step(sched, 0.0)
    answer(robot, sched, 0.0005)
    assert waits(sched.next(0.0005), period), "waits for its tick"
    step(sched, period + 0.001)  # stepped 1 ms late
    answer(robot, sched, period + 0.0012)
    assert waits(sched.next(period + 0.0012), 2 * period), "on the schedule: caught up"
    stall = MAX_BEHIND / 2  # a stall the schedule catches up: steps at once until on it
    step(sched, 2 * period + stall)
    answer(robot, sched, 2 * period + stall)
    assert sched.next(2 * period + stall) == Step(), "behind: caught up"
    t = 3 * period + stall
    step(sched, t + 2 * MAX_BEHIND)  # a longer stall (a hung commander)
    answer(robot, sched, t + 2 * MAX_BEHIND)
    assert waits(sched.next(t + 2 * MAX_BEHIND), t + 2 * MAX_BEHIND + period), \
        "re-anchored, no burst"


def test_lockstep_unpaced_steps_as_fast_as_the_answers_come(node_config):
    robots, sched = robots_and_scheduler(node_config, real_time_factor=0.0)
    sched.begin(0.0)
    for k in range(5):
        answer(robots[0], sched, 1e-6 * k)
        assert sched.next(1e-6 * k) == Step()
        step(sched, 1e-6 * k)


def test_lockstep_sim_time_starts_once_every_peer_in_the_graph_reported(node_config):
    """Every robot has commanded, but the scenario player (in the graph) has not reported:
    sim time waits, /clock alone goes out every start_state_period, a WARN after
    STALL_REPORT; its first report starts sim time."""
    robots, sched = robots_and_scheduler(node_config)
    sched.peers.graph_seen(0, ["/scenario"])
    period = node_config.start_state_period
    sched.begin(0.0)
    answer(robots[0], sched)
    first = sched.next(0.0)
    assert isinstance(first, Wait) and not sched.started and first.republish == ()
    assert not first.clock, "the start state just went out"
    assert sched.next(period).clock, "/clock again"
    stall = sched.next(STALL_REPORT + period)
    assert "/scenario" in stall.notices[0].text
    assert sched.next(STALL_REPORT + 1.5 * period).notices == (), "said once"
    sched.peers.heard(0, "/scenario", 0, 0)
    assert sched.next(2.0) == Step() and sched.started
