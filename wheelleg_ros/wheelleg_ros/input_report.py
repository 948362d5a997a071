"""The ``diagnostics`` status of a node off the control loop (planner, scenario player):
the refused inputs it counted (InputFaults) as a level, a message and key/values. No
rclpy: the nodes put it in a diagnostic_msgs/DiagnosticStatus.

Level: ERROR while /clock has been refused within ``warn_hold`` and no /clock accepted
in that time (the node's sim time stands: a stranger's clock, or a jump it will not
follow); WARN while any input has been refused within ``warn_hold``, or the node is not
ready (the reason given); OK otherwise.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

from wheelleg_common.input_faults import InputFaults
from wheelleg_common.clock_guard import SimClockConfig

from wheelleg_common.levels import ERROR, LEVEL_NAMES, OK, WARN  # noqa: F401 (re-exported)


@dataclass(frozen=True)
class DiagnosticsConfig:
    """period: between two diagnostics messages [s of wall time].
    warn_hold: the level stays WARN (ERROR) this long after a refused input [s wall]."""

    period: float
    warn_hold: float

    def __post_init__(self) -> None:
        for name in ("period", "warn_hold"):
            if not getattr(self, name) > 0:
                raise ValueError(f"diagnostics.{name} must be > 0 s, got {getattr(self, name)}")


class InputGuardParams:
    """The /clock check and diagnostics parameters both nodes share, as their configs'
    fields max_clock_jump [s of sim time], clock_resync_count [-], diagnostics_period and
    diagnostics_warn_hold [s of wall time]; call check_input_guard() in __post_init__."""

    max_clock_jump: float
    clock_resync_count: int
    diagnostics_period: float
    diagnostics_warn_hold: float

    @property
    def sim_clock(self) -> SimClockConfig:
        return SimClockConfig(max_jump=self.max_clock_jump, resync_count=self.clock_resync_count)

    @property
    def diagnostics(self) -> DiagnosticsConfig:
        return DiagnosticsConfig(period=self.diagnostics_period,
                                 warn_hold=self.diagnostics_warn_hold)

    def check_input_guard(self) -> None:
        """ValueError if either config is invalid (their own checks)."""
        _ = self.sim_clock, self.diagnostics


@dataclass(frozen=True)
class Report:
    level: int
    message: str
    values: dict[str, str]


@dataclass
class InputReport:
    """Turns an InputFaults' counts into a Report, once a diagnostics period."""

    faults: InputFaults
    warn_hold: float
    clock: Callable[[], float] = time.monotonic
    _totals: dict[str, int] = field(default_factory=dict)
    _last_refusal: float = -math.inf  # [s wall] when a count last grew
    _last_clock_refusal: float = -math.inf
    _latest: str = ""  # the reason of the last refusal seen
    _latest_clock: str = ""

    def report(self, not_ready: str | None = None, clock_accepted: float = -math.inf,
               extra: dict[str, object] | None = None, warning: str | None = None) -> Report:
        """The status now. ``not_ready``: why the node cannot work yet, if so;
        ``clock_accepted``: wall time [s] of the last accepted /clock (-inf: none, or the
        node does not use one); ``extra``: more key/values (node state, counters);
        ``warning``: a state of the node's own to report at WARN (at least)."""
        now = self.clock()
        totals = self.faults.totals()
        reasons = self.faults.last_reasons()
        for key, count in totals.items():
            if count > self._totals.get(key, 0):
                self._last_refusal, self._latest = now, reasons[key]
                if key.startswith("/clock "):
                    self._last_clock_refusal, self._latest_clock = now, reasons[key]
        self._totals = totals
        recent = now - self._last_refusal <= self.warn_hold
        clock_recent = now - self._last_clock_refusal <= self.warn_hold
        if clock_recent and now - clock_accepted > self.warn_hold:
            level = ERROR
            message = (f"sim time stands: no /clock accepted for more than "
                       f"{self.warn_hold:g} s, /clock refused ({self._latest_clock})")
        elif recent:
            level, message = WARN, f"refused input: {self._latest}"
        elif not_ready is not None:
            level, message = WARN, f"waiting: {not_ready}"
        else:
            level, message = OK, "running"
        if warning:
            level, message = max(level, WARN), (warning if level == OK
                                                else f"{message}; {warning}")
        values: dict[str, str] = {"level": LEVEL_NAMES[level],
                                  "refused_total": str(self.faults.total)}
        values.update({f"refused {key}": str(count) for key, count in totals.items()})
        values.update({f"last_reason {key}": reason for key, reason in reasons.items()})
        for key, value in (extra or {}).items():
            values[key] = str(value)
        return Report(level, message, values)

