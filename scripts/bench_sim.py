#!/usr/bin/env python3
"""Benchmark of the simulator: the PyBullet core's step cost and the lockstep round trip.

(a) Core: ``SimWorld(SimConfig.from_files(), urdf_path())`` held by a joint PD computed
    here (gains of config/joint_hold.yaml, hips/knees at their start angles, wheels
    damped), torques applied every 2 physics steps (500 Hz control at 1 kHz physics).
    Timed per call with perf_counter: ``step(2)`` (reported per physics step) and
    ``state()``; ``--repeats`` repeats of ``--steps`` physics steps from ``reset()``.
    Median and p99 over all calls of all repeats, and the range of the repeats' medians.
(b) Lockstep over DDS: ``wheelleg_sim.ros.sim_node`` (config/sim.yaml, ``duration``) and
    ``wheelleg_control.ros.joint_hold_node`` (config/joint_hold.yaml, sim time) as
    subprocesses in a ROS_DOMAIN_ID of their own with LOCALHOST discovery, at each
    control rate of ``--rates`` (``-p control_rate:=R``). From the first /clock with
    sim time > 0 (a subscriber in this process, dropped once it has seen it, so as not
    to load the 2 cores) to the simulator's "reached duration" log line (its wall
    stamp): control periods per wall second (steps/s), real-time factor (sim s / wall
    s), wall time per control period. Median of ``--runs`` runs per rate, rates
    interleaved; ``--observed-runs`` more runs keep the subscriber and time the last
    /clock instead (the observer's effect).

Speed is measured, not asserted: this prints figures; it checks nothing.

Usage: .venv/bin/python scripts/bench_sim.py [--quick] [--repeats N] [--steps N]
           [--runs N] [--observed-runs N] [--duration S] [--rates 500,1000]
           [--domain-id N] [--skip-dds] [--keep DIR]
"""

from __future__ import annotations

import argparse
import os
import platform
import random
import re
import statistics
import struct
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from wheelleg_common.progress import Progress  # one updating line on a terminal

ROOT = Path(__file__).resolve().parents[1]
SIM_MODULE = "wheelleg_sim.ros.sim_node"
HOLD_MODULE = "wheelleg_control.ros.joint_hold_node"
LOCKSTEP_WARNING = "no joint command for"  # the simulator's lockstep time-out warning


# -- shared helpers (bench_control.py and bench_graph.py import these) -------------------

def machine_line() -> str:
    """nproc, CPU model, load average, Python: where the figures were measured."""
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()
    return (f"machine: nproc {os.cpu_count()}, {model}; load average {load[0]:.2f} "
            f"(1 min) at start; Python {platform.python_version()}")


def percentile_us(values_s: list[float] | np.ndarray, q: float) -> float:
    """The q-th percentile of durations given in seconds, in µs."""
    return float(np.percentile(np.asarray(values_s), q)) * 1e6


def pick_domain(requested: int | None) -> int:
    """ROS_DOMAIN_ID for this run: the requested one, else random in 201-232 (the tests
    draw from 20-200), set in os.environ with LOCALHOST discovery for every child."""
    domain = requested if requested is not None else random.randint(201, 232)
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return domain


#: The ClockWatch's node name (a lockstep peer of the runs it times).
PEER = "bench_clock_watch"


