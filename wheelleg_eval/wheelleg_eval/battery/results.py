"""What a battery case yields: measured figures (each with its unit and what passes)
and the case's outcome."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

#: Case outcomes. REJECTED: the planner declined a box jump (its reason in the notes):
#: nothing to judge, not a failure. ERROR: the case raised (counts as a failure).
PASS, FAIL, REJECTED, ERROR = "pass", "FAIL", "rejected", "ERROR"
STATUSES = (PASS, FAIL, REJECTED, ERROR)


@dataclass(frozen=True)
class Figure:
    """One measured figure: ``value`` in ``unit``; ``limit`` says what passes ('' for a
    figure that is only reported); ``ok`` None when not judged."""

    name: str
    value: Any  # float, or a short text (e.g. "no" for the fall)
    unit: str = ""
    limit: str = ""
    ok: bool | None = None

    def text(self) -> str:
        """The value with its unit: floats with 3 decimals (3 significant digits below
        1e-3)."""
        value = self.value
        if isinstance(value, float):
            value = f"{value:.3g}" if 0.0 < abs(value) < 1e-3 else f"{value:.3f}"
        return f"{value} {self.unit}".strip()


@dataclass(frozen=True)
class CaseResult:
    """The outcome of one case: its status, figures and notes."""

    name: str
    status: str  # PASS, FAIL, REJECTED or ERROR
    figures: tuple[Figure, ...]
    notes: tuple[str, ...]  # the planner's answers, the setup actually used, errors
    sim_time: float  # [s] simulated
    wall_time: float  # [s]

    @property
    def failed(self) -> bool:
        """FAIL or ERROR."""
        return self.status in (FAIL, ERROR)
