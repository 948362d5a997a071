#!/usr/bin/env python3
"""Benchmark of the node graph against the bare rclpy lockstep floor, side by side.

(a) Floors: two processes of this script, EventsExecutor, reliable QoS: one publishes
    /clock, joint_states (6 joints) and imu/data each period and waits for the answer,
    the other answers each joint state with one JointState of its stamp. Nothing else:
    the least a lockstep exchange of these messages costs in rclpy over DDS here. And
    the one-process floor: the same two nodes in one process on one EventsExecutor (the
    answer computed in the publisher's thread), what composition can reach.
(b) The graph as scripts/start.sh runs it in lockstep: recorder (on, to a temporary
    bag), planner, simulator (``-p control_rate:=R``), scenario player, then the
    whole-body controller once the player logs "ready: planner matched" (all at normal
    priority, the controller and the player without sim time, as start.sh starts them);
    and composed (``start.sh --compose``): recorder, planner and scenario player, then
    the simulator and the controller in one wheelleg_container; on the paper's
    scenario (config/scenario.yaml), in a ROS_DOMAIN_ID of its own with LOCALHOST
    discovery. Timed from the first /clock with sim time > 0 to the simulator's
    "reached duration" log line (bench_sim.ClockWatch). Each node's CPU time (user +
    system, /proc/<pid>/stat, sampled every 50 ms) over that window, per control period:
    where the time goes, per process.
(c) Optionally (``--free-running``) both layouts free-running at each rate (planner,
    player and recorder at nice 19, as start.sh runs them): the simulator's deadline
    summary line (fresh / late / safe periods, command age).
(d) Optionally (``--hogs N``) everything beside N busy-loop processes (``while :; do
    :; done``, nice 0), started before the first case and stopped after the last.

Printed: wall time per control period, its multiple of the floor (same run of this
script), real-time factor; per-process CPU per period. Speed is measured, not asserted:
this checks nothing.

Usage: .venv/bin/python scripts/bench_graph.py [--quick] [--runs N] [--rates 500,1000]
           [--duration S] [--no-record] [--free-running] [--hogs N] [--layouts L]
           [--domain-id N] [--keep DIR]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from wheelleg_common.progress import Progress  # noqa: E402  (one updating line on a terminal)
from bench_sim import (  # noqa: E402  (the shared helpers of the sibling benchmark)
    PEER, ROOT, ClockWatch, format_table, machine_line, pick_domain, stop_all, wait_for_line,
)

NAMES = [f"{side}_{joint}" for side in ("left", "right") for joint in ("hip", "knee", "wheel")]
TICKS_PER_S = os.sysconf("SC_CLK_TCK")


# -- (a) the floor --------------------------------------------------------------------------

def floor_sim_endpoints(node, qos) -> tuple[tuple, list[bool]]:
    """The floor simulator's endpoints on ``node``: the /clock, joint_states and imu/data
    publishers, and a flag that joint_commands sets (``answered[0]``)."""
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState

    publishers = (node.create_publisher(Clock, "/clock", qos),
                  node.create_publisher(JointState, "joint_states", qos),
                  node.create_publisher(Imu, "imu/data", qos))
    answered = [False]
    node.create_subscription(JointState, "joint_commands",
                             lambda _m: answered.__setitem__(0, True), qos)
    return publishers, answered


def floor_periods(executor, publishers, answered: list[bool], periods: int,
                  period_ns: int) -> None:
    """The timed floor loop: per period, /clock, joint_states and imu/data out
    (``publishers`` in that order), then spin until the answer came (``answered[0]``);
    prints "start" before and "floor <periods> <wall s>" after."""
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState

    pub_clock, pub_state, pub_imu = publishers
    print("start", flush=True)
    state, imu, clock = JointState(), Imu(), Clock()
    state.name = NAMES
    start = time.perf_counter()
    for k in range(periods):
        sec, nsec = divmod(k * period_ns, 1_000_000_000)
        for stamp in (clock.clock, state.header.stamp, imu.header.stamp):
            stamp.sec, stamp.nanosec = sec, nsec
        state.position = [0.1 * k] * 6
        state.velocity = [0.2] * 6
        state.effort = [0.3] * 6
        answered[0] = False
        pub_clock.publish(clock)
        pub_state.publish(state)
        pub_imu.publish(imu)
        while not answered[0]:
            executor.spin_once(timeout_sec=1.0)
    wall = time.perf_counter() - start
    print(f"floor {periods} {wall:.6f}", flush=True)


def floor_sim(periods: int, period_ns: int) -> None:
    """Floor process 1: publish /clock + joint_states + imu/data, wait for the answer."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    rclpy.init()
    node = rclpy.create_node("floor_sim")
    publishers, answered = floor_sim_endpoints(node, qos)
    pub_state = publishers[1]
    executor = EventsExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + 30.0
    while pub_state.get_subscription_count() == 0 or node.count_publishers("joint_commands") == 0:
        if time.monotonic() > deadline:
            sys.exit("floor: the answerer did not match within 30 s")
        executor.spin_once(timeout_sec=0.05)
    time.sleep(0.5)  # discovery settles
    floor_periods(executor, publishers, answered, periods, period_ns)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()