class ClockWatch:
    """Times a lockstep run from /clock, seen by a subscriber in this process.

    Start: the first /clock with sim time > 0 (before the first command the simulator
    republishes the state of t = 0). End: with ``observe=True`` the last /clock
    received; by default the subscription is dropped once the start is seen, so that
    this process takes no CPU from the nodes on a 2-core machine, and the end is the
    wall time stamp of the simulator's log line "reached duration" (logged right after
    its last step and /clock). Wall times are time.time() (the log's clock).

    The watch is a lockstep peer (:data:`PEER`, for the simulator's ``lockstep_peers``)
    that reports "done" with its first /clock: sim time does not start before it listens.
    """

    def __init__(self) -> None:
        from wheelleg_testing.support import RosClient

        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from std_msgs.msg import Header

        from wheelleg_common.lockstep import PROGRESS_TOPIC

        self.client = RosClient(PEER)
        self.samples: list[tuple[int, float]] = []  # (sim time [ns], wall time [s])
        self._sub = None
        self._progress = self.client.node.create_publisher(
            Header, PROGRESS_TOPIC, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))

    def subscribe(self) -> None:
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        self.unsubscribe()
        self.samples = []
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        # raw CDR: no deserialization in the callback (it runs 500-1000 times a second)
        self._sub = self.client.node.create_subscription(Clock, "/clock", self._on_clock,
                                                         qos, raw=True)

    def unsubscribe(self) -> None:
        if self._sub is not None:
            self.client.node.destroy_subscription(self._sub)
            self._sub = None

    def _on_clock(self, data: bytes) -> None:
        wall = time.time()
        little = data[1] == 1  # CDR encapsulation: 0x0001 = little endian
        sec, nsec = struct.unpack("<iI" if little else ">iI", data[4:12])
        if not self.samples:  # listening: the run need not wait for this peer
            from builtin_interfaces.msg import Time
            from std_msgs.msg import Header

            from wheelleg_common.lockstep import DONE_SEC

            self._progress.publish(Header(frame_id=f"/{PEER}", stamp=Time(sec=DONE_SEC)))
        self.samples.append((sec * 1_000_000_000 + nsec, wall))

    def spin_until(self, condition, timeout: float, what: str) -> None:
        self.client.spin_until(condition, timeout, what)

    def drain(self, seconds: float = 0.3) -> None:
        """Spin a little longer for messages still on their way."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.client.executor.spin_once(timeout_sec=0.05)

    def wait_first_clock(self, sim, timeout: float = 60.0) -> None:
        """Until /clock arrives here (t = 0, republished until the first command)."""
        self.spin_until(lambda: bool(self.samples) or sim.proc.poll() is not None,
                        timeout, "the simulator's first /clock")
        if not self.samples:
            raise RuntimeError(f"simulator exited ({sim.proc.returncode}):\n"
                               f"{sim.output()[-2000:]}")

    def measure(self, sim, timeout: float, observe: bool = False) -> dict[str, float]:
        """Wait for the simulator to exit; (sim s, wall s) of the run, see the class."""
        self.spin_until(lambda: any(t > 0 for t, _ in self.samples) or sim.proc.poll() is not None,
                        timeout, "the first control step")
        deadline = time.monotonic() + timeout
        if observe:
            self.spin_until(lambda: sim.proc.poll() is not None, timeout,
                            "the simulator to reach its duration")
            self.drain()
        else:
            self.unsubscribe()
            while sim.proc.poll() is None:
                if time.monotonic() > deadline:
                    raise TimeoutError(f"the simulator did not finish within {timeout:g} s")
                time.sleep(0.05)
        if sim.proc.returncode != 0:
            raise RuntimeError(f"simulator exited {sim.proc.returncode}:\n{sim.output()[-2000:]}")
        moving = [s for s in self.samples if s[0] > 0]
        if not moving:
            raise RuntimeError("no /clock with sim time > 0 was received")
        t0, w0 = moving[0]
        match = re.search(r"\[(\d+\.\d+)\] \[[^]]*simulator\]: reached duration (\S+) s",
                          sim.output())
        if observe:
            t1, w1 = moving[-1]
        elif match:
            t1, w1 = round(float(match.group(2)) * 1e9), float(match.group(1))
        else:
            raise RuntimeError("no 'reached duration' line in the simulator's log")
        sim_s, wall_s = (t1 - t0) * 1e-9, w1 - w0
        return {"sim": sim_s, "wall": wall_s, "rtf": sim_s / wall_s,
                "timeouts": sim.output().count(LOCKSTEP_WARNING)}

    def close(self) -> None:
        self.unsubscribe()
        self.client.close()


def stop_all(nodes) -> None:
    """SIGINT to each node still running, in reverse start order (SIGKILL after 10 s)."""
    for node in reversed(nodes):
        node.stop()


def wait_for_line(node, text: str, timeout: float, watch: ClockWatch | None = None) -> None:
    """Until ``text`` is in the node's output (spinning ``watch`` meanwhile)."""
    deadline = time.monotonic() + timeout
    while text not in node.output():
        if node.proc.poll() is not None:
            raise RuntimeError(f"{node.module} exited ({node.proc.returncode}) before "
                               f"'{text}':\n{node.output()[-2000:]}")
        if time.monotonic() > deadline:
            raise TimeoutError(f"no '{text}' from {node.module} within {timeout:g} s")
        if watch is not None:
            watch.drain(0.1)
        else:
            time.sleep(0.1)


