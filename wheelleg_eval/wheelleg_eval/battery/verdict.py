"""A played case's verdict: its judge's figures, its status (FAIL when any judged
figure fails; REJECTED when the planner declined the box jump of a box case; PASS
otherwise) and the notes (the planner's answers, the setup, why the run stopped)."""

from __future__ import annotations

from typing import NamedTuple

from wheelleg_eval.battery.case import Case
from wheelleg_eval.battery.record import Run
from wheelleg_eval.battery.results import FAIL, PASS, REJECTED, Figure


class Verdict(NamedTuple):
    """The status (results.PASS, FAIL or REJECTED), figures and notes of a played case."""

    status: str
    figures: tuple[Figure, ...]
    notes: tuple[str, ...]


def run_notes(run: Run) -> list[str]:
    """What the planner said (velocity commands clamped, deferred or refused; jumps
    rejected), the loop's setup, and why the run stopped early."""
    notes = [f"t = {t:.2f} s: cmd_vel {v:g} m/s, {w:g} rad/s: {reason}"
             for t, v, w, ok, reason in run.velocity if reason or not ok]
    notes += [f"t = {j.t:.2f} s: {j.label} rejected: {j.reason}"
              for j in run.jumps if not j.accepted]
    notes += run.setup
    if run.stopped:
        notes.append(f"stopped: {run.stopped}")
    return notes


def verdict(case: Case, run: Run) -> Verdict:
    """The verdict of ``case`` played as ``run``."""
    figures = tuple(case.judge(run))
    box_rejected = bool(run.boxes) and bool(run.jumps) and not run.jumps[0].accepted
    if any(f.ok is False for f in figures):
        status = FAIL
    elif box_rejected:
        status = REJECTED
    else:
        status = PASS
    return Verdict(status, figures, tuple(run_notes(run)))