def answer_states(node, qos) -> None:
    """The floor's controller on ``node``: each joint_states answered at once by a
    joint_commands of its stamp (zero efforts); imu/data subscribed and dropped."""
    from sensor_msgs.msg import Imu, JointState

    pub = node.create_publisher(JointState, "joint_commands", qos)

    def on_state(msg: JointState) -> None:
        out = JointState()
        out.header.stamp = msg.header.stamp
        out.name = NAMES
        out.effort = [0.0] * 6
        pub.publish(out)

    node.create_subscription(JointState, "joint_states", on_state, qos)
    node.create_subscription(Imu, "imu/data", lambda _m: None, qos)


def floor_answer() -> None:
    """Floor process 2: answer each joint state with a JointState of its stamp."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    rclpy.init()
    node = rclpy.create_node("floor_answer")
    answer_states(node, qos)
    executor = EventsExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


def floor_one_process(periods: int, period_ns: int) -> None:
    """The one-process floor: the floor's two nodes in this process, one EventsExecutor:
    the answer is computed inside the publisher's spin, in the same thread."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    rclpy.init()
    sim, answerer = rclpy.create_node("floor_sim"), rclpy.create_node("floor_answer")
    publishers, answered = floor_sim_endpoints(sim, qos)
    answer_states(answerer, qos)
    executor = EventsExecutor()
    executor.add_node(sim)
    executor.add_node(answerer)
    end = time.monotonic() + 0.5  # discovery settles
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    floor_periods(executor, publishers, answered, periods, period_ns)
    executor.shutdown()
    rclpy.try_shutdown()


def floor_one_run(periods: int, period_ns: int) -> dict[str, float]:
    """One run of the one-process floor in a subprocess: wall and CPU per period [s]."""
    proc = subprocess.Popen([sys.executable, __file__, "--floor-one", str(periods),
                             str(period_ns)], env=dict(os.environ), stdout=subprocess.PIPE,
                            text=True)
    if proc.stdout.readline().strip() != "start":
        raise RuntimeError("one-process floor: did not start")
    cpu = CpuMeter({"floor": proc.pid})
    while proc.poll() is None:
        cpu.sample()
        time.sleep(0.05)
    fields = proc.stdout.read().split()
    if len(fields) != 3 or fields[0] != "floor":
        raise RuntimeError(f"one-process floor failed: {fields!r}")
    return {"period": float(fields[2]) / periods,
            "cpu": {k: v / periods for k, v in cpu.totals().items()}}


