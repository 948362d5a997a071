"""What one simulated robot's ``diagnostics`` say, and when (no rclpy): the level (the
most severe problem), the message and the key/values, the deadline line to log, and the
summary lines at exit. The node publishes it (once a wall second, or at once on news).

Problems, most severe first: waiting for the first command (WARN), the deadline level
of the sliding window (WARN / ERROR), a held (WARN) or the safe command (ERROR), the
publishers of joint_commands (ERROR with more than one, or none once sim time runs), a
lockstep wait beyond :data:`~wheelleg_sim.scheduler.STALL_REPORT` (WARN), another
/clock publisher (ERROR), a problem of the last :data:`RECENT` s (WARN), clamped
efforts of the last RECENT s (WARN).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.levels import LEVEL_NAMES, OK, WARN
from wheelleg_sim.command_gate import DeadlineStats
from wheelleg_sim.command_intake import CommandIntake
from wheelleg_sim.clock_watch import ClockWatch
from wheelleg_sim.scheduler import STALL_REPORT, Scheduler

#: A refused or clamped command keeps diagnostics at WARN for this long [s wall].
RECENT = 2.0
#: Diagnostics once this often without news, the deadline line at most this often [s wall].
REPORT_PERIOD = 1.0
#: The diagnostics' hardware id.
HARDWARE_ID = "wheelleg_sim"


@dataclass(frozen=True)
class SimStatus:
    """What a robot's report needs of the simulator: its node name, the sim time of the
    current state [ns], whether sim time runs, the labels of the robots it waits for
    (first command), lockstep with sim time running: when the current state went out
    [s, monotonic] (else None), the problem of the /clock publishers (level, text) if
    any, and how many robots it steps."""

    node: str
    now_ns: int
    started: bool
    waiting: tuple[str, ...]
    answers_since: float | None
    clocks: tuple[int, str] | None
    robots: int

    @classmethod
    def of(cls, scheduler: Scheduler, node: str, clocks: ClockWatch) -> SimStatus:
        """The status of the simulator node ``node`` now."""
        robots = scheduler.robots
        return cls(node, scheduler.now_ns, scheduler.started,
                   tuple(robots[i].label or node for i in scheduler.waiting_robots()),
                   scheduler.answers_since, clocks.status(), len(robots))

    def waited(self, robot: CommandIntake, wall: float) -> float:
        """How long the current state has waited for ``robot``'s answer at ``wall`` [s];
        0 when it has answered, or outside a running lockstep."""
        if self.answers_since is None or robot.answered:
            return 0.0
        return wall - self.answers_since


@dataclass(frozen=True)
class Status:
    """One diagnostics status: name, level (OK / WARN / ERROR), message, key/values."""

    name: str
    level: int
    message: str
    values: dict[str, object]


def _ratio(x: float) -> str:
    return "nan" if x != x else f"{x:.4f}"


def _age(x: float) -> str:
    return "nan" if x != x else f"{x:g}"


def _since(t: float | None) -> str:
    return "-" if t is None else f"{t:.3f}"


class RobotReport:
    """Builds the diagnostics of the robot whose command intake is ``robot`` and keeps
    when they and the deadline line last went out."""

    def __init__(self, robot: CommandIntake) -> None:
        self.robot = robot
        self.config = robot.config
        self._last_report = -math.inf
        self._last_deadline_line = -math.inf

    def due(self, wall: float, force: bool) -> bool:
        """Diagnostics go out now (``force``, or a REPORT_PERIOD after the last);
        counts them as sent."""
        if not force and wall - self._last_report < REPORT_PERIOD:
            return False
        self._last_report = wall
        return True

    def achieved_rtf(self, wall: float | None = None) -> float:
        """Sim seconds per wall second between the first and last period stepped (of
        the sliding window at ``wall`` [s, monotonic] if given, else of the whole run);
        NaN with fewer than two periods."""
        m = self.robot.monitor
        if wall is not None:
            n, span = m.window(wall).periods, m.window_span()
        else:
            n = m.periods
            span = (m.last_wall - m.first_wall) if m.first_wall is not None else 0.0
        if n < 2 or span <= 0:
            return float("nan")
        return (n - 1) * self.robot.period_ns * 1e-9 / span

    def deadline_text(self, w: DeadlineStats) -> str:
        median = "-" if w.age_median != w.age_median else f"{w.age_median:g}"
        return (f"deadline: {w.late} late, {w.safe} safe of the {w.periods} periods of the "
                f"last {self.config.deadline.window:g} s ({100 * w.non_fresh_ratio:.1f} % "
                f"not fresh), command age median {median} / max {w.age_max} periods")

    def problems(self, sim: SimStatus, wall: float) -> list[tuple[int, str]]:
        """Everything not OK now, as (level, text), most severe first."""
        r = self.robot
        out: list[tuple[int, str]] = []
        if not r.started:
            out.append((WARN, "waiting for the first joint command"))
        elif not sim.started:
            out.append((WARN, "sim time waits for the first joint command of "
                              + ", ".join(sim.waiting)))
        else:
            window = r.monitor.window(wall)
            deadline_level = r.monitor.level(window)
            if deadline_level != OK:
                out.append((deadline_level, self.deadline_text(window)))
        for status in (r.escalation.status() if sim.started else None,
                       r.commander.status(r.started)):
            if status is not None:
                out.append(status)
        waited = sim.waited(r, wall)
        if waited >= STALL_REPORT:
            out.append((WARN, f"lockstep: waiting {waited:.1f} s for the answer to t = "
                              f"{sim.now_ns * 1e-9:.3f} s (the commander "
                              f"{r.commander.commander_label} is in the graph)"))
        if sim.clocks is not None:
            out.append(sim.clocks)
        if wall - r.problem_wall < RECENT:
            out.append((WARN, r.last_problem))
        if wall - r.clamps.last_wall < RECENT:
            out.append((WARN, r.clamps.text()))
        out.sort(key=lambda p: -p[0])
        return out

    def deadline_line(self, sim: SimStatus, wall: float, final: bool
                      ) -> tuple[int, str] | None:
        """The deadline (level, line) to log with these diagnostics: when the window is
        not OK while sim time runs, at most once a REPORT_PERIOD, not at the end."""
        if not sim.started or final or wall - self._last_deadline_line < REPORT_PERIOD:
            return None
        window = self.robot.monitor.window(wall)
        level = self.robot.monitor.level(window)
        if level == OK:
            return None
        self._last_deadline_line = wall
        return level, self.deadline_text(window)

    def status(self, sim: SimStatus, wall: float, final: bool = False) -> Status:
        """The diagnostics status now (``final``: the last one, at exit)."""
        r, c = self.robot, self.config
        window = r.monitor.window(wall)
        label = r.label
        name = f"{sim.node}{' ' + label if label else ''}: {c.mode}"
        problems = self.problems(sim, wall)
        level = problems[0][0] if problems else OK
        message = "; ".join(text for _, text in problems) if problems else "running"
        if final:
            message = "finished: " + message
        total = r.monitor.totals()
        esc = r.escalation
        values = {
            "sim_time": f"{sim.now_ns * 1e-9:.3f}",
            "mode": c.mode,
            "level": LEVEL_NAMES[level],
            # Totals since sim time started.
            "periods": total.periods,
            "fresh": total.fresh,
            "late": total.late,
            "safe": total.safe,
            "fresh_ratio": _ratio(total.fresh_ratio),
            "command_age_median": _age(total.age_median),  # [control periods]
            "command_age_max": total.age_max,  # [control periods]
            "overruns": r.monitor.overruns,
            "real_time_factor": _ratio(self.achieved_rtf()),  # achieved, sim s / wall s
            # The sliding window (deadline.window s of wall time).
            "window": f"{c.deadline.window:g}",  # [s wall]
            "window_periods": window.periods,
            "window_fresh": window.fresh,
            "window_late": window.late,
            "window_safe": window.safe,
            "window_fresh_ratio": _ratio(window.fresh_ratio),
            "window_command_age_median": _age(window.age_median),
            "window_command_age_max": window.age_max,
            "window_real_time_factor": _ratio(self.achieved_rtf(wall)),
            "warn_ratio": f"{c.deadline.warn_ratio:g}",
            "error_ratio": f"{c.deadline.error_ratio:g}",
            "clock_rate": f"{1e9 / c.clock_period_ns:g}" if c.clock_period_ns
            else f"{c.control_rate:g}",  # [Hz sim]
            # Robots this simulator steps together (one world, one /clock).
            "robots": sim.robots,
            # What the robot runs on now: command, held (the last valid one, WARN) or
            # safe (ERROR); since when [s sim] ("-" when not).
            "command_source": esc.source.value,
            "held_since": _since(esc.held_since),
            "safe_since": _since(esc.safe_since),
            "safe_stretches": esc.safe_stretches,
            # Lockstep: the longest wait for an answer and the time-out [s wall].
            "answer_wait_max": f"{r.answer_wait_max:.3f}",
            "lockstep_timeout": f"{c.lockstep_timeout:g}",
            # The pace asked for (real_time_factor; 0 = lockstep as fast as possible).
            "real_time_factor_target": f"{c.real_time_factor:g}",
            # One commander: the publishers of joint_commands and the claimed one.
            **r.commander.values(),
            # Refused commands: per "<topic> <kind>" (stamp, size, names, non-finite,
            # malformed, foreign, stale, internal) and in total (stale and foreign apart).
            **{f"refused {k}": v for k, v in r.faults.totals().items()},
            "commands_stale": r.stale,
            # Commands beyond the URDF effort limits (clamped), in all and per joint.
            "clamped_commands": r.clamps.commands,
            **{f"clamped {k}": v for k, v in r.clamps.counts().items()},
            # Earlier names, kept for existing readers.
            "commands_applied": r.commands_received,  # valid commands received
            "commands_held": total.late,
            "safe_commands": total.safe,
            "commands_rejected": r.rejected,  # refused, not counting stale / foreign
            "last_problem": r.last_problem,
        }
        return Status(name, level, message, values)

    def deadline_summary(self) -> str:
        """The run's deadline summary line (at exit)."""
        return self.robot.monitor.summary(self.achieved_rtf())

    def input_summary(self) -> str:
        """The one-line summary of the commands taken (logged at exit)."""
        r, c = self.robot, self.config
        refused = ", ".join(f"{k.split(' ', 1)[1]} {v}" for k, v in r.faults.totals().items())
        clamped = ", ".join(f"{k} {v}" for k, v in r.clamps.counts().items())
        wait = (f"; longest lockstep wait for an answer {r.answer_wait_max:.3f} s "
                f"(time-out {c.lockstep_timeout:g} s)" if c.lockstep else "")
        return (f"command summary: {r.commands_received} applied, refused "
                f"{refused or 'none'}; clamped {r.clamps.commands}"
                + (f" ({clamped})" if clamped else "")
                + f"; most publishers at once {r.commander.max_publishers}, commander "
                f"{r.commander.commander_label}" + wait)
