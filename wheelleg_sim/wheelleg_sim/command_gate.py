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
from wheelleg_common.safety import safe_torques

_ORDER = list(JOINT_NAMES)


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

    hold_time: float
    safe_damping: float

    def __post_init__(self) -> None:
        if not self.hold_time >= 0.0:
            raise ValueError(f"hold_time must be >= 0 s, got {self.hold_time}")
        if not self.safe_damping >= 0.0:
            raise ValueError(f"safe_damping must be >= 0 N m s/rad, got {self.safe_damping}")


def parse_command(names: Sequence[str], efforts: Sequence[float]) -> np.ndarray:
    """Efforts in JOINT_NAMES order from a named command; ValueError says what is wrong.

    Every joint must be named exactly once, with one finite effort per name [N m].
    """
    names = list(names)
    if names == _ORDER and len(efforts) == len(_ORDER):  # the usual case: JOINT_NAMES order
        values = list(efforts)
        if all(map(math.isfinite, values)):
            return np.array(values)
        raise ValueError(f"non-finite effort in {values}")
    if len(names) != len(efforts):
        raise ValueError(f"{len(names)} names but {len(efforts)} efforts")
    unknown = sorted(set(names) - set(JOINT_NAMES))
    if unknown:
        raise ValueError(f"unknown joint name(s) {unknown}; expected {list(JOINT_NAMES)}")
    if len(set(names)) != len(names):
        raise ValueError("a joint is named twice")
    missing = sorted(set(JOINT_NAMES) - set(names))
    if missing:
        raise ValueError(f"missing joint(s) {missing}: every command sets all six joints")
    tau = np.empty(len(JOINT_NAMES))
    for name, effort in zip(names, efforts):
        tau[JOINT_NAMES.index(name)] = effort
    if not np.all(np.isfinite(tau)):
        raise ValueError(f"non-finite effort in {tau.tolist()}")
    return tau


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

    window: float
    warn_ratio: float
    error_ratio: float

    def __post_init__(self) -> None:
        if not self.window > 0.0:
            raise ValueError(f"deadline.window must be > 0 s, got {self.window}")
        if not 0.0 <= self.warn_ratio <= self.error_ratio <= 1.0:
            raise ValueError(
                "deadline ratios must satisfy 0 <= warn_ratio <= error_ratio <= 1, got "
                f"warn_ratio {self.warn_ratio}, error_ratio {self.error_ratio}")


#: Diagnostic levels (diagnostic_msgs/DiagnosticStatus values, without rclpy).
OK, WARN, ERROR = 0, 1, 2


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
