"""Validation of incoming torque commands, the simulator's safe fallback and its
deadline accounting (no rclpy).

The simulator applies, each control period, either the command that answers the state
it published, the last valid command (for at most ``hold_time`` after the stamp of the
state it answered), or the safe command: zero wheel torque and viscous damping on hips
and knees. :class:`DeadlineMonitor` grades every period FRESH / LATE / SAFE and keeps
the totals and a sliding wall-time window of them.
"""

from __future__ import annotations

import enum
import math
from collections import Counter, deque
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.params import spec
from wheelleg_common.safety import safe_torques
from wheelleg_common.settings import shared_field

_ORDER = list(JOINT_NAMES)

#: Diagnostic levels (diagnostic_msgs/DiagnosticStatus values, without rclpy).
from wheelleg_common.levels import ERROR, OK, WARN  # noqa: F401 (re-exported)


class CommandSource(enum.Enum):
    """Where the torques applied in one control period came from."""

    COMMAND = "command"  # the command received for this period
    HELD = "held"  # the last valid command, within hold_time
    SAFE = "safe"  # the safe command (no valid command, or too old)


@dataclass(frozen=True)
class GateConfig:
    """Parameters of :class:`CommandGate`.

    hold_time: how long the last valid command is reused when none (or a bad one)
        arrives [s of sim time].
    safe_damping: viscous damping of hips and knees in the safe command [N m s/rad].
    """

    hold_time: float = spec(
        "reuse the last valid command for this long when none or a bad one arrives; then "
        "the safe command", "s of sim time", low=0.0)
    safe_damping: float = shared_field("safe_damping")

    def __post_init__(self) -> None:
        if not self.hold_time >= 0.0:
            raise ValueError(f"hold_time must be >= 0 s, got {self.hold_time}")
        if not self.safe_damping >= 0.0:
            raise ValueError(f"safe_damping must be >= 0 N m s/rad, got {self.safe_damping}")


class CommandError(ValueError):
    """A command that cannot be applied; ``kind`` is a short stable label for the counts
    on diagnostics: "size" (name/effort lengths), "names" (unknown, repeated or missing
    joints), "non-finite" (NaN/inf effort)."""

    def __init__(self, kind: str, reason: str) -> None:
        super().__init__(reason)
        self.kind = kind


def parse_command(names: Sequence[str], efforts: Sequence[float]) -> np.ndarray:
    """Efforts in JOINT_NAMES order from a named command; CommandError (a ValueError)
    says what is wrong.

    Every joint must be named exactly once, with one finite effort per name [N m].
    """
    names = list(names)
    if names == _ORDER and len(efforts) == len(_ORDER):  # the usual case: JOINT_NAMES order
        values = list(efforts)
        if all(map(math.isfinite, values)):
            return np.array(values, dtype=float)
        raise CommandError("non-finite", f"non-finite effort in {values}")
    if len(names) != len(efforts):
        raise CommandError("size", f"{len(names)} names but {len(efforts)} efforts")
    unknown = sorted(set(names) - set(JOINT_NAMES))
    if unknown:
        shown = unknown[:6] + (["..."] if len(unknown) > 6 else [])
        raise CommandError("names", f"unknown joint name(s) {shown}; expected "
                                    f"{list(JOINT_NAMES)}")
    if len(set(names)) != len(names):
        raise CommandError("names", "a joint is named twice")
    missing = sorted(set(JOINT_NAMES) - set(names))
    if missing:
        raise CommandError("names", f"missing joint(s) {missing}: every command sets all "
                                    "six joints")
    tau = np.empty(len(JOINT_NAMES))
    for name, effort in zip(names, efforts):
        tau[JOINT_NAMES.index(name)] = effort
    if not np.all(np.isfinite(tau)):
        raise CommandError("non-finite", f"non-finite effort in {tau.tolist()}")
    return tau


