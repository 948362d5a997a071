"""The acceptance policy of one robot's joint_commands and the command of each period
(wheelleg_sim.command_intake, no DDS)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.levels import ERROR, OK, WARN
from wheelleg_sim.command_gate import CommandSource, Deadline
from wheelleg_sim.command_intake import GRAPH_RECHECK, CommandIntake, Outcome
from wheelleg_sim.commander import Publisher

PERIOD = 2_000_000  # [ns] config/sim.yaml: 500 Hz
LIMITS = [250.0, 400.0, 60.0, 250.0, 400.0, 60.0]  # [N m] the URDF's, JOINT_NAMES order
VALID = [5.0, -5.0, 1.0, 5.0, -5.0, 1.0]
CONTROLLER = Publisher("/controller", bytes(range(16)))
ROGUE = Publisher("/rogue", bytes(range(100, 116)))
DQ = np.zeros(6)


def intake(config, **changes) -> CommandIntake:
    return CommandIntake(dataclasses.replace(config, **changes), "joint_commands", True,
                         LIMITS)


def send(r: CommandIntake, now_ns: int, efforts=VALID, stamp_ns: int | None = None,
         gid: bytes | None = CONTROLLER.gid, names=JOINT_NAMES, wall: float = 0.0,
         sec: int | None = None, nanosec: int | None = None):
    """One message answering the state ``stamp_ns`` (default: the current one), settled
    as the node does once its lines went out."""
    stamp = now_ns if stamp_ns is None else stamp_ns
    receipt = r.receive(gid, stamp // 10**9 if sec is None else sec,
                        stamp % 10**9 if nanosec is None else nanosec, list(names),
                        list(efforts), now_ns, wall)
    if receipt.claim:
        r.graph_seen([CONTROLLER])
        r.claim(gid)
    r.settle(receipt)
    return receipt


def test_the_first_valid_command_starts_the_robot_and_claims(node_config):
    r = intake(node_config)
    receipt = r.receive(CONTROLLER.gid, 0, 0, list(JOINT_NAMES), VALID, 0, 1.0)
    assert receipt.outcome is Outcome.ACCEPTED and receipt.claim and receipt.answers
    assert r.started and not r.answered, "the answer counts once settled"
    r.graph_seen([CONTROLLER])
    assert r.claim(CONTROLLER.gid).startswith("commander: /controller (gid ")
    r.settle(receipt)
    assert r.answered and r.commands_received == 1 and r.heard_wall == 1.0
    command = r.period_command(0, DQ)
    np.testing.assert_array_equal(command.tau, VALID)
    assert (command.grade, command.age, command.source) == (
        Deadline.FRESH, 0, CommandSource.COMMAND)
    assert not send(r, 0).claim, "one claim"


def test_bad_stamps_are_refused_and_are_no_answer(node_config):
    """Negative, nanosec >= 1e9, in the future or between periods: refused ('stamp'),
    logged and reported; the state is still unanswered."""
    r = intake(node_config)
    now = 10 * PERIOD
    for stamp in (dict(sec=-1, nanosec=0), dict(sec=0, nanosec=1_500_000_000),
                  dict(stamp_ns=now + PERIOD), dict(stamp_ns=now - PERIOD // 2)):
        receipt = send(r, now, **stamp)
        assert receipt.outcome is Outcome.REFUSED and not receipt.answers
    assert not r.answered and r.rejected == 4
    assert r.faults.totals() == {"joint_commands stamp": 4}
    assert r.last_problem.startswith("joint_commands: refused (stamp): stamp ")


def test_refusals_are_logged_once_a_second_and_reported_with_the_line(node_config):
    r = intake(node_config)
    first = send(r, 0, sec=-1, wall=0.0)
    assert first.lines == ((WARN, "joint_commands: refused a message: negative stamp "
                                  "(sec -1)"),) and first.report
    again = send(r, 0, sec=-1, wall=0.5)
    assert again.lines == () and not again.report, "throttled"
    assert r.problem_wall == 0.5


def test_lockstep_bad_content_is_an_answer_that_gets_the_held_command(node_config):
    r = intake(node_config)
    send(r, 0)
    r.new_state()
    receipt = send(r, PERIOD, efforts=[np.nan] * 6)
    assert receipt.outcome is Outcome.REFUSED and receipt.answers and receipt.tau is None
    assert r.faults.totals() == {"joint_commands non-finite": 1}
    assert r.answered and r.answer is None
    command = r.period_command(PERIOD, DQ)
    np.testing.assert_array_equal(command.tau, VALID)
    assert (command.grade, command.age, command.source) == (
        Deadline.LATE, 1, CommandSource.HELD)


def test_lockstep_late_and_second_answers_are_stale(node_config):
    r = intake(node_config)
    send(r, 0)
    second = send(r, 0)
    assert second.outcome is Outcome.STALE, "the first answer to a state is the answer"
    assert second.lines[0][0] == OK and "answers a state already answered" in \
        second.lines[0][1]
    r.new_state()
    receipt = send(r, PERIOD, stamp_ns=0)
    assert receipt.outcome is Outcome.STALE and receipt.lines == (), "throttled"
    assert "answers a state already stepped" in r.faults.last_reasons()[
        "joint_commands stale"]
    assert r.stale == 2 and r.rejected == 0 and not r.answered


def test_free_running_takes_any_newer_answer_and_grades_it(node_config):
    """Free-running: an answer to an older state is still taken if it is newer than the
    last one (LATE, its age in periods); an older one is stale; without any the safe
    command applies after hold_time."""
    r = intake(node_config, lockstep=False)
    send(r, 0)
    assert r.period_command(0, DQ).grade is Deadline.FRESH
    assert send(r, 3 * PERIOD, stamp_ns=PERIOD).outcome is Outcome.ACCEPTED
    command = r.period_command(3 * PERIOD, DQ)
    assert (command.grade, command.age) == (Deadline.LATE, 2)
    assert send(r, 3 * PERIOD, stamp_ns=0).outcome is Outcome.STALE
    hold = node_config.gate.hold_time
    late = PERIOD + round(hold * 1e9) + PERIOD
    command = r.period_command(late, np.ones(6))
    assert command.grade is Deadline.SAFE and command.age is None
    assert command.source is CommandSource.SAFE
    assert command.tau[JOINT_NAMES.index("left_wheel")] == 0.0
    assert command.tau[JOINT_NAMES.index("left_hip")] == -node_config.safe_damping


def test_foreign_commands_are_refused_and_a_new_publisher_rechecked(node_config):
    r = intake(node_config)
    send(r, 0)
    r.graph_checking(0.0)
    assert r.next_graph_check == node_config.graph_check_period
    receipt = send(r, 0, gid=ROGUE.gid, wall=0.1)
    assert receipt.outcome is Outcome.FOREIGN and "not the commander /controller" in \
        receipt.lines[0][1]
    assert r.commander.foreign == 1 and r.rejected == 0
    assert r.next_graph_check == pytest.approx(0.1 + GRAPH_RECHECK)
    assert r.faults.totals() == {"joint_commands foreign": 1}


def test_clamped_efforts_are_a_warning_and_applied_as_sent(node_config):
    r = intake(node_config)
    receipt = send(r, 0, efforts=[0.0, 1e6, 0.0, 0.0, 0.0, -1e300])
    assert receipt.outcome is Outcome.ACCEPTED
    assert receipt.lines[0][0] == WARN and "left_knee 1e+06 to 400 N m" in receipt.lines[0][1]
    assert r.clamps.counts() == {"left_knee": 1, "right_wheel": 1}


def test_the_commander_is_awaited_until_it_is_silent_or_gone(node_config):
    r = intake(node_config)
    assert r.awaited(0.0), "before the first graph check the commander is assumed"
    r.graph_seen([])
    assert not r.awaited(0.0), "no publisher in the graph"
    send(r, 0, wall=1.0)
    assert r.awaited(1.0 + node_config.graph_check_period / 2), "heard since the check"
    r.graph_seen([CONTROLLER])
    r.silent = True
    assert r.commander_alive(5.0) and not r.awaited(5.0)
    send(r, 0, wall=6.0)
    assert not r.silent, "heard again"


def test_record_escalates_held_then_safe(node_config):
    r = intake(node_config)
    send(r, 0)
    assert r.record(r.period_command(0, DQ), 0, 0.0) is None
    r.new_state()
    held = r.record(r.period_command(PERIOD, DQ), PERIOD, 0.002)
    assert held[0] == WARN and held[1].startswith("no valid command: holding the last one")
    t = 12 * PERIOD
    safe = r.record(r.period_command(t, DQ), t, 0.024)
    assert safe[0] == ERROR and "safe command (damping 20 N m s/rad" in safe[1]
    totals = r.monitor.totals()
    assert (totals.fresh, totals.late, totals.safe) == (1, 1, 1)