def format_table(header: list[str], rows: list[list[str]]) -> str:
    """A plain text table, first column left-aligned, the others right-aligned."""
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    def line(cells):
        return "  ".join(str(c).ljust(w) if i == 0 else str(c).rjust(w)
                         for i, (c, w) in enumerate(zip(cells, widths)))
    return "\n".join([line(header), "  ".join("-" * w for w in widths), *map(line, rows)])


# -- (a) the simulator core ---------------------------------------------------------------

def bench_core(repeats: int, steps: int) -> dict[str, list[np.ndarray]]:
    """Per-call durations [s] of step(2) (per physics step), state() and the PD, per repeat."""
    from wheelleg_common.joints import JOINT_NAMES
    from wheelleg_common.params import config_dir, read_params_file
    from wheelleg_description.files import urdf_path
    from wheelleg_sim.world import SimConfig, SimWorld

    gains = read_params_file(config_dir() / "joint_hold.yaml", "joint_hold")
    kp, kd, wheel_kd = float(gains["kp"]), float(gains["kd"]), float(gains["wheel_kd"])
    wheel = np.array([n.endswith("_wheel") for n in JOINT_NAMES])
    per_tick = 2  # physics steps per control period: 500 Hz control at 1 kHz physics
    clock = time.perf_counter
    out: dict[str, list[np.ndarray]] = {"step": [], "state": [], "pd": []}
    world = SimWorld(SimConfig.from_files(), str(urdf_path()))
    try:
        for rep in range(repeats + 1):  # repeat 0: warm-up, not counted
            world.reset()
            q_ref = world.state().q.copy()
            ticks = steps // per_tick if rep else 100
            t_step, t_state, t_pd = (np.empty(ticks) for _ in range(3))
            state = world.state()
            for k in range(ticks):
                a = clock()
                tau = kp * (q_ref - state.q) - kd * state.dq
                tau[wheel] = -wheel_kd * state.dq[wheel]
                world.apply_torques(tau)
                b = clock()
                world.step(per_tick)
                c = clock()
                state = world.state()
                d = clock()
                t_pd[k], t_step[k], t_state[k] = b - a, (c - b) / per_tick, d - c
            if rep:
                out["step"].append(t_step)
                out["state"].append(t_state)
                out["pd"].append(t_pd)
    finally:
        world.close()
    return out


def core_rows(core: dict[str, list[np.ndarray]]) -> list[list[str]]:
    """[label, n, median, p99, range of the repeats' medians] per timed call, in µs."""
    labels = {"step": "SimWorld.step(2), per physics step [us]", "state": "SimWorld.state() [us]",
              "pd": "PD hold + apply_torques() [us]"}
    rows = []
    for key, label in labels.items():
        pooled = np.concatenate(core[key])
        medians = [float(np.median(r)) * 1e6 for r in core[key]]
        rows.append([label, str(len(pooled)), f"{percentile_us(pooled, 50):.1f}",
                     f"{percentile_us(pooled, 99):.1f}", f"{min(medians):.1f}-{max(medians):.1f}"])
    period = sum(np.concatenate(core[k]) * (2 if k == "step" else 1) for k in labels)
    medians = [float(np.median(sum(core[k][i] * (2 if k == "step" else 1) for k in labels))) * 1e6
               for i in range(len(core["step"]))]
    rows.append(["core control period: 2 steps + state + PD [us]", str(len(period)),
                 f"{percentile_us(period, 50):.1f}", f"{percentile_us(period, 99):.1f}",
                 f"{min(medians):.1f}-{max(medians):.1f}"])
    return rows


