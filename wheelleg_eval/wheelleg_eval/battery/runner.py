"""Runs battery cases: one in this process (:func:`run_case`: prepare, play, judge; an
exception becomes an ERROR result), or many as tasks of the engine (:func:`run_battery`:
wheelleg_eval.engine, Dask distributed; each loop has its own PyBullet client)."""

from __future__ import annotations

import time
import traceback
from typing import Callable, Sequence

from wheelleg_eval.battery.case import Case
from wheelleg_eval.battery.catalogue import case_named
from wheelleg_eval.battery.player import play
from wheelleg_eval.battery.results import ERROR, CaseResult
from wheelleg_eval.battery.verdict import verdict
from wheelleg_eval.engine import CaseEngine, LostCase
from wheelleg_eval.in_process_loop import LoopConfig


def run_case(case: Case | str, base: LoopConfig | None = None) -> CaseResult:
    """Play and judge one case (or the catalogue's case of that name) in the loop of
    ``base`` (default: the project's files); exceptions become ERROR."""
    if isinstance(case, str):
        case = case_named(case)
    start = time.perf_counter()
    try:
        base = base or LoopConfig.from_files()
        if case.prepare is not None:
            case = case.prepare(case, base)
        run = play(case, base)
        status, figures, notes = verdict(case, run)
        notes = case.notes + notes
        sim_time = float(run.t[-1]) if run.t.size else 0.0
    except Exception as error:  # a case that cannot run is a result, not a crash
        status, figures, sim_time = ERROR, (), 0.0
        where = traceback.extract_tb(error.__traceback__)[-1]
        notes = (" ".join(traceback.format_exception_only(type(error), error)).strip(),
                 f"raised in {where.filename}:{where.lineno} ({where.name})")
    return CaseResult(case.name, status, figures, notes, sim_time,
                      time.perf_counter() - start)


def run_battery(cases: Sequence[Case], jobs: int = 2,
                progress: Callable[[CaseResult], None] | None = None,
                scheduler: str | None = None) -> list[CaseResult]:
    """Run ``cases`` (of the catalogue: the workers look them up by name) as tasks of the
    engine (wheelleg_eval.engine): a local cluster of ``jobs`` worker processes (0: in
    this process), or the cluster of ``scheduler`` (its address) if given; results in case
    order. ``progress`` is called with each result as it comes. A case whose workers
    died under it is an ERROR result that says so."""
    names = [c.name for c in cases]
    workers = 0 if scheduler is None and len(names) <= 1 else min(jobs, len(names))

    def finished(name, result) -> None:
        if progress:
            progress(_as_result(name, result))

    # longest first: the slowest case does not start last
    by_length = sorted(cases, key=lambda c: -c.duration)
    with CaseEngine(scheduler, workers) as engine:
        done = engine.run(run_case, [(c.name, c.name) for c in by_length], finished)
    return [_as_result(name, done[name]) for name in names]


def _as_result(name: str, result: CaseResult | LostCase) -> CaseResult:
    """A lost case (its workers died) as an ERROR result."""
    if isinstance(result, LostCase):
        return CaseResult(name, ERROR, (), (f"lost: {result.reason}",), 0.0, 0.0)
    return result