def floor_run(periods: int, period_ns: int) -> dict[str, float]:
    """One floor run in two subprocesses: wall per period [s] and CPU per period [s]."""
    env = dict(os.environ)
    answer = subprocess.Popen([sys.executable, __file__, "--floor-answer"], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        sim = subprocess.Popen([sys.executable, __file__, "--floor-sim", str(periods),
                                str(period_ns)], env=env, stdout=subprocess.PIPE, text=True)
        if sim.stdout.readline().strip() != "start":  # matched: the timed loop begins
            raise RuntimeError("floor: the publisher did not start")
        cpu = CpuMeter({"floor sim": sim.pid, "floor answer": answer.pid})
        while sim.poll() is None:
            cpu.sample()
            time.sleep(0.05)
        out = sim.stdout.read()
    finally:
        answer.send_signal(2)
        answer.wait(10)
    fields = out.split()
    if len(fields) != 3 or fields[0] != "floor":
        raise RuntimeError(f"floor run failed: {out!r}")
    wall = float(fields[2])
    return {"period": wall / periods, "cpu": {k: v / periods for k, v in cpu.totals().items()}}


# -- CPU per process ----------------------------------------------------------------------------

class CpuMeter:
    """User + system CPU seconds of processes since construction (/proc/<pid>/stat)."""

    def __init__(self, pids: dict[str, int]) -> None:
        self.pids = pids
        self.start = {name: _cpu_seconds(pid) for name, pid in pids.items()}
        self.last = dict(self.start)

    def sample(self) -> None:
        for name, pid in self.pids.items():
            value = _cpu_seconds(pid)
            if value is not None:
                self.last[name] = value

    def totals(self) -> dict[str, float]:
        return {name: (self.last[name] or 0.0) - (self.start[name] or 0.0) for name in self.pids}


def _cpu_seconds(pid: int) -> float | None:
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / TICKS_PER_S  # utime, stime


# -- (b), (c) the graph ---------------------------------------------------------------------

def graph_run(watch: ClockWatch, rate: float, duration: float, record: bool, lockstep: bool,
              logdir: Path, tag: str, composed: bool = False, camera: bool = False) -> dict:
    """The start.sh graph at ``rate`` (``composed``: the simulator and the controller in
    one wheelleg_container, as ``start.sh --compose``; ``camera``: the simulator's depth
    camera on, config/sim.yaml camera.*); timed by ``watch``; CPU per process (composed:
    the container's in the simulator's column)."""
    from wheelleg_testing.support import NodeProcess

    env = dict(os.environ)
    cfg = ROOT / "config"
    shared = ["--params-file", str(cfg / "robot.yaml")]
    sim_time = ["-p", "use_sim_time:=true"]
    nodes: dict[str, object] = {}
    background = not lockstep  # as start.sh: free-running, the rest at nice 19

    def start(module: str, name: str, *args: str, off_loop: bool = False) -> NodeProcess:
        nodes[name] = NodeProcess(module, [*shared, *args], logdir / f"{tag}_{name}.log", env,
                                  nice=19 if off_loop and background else 0)
        return nodes[name]

    sim_args = ["--params-file", str(cfg / "sim.yaml"), "-p", f"duration:={duration}",
                "-p", f"control_rate:={rate}", "-p", "real_time_factor:=" + ("0.0" if lockstep else "1.0"),
                "-p", f"lockstep:={'true' if lockstep else 'false'}",
                "-p", f"lockstep_peers:=planner,scenario,{PEER}"]
    if camera:
        sim_args += ["-p", "camera.enabled:=true"]
    watch.subscribe()
    try:
        if record:
            recorder = start("wheelleg_bag.ros.recorder_node", "recorder", "--params-file",
                             str(cfg / "recorder.yaml"), "-p", f"output:={logdir / f'{tag}_bag'}",
                             off_loop=True)
            wait_for_line(recorder, "ready: recording", 60.0)
        start("wheelleg_planner.ros.planner_node", "planner",
              "--params-file", str(cfg / "planner.yaml"), *sim_time, off_loop=True)
        if composed:
            player = start("wheelleg_planner.ros.scenario_node", "scenario",
                           "--params-file", str(cfg / "scenario.yaml"), off_loop=True)
            sim = NodeProcess(
                "wheelleg_bringup.container",
                ["--node", "sim", "--ros-args", *shared, *sim_args, "--node", "controller",
                 "--ros-args", *shared, "--params-file", str(cfg / "controller.yaml")],
                logdir / f"{tag}_simulator.log", env, plain=True)
            nodes["simulator"] = sim
            watch.wait_first_clock(sim)
        else:
            sim = start("wheelleg_sim.ros.sim_node", "simulator", *sim_args)
            player = start("wheelleg_planner.ros.scenario_node", "scenario",
                           "--params-file", str(cfg / "scenario.yaml"), off_loop=True)
            watch.wait_first_clock(sim)
            wait_for_line(player, "ready: planner matched", 60.0, watch)
            start("wheelleg_control.ros.controller_node", "controller",
                  "--params-file", str(cfg / "controller.yaml"))
        watch.spin_until(lambda: any(t > 0 for t, _ in watch.samples)
                         or sim.proc.poll() is not None, 60.0, "the first control step")
        cpu = CpuMeter({name: node.proc.pid for name, node in nodes.items()})
        watch.unsubscribe()
        while sim.proc.poll() is None:
            cpu.sample()
            time.sleep(0.05)
        result = watch.measure(sim, 60.0 + 30.0 * duration)
        result["cpu"] = cpu.totals()
        result["deadline"] = next((line.split("]: ", 1)[1] for line in sim.output().splitlines()
                                   if "deadline summary" in line), "no deadline summary")
    finally:
        stop_all(list(nodes.values()))
        watch.unsubscribe()
    result["periods"] = result["sim"] * rate
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Node-graph benchmark: wall time per control period of the lockstep "
                    "graph (recorder on), separate processes and composed, as multiples of "
                    "the bare rclpy lockstep floors (two processes, one process); real-time "
                    "factors, CPU per process, free-running deadlines. Prints tables; "
                    "checks nothing.")
    parser.add_argument("--quick", action="store_true",
                        help="smoke run (~1 min): 2 s of sim time, 1 run, 500 Hz only")
    parser.add_argument("--runs", type=int, default=None, help="runs per case (default 2)")
    parser.add_argument("--rates", default=None,
                        help="control rates of the graph runs [Hz] (default 500,1000)")
    parser.add_argument("--duration", type=float, default=None,
                        help="sim time of every graph run [s] (default: the scenario's, 9 s)")
    parser.add_argument("--no-record", action="store_true", help="graph runs without recorder")
    parser.add_argument("--free-running", action="store_true",
                        help="also the free-running graph at each rate, each layout")
    parser.add_argument("--layouts", default="separate,composed",
                        help="graph layouts: separate (a process per node) and/or composed "
                             "(simulator + controller in one container)")
    parser.add_argument("--camera", action="store_true",
                        help="also each lockstep graph with the depth camera on, beside it")
    parser.add_argument("--hogs", type=int, default=0,
                        help="busy-loop processes running beside every case (default 0)")
    parser.add_argument("--domain-id", type=int, default=None,
                        help="ROS_DOMAIN_ID (default: random in 201-232)")
    parser.add_argument("--keep", type=Path, default=None, help="keep logs and bags here")
    parser.add_argument("--floor-sim", nargs=2, type=int, help=argparse.SUPPRESS)
    parser.add_argument("--floor-answer", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--floor-one", nargs=2, type=int, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.floor_sim:
        floor_sim(*args.floor_sim)
        return 0
    if args.floor_answer:
        floor_answer()
        return 0
    if args.floor_one:
        floor_one_process(*args.floor_one)
        return 0

    from wheelleg_eval.in_process_loop import load_scenario

    runs = args.runs or (1 if args.quick else 2)
    rates = [float(r) for r in (args.rates or ("500" if args.quick else "500,1000")).split(",")]
    layouts = [name.strip() for name in args.layouts.split(",") if name.strip()]
    if not set(layouts) <= {"separate", "composed"} or not layouts:
        parser.error("--layouts: separate and/or composed")
    duration = args.duration or (2.0 if args.quick else load_scenario().duration)
    record = not args.no_record
    print(machine_line(), flush=True)
    domain = pick_domain(args.domain_id)
    print(f"ROS_DOMAIN_ID={domain}, discovery LOCALHOST; {runs} run(s) per case, "
          f"{duration:g} s of sim time, recorder {'on' if record else 'off'}, "
          f"{args.hogs} CPU hog(s) beside", flush=True)
    started = time.monotonic()
    tmp = None if args.keep else tempfile.TemporaryDirectory(prefix="bench_graph_")
    logdir = args.keep or Path(tmp.name)
    logdir.mkdir(parents=True, exist_ok=True)
    floors: list[dict] = []
    floors_one: list[dict] = []
    graphs: dict[tuple[str, float], list[dict]] = {}
    free: dict[tuple[str, float], dict] = {}
    watch = ClockWatch()
    cases = runs * (2 + len(rates) * len(layouts) * (2 if args.camera else 1))
    cases += len(rates) * len(layouts) if args.free_running else 0
    bar = Progress("bench_graph", total=cases, unit="runs")
    hogs = [subprocess.Popen(["sh", "-c", "while :; do :; done"]) for _ in range(args.hogs)]
    try:
        for i in range(runs):  # interleaved: a drift of the machine's load touches all alike
            periods = round(duration * 500)
            bar.update(text=f"floor run {i + 1}", force=True)
            floors.append(floor_run(periods, 2_000_000))
            floors_one.append(floor_one_run(periods, 2_000_000))
            bar.update(bar.done + 2)
            bar.echo(f"  floor run {i + 1}: {floors[-1]['period'] * 1e6:.0f} us per period "
                     f"(two processes), {floors_one[-1]['period'] * 1e6:.0f} us (one process)")
            for rate in rates:
                for layout in layouts:
                    for camera in (False, True) if args.camera else (False,):
                        name = layout + (" + camera" if camera else "")
                        bar.update(text=f"graph {name} {rate:g} Hz run {i + 1}", force=True)
                        r = graph_run(watch, rate, duration, record, True, logdir,
                                      f"{layout}_{rate:g}Hz_{i}{'_camera' if camera else ''}",
                                      composed=layout == "composed", camera=camera)
                        graphs.setdefault((name, rate), []).append(r)
                        bar.update(bar.done + 1)
                        bar.echo(f"  graph {name} {rate:g} Hz run {i + 1}: "
                                 f"{r['wall'] / r['periods'] * 1e6:.0f} us per period, "
                                 f"RTF {r['rtf']:.2f} ({r['timeouts']} lockstep time-outs)")
        if args.free_running:
            for rate in rates:
                for layout in layouts:
                    bar.update(text=f"free-running {layout} {rate:g} Hz", force=True)
                    free[(layout, rate)] = graph_run(
                        watch, rate, duration, record, False, logdir,
                        f"free_{layout}_{rate:g}", composed=layout == "composed")
                    bar.update(bar.done + 1)
                    bar.echo(f"  free-running {layout} {rate:g} Hz: "
                             f"{free[(layout, rate)]['deadline']}")
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()
        bar.close()
        watch.close()
        if tmp is not None:
            tmp.cleanup()

    floor_us = statistics.median(f["period"] for f in floors) * 1e6
    one_us = statistics.median(f["period"] for f in floors_one) * 1e6
    rows = [["bare rclpy lockstep floor, two processes (3 msgs out, 1 back)",
             str(len(floors)), f"{floor_us:.0f}", "1.0", f"{floor_us / one_us:.1f}",
             f"{2000 / floor_us:.2f} / {1000 / floor_us:.2f}"],
            ["bare rclpy lockstep floor, one process, one executor", str(len(floors_one)),
             f"{one_us:.0f}", f"{one_us / floor_us:.2f}", "1.0",
             f"{2000 / one_us:.2f} / {1000 / one_us:.2f}"]]
    for (layout, rate), results in graphs.items():
        per = statistics.median(r["wall"] / r["periods"] for r in results) * 1e6
        rtf = statistics.median(r["rtf"] for r in results)
        rows.append([f"graph {rate:g} Hz, lockstep, {layout}, recorder "
                     f"{'on' if record else 'off'}", str(len(results)), f"{per:.0f}",
                     f"{per / floor_us:.1f}", f"{per / one_us:.1f}", f"{rtf:.2f}"])
    for (name, rate), results in graphs.items():
        if name.endswith(" + camera") and (name[:-len(" + camera")], rate) in graphs:
            base = statistics.median(r["rtf"] for r in graphs[(name[:-len(" + camera")], rate)])
            with_camera = statistics.median(r["rtf"] for r in results)
            print(f"depth camera, {name[:-len(' + camera')]} {rate:g} Hz: RTF {base:.2f} -> "
                  f"{with_camera:.2f} ({(with_camera / base - 1) * 100:+.1f} %)")
    print()
    print(f"bench_graph: wall time per control period (median of runs); RTF = sim s / wall s "
          f"(floors: at 500 Hz / 1 kHz); {args.hogs} CPU hog(s) beside")
    print(format_table(["case", "runs", "wall per period [us]", "x floor", "x 1-proc floor",
                        "RTF"], rows))
    names = ["simulator", "controller", "planner", "scenario", "recorder"]
    cpu_rows = [["floor, two processes",
                 f"{statistics.median(f['cpu']['floor sim'] for f in floors) * 1e6:.0f}",
                 f"{statistics.median(f['cpu']['floor answer'] for f in floors) * 1e6:.0f}",
                 "", "", "", ""],
                ["floor, one process",
                 f"{statistics.median(f['cpu']['floor'] for f in floors_one) * 1e6:.0f}",
                 "(in it)", "", "", "", ""]]
    for (layout, rate), results in graphs.items():
        cells = []
        for name in names:
            values = [r["cpu"].get(name) for r in results if name in r["cpu"]]
            cells.append(f"{statistics.median(v / r['periods'] for v, r in zip(values, results)) * 1e6:.0f}"
                         if values else ("(in sim)" if layout == "composed" else ""))
        total = statistics.median(sum(r["cpu"].values()) / r["periods"] for r in results) * 1e6
        cpu_rows.append([f"graph {rate:g} Hz {layout}", *cells, f"{total:.0f}"])
    print()
    print("CPU time per control period and process [us] (user + system; composed: the "
          "simulator's column is the container's)")
    print(format_table(["case", *names, "all"], cpu_rows))
    if free:
        print()
        print(f"free-running, recorder {'on' if record else 'off'}, {args.hogs} CPU hog(s):")
        for (layout, rate), r in free.items():
            print(f"  {rate:g} Hz {layout}: {r['deadline']}")
    print(f"(total {time.monotonic() - started:.0f} s; load average {os.getloadavg()[0]:.2f} "
          "(1 min) at the end)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