# -- (b) lockstep over DDS ----------------------------------------------------------------

def lockstep_run(watch: ClockWatch, rate: float, duration: float, logdir: Path,
                 tag: str, observe: bool) -> dict[str, float]:
    """One simulator + joint-hold run, timed by ``watch``."""
    from wheelleg_testing.support import NodeProcess, project_params

    env = dict(os.environ)
    sim_args = [*project_params("sim.yaml"), "-p", f"duration:={duration}",
                "-p", f"control_rate:={rate}", "-p", "real_time_factor:=0.0"]
    hold_args = [*project_params("joint_hold.yaml"), "-p", "use_sim_time:=true"]
    nodes = []
    watch.subscribe()
    try:
        sim = NodeProcess(SIM_MODULE, sim_args, logdir / f"{tag}_simulator.log", env)
        nodes.append(sim)
        # sim time starts with the first command: start the controller once /clock
        # reaches this process, so that the watch sees the first step
        watch.wait_first_clock(sim)
        nodes.append(NodeProcess(HOLD_MODULE, hold_args, logdir / f"{tag}_joint_hold.log", env))
        result = watch.measure(sim, 60.0 + 20.0 * duration, observe)
    finally:
        stop_all(nodes)
        watch.unsubscribe()
    result["steps_per_s"] = result["sim"] * rate / result["wall"]
    return result


def run_rows(prefix: str, runs: list[dict[str, float]], rate: float,
             rtf_only: bool = False) -> list[list[str]]:
    """[label, n, median, "", range] rows of steps/s, RTF and wall µs per control period."""
    figures = [("steps/s (control periods per wall s)", [r["steps_per_s"] for r in runs], "{:.0f}"),
               ("real-time factor", [r["rtf"] for r in runs], "{:.2f}"),
               ("wall us per control period", [1e6 * r["wall"] / (r["sim"] * rate) for r in runs],
                "{:.0f}")]
    if rtf_only:
        figures = figures[1:2]
    return [[f"{prefix}: {name}", str(len(values)), fmt.format(statistics.median(values)), "",
             f"{fmt.format(min(values))}-{fmt.format(max(values))}"]
            for name, values, fmt in figures]


def lockstep_rows(results: dict[tuple[float, bool], list[dict[str, float]]]) -> list[list[str]]:
    """Rows per control rate: medians over the runs; observed runs: RTF only."""
    rows = []
    for (rate, observed), runs in results.items():
        prefix = f"lockstep {rate:g} Hz" + (", /clock observed" if observed else "")
        rows += run_rows(prefix, runs, rate, rtf_only=observed)
    plain = {rate: runs for (rate, observed), runs in results.items() if not observed}
    if len(plain) == 2:  # side by side, same run of this script
        (low, a), (high, b) = sorted(plain.items())
        ratio = (statistics.median(r["steps_per_s"] for r in b)
                 / statistics.median(r["steps_per_s"] for r in a))
        rows.append([f"lockstep steps/s ratio {high:g} Hz / {low:g} Hz", "", f"{ratio:.2f}",
                     "", ""])
    return rows


