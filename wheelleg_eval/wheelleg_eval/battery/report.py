"""The battery's results as text and as JSON: the pass/fail table (one line per
figure, failures marked, a summary line) and JSON-ready dicts with each case's
description."""

from __future__ import annotations

import dataclasses
from typing import Any, Sequence

from wheelleg_eval.battery.catalogue import all_cases
from wheelleg_eval.battery.results import ERROR, FAIL, PASS, REJECTED, STATUSES, CaseResult, \
    Figure

#: Width of the figure name column [characters].
_FIGURE_WIDTH = 42
#: Width of the value column [characters].
_VALUE_WIDTH = 22


def format_result(result: CaseResult, width: int = 28) -> list[str]:
    """The lines of one case in the table (``width``: of the case name column
    [characters]); a case without figures shows its first note as the error."""
    lines = []
    first = True
    figures = result.figures or (Figure("error", result.notes[0] if result.notes else "?"),)
    for f in figures:
        mark = "" if f.ok is not False else "   <-- FAIL"
        head = (f"{result.name:<{width}} {result.status:<8}" if first else " " * (width + 9))
        limit = f"  [{f.limit}]" if f.limit else ""
        lines.append(f"{head} {f.name:<{_FIGURE_WIDTH}} {f.text():<{_VALUE_WIDTH}}{limit}{mark}")
        first = False
    for note in result.notes if result.figures else result.notes[1:2]:
        lines.append(" " * (width + 9) + f" note: {note}")
    return lines


def format_table(results: Sequence[CaseResult]) -> str:
    """The pass/fail table of a battery run, then a summary line (and the failed cases)."""
    width = max([len(r.name) for r in results] + [4])
    header = (f"{'case':<{width}} {'result':<8} {'figure':<{_FIGURE_WIDTH}} "
              f"{'value':<{_VALUE_WIDTH}}  [pass if]")
    lines = [header, "-" * (len(header) + 20)]
    for r in results:
        lines += format_result(r, width)
    counts = {s: sum(r.status == s for r in results) for s in STATUSES}
    sim = sum(r.sim_time for r in results)
    wall = sum(r.wall_time for r in results)
    lines.append("-" * (len(header) + 20))
    lines.append(f"{len(results)} cases: {counts[PASS]} pass, {counts[FAIL]} fail, "
                 f"{counts[ERROR]} error, {counts[REJECTED]} rejected by the planner; "
                 f"{sim:.0f} s simulated, {wall:.0f} s of wall time summed over the cases")
    failed = [r.name for r in results if r.failed]
    if failed:
        lines.append("failed: " + ", ".join(failed))
    return "\n".join(lines)


def results_json(results: Sequence[CaseResult]) -> list[dict[str, Any]]:
    """JSON-ready dicts of the results (with each case's description and ``failed``)."""
    described = {c.name: c.description for c in all_cases()}
    return [{**dataclasses.asdict(r), "description": described.get(r.name, ""),
             "failed": r.failed} for r in results]
