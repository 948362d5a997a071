"""Bad input bookkeeping shared by every node (no rclpy): what was refused, how often,
and when to say so.

A node that meets a bad message (a negative stamp, NaN, wrong sizes, an unknown enum, a
second publisher) refuses it, logs one line per topic and reason at most every
``log_period`` seconds of wall time (the count since the last line included), counts it,
and reports the totals on ``diagnostics``. Callbacks never raise on message content.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

#: Nanoseconds in a second: builtin_interfaces/Time.nanosec must be below it.
NANOSECONDS = 1_000_000_000


def stamp_problem(sec: int, nanosec: int) -> str | None:
    """Why a builtin_interfaces/Time (sec [s], nanosec [ns]) is not a valid ROS time, or
    None: ROS 2 times are non-negative and nanosec is below 1e9 (rclpy raises on both)."""
    if sec < 0:
        return f"negative stamp (sec {sec})"
    if not 0 <= nanosec < NANOSECONDS:
        return f"stamp nanosec {nanosec} outside [0, 1e9)"
    return None


def stamp_seconds(sec: int, nanosec: int) -> float:
    """A valid stamp as seconds (float)."""
    return sec + nanosec * 1e-9


def non_finite(values, name: str) -> str | None:
    """'<name> is not finite (...)' if any of ``values`` is NaN or infinite, else None."""
    bad = [v for v in values if not math.isfinite(v)]
    if bad:
        return f"{name} is not finite ({bad[0]})"
    return None


@dataclass
class _Count:
    total: int = 0
    since_log: int = 0
    last_log: float = -math.inf
    last_reason: str = ""


@dataclass
class InputFaults:
    """Counts of refused inputs per topic and kind; decides when to log.

    ``refuse(topic, kind, reason)`` returns the line to log now (or None while
    throttled); ``totals()`` the counts per topic for diagnostics."""

    log_period: float = 1.0  # [s wall] between two lines for one topic and kind
    clock: Callable[[], float] = time.monotonic
    _counts: dict[tuple[str, str], _Count] = field(default_factory=dict)

    def refuse(self, topic: str, kind: str, reason: str) -> str | None:
        """Count one refused message on ``topic`` of ``kind`` (a short stable label, e.g.
        'stamp'); the log line to write now, or None (throttled)."""
        count = self._counts.setdefault((topic, kind), _Count())
        count.total += 1
        count.since_log += 1
        count.last_reason = reason
        now = self.clock()
        if now - count.last_log < self.log_period:
            return None
        line = f"{topic}: refused {count.since_log} message(s): {reason}"
        if count.since_log == 1:
            line = f"{topic}: refused a message: {reason}"
        count.since_log, count.last_log = 0, now
        return line

    @property
    def total(self) -> int:
        """All refused messages so far."""
        return sum(c.total for c in self._counts.values())

    def totals(self) -> dict[str, int]:
        """'<topic> <kind>' -> refused count, for diagnostics key/values."""
        return {f"{topic} {kind}": c.total for (topic, kind), c in sorted(self._counts.items())}

    def last_reasons(self) -> dict[str, str]:
        """'<topic> <kind>' -> the latest reason."""
        return {f"{topic} {kind}": c.last_reason
                for (topic, kind), c in sorted(self._counts.items())}