class ClampCounter:
    """Counts commands whose effort exceeds the URDF limit of a joint (the simulator
    clamps them: the robot gets less than was asked) and decides when to log."""

    def __init__(self, limits: Sequence[float], log_period: float = 1.0) -> None:
        self.limits = np.asarray(limits, dtype=float)
        self.log_period = log_period
        self.per_joint = [0] * len(JOINT_NAMES)
        self.commands = 0  # commands with at least one joint beyond its limit
        self.last_wall = -math.inf  # when the last clamped command came [s, monotonic]
        self._since_log = 0
        self._last_log = -math.inf

    def check(self, tau: np.ndarray, wall: float) -> str | None:
        """Count ``tau`` (JOINT_NAMES order) if it is beyond a limit; the log line to
        write now (None when nothing is clamped or the line is throttled)."""
        over = np.abs(tau) > self.limits
        if not over.any():
            return None
        self.commands += 1
        self._since_log += 1
        self.last_wall = wall
        for i in np.flatnonzero(over):
            self.per_joint[i] += 1
        if wall - self._last_log < self.log_period:
            return None
        joints = ", ".join(f"{JOINT_NAMES[i]} {tau[i]:.4g} to {self.limits[i]:g} N m"
                           for i in np.flatnonzero(over))
        line = (f"joint_commands: clamped {self._since_log} command(s) to the URDF effort "
                f"limits; the latest: {joints}")
        self._since_log, self._last_log = 0, wall
        return line

    def counts(self) -> dict[str, int]:
        """Joint name -> clamped commands, the joints that were clamped at all."""
        return {JOINT_NAMES[i]: n for i, n in enumerate(self.per_joint) if n}

    def text(self) -> str:
        """'clamped efforts (beyond the URDF limits) in N commands: joint n, ...'."""
        joints = ", ".join(f"{name} {n}" for name, n in self.counts().items())
        return f"clamped efforts (beyond the URDF limits) in {self.commands} commands: {joints}"


class CommandGate:
    """Chooses the torques for each control period from what arrived."""

    def __init__(self, config: GateConfig) -> None:
        self._config = config
        self._last_valid: np.ndarray | None = None
        self._last_valid_time = -np.inf

    @property
    def last_time(self) -> float:
        """Sim time the last valid command was accepted for [s] (-inf before any)."""
        return self._last_valid_time

    @property
    def last(self) -> np.ndarray | None:
        """The last valid command (not a copy), None before any."""
        return self._last_valid

    def accept(self, tau: np.ndarray, time: float) -> None:
        """Record a valid command for sim time ``time`` [s] (the stamp it answers)."""
        self._last_valid = np.array(tau, dtype=float)
        self._last_valid_time = time

    def fallback(self, time: float, joint_velocities: np.ndarray) -> tuple[np.ndarray, CommandSource]:
        """Torques when no valid command answers the period starting at ``time`` [s]."""
        # 1 ns of slack: sim times are multiples of the period, held as floats.
        if (self._last_valid is not None
                and time - self._last_valid_time <= self._config.hold_time + 1e-9):
            return self._last_valid.copy(), CommandSource.HELD
        return safe_torques(joint_velocities, self._config.safe_damping), CommandSource.SAFE

    def reset(self) -> None:
        """Forget the last valid command."""
        self._last_valid = None
        self._last_valid_time = -np.inf


