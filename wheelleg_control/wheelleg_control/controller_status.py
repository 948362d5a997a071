"""What the controller says about itself (no rclpy): the level and message of each
wbc/status and of its diagnostics, and the diagnostics' key/values.

wbc/status of a tick: the reference supervisor's status (a controlled stop, a resume, a
crowd on body_plan) and a crowd on another watched topic (ERROR), a failed QP (WARN),
the refusal since the last status (WARN); the safe command's: ERROR with why.
Diagnostics: the same reference and graph status, WARN for ``diagnostics_warn_hold``
after a refused input, ERROR while the inputs are stale, WARN until robot_description
came; key/values of the reference mode, the planner, the refusals and the publishers.
Levels: wheelleg_common.levels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from wheelleg_common.input_faults import InputFaults
from wheelleg_common.levels import ERROR, LEVEL_NAMES, OK, WARN
from wheelleg_common.reference import BodyReferenceSample
from wheelleg_control.reference_supervisor import ReferenceSupervisor
from wheelleg_control.whole_body_controller import ControlOutput


def join(*parts: str) -> str:
    """The non-empty parts joined by '; '."""
    return "; ".join(p for p in parts if p)


def stale_text(stale_timeout: float) -> str:
    """What the safe command for stale inputs says (``stale_timeout`` [s wall])."""
    return f"no joint_states for {stale_timeout:g} s: safe command"


@dataclass(frozen=True)
class TickStatus:
    """One wbc/status: the state stamp it answers [ns], level and message; with the tick's
    ``output``, the ``reference`` it tracked, ``gravity_support`` m_b g [N] (added to
    F_z in stance: the message carries the wrench the legs must apply, as the paper's
    Fig. 8) and ``wheel_clearance`` [m] (RobotModel.wheel_clearance of the estimate and
    the answered joint angles); without (None), the safe command's status."""

    stamp_ns: int
    level: int
    message: str
    output: ControlOutput | None = None
    reference: BodyReferenceSample | None = None
    gravity_support: float = 0.0
    wheel_clearance: float = math.nan


@dataclass(frozen=True)
class DiagnosticsReport:
    """One diagnostics status: level, message, key/values (written with str), stamped
    with the last state answered [ns of sim time]."""

    level: int
    message: str
    values: dict[str, object]
    stamp_ns: int


class DiagnosticsPace:
    """Diagnostics every ``period`` s of wall time, and at once when the level changes."""

    def __init__(self, period: float) -> None:
        self.period = period
        self.last_wall = -math.inf  # [s wall] of the last diagnostics
        self.last_level = OK

    def due(self, wall: float, level: int) -> bool:
        """Whether diagnostics at ``level`` go out at ``wall``."""
        return wall - self.last_wall >= self.period or level != self.last_level

    def sent(self, wall: float, level: int) -> None:
        """Diagnostics at ``level`` went out at ``wall``."""
        self.last_wall, self.last_level = wall, level


def reference_status(supervisor: ReferenceSupervisor | None,
                     graph_problems: Mapping[str, str]) -> tuple[int, str]:
    """(level, message) of the reference and the graph (body_plan's crowd is the
    supervisor's to say)."""
    level, text = supervisor.status() if supervisor is not None else (OK, "")
    for topic, problem in graph_problems.items():
        if topic != "body_plan":
            level, text = ERROR, join(text, problem)
    return level, text


def diagnostics_status(reference: tuple[int, str], recent_refusal: str | None,
                       stale_timeout: float | None, controlling: bool) -> tuple[int, str]:
    """(level, message) of diagnostics from the ``reference`` status: WARN with the
    ``recent_refusal`` (within diagnostics_warn_hold, else None), ERROR while the inputs
    are stale (``stale_timeout`` given), WARN while not ``controlling`` (no
    robot_description yet)."""
    level, text = reference
    if recent_refusal is not None:
        level = max(level, WARN)
        text = join(text, f"refused {recent_refusal}")
    if stale_timeout is not None:
        level, text = ERROR, join(stale_text(stale_timeout), text)
    if not controlling:
        level, text = max(level, WARN), join("waiting for robot_description", text)
    return level, text


def diagnostics_values(level: int, supervisor: ReferenceSupervisor | None, last_tick_ns: int,
                       wall: float, skipped_states: int, faults: InputFaults,
                       publisher_names: Mapping[str, str]) -> dict[str, object]:
    """The diagnostics key/values: the ``level``'s name, the last tick [s of sim time],
    the reference mode and the planner (``supervisor``, None before robot_description),
    the states skipped, the refusals per topic and kind, the watched topics' publishers."""
    sup = supervisor
    last = max(last_tick_ns, 0)
    values: dict[str, object] = {
        "level": LEVEL_NAMES[level],
        "last_tick": f"{last * 1e-9:.3f}",
        "mode": sup.mode.name.lower() if sup is not None else "waiting for robot_description",
        "plan_revision": sup.planner.revision if sup is not None and sup.planner else 0,
        "planner": (sup.planner_id.node or "(node not known yet)")
        if sup is not None and sup.planner_id is not None else "",
        "planner_silent": (sup.silence(last, wall) or "no") if sup is not None else "no",
        "body_reference_max_gap": (f"{sup.max_gap[0]:.3f} s wall, {sup.max_gap[1]:.3f} s sim"
                                   if sup is not None else ""),
        "controlled_stops": sup.stops if sup is not None else 0,
        "resumes": sup.resumes if sup is not None else 0,
        "late_plans": sup.late_plans if sup is not None else 0,
        "skipped_states": skipped_states,
        "refused_total": faults.total,
    }
    values.update({f"{topic} publishers": names for topic, names in publisher_names.items()})
    values.update({f"refused {key}": count for key, count in faults.totals().items()})
    values.update({f"last refused {key}": reason
                   for key, reason in faults.last_reasons().items()})
    return values
