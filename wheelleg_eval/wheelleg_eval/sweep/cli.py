"""``scripts/sweep STUDY.yaml --out DIR``: run a study's cases (wheelleg_eval.sweep.study)
as tasks of Dask distributed (wheelleg_eval.engine: a local cluster of --jobs workers, or
--scheduler ADDR), the results streaming into DIR/results.csv, then the maps into DIR.

Re-running with the same DIR resumes: the cases whose key is in DIR/results.csv are not
run again (--rerun-errors runs the ERROR ones again). Exit status: 0 every case passed
(or was rejected by the planner), 1 some failed or were lost, 2 a study that cannot run.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from wheelleg_common.params import overriding
from wheelleg_common.progress import Progress
from wheelleg_eval.battery.results import ERROR, FAIL
from wheelleg_eval.engine import CaseEngine, EngineError, LostCase, add_engine_arguments
from wheelleg_eval.sweep.maps import write_maps
from wheelleg_eval.sweep.results_table import read_table, write_table
from wheelleg_eval.sweep.study import StudyCase, StudyError, load_study
from wheelleg_eval.sweep.study_case import (check_names, loop_config, node_overrides,
                                            run_study_case, script)

RESULTS = "results.csv"


def _lost_row(case: StudyCase, lost: LostCase) -> dict[str, Any]:
    return {"key": case.key, "status": ERROR, "outcome": "error", **dict(case.parameters),
            "error": f"lost: {lost.reason}"}


def summary(rows: list[dict[str, Any]]) -> str:
    """Counts by status and outcome, and the pass rate."""
    by_status: dict[str, int] = {}
    by_outcome: dict[str, int] = {}
    for row in rows:
        by_status[row["status"]] = by_status.get(row["status"], 0) + 1
        by_outcome[row["outcome"]] = by_outcome.get(row["outcome"], 0) + 1
    passed = by_status.get("pass", 0)
    rate = 100.0 * passed / len(rows) if rows else 0.0
    return (f"{len(rows)} cases: " + ", ".join(f"{n} {s}" for s, n in sorted(by_status.items()))
            + f" (pass rate {rate:.1f} %); outcomes: "
            + ", ".join(f"{n} {o}" for o, n in sorted(by_outcome.items())))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="scripts/sweep", description="Run a study (a grid or a random sample of "
        "parameters over a scenario) in the in-process loop on Dask distributed; results "
        "in OUT/results.csv (one row per case), maps in OUT/.")
    parser.add_argument("study", type=Path, help="the study file (YAML; see "
                        "config/studies/ and docs/studies.md)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="results folder (resumed if it has results.csv)")
    add_engine_arguments(parser, "cases")
    parser.add_argument("--limit", type=int, metavar="N",
                        help="run at most N of the cases still to run")
    parser.add_argument("--rerun-errors", action="store_true",
                        help="run the cases with an ERROR row again")
    parser.add_argument("--list", action="store_true",
                        help="print the cases (key and parameters) and exit")
    parser.add_argument("--maps-only", action="store_true",
                        help="draw the maps from OUT/results.csv and exit")
    args = parser.parse_args(argv)
    try:
        study = load_study(args.study)
        cases = study.cases()
        if cases:  # the names, and the first and last cases' configs, before any worker
            check_names(dict(cases[0].parameters))
            for case in (cases[0], cases[-1]):
                parameters = dict(case.parameters)
                with tempfile.TemporaryDirectory() as folder:
                    config = loop_config(parameters, Path(folder))
                    if case.scenario == "path":
                        from wheelleg_eval.path_run import path_follower_config

                        with overriding(node_overrides(parameters)):
                            path_follower_config()
                    else:
                        script(case.scenario, parameters, config)
    except (StudyError, ValueError, KeyError) as error:
        print(f"sweep: {error}", file=sys.stderr)
        return 2
    if args.list:
        for case in cases:
            print(case.key, " ".join(f"{k}={v}" for k, v in case.parameters))
        print(f"{len(cases)} cases", file=sys.stderr)
        return 0

    table = args.out / RESULTS
    rows = read_table(table)
    if args.rerun_errors:
        rows = [r for r in rows if r["status"] != ERROR]
    if args.maps_only:
        for path in write_maps(study, rows, args.out):
            print(f"wrote {path}")
        return 0
    done = {r["key"] for r in rows}
    todo = [c for c in cases if c.key not in done]
    if args.limit is not None:
        todo = todo[:max(args.limit, 0)]
    args.out.mkdir(parents=True, exist_ok=True)
    copy = args.out / "study.yaml"
    if not copy.exists():
        shutil.copyfile(args.study, copy)
    print(f"sweep {study.name}: {len(cases)} cases, {len(cases) - len(todo)} already in "
          f"{table}, {len(todo)} to run", flush=True)
    parameters = study.parameter_names
    by_key = {c.key: c for c in todo}
    failed = 0
    start = time.perf_counter()
    bar = Progress("sweep", total=len(todo), unit="cases")

    def finished(key: str, result: Any) -> None:
        nonlocal failed
        row = _lost_row(by_key[key], result) if isinstance(result, LostCase) else result
        rows.append(row)
        failed += row["status"] in (FAIL, ERROR)
        write_table(table, rows, parameters)
        if row["status"] == ERROR:
            bar.echo(f"ERROR {key}: {row.get('error', '')}", file=sys.stderr)
        ran = sum(1 for r in rows if r["key"] in by_key)
        bar.update(ran, f"{failed} failed", force=True)

    workers = 0 if args.scheduler is None and len(todo) <= 1 else args.jobs
    try:
        with bar:
            if todo:
                with CaseEngine(args.scheduler, workers) as engine:
                    bar.update(0, engine.describe(), force=True)
                    engine.run(run_study_case, [(c.key, c) for c in todo], finished)
    except EngineError as error:
        print(f"sweep: {error}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - start
    write_table(table, rows, parameters)
    print(summary(rows))
    if todo:
        case_time = sum(r.get("wall_time", 0.0) or 0.0 for r in rows if r["key"] in by_key)
        print(f"wall time {wall:.1f} s for {len(todo)} cases ({case_time / len(todo):.2f} s "
              f"per case in a worker, {wall / len(todo):.2f} s per case here)")
    for path in write_maps(study, rows, args.out):
        print(f"wrote {path}")
    print(f"results: {table}")
    return 1 if any(r["status"] in (FAIL, ERROR) for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
