#!/usr/bin/env python3
"""How the robustness battery scales on the engine (wheelleg_eval.engine, Dask
distributed), measured side by side in one run: in this process (no engine), a local
cluster of 1 and of 2 workers, and a cluster of a scheduler and 2 worker processes
started with the ``dask`` CLI on the loopback, as separate hosts would start them
(--no-nanny: each worker a plain process that joins by the scheduler's address).

Prints per setting the wall time, the wall time per case, the case time summed in the
workers, and the speed-up over the first setting; checks that every setting gives the
same statuses. It asserts nothing about speed.

  .venv/bin/python scripts/bench_engine.py                # the fast subset (7 cases)
  .venv/bin/python scripts/bench_engine.py --all          # the whole battery
  .venv/bin/python scripts/bench_engine.py --settings local1,local2,cluster2
  .venv/bin/python scripts/bench_engine.py --quick        # 2 cases, local2 and cluster2
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from wheelleg_eval.battery.catalogue import all_cases, fast_cases
from wheelleg_eval.battery.runner import run_battery

SETTINGS = ("here", "local1", "local2", "cluster2")


def _cluster(workers: int, folder: Path) -> tuple[str, list[subprocess.Popen]]:
    """A scheduler and ``workers`` worker processes on the loopback; its address."""
    dask = str(Path(sys.executable).with_name("dask"))
    address_file = folder / "scheduler.json"
    log = (folder / "cluster.log").open("w")
    processes = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                   "--no-dashboard", "--scheduler-file", str(address_file)],
                                  stdout=log, stderr=subprocess.STDOUT,
                                  start_new_session=True)]
    deadline = time.monotonic() + 60
    while not address_file.exists():
        if time.monotonic() > deadline:
            raise RuntimeError(f"no scheduler within 60 s: {folder / 'cluster.log'}")
        time.sleep(0.1)  # polling for the scheduler's address file
    address = json.loads(address_file.read_text())["address"]
    for _ in range(workers):
        processes.append(subprocess.Popen(
            [dask, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
             "--host", "127.0.0.1"], stdout=log, stderr=subprocess.STDOUT,
            start_new_session=True))
    from distributed import Client

    with Client(address, timeout=30) as client:
        client.wait_for_workers(workers, timeout=60)
    return address, processes


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--all", action="store_true", help="the whole battery")
    parser.add_argument("--settings", default=",".join(SETTINGS),
                        help=f"comma-separated of {', '.join(SETTINGS)} (default: all)")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run: the 2 shortest cases, local2 and cluster2")
    args = parser.parse_args()
    cases = list(all_cases() if args.all else fast_cases())
    settings = args.settings.split(",")
    if args.quick:
        cases = sorted(all_cases(), key=lambda c: c.duration)[:2]
        settings = ["local2", "cluster2"]
    unknown = set(settings) - set(SETTINGS)
    if unknown:
        parser.error(f"unknown setting(s) {', '.join(sorted(unknown))}")
    which = "whole battery" if args.all else "quick" if args.quick else "fast subset"
    print(f"{len(cases)} cases ({which}), {os.cpu_count()} CPUs")
    rows, statuses = [], {}
    for setting in settings:
        processes: list[subprocess.Popen] = []
        with tempfile.TemporaryDirectory() as folder:
            try:
                if setting == "cluster2":
                    t0 = time.perf_counter()
                    address, processes = _cluster(2, Path(folder))
                    up = time.perf_counter() - t0
                    print(f"cluster2: scheduler {address} and 2 workers up in {up:.1f} s "
                          "(not counted below)", flush=True)
                start = time.perf_counter()
                if setting == "cluster2":
                    results = run_battery(cases, scheduler=address)
                else:
                    jobs = {"here": 0, "local1": 1, "local2": 2}[setting]
                    results = run_battery(cases, jobs=jobs)
                wall = time.perf_counter() - start
            finally:
                for process in processes:
                    os.killpg(process.pid, signal.SIGTERM)
                    process.wait(timeout=30)
        statuses[setting] = [(r.name, r.status) for r in results]
        rows.append((setting, wall, sum(r.wall_time for r in results)))
        print(f"{setting}: {wall:.1f} s", flush=True)
    base = rows[0][1]
    print(f"\n{'setting':<10} {'wall [s]':>9} {'per case [s]':>13} {'case time [s]':>14} "
          f"{'speed-up':>9}")
    for setting, wall, case_time in rows:
        print(f"{setting:<10} {wall:9.1f} {wall / len(cases):13.2f} {case_time:14.1f} "
              f"{base / wall:8.2f}x")
    same = all(s == statuses[settings[0]] for s in statuses.values())
    print("statuses: " + ("the same in every setting" if same else "DIFFER between settings"))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
