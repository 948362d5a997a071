"""What the simulator does with one robot's ``joint_commands`` (no rclpy): which
messages it accepts, which command each control period gets, and the accounting of the
periods applied.

A message is refused, counted per kind and logged (one line per kind and second) when
it comes from another publisher than the commander (``foreign``), when its stamp is not
a valid time or answers no published state (negative, nanosec >= 1e9, in the future,
not a multiple of the period: ``stamp``), or when sizes, names or efforts are wrong
(:func:`wheelleg_sim.command_gate.parse_command`); an answer to a state already stepped
(in lockstep: already answered) is counted as stale and never applied. A refused answer
to the current state still ends the lockstep wait (with the held or safe command).
Efforts beyond the URDF limits are counted per joint. The first valid command starts
the robot and claims joint_commands for its publisher (:mod:`wheelleg_sim.commander`).

Each period (:meth:`CommandIntake.period_command`): lockstep, the answer to the
current state; free-running, the newest valid command if it answers the newest state;
else the held command (LATE) within ``gate.hold_time`` of the state it answered, then
the safe command (SAFE); graded FRESH / LATE / SAFE for the deadline accounting.
Times: sim time in ns (stamps, the current state), wall time in s (monotonic), passed in.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from wheelleg_common.input_faults import InputFaults, stamp_problem
from wheelleg_sim.command_gate import (
    ClampCounter,
    CommandError,
    CommandGate,
    CommandSource,
    Deadline,
    DeadlineMonitor,
    Escalation,
    parse_command,
)
from wheelleg_common.levels import OK, WARN
from wheelleg_sim.commander import CommanderWatch, Publisher
from wheelleg_sim.sim_config import SimNodeConfig

#: A command from a publisher the last graph check did not see: look again within [s].
GRAPH_RECHECK = 0.05


class Outcome(enum.Enum):
    """What became of one joint_commands message."""

    ACCEPTED = "accepted"  # a valid command, applied to its period
    REFUSED = "refused"  # counted per kind (stamp, size, names, non-finite, malformed, ...)
    FOREIGN = "foreign"  # from another publisher than the commander: refused
    STALE = "stale"  # answers a state already stepped (or answered): never applied


@dataclass(frozen=True)
class Receipt:
    """The outcome of one message and what to do about it, in this order: log ``lines``
    (level, text), ``report`` diagnostics now, ``claim`` (the robot's first valid
    command: look at the graph, then :meth:`CommandIntake.claim`), then
    :meth:`CommandIntake.settle`: lockstep, the message ``answers`` the current state
    with ``tau`` (None: a refused answer, the held or safe command applies)."""

    outcome: Outcome
    lines: tuple[tuple[int, str], ...] = ()
    report: bool = False
    claim: bool = False
    answers: bool = False
    tau: np.ndarray | None = None


@dataclass(frozen=True)
class PeriodCommand:
    """The torques of one control period [N m, JOINT_NAMES order], their deadline grade,
    the command's age [control periods] (None for SAFE) and where they came from."""

    tau: np.ndarray
    grade: Deadline
    age: int | None
    source: CommandSource


