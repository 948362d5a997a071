#!/usr/bin/env python3
"""Robustness battery of the in-process loop (wheelleg_eval.battery): turns,
pushes, payloads, IMU noise, low friction, one tick of latency, boxes, repeated jumps,
jumps from standstill; judged from the simulator's ground truth.

Prints a pass/fail table with the figures (each case's criteria in its description:
--list) and exits 1 if any case fails or errors (0 otherwise; a box jump the planner
rejects is reported as 'rejected', with its reason, and is not a failure).

The cases run as tasks of Dask distributed (wheelleg_eval.engine): a local cluster of
--jobs worker processes, or an existing cluster with --scheduler ADDR.

Usage: .venv/bin/python scripts/robustness.py [--case NAME ...] [--fast] [--jobs N]
           [--scheduler ADDR] [--json PATH] [--list] [--progress]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from wheelleg_common.progress import Progress
from wheelleg_eval.battery.catalogue import select
from wheelleg_eval.battery.report import format_result, format_table, results_json
from wheelleg_eval.battery.results import CaseResult
from wheelleg_eval.battery.runner import run_battery
from wheelleg_eval.engine import EngineError, add_engine_arguments


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Robustness battery of the in-process loop, judged from ground truth. "
                    "Exit 1 if any case fails.")
    parser.add_argument("--case", action="append", default=[], metavar="NAME",
                        help="run this case (repeatable; shell patterns such as 'box_*' "
                             "allowed); default: all")
    parser.add_argument("--fast", action="store_true",
                        help="only the fast subset (the one in the test suite)")
    add_engine_arguments(parser, "cases")
    parser.add_argument("--json", type=Path, metavar="PATH",
                        help="also write the results (figures, notes, descriptions) as JSON")
    parser.add_argument("--list", action="store_true",
                        help="list the selected cases with their descriptions and exit")
    parser.add_argument("--progress", action="store_true",
                        help="print each case's lines as it finishes (stderr)")
    args = parser.parse_args(argv)
    try:
        cases = select(args.case, fast=args.fast)
    except ValueError as error:
        parser.error(str(error))
    if args.list:
        for case in cases:
            fast = " (fast)" if case.fast else ""
            print(f"{case.name}{fast}  [{case.group}, {case.duration:.2f} s]\n"
                  f"    {case.description}")
        return 0

    # One updating line on a terminal (wheelleg_common.progress; nothing in a log file).
    bar = Progress("battery", total=len(cases), unit="cases")
    finished = []

    def progress(result: CaseResult) -> None:
        finished.append(result)
        if args.progress:
            bar.clear()
            print("\n".join(format_result(result)), file=sys.stderr, flush=True)
        failed = sum(r.failed for r in finished)
        bar.update(len(finished), f"{failed} failed; last: {result.name} {result.status}",
                   force=True)

    start = time.perf_counter()
    where = args.scheduler or f"{args.jobs} local worker(s)"
    try:
        with bar:
            bar.update(0, where, force=True)
            results = run_battery(cases, jobs=args.jobs, progress=progress,
                                  scheduler=args.scheduler)
    except EngineError as error:
        print(f"robustness: {error}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - start
    print(format_table(results))
    print(f"wall time {wall:.1f} s on {where}; {sum(r.wall_time for r in results):.1f} s "
          "of case time")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(results_json(results), indent=2, default=str))
        print(f"wrote {args.json}")
    return 1 if any(r.failed for r in results) else 0


if __name__ == "__main__":
    sys.exit(main())