TABLE_HEADER = ["measurement", "n", "median", "p99", "range"]
OBSERVED_NOTE = ("', /clock observed': runs where this process also takes every /clock (a "
                 "third busy process on 2 cores) and times the last one")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Simulator benchmark: SimWorld step/state cost and the lockstep "
                    "round trip over DDS (sim_node + joint_hold_node). Prints one table.")
    parser.add_argument("--quick", action="store_true",
                        help="smoke run (~15 s): 5 x 1000 steps, 1 run x 2 s sim per rate")
    parser.add_argument("--repeats", type=int, default=None,
                        help="core repeats (default 10; quick 5)")
    parser.add_argument("--steps", type=int, default=1000,
                        help="physics steps per core repeat (default 1000)")
    parser.add_argument("--runs", type=int, default=None,
                        help="DDS runs per control rate (default 3; quick 1)")
    parser.add_argument("--observed-runs", type=int, default=None,
                        help="extra DDS runs per rate with /clock taken by this process "
                             "throughout (default 1; quick 0)")
    parser.add_argument("--duration", type=float, default=None,
                        help="sim time of each DDS run [s] (default 5; quick 2)")
    parser.add_argument("--rates", default="500,1000",
                        help="control rates of the DDS runs [Hz] (default 500,1000)")
    parser.add_argument("--domain-id", type=int, default=None,
                        help="ROS_DOMAIN_ID of the DDS runs (default: random in 201-232)")
    parser.add_argument("--skip-dds", action="store_true", help="core benchmark only")
    parser.add_argument("--keep", type=Path, default=None,
                        help="keep the nodes' logs in this directory (default: a temp dir)")
    args = parser.parse_args(argv)
    repeats = args.repeats if args.repeats is not None else (5 if args.quick else 10)
    runs = args.runs if args.runs is not None else (1 if args.quick else 3)
    observed_runs = (args.observed_runs if args.observed_runs is not None
                     else (0 if args.quick else 1))
    duration = args.duration or (2.0 if args.quick else 5.0)
    rates = [float(r) for r in args.rates.split(",") if r]

    print(machine_line(), flush=True)
    started = time.monotonic()
    core = bench_core(max(repeats, 1), args.steps)
    results: dict[tuple[float, bool], list[dict[str, float]]] = {}
    if not args.skip_dds:
        domain = pick_domain(args.domain_id)
        print(f"lockstep runs: ROS_DOMAIN_ID={domain}, discovery LOCALHOST, "
              f"{runs} (+{observed_runs} observed) run(s) x {duration:g} s sim per rate",
              flush=True)
        tmp = None if args.keep else tempfile.TemporaryDirectory(prefix="bench_sim_")
        logdir = args.keep or Path(tmp.name)
        logdir.mkdir(parents=True, exist_ok=True)
        watch = ClockWatch()
        bar = Progress("bench_sim lockstep", total=(runs + observed_runs) * len(rates),
                       unit="runs")
        try:
            # rates interleaved, observed run(s) in the middle: a drift of the
            # machine's load touches every row alike
            schedule = [False] * runs
            schedule[runs // 2:runs // 2] = [True] * observed_runs
            for i, observe in enumerate(schedule):
                for rate in rates:
                    bar.update(text=f"{rate:g} Hz run {i + 1}", force=True)
                    r = lockstep_run(watch, rate, duration, logdir, f"{rate:g}Hz_{i}", observe)
                    bar.update(bar.done + 1)
                    bar.echo(f"  {rate:g} Hz run {i + 1}{' (observed)' if observe else ''}: "
                             f"{r['steps_per_s']:.0f} steps/s, RTF {r['rtf']:.2f} "
                             f"({r['sim']:.2f} s sim in {r['wall']:.2f} s wall, "
                             f"{r['timeouts']} lockstep time-outs)")
                    results.setdefault((rate, observe), []).append(r)
        finally:
            bar.close()
            watch.close()
            if tmp is not None:
                tmp.cleanup()
        results = {(rate, obs): results[(rate, obs)] for rate in rates for obs in (False, True)
                   if (rate, obs) in results}

    rows = core_rows(core) + lockstep_rows(results)
    print()
    print(f"bench_sim: SimWorld core (joint PD hold, torques every 2 physics steps = 500 Hz "
          f"control, {repeats} repeats x {args.steps} physics steps after reset, n = calls, "
          "range = of the repeats' medians)")
    if results:
        print(f"and lockstep over DDS (sim_node + joint_hold_node, {duration:g} s sim per run, "
              "first /clock > 0 to the simulator's 'reached duration'; n = runs, range = "
              "min-max)")
    print(format_table(TABLE_HEADER, rows))
    if results:
        timeouts = sum(r["timeouts"] for runs in results.values() for r in runs)
        print(f"lockstep time-out warnings in the simulator logs: {timeouts}")
        if observed_runs:
            print(OBSERVED_NOTE)
    print(f"(total {time.monotonic() - started:.0f} s; load average {os.getloadavg()[0]:.2f} "
          "(1 min) at the end)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