class CommandIntake:
    """One robot's joint_commands: acceptance, the command of each period, accounting.

    ``topic``: its joint_commands topic (for the texts); ``attributable``: messages come
    with their publisher's GID; ``effort_limits``: the URDF's [N m]; ``label``: how logs
    and diagnostics name the robot ("" for the only one)."""

    def __init__(self, config: SimNodeConfig, topic: str, attributable: bool,
                 effort_limits: Sequence[float], label: str = "") -> None:
        self.config = config
        self.topic = topic
        self.label = label
        self.lockstep = config.lockstep
        self.period_ns = config.period_ns
        gate = config.gate_config
        self.gate = CommandGate(gate)
        self.monitor = DeadlineMonitor(config.deadline)
        self.commander = CommanderWatch(topic, attributable)
        self.faults = InputFaults()
        self.clamps = ClampCounter(effort_limits)
        hold_periods = gate.hold_time * config.control_rate
        self.escalation = Escalation(
            gate.hold_time, gate.safe_damping,
            held_report=1 if config.lockstep else max(2, round(hold_periods / 2)))
        self.started = False  # a first valid command arrived
        self.answered = False  # lockstep: an answer (valid or not) to the current state
        self.answer: np.ndarray | None = None  # lockstep: its torques, None if invalid
        self.newest_stamp_ns = -1  # stamp of the newest valid command
        self.commands_received = 0  # valid commands accepted
        self.rejected = 0  # refused as malformed (stamp, size, names, non-finite, ...)
        self.stale = 0  # answers to a state already stepped
        self.last_problem = ""  # the latest problem, for diagnostics
        self.problem_wall = -math.inf  # when it came [s, monotonic]
        self.heard_wall = -math.inf  # when the commander was last heard [s, monotonic]
        self.silent = False  # lockstep: the commander missed lockstep_timeout
        self.answer_wait_max = 0.0  # lockstep: longest wait for an answer [s wall]
        self.next_graph_check = -math.inf  # when to look at the publishers [s, monotonic]

    # -- messages -------------------------------------------------------------------

    def receive(self, gid: bytes | None, sec: int, nanosec: int, names: Sequence[str],
                efforts: Sequence[float], now_ns: int, wall: float) -> Receipt:
        """One joint_commands message of the publisher ``gid`` (None: unknown), stamped
        ``sec``/``nanosec``, while the current state is of sim time ``now_ns`` [ns];
        ``wall`` [s, monotonic] when it is taken."""
        commander = self.commander
        if commander.is_foreign(gid):
            commander.foreign += 1
            if not commander.in_graph(gid):  # a new publisher: look at the graph soon
                self.next_graph_check = min(self.next_graph_check, wall + GRAPH_RECHECK)
            return self.refuse("foreign", f"from {commander.label_of(gid)}, not the "
                                          f"commander {commander.commander_label}", wall)
        self.heard_wall = wall
        self.silent = False
        problem = stamp_problem(sec, nanosec)
        if problem is not None:
            return self.refuse("stamp", problem, wall)
        stamp_ns = sec * 1_000_000_000 + nanosec
        lockstep = self.lockstep
        if stamp_ns > now_ns or stamp_ns % self.period_ns:
            return self.refuse("stamp", f"stamp {stamp_ns * 1e-9:.9g} s answers no published "
                                        f"state (now {now_ns * 1e-9:.3f} s)", wall)
        if (stamp_ns < (now_ns if lockstep else self.newest_stamp_ns)
                or (lockstep and self.answered)):
            self.stale += 1  # lockstep: the first answer to a state is the answer
            line = self.faults.refuse(
                self.topic, "stale",
                f"stamp {stamp_ns * 1e-9:.3f} s answers a state already "
                f"{'answered' if stamp_ns == now_ns else 'stepped'} (now "
                f"{now_ns * 1e-9:.3f} s): a late answer")
            return Receipt(Outcome.STALE, ((OK, line),) if line else ())
        try:
            tau = parse_command(names, efforts)
        except CommandError as exc:
            refused = self.refuse(exc.kind, str(exc), wall)
            # a bad answer is still an answer
            return dataclasses.replace(refused, answers=lockstep)
        line = self.clamps.check(tau, wall)
        self.gate.accept(tau, stamp_ns * 1e-9)
        self.newest_stamp_ns = stamp_ns
        self.commands_received += 1
        first = not self.started
        self.started = True
        return Receipt(Outcome.ACCEPTED, ((WARN, line),) if line else (), claim=first,
                       answers=lockstep, tau=tau)

    def refuse(self, kind: str, reason: str, wall: float) -> Receipt:
        """A refused message of ``kind`` (counted, not applied): the throttled log line,
        and diagnostics now when there is one."""
        if kind != "foreign":
            self.rejected += 1
        line = self.faults.refuse(self.topic, kind, reason)
        self.remember(f"{self.topic}: refused ({kind}): {reason}", wall)
        outcome = Outcome.FOREIGN if kind == "foreign" else Outcome.REFUSED
        return Receipt(outcome, ((WARN, line),) if line else (), report=bool(line))

    def claim(self, gid: bytes | None) -> str | None:
        """The first valid command's publisher claims the topic (at its stamp); the line
        to log, if any. After :meth:`receive` said ``claim`` and the graph was looked at
        (so that the commander is named)."""
        return self.commander.claim(gid, self.newest_stamp_ns * 1e-9)

    def settle(self, receipt: Receipt) -> None:
        """Lockstep: the message of ``receipt`` is the answer to the current state (once
        its lines and diagnostics went out)."""
        if receipt.answers:
            self.answered, self.answer = True, receipt.tau

    def remember(self, text: str, wall: float) -> None:
        """A problem for diagnostics (WARN for a while, see the report)."""
        self.last_problem = text
        self.problem_wall = wall

    # -- the graph ------------------------------------------------------------------

    def graph_check_due(self, wall: float) -> bool:
        """Time to look at the publishers of joint_commands."""
        return wall >= self.next_graph_check

    def graph_checking(self, wall: float) -> None:
        """The publishers are looked at now: next time after graph_check_period."""
        self.next_graph_check = wall + self.config.graph_check_period

    def graph_seen(self, publishers: list[Publisher]) -> list[tuple[int, str]]:
        """The publishers the graph shows; the (level, line) pairs to log."""
        return self.commander.update(publishers)

    def commander_alive(self, wall: float) -> bool:
        """The commander is in the graph, or was heard since the last graph check
        (discovery may lag its first messages)."""
        return (self.commander.commander_present()
                or wall - self.heard_wall < self.config.graph_check_period)

    def awaited(self, wall: float) -> bool:
        """Lockstep: the world waits for this robot's answer (up to lockstep_timeout):
        its commander is alive and has not missed the time-out since it was last heard."""
        return self.commander_alive(wall) and not self.silent

    # -- the command of a period ----------------------------------------------------

    def period_command(self, now_ns: int, joint_velocities: np.ndarray) -> PeriodCommand:
        """The command for the period starting at the current state (sim time ``now_ns``
        [ns]; ``joint_velocities`` [rad/s] for the safe command's damping)."""
        if self.lockstep:
            if self.answered and self.answer is not None:
                return PeriodCommand(self.answer, Deadline.FRESH, 0, CommandSource.COMMAND)
        elif self.newest_stamp_ns == now_ns and self.gate.last is not None:
            return PeriodCommand(self.gate.last, Deadline.FRESH, 0, CommandSource.COMMAND)
        tau, source = self.gate.fallback(now_ns * 1e-9, joint_velocities)
        if source is CommandSource.HELD:
            age = (now_ns - self.newest_stamp_ns) // self.period_ns
            return PeriodCommand(tau, Deadline.LATE, age, source)
        return PeriodCommand(tau, Deadline.SAFE, None, source)

    def record(self, command: PeriodCommand, now_ns: int, wall: float
               ) -> tuple[int, str] | None:
        """Account for ``command`` applied from sim time ``now_ns`` [ns], stepped at
        ``wall`` [s, monotonic]; the (level, line) to log now (and report), if any."""
        self.monitor.record(command.grade, command.age, wall)
        return self.escalation.record(command.source, now_ns * 1e-9, self.gate.last_time,
                                      wall)

    def new_state(self) -> None:
        """Sim time advanced: the next answer is to the new state."""
        self.answered, self.answer = False, None