class Escalation:
    """Which command the robot is on, period by period, and what to say about it.

    A stretch of HELD periods is reported at WARN once it lasts ``held_report``
    periods (1 in lockstep, where every hold is a missed answer; more when free-running,
    where a period or two of lateness is the deadline monitor's business); the SAFE
    command at ERROR from its first period; the return to valid commands at INFO. Log
    lines of one kind at most every ``log_period`` s of wall time (the number of
    suppressed ones is in the next). ``hold_time`` [s] and ``safe_damping`` [N m s/rad]
    are the gate's, for the texts."""

    def __init__(self, hold_time: float, safe_damping: float, held_report: int = 1,
                 log_period: float = 1.0) -> None:
        self.hold_time = hold_time
        self.safe_damping = safe_damping
        self.held_report = max(1, held_report)
        self.log_period = log_period
        self.source = CommandSource.COMMAND
        self.held_since: float | None = None  # sim time the current held/safe stretch began
        self.safe_since: float | None = None  # sim time the safe command began
        self.held_of: float | None = None  # stamp of the command being held
        self.stretch = 0  # periods in the current HELD/SAFE stretch
        self.reported = False  # the current stretch was logged
        self.safe_stretches = 0  # how often the safe command began
        self._last_log: dict[str, float] = {}
        self._suppressed: dict[str, int] = {}

    def _throttled(self, kind: str, text: str, wall: float) -> str | None:
        if wall - self._last_log.get(kind, -math.inf) < self.log_period:
            self._suppressed[kind] = self._suppressed.get(kind, 0) + 1
            return None
        self._last_log[kind] = wall
        n = self._suppressed.pop(kind, 0)
        return text + (f" ({n} more such since the last line)" if n else "")

    def safe_text(self) -> str:
        return (f"no valid command for {self.hold_time * 1e3:g} ms: safe command (damping "
                f"{self.safe_damping:g} N m s/rad, zero wheel torque) since t = "
                f"{self.safe_since:.3f} s")

    def held_text(self) -> str:
        return (f"no valid command: holding the last one (of t = {self.held_of:.3f} s, for "
                f"up to {self.hold_time * 1e3:g} ms) since t = {self.held_since:.3f} s")

    def record(self, source: CommandSource, time: float, last_valid: float,
               wall: float) -> tuple[int, str] | None:
        """The period starting at sim time ``time`` [s] runs on ``source``;
        ``last_valid`` is the stamp of the last valid command [s]. Returns (level, line)
        to log now, or None."""
        previous, self.source = self.source, source
        if source is CommandSource.COMMAND:
            if previous is CommandSource.COMMAND:
                return None
            reported, stretch, since = self.reported, self.stretch, self.held_since
            self.stretch, self.reported = 0, False
            self.held_since = self.safe_since = self.held_of = None
            if not reported:
                return None
            line = self._throttled(
                "back", f"valid commands again at t = {time:.3f} s after {stretch} periods "
                        f"without (since t = {since:.3f} s)", wall)
            return (OK, line) if line else None
        if previous is CommandSource.COMMAND:
            self.held_since, self.stretch, self.reported = time, 0, False
        self.stretch += 1
        if source is CommandSource.SAFE:
            if previous is not CommandSource.SAFE:
                self.safe_since = time
                self.safe_stretches += 1
                self.reported = True
                line = self._throttled("safe", self.safe_text(), wall)
                return (ERROR, line) if line else None
            return None
        self.held_of = last_valid
        if not self.reported and self.stretch >= self.held_report:
            self.reported = True
            line = self._throttled("held", self.held_text(), wall)
            return (WARN, line) if line else None
        return None

    def status(self) -> tuple[int, str] | None:
        """(level, text) for diagnostics while on the safe command (ERROR) or on a
        reported hold (WARN); None on valid commands."""
        if self.source is CommandSource.SAFE:
            return ERROR, self.safe_text()
        if self.source is CommandSource.HELD and self.reported:
            return WARN, self.held_text()
        return None


class Deadline(enum.IntEnum):
    """How the command applied in one control period met its deadline."""

    FRESH = 0  # computed from the newest published state (stamp equal to it)
    LATE = 1  # an older valid command, held within hold_time
    SAFE = 2  # none within hold_time: the safe command


@dataclass(frozen=True)
class DeadlineConfig:
    """Thresholds of :class:`DeadlineMonitor` (``deadline.*`` in config/sim.yaml).

    window: length of the sliding window the level is judged on [s wall].
    warn_ratio: WARN when the window's share of non-fresh periods exceeds this [-].
    error_ratio: ERROR above this share, or on any SAFE period in the window [-].
    """

    window: float = spec("sliding window the deadline level is judged on", "s of wall time",
                         low=0.0)
    warn_ratio: float = spec(
        "WARN when more than this share of the window's periods is not fresh (<= "
        "error_ratio)", "", low=0.0, high=1.0)
    error_ratio: float = spec(
        "ERROR when more than this share of the window's periods is not fresh, or on any "
        "SAFE period", "", low=0.0, high=1.0)

    def __post_init__(self) -> None:
        if not self.window > 0.0:
            raise ValueError(f"deadline.window must be > 0 s, got {self.window}")
        if not 0.0 <= self.warn_ratio <= self.error_ratio <= 1.0:
            raise ValueError(
                "deadline ratios must satisfy 0 <= warn_ratio <= error_ratio <= 1, got "
                f"warn_ratio {self.warn_ratio}, error_ratio {self.error_ratio}")


