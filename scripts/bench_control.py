#!/usr/bin/env python3
"""Benchmark of the whole-body controller: tick cost and in-process speed.

(a) Tick cost, split: the in-process loop (``wheelleg_eval.in_process_loop``:
    ``LoopConfig.from_files()``, ``InProcessLoop``, ``load_scenario()`` = the paper's
    9 s scenario, two 0.45 m jumps) runs with ``on_tick`` keeping each tick's state
    and reference (run 1). A fresh ``WholeBodyController`` then replays these inputs
    (``--replays`` times, interleaved with the loop runs of (b); the torques must equal
    the run's) with its pieces timed by
    perf_counter wrappers on the instance: ``estimator.update`` (and inside it
    ``body_model.update``, the Pinocchio kinematics, Jacobians, rnea and CoM; the mass
    matrix is not needed per tick), ``wrench_law.wrench``
    (Eq. 12), ``qp.solve`` (Eqs. 13-14; ``QPResult.solve_time`` is the proxqp
    update+solve inside it), ``leg_model.torques`` (Eq. 15, both legs summed) and the
    whole ``update``. The rest of ``update`` is the whole minus the pieces. The
    uninstrumented whole tick is the trace's ``tick_cost`` column of the loop runs (b).
(b) In-process real-time factor of the scenario: sim seconds / wall seconds of
    ``InProcessLoop.run`` (construction excluded), median of ``--runs``.
The node graph over DDS (simulator, planner, controller, recorder) is benchmarked by
scripts/bench_graph.py, beside the bare rclpy lockstep floor.

Speed is measured, not asserted: this prints figures; it checks nothing.

Usage: .venv/bin/python scripts/bench_control.py [--quick] [--runs N] [--replays N]
           [--duration S] [--profile N]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from wheelleg_common.progress import Progress  # noqa: E402  (one updating line on a terminal)
from wheelleg_description.robot_model import RobotModel
from bench_sim import (  # noqa: E402  (the shared helpers of the sibling benchmark)
    format_table, machine_line, percentile_us,
)

PIECES = [  # key, label (ticks it runs in)
    ("estimator", "estimator: StateEstimator.update [us]"),
    ("pinocchio", "  of which TorsoFrameModel.update (Pinocchio) [us]"),
    ("wrench", "virtual wrench, Eq. 12 [us]"),
    ("qp", "QP, Eqs. 13-14: qp.solve (stance ticks) [us]"),
    ("proxqp", "  of which proxqp update+solve [us]"),
    ("legs", "leg dynamics, Eq. 15, both legs (stance ticks) [us]"),
    ("rest", "rest of update() (mode, b, lean, flight law) [us]"),
    ("whole", "whole tick, replay (instrumented) [us]"),
    ("tick_cost", "whole tick, in the loop (trace tick_cost) [us]"),
]
TABLE_HEADER = ["measurement", "n", "median", "p99", "mean", "share", "range"]


# -- (a) + (b): in process ---------------------------------------------------------------

REPLAY_KEYS = ("estimator", "pinocchio", "wrench", "qp", "proxqp", "legs", "rest", "whole")


def in_process(runs: int, replays: int, duration: float | None) -> dict:
    """``runs`` runs of the scenario, and ``replays`` instrumented replays of run 1's
    inputs, interleaved (run, replay, run, replay, ...) so that a drift of the machine's
    load touches both alike. Returns walls [s], sim [s], traces, per-tick replay samples,
    stance ticks, the largest replayed torque difference, the config and the ticks."""
    from wheelleg_eval.in_process_loop import (
        InProcessLoop, LoopConfig, load_scenario, measurements,
    )

    cfg = LoopConfig.from_files()
    scenario = load_scenario()
    if duration is not None:
        scenario = dataclasses.replace(scenario, duration=duration)
    walls, traces, inputs = [], [], []
    samples: dict[str, list[float]] = {k: [] for k in REPLAY_KEYS}
    stance_ticks, diff = 0, 0.0
    bar = Progress("bench_control", total=runs + replays, unit="steps")
    for i in range(max(runs, replays)):
        bar.update(text=f"in-process run {i + 1}" if i < runs else f"replay {i + 1}",
                   force=True)
        if i < runs:
            loop = InProcessLoop(cfg)
            period = loop.period_ns
            tick = [0]

            def keep(state, reference, out, tick=tick, period=period):
                inputs.append((measurements(state, tick[0] * period * 1e-9), reference,
                               out.torques))
                tick[0] += 1

            try:
                start = time.perf_counter()
                trace = loop.run(scenario, on_tick=keep if i == 0 else None)
                walls.append(time.perf_counter() - start)
            finally:
                loop.close()
            traces.append(trace)
            bar.update(bar.done + 1, f"replay {i + 1}" if i < replays else "")
            bar.echo(f"  in-process run {i + 1}: {scenario.duration:g} s sim in {walls[-1]:.2f} s "
                     f"wall, RTF {scenario.duration / walls[-1]:.2f}")
        if i < replays:
            stance_ticks, d = replay_once(cfg, inputs, samples)
            diff = max(diff, d)
            bar.update(bar.done + 1, "")
            bar.echo(f"  replay {i + 1}: median tick "
                     f"{percentile_us(samples['whole'][-len(inputs):], 50):.0f} us")
    bar.close()
    return {"walls": walls, "sim": scenario.duration, "traces": traces, "samples": samples,
            "stance_ticks": stance_ticks, "diff": diff, "cfg": cfg, "inputs": inputs}


def _timed(fn, bucket: dict, key: str):
    """``fn`` with its wall time added to ``bucket[key]``."""
    clock = time.perf_counter

    def wrapper(*args, **kwargs):
        start = clock()
        try:
            return fn(*args, **kwargs)
        finally:
            bucket[key] += clock() - start
    return wrapper


def replay_once(cfg, inputs, samples: dict[str, list[float]]) -> tuple[int, float]:
    """Feed ``inputs`` to a fresh controller with its pieces timed; appends per-tick
    durations [s] to ``samples`` (NaN where a piece did not run). Returns the number of
    stance ticks and the largest torque difference to the recorded run."""
    from wheelleg_control.whole_body_controller import WholeBodyController

    ctl = WholeBodyController(cfg.controller, RobotModel.from_file(cfg.urdf))
    bucket = dict.fromkeys(REPLAY_KEYS, 0.0)
    calls = {"qp": 0}
    ctl.estimator.update = _timed(ctl.estimator.update, bucket, "estimator")
    ctl.body_model.update = _timed(ctl.body_model.update, bucket, "pinocchio")
    ctl.wrench_law.wrench = _timed(ctl.wrench_law.wrench, bucket, "wrench")
    solve = _timed(ctl.qp.solve, bucket, "qp")

    def qp_solve(b):
        calls["qp"] += 1
        result = solve(b)
        bucket["proxqp"] += result.solve_time
        return result
    ctl.qp.solve = qp_solve
    ctl.leg_model.torques = _timed(ctl.leg_model.torques, bucket, "legs")
    clock = time.perf_counter
    diff, stance_ticks = 0.0, 0
    for m, ref, torques in inputs:
        for k in REPLAY_KEYS:
            bucket[k] = 0.0
        calls["qp"] = 0
        start = clock()
        out = ctl.update(m, ref)
        whole = clock() - start
        diff = max(diff, float(np.max(np.abs(out.torques - torques))))
        stance = calls["qp"] > 0
        stance_ticks += stance
        for k in ("estimator", "pinocchio", "wrench"):
            samples[k].append(bucket[k])
        for k in ("qp", "proxqp", "legs"):
            samples[k].append(bucket[k] if stance else np.nan)
        parts = bucket["estimator"] + bucket["wrench"] + bucket["qp"] + bucket["legs"]
        samples["rest"].append(whole - parts)
        samples["whole"].append(whole)
    return stance_ticks, diff


def profile_replay(cfg, inputs, top: int) -> None:
    """One uninstrumented replay under cProfile; prints the ``top`` functions by own time."""
    import cProfile
    import pstats

    from wheelleg_control.whole_body_controller import WholeBodyController

    ctl = WholeBodyController(cfg.controller, RobotModel.from_file(cfg.urdf))
    profiler = cProfile.Profile()
    profiler.enable()
    for m, ref, _ in inputs:
        ctl.update(m, ref)
    profiler.disable()
    stats = pstats.Stats(profiler, stream=sys.stdout)
    stats.strip_dirs().sort_stats("tottime").print_stats(top)


def split_rows(samples: dict[str, list[float]], groups: dict[str, int]) -> list[list[str]]:
    """Per piece: n, median, p99, mean (where it ran), share of the mean whole tick (over
    all ticks), range of the medians of the ``groups[key]`` replays/runs."""
    mean_tick = float(np.mean(samples["whole"]))
    rows = []
    for key, label in PIECES:
        values = np.asarray(samples[key], dtype=float)
        ran = values[~np.isnan(values)]
        share = "" if key == "tick_cost" else f"{100 * np.nansum(values) / len(values) / mean_tick:.0f}%"
        medians = [float(np.nanmedian(g)) * 1e6 for g in np.array_split(values, groups[key])]
        rows.append([label, str(len(ran)), f"{percentile_us(ran, 50):.1f}",
                     f"{percentile_us(ran, 99):.1f}", f"{float(np.mean(ran)) * 1e6:.1f}", share,
                     f"{min(medians):.1f}-{max(medians):.1f}"])
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Controller benchmark: whole-body controller tick cost (estimator / "
                    "Eq. 12 / QP / Eq. 15) and the in-process real-time factor of the "
                    "paper's 9 s scenario. Prints one table. The node graph over DDS: "
                    "scripts/bench_graph.py.")
    parser.add_argument("--quick", action="store_true",
                        help="smoke run (~5 s): 2 s of the scenario, 1 run each")
    parser.add_argument("--runs", type=int, default=None,
                        help="in-process runs of the scenario (default 3; quick 1)")
    parser.add_argument("--replays", type=int, default=None,
                        help="instrumented replays of run 1's inputs (default 3; quick 1)")
    parser.add_argument("--duration", type=float, default=None,
                        help="sim time of every run [s] (default: the scenario's, 9 s; "
                             "quick 2 s: no jump)")
    parser.add_argument("--profile", type=int, default=0, metavar="N",
                        help="also profile one more replay (cProfile) and print its N "
                             "functions of most own time (default 0: no profile)")
    args = parser.parse_args(argv)
    runs = max(1, args.runs if args.runs is not None else (1 if args.quick else 3))
    replays = max(1, args.replays if args.replays is not None else (1 if args.quick else 3))
    duration = args.duration or (2.0 if args.quick else None)

    print(machine_line(), flush=True)
    started = time.monotonic()
    res = in_process(runs, replays, duration)
    walls, sim_s, traces, inputs, cfg = (res["walls"], res["sim"], res["traces"],
                                         res["inputs"], res["cfg"])
    samples, stance_ticks, diff = res["samples"], res["stance_ticks"], res["diff"]
    samples["tick_cost"] = [c for tr in traces for c in tr.columns["tick_cost"]]
    trace = traces[0]
    jumps = [text for _, kind, text in trace.events if kind == "jump"]
    z_min = float(np.min(trace.columns["z"]))
    qp_fail = int(np.sum(~np.asarray(trace.columns["qp_ok"])))
    controller_s = [float(np.sum(tr.columns["tick_cost"])) for tr in traces]

    ticks = len(inputs)
    rtf = [sim_s / w for w in walls]
    share = [100 * c / w for c, w in zip(controller_s, walls)]
    rows = split_rows(samples, {**dict.fromkeys(samples, replays), "tick_cost": runs})
    rows.append([f"in-process loop, {sim_s:g} s scenario: real-time factor", str(runs),
                 f"{statistics.median(rtf):.2f}", "", "", "", f"{min(rtf):.2f}-{max(rtf):.2f}"])
    per_tick = [1e6 * w / ticks for w in walls]
    rows.append(["in-process loop: wall us per control period", str(runs),
                 f"{statistics.median(per_tick):.0f}", "", "", "",
                 f"{min(per_tick):.0f}-{max(per_tick):.0f}"])
    rows.append(["in-process loop: controller ticks' share of wall [%]", str(runs),
                 f"{statistics.median(share):.0f}", "", "", "",
                 f"{min(share):.0f}-{max(share):.0f}"])
    print()
    print(f"bench_control: WholeBodyController.update at 500 Hz on the {ticks} ticks of the "
          f"{sim_s:g} s scenario ({stance_ticks} stance, {ticks - stance_ticks} flight) x "
          f"{replays} replay(s), n = ticks, share = of the mean instrumented tick, range = of "
          "the replays'/runs' medians;")
    print(f"in-process loop (simulator + planner + controller cores, no DDS) x {runs} run(s)")
    print(format_table(TABLE_HEADER, rows))
    accepted = sum("accepted" in text for text in jumps)
    print(f"checks: replayed torques {'identical to the run' if diff == 0.0 else f'within {diff:.2g} N m of the run'}; "
          f"in-process run 1: {accepted}/{len(jumps)} jumps accepted, torso z min {z_min:.2f} m, "
          f"{qp_fail} QP failures")
    if args.profile:
        print()
        print(f"profile of one more replay (cProfile; own time, {args.profile} largest):")
        profile_replay(cfg, inputs, args.profile)
    print(f"(total {time.monotonic() - started:.0f} s; load average {os.getloadavg()[0]:.2f} "
          "(1 min) at the end)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
