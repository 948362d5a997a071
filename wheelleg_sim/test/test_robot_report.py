"""What a simulated robot's diagnostics say and when (wheelleg_sim.robot_report), the
/clock watch and the pacing of the main loop's waits (no DDS; wall times given)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.levels import ERROR, OK, WARN
from wheelleg_sim.clock_watch import ClockWatch
from wheelleg_sim.command_gate import Deadline
from wheelleg_sim.command_intake import CommandIntake
from wheelleg_sim.commander import Publisher
from wheelleg_sim.input_pacer import MAX_WAIT, InputPacer
from wheelleg_sim.robot_report import RECENT, RobotReport, SimStatus
from wheelleg_sim.scheduler import make_scheduler

LIMITS = [250.0, 400.0, 60.0] * 2
CONTROLLER = Publisher("/controller", bytes(range(16)))

#: The diagnostics keys readers use (scripts, tests, the metrics), in this order.
KEYS = [
    "sim_time", "mode", "level", "periods", "fresh", "late", "safe", "fresh_ratio",
    "command_age_median", "command_age_max", "overruns", "real_time_factor", "window",
    "window_periods", "window_fresh", "window_late", "window_safe", "window_fresh_ratio",
    "window_command_age_median", "window_command_age_max", "window_real_time_factor",
    "warn_ratio", "error_ratio", "clock_rate", "robots", "command_source", "held_since",
    "safe_since", "safe_stretches", "answer_wait_max", "lockstep_timeout",
    "real_time_factor_target",
    "joint_commands_publishers", "publishers", "commander", "commands_attributable",
    "commands_foreign", "commands_stale", "clamped_commands", "commands_applied",
    "commands_held", "safe_commands", "commands_rejected", "last_problem",
]


def setup(config, n: int = 1, **changes):
    config = dataclasses.replace(config, **changes)
    robots = [CommandIntake(config, "joint_commands", True, LIMITS, "" if n == 1
                            else f"/robot{k + 1}") for k in range(n)]
    return robots, make_scheduler(config, robots), ClockWatch()


def answer(robot, sched, efforts=(0.0,) * 6, wall=0.0):
    t = sched.now_ns
    robot.settle(robot.receive(CONTROLLER.gid, t // 10**9, t % 10**9, list(JOINT_NAMES),
                               list(efforts), t, wall))


def test_waiting_for_the_first_command_then_running(node_config):
    (robot,), sched, clocks = setup(node_config)
    report = RobotReport(robot)
    sim = SimStatus.of(sched, "simulator", clocks)
    status = report.status(sim, 0.0)
    assert status.name == "simulator: lockstep"
    assert (status.level, status.message) == (WARN, "waiting for the first joint command")
    assert list(status.values) == KEYS
    assert status.values["level"] == "WARN" and status.values["clock_rate"] == "100"
    answer(robot, sched)
    sched.next(0.0)
    robot.graph_seen([CONTROLLER])
    status = report.status(SimStatus.of(sched, "simulator", clocks), 0.0)
    assert (status.level, status.message) == (OK, "running")
    final = report.status(SimStatus.of(sched, "simulator", clocks), 0.0, final=True)
    assert final.message == "finished: running"


def test_several_robots_name_whom_sim_time_waits_for(node_config):
    robots, sched, clocks = setup(node_config, 2)
    answer(robots[0], sched)
    sched.next(0.0)
    status = RobotReport(robots[0]).status(SimStatus.of(sched, "simulator", clocks), 0.0)
    assert status.name == "simulator /robot1: lockstep"
    assert status.message == "sim time waits for the first joint command of /robot2"
    assert status.values["robots"] == 2


def test_problems_are_sorted_by_level_and_recent_ones_fade(node_config):
    """A refused command is a WARN for RECENT s, another /clock publisher an ERROR while
    it lasts, most severe first."""
    (robot,), sched, clocks = setup(node_config)
    answer(robot, sched)
    sched.next(0.0)
    robot.graph_seen([CONTROLLER])
    robot.refuse("stamp", "negative stamp (sec -1)", 10.0)
    assert clocks.news(["/other_sim"]).startswith("/clock is also published by /other_sim")
    clocks.others = ("/other_sim",)
    assert clocks.news(["/other_sim"]) is None, "said once"
    report = RobotReport(robot)
    status = report.status(SimStatus.of(sched, "simulator", clocks), 10.5)
    assert status.level == ERROR
    assert status.message == ("/clock is also published by /other_sim: another simulator "
                              "on this domain; joint_commands: refused (stamp): negative "
                              "stamp (sec -1)")
    assert status.values["refused joint_commands stamp"] == 1
    clocks.others = ()
    later = report.status(SimStatus.of(sched, "simulator", clocks), 10.0 + RECENT)
    assert (later.level, later.message) == (OK, "running")
    assert later.values["last_problem"].startswith("joint_commands: refused (stamp)")


def test_a_long_lockstep_wait_is_a_warning(node_config):
    (robot,), sched, clocks = setup(node_config)
    answer(robot, sched)
    sched.next(0.0)
    robot.graph_seen([CONTROLLER])
    sched.step_begins(0.0)
    sched.step_ends()
    sched.state_out(1.0)
    status = RobotReport(robot).status(SimStatus.of(sched, "simulator", clocks), 2.5)
    assert status.level == WARN and status.message.startswith(
        "lockstep: waiting 1.5 s for the answer to t = 0.002 s (the commander ")


def test_deadline_line_and_diagnostics_timing(node_config):
    """Diagnostics once a second unless forced; the deadline line (window not OK) at
    most once a second while sim time runs, never with the final report."""
    (robot,), sched, clocks = setup(node_config, lockstep=False)
    report = RobotReport(robot)
    assert report.due(0.0, False) and not report.due(0.5, False) and report.due(0.6, True)
    assert not report.due(1.5, False) and report.due(1.6, False)
    answer(robot, sched)
    sched.next(0.0)
    robot.graph_seen([CONTROLLER])
    for k in range(100):  # 10 % late: above warn_ratio (1 %), at error_ratio (10 %)
        grade = Deadline.LATE if k % 10 == 0 else Deadline.FRESH
        robot.monitor.record(grade, 1 if grade is Deadline.LATE else 0, 0.002 * k)
    sim = SimStatus.of(sched, "simulator", clocks)
    line = report.deadline_line(sim, 0.2, final=False)
    assert line == (WARN, "deadline: 10 late, 0 safe of the 100 periods of the last 1 s "
                          "(10.0 % not fresh), command age median 0 / max 1 periods")
    assert report.deadline_line(sim, 0.5, final=False) is None, "once a second"
    assert report.deadline_line(sim, 1.3, final=True) is None, "not with the final one"
    values = report.status(sim, 0.2).values
    assert values["window_late"] == 10 and values["fresh_ratio"] == "0.9000"
    assert values["real_time_factor"] == f"{99 * 0.002 / 0.198:.4f}"


def test_summaries(node_config):
    (robot,), sched, clocks = setup(node_config)
    answer(robot, sched, efforts=[0.0, 1e6, 0.0, 0.0, 0.0, 0.0])
    report = RobotReport(robot)
    robot.record(robot.period_command(0, np.zeros(6)), 0, 0.0)
    assert report.deadline_summary().startswith("deadline summary: 1 periods, fresh 1 ")
    assert report.input_summary() == (
        "command summary: 1 applied, refused none; clamped 1 (left_knee 1); most "
        "publishers at once 0, commander -; longest lockstep wait for an answer 0.000 s "
        "(time-out 5 s)")


def test_the_pacer_looks_at_the_graph_and_serves_in_turn(node_config):
    (robot,), sched, _ = setup(node_config)
    pacer = InputPacer(0.5)
    chores = pacer.chores(0.0, [robot], serve=True)
    assert chores.graph == (0,) and chores.clocks and chores.service
    robot.graph_checking(0.0)
    chores = pacer.chores(0.05, [robot], serve=True)
    assert chores.graph == () and not chores.clocks and not chores.service
    assert pacer.chores(0.1, [robot], serve=True).service
    assert not pacer.chores(0.3, [robot], serve=False).service
    assert pacer.chores(0.5, [robot], serve=False) == type(chores)((0,), True, False)
    assert pacer.timeout(0.4, 10.0, [robot]) == pytest.approx(0.1)
    assert pacer.timeout(0.0, 10.0, [robot]) == MAX_WAIT
    assert pacer.timeout(0.0, 0.03, [robot]) == pytest.approx(0.03)