@dataclass(frozen=True)
class DeadlineStats:
    """Counts over some periods; ages in control periods (applied commands only)."""

    periods: int
    fresh: int
    late: int
    safe: int
    age_median: float
    age_max: int

    @property
    def fresh_ratio(self) -> float:
        return self.fresh / self.periods if self.periods else float("nan")

    @property
    def non_fresh_ratio(self) -> float:
        return (self.late + self.safe) / self.periods if self.periods else 0.0


def _median_of_counts(ages: Counter) -> float:
    n = sum(ages.values())
    if n == 0:
        return float("nan")
    lo, hi = (n - 1) // 2, n // 2  # the two middle ranks (equal when n is odd)
    seen, low_value = 0, None
    for age in sorted(ages):
        seen += ages[age]
        if low_value is None and seen > lo:
            low_value = age
        if seen > hi:
            return (low_value + age) / 2
    return float("nan")  # pragma: no cover


class DeadlineMonitor:
    """Per-period deadline grades: totals and a sliding window of wall time."""

    def __init__(self, config: DeadlineConfig) -> None:
        self.config = config
        self.counts = {d: 0 for d in Deadline}
        self.ages: Counter = Counter()  # age [periods] of applied commands -> count
        self.overruns = 0
        self._window: deque[tuple[float, int, int]] = deque()  # (wall, grade, age or -1)
        self.first_wall: float | None = None
        self.last_wall: float | None = None

    def record(self, grade: Deadline, age: int | None, wall: float) -> None:
        """One control period graded ``grade``; ``age`` of the applied command [periods]
        (None for SAFE); ``wall`` the monotonic time it was stepped [s]."""
        self.counts[grade] += 1
        if age is not None:
            self.ages[age] += 1
        self._window.append((wall, int(grade), -1 if age is None else age))
        if self.first_wall is None:
            self.first_wall = wall
        self.last_wall = wall
        self._trim(wall)

    def overrun(self) -> None:
        """The simulator itself missed a wall tick by more than a period."""
        self.overruns += 1

    def _trim(self, wall: float) -> None:
        start = wall - self.config.window
        window = self._window
        while window and window[0][0] < start:
            window.popleft()

    @property
    def periods(self) -> int:
        return sum(self.counts.values())

    def totals(self) -> DeadlineStats:
        """Counts and ages since the start."""
        return DeadlineStats(
            self.periods, self.counts[Deadline.FRESH], self.counts[Deadline.LATE],
            self.counts[Deadline.SAFE], _median_of_counts(self.ages),
            max(self.ages) if self.ages else 0)

    def window(self, wall: float) -> DeadlineStats:
        """Counts and ages of the periods stepped within ``window`` s before ``wall``."""
        self._trim(wall)
        grades = Counter(g for _, g, _ in self._window)
        ages = Counter(a for _, _, a in self._window if a >= 0)
        return DeadlineStats(
            len(self._window), grades[Deadline.FRESH], grades[Deadline.LATE],
            grades[Deadline.SAFE], _median_of_counts(ages), max(ages) if ages else 0)

    def window_span(self) -> float:
        """Wall time between the first and last period of the window [s]."""
        if len(self._window) < 2:
            return 0.0
        return self._window[-1][0] - self._window[0][0]

    def level(self, stats: DeadlineStats) -> int:
        """OK / WARN / ERROR of a window's stats against the thresholds."""
        if stats.safe > 0 or stats.non_fresh_ratio > self.config.error_ratio:
            return ERROR
        if stats.non_fresh_ratio > self.config.warn_ratio:
            return WARN
        return OK

    def summary(self, achieved_rtf: float) -> str:
        """The one-line summary of the whole run."""
        t = self.totals()
        ratio = f"{100 * t.fresh_ratio:.1f} %" if t.periods else "-"
        median = "-" if t.age_median != t.age_median else f"{t.age_median:g}"
        return (f"deadline summary: {t.periods} periods, fresh {t.fresh} ({ratio}), "
                f"late {t.late}, safe {t.safe}, command age median {median} / max "
                f"{t.age_max} periods, overruns {self.overruns}, achieved RTF {achieved_rtf:.2f}")
