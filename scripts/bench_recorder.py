#!/usr/bin/env python3
"""How many messages per second the recorder holds on this machine, without loss.

For each rate of ``--rates`` (total msgs/s) and each of ``--runs`` runs, a fresh
recorder (config/recorder.yaml, its own ROS_DOMAIN_ID, LOCALHOST discovery) records
while a publisher in another process sends ``--seconds`` worth of sensor_msgs/
JointState messages (6 joints, as the simulator's joint_states) round-robin on
``--topics`` reliable topics with keep-last depth ``--depth`` (default 10, the
controller's and planner's; the simulator's is 100): a publisher drops a message once
``depth`` newer ones are unacknowledged, so the recorder's DDS side may fall only that
far behind (its Python side has the subscriptions' depth of slack). A run's
loss is published minus recorded; its throughput is the recorded messages over the
span of their receive times; its recorder CPU is the recorder process's user + system
time from "go" to the stop signal per recorded message (what recording costs the
graph's 2 cores). Printed: per rate the median throughput, the losses and the median
CPU per message; then the highest rate recorded without loss in every run (naming the
lower rates that lost some, if any: losses here are scheduling hiccups of a loaded
2-core machine as often as the recorder's). Figures only, nothing is checked (the
tests do: wheelleg_bag/test/test_record_burst.py).

Measured on this machine, 4 topics, depth 10, 3 runs per rate (see the module
docstrings of wheelleg_bag/ros/recorder_node.py and wheelleg_bag/recorder_schedule.py
for the design): the recorder costs ~8-16 us of CPU per message (EventsExecutor callbacks and the mcap library's per-message
records: ~17-33 us), about 4 us of it in Fast DDS's receive thread.

Usage: scripts/bench_recorder.py [--rates 5000,10000,15000,20000] [--runs 3]
                                 [--seconds 2] [--topics 4] [--depth 10]
                                 [--load N] [-p compression:=none ...] [--keep DIR]

--load N runs N busy Python processes (pure-Python loops, as the simulator's and the
controller's GIL-bound work) during each run, so that recorder and publisher share the
machine's cores with the graph.
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from wheelleg_common.progress import Progress  # one updating line on a terminal

ROOT = Path(__file__).resolve().parents[1]
PREFIX = "/bench/joint_states_"


def publish(rate: float, seconds: float, topics: int, depth: int) -> None:
    """Publisher process: once matched, wait for "go" on stdin (the recorder has matched
    every topic on its side too), then send."""
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node("bench_publisher")
    qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
    pubs = [node.create_publisher(JointState, f"{PREFIX}{i}", qos) for i in range(topics)]
    deadline = time.monotonic() + 30.0
    while any(p.get_subscription_count() == 0 for p in pubs):
        if time.monotonic() > deadline:
            sys.exit("bench publisher: the recorder did not subscribe within 30 s")
        time.sleep(0.01)
    print("matched", flush=True)
    sys.stdin.readline()
    msg = JointState(name=[f"j{i}" for i in range(6)], position=[0.1] * 6,
                     velocity=[0.2] * 6, effort=[0.3] * 6)
    count = int(rate * seconds)
    start = time.monotonic()
    for i in range(count):
        ahead = start + i / rate - time.monotonic()
        if ahead > 0.001:
            time.sleep(ahead)
        msg.header.stamp.nanosec = i
        pubs[i % topics].publish(msg)
    for p in pubs:
        p.wait_for_all_acked(Duration(seconds=10))
    print(count, flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of a live process so far [s] (Linux /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _busy() -> None:
    """A --load process: a pure-Python loop until killed."""
    x = 0
    while True:
        x = (x * 1103515245 + 12345) % 2147483648


def run_once(
    rate: float, args: argparse.Namespace, workdir: Path, index: int
) -> tuple[float, int, float]:
    """One recorder + publisher run: (recorded msgs/s, messages lost, recorder CPU
    seconds while recording)."""
    from wheelleg_bag.reader import Bag

    env = dict(os.environ, ROS_DOMAIN_ID=str(random.randint(100, 200)),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    bag = workdir / f"run{index}"
    declared = ",".join(f"'{PREFIX}{i} sensor_msgs/msg/JointState'" for i in range(args.topics))
    with open(workdir / f"recorder{index}.log", "w") as log:
        recorder = subprocess.Popen(
            [sys.executable, "-m", "wheelleg_bag.ros.recorder_node", "--ros-args",
             "--params-file", str(ROOT / "config/recorder.yaml"), "-p", f"output:={bag}",
             "-p", f"include_regex:={PREFIX}.*", "-p", f"declared_topics:=[{declared}]",
             *(arg for p in args.param for arg in ("-p", p))],
            stdout=log, stderr=subprocess.STDOUT, env=env, cwd=ROOT,
        )
        try:
            publisher = subprocess.Popen(
                [sys.executable, __file__, "--publisher", "--rate", str(rate),
                 "--seconds", str(args.seconds), "--topics", str(args.topics),
                 "--depth", str(args.depth)],
                env=env, cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                stderr=subprocess.PIPE, text=True,
            )
            _wait_for_matches(workdir / f"recorder{index}.log", args.topics)
            load = [subprocess.Popen([sys.executable, __file__, "--busy"])
                    for _ in range(args.load)]
            cpu_start = _cpu_seconds(recorder.pid)
            out, err = publisher.communicate("go\n", timeout=300)
            cpu = _cpu_seconds(recorder.pid) - cpu_start
            for p in load:
                p.kill()
                p.wait()
            if publisher.returncode != 0:
                log_tail = (workdir / f"recorder{index}.log").read_text()[-2000:]
                sys.exit(f"bench: publisher failed: {err.strip()[-500:]}\n"
                         f"recorder log (end):\n{log_tail}")
            published = int(out.split()[-1])
        finally:
            recorder.send_signal(2)
            recorder.wait(30)
    with Bag(bag) as b:
        times = sorted(m.log_time_ns for m in b.messages())
    span = (times[-1] - times[0]) * 1e-9 if len(times) > 1 else float("nan")
    return len(times) / span, published - len(times), cpu


def _wait_for_matches(log: Path, topics: int, timeout: float = 30.0) -> None:
    """Until the recorder reports a matched publisher on every bench topic."""
    deadline = time.monotonic() + timeout
    wanted = [f"{PREFIX}{i}: 1 publisher(s) matched" for i in range(topics)]
    while not all(w in log.read_text() for w in wanted):
        if time.monotonic() > deadline:
            sys.exit(f"bench: the recorder did not match the publisher in {timeout:g} s ({log})")
        time.sleep(0.05)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rates", default="5000,10000,15000,20000",
                        help="total publish rates to try [msgs/s], comma-separated")
    parser.add_argument("--runs", type=int, default=3, help="runs per rate (default 3)")
    parser.add_argument("--seconds", type=float, default=2.0, help="publishing time per run [s]")
    parser.add_argument("--topics", type=int, default=4, help="topics, round-robin (default 4)")
    parser.add_argument("--depth", type=int, default=10, help="publisher keep-last depth (10)")
    parser.add_argument("--load", type=int, default=0,
                        help="busy Python processes running alongside (default 0)")
    parser.add_argument("--keep", metavar="DIR", help="keep the bags and logs in DIR")
    parser.add_argument("-p", "--param", action="append", default=[], metavar="NAME:=VALUE",
                        help="extra recorder parameter, e.g. -p compression:=none")
    parser.add_argument("--publisher", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--busy", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--rate", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.busy:
        _busy()
    if args.publisher:
        publish(args.rate, args.seconds, args.topics, args.depth)
        return 0
    held = 0.0
    highest = None
    lossy: list[float] = []
    with tempfile.TemporaryDirectory(prefix="bench_recorder_") as tmp:
        if args.keep:
            tmp = args.keep
            Path(tmp).mkdir(parents=True, exist_ok=False)
        rates = [float(r) for r in args.rates.split(",")]
        bar = Progress("bench_recorder", total=len(rates) * args.runs, unit="runs")
        for n, rate in enumerate(rates):
            results = []
            for i in range(args.runs):
                bar.update(n * args.runs + i, f"{rate:.0f} msgs/s run {i + 1}", force=True)
                results.append(run_once(rate, args, Path(tmp), n * args.runs + i))
            bar.update((n + 1) * args.runs)
            throughput = statistics.median(r for r, _, _ in results)
            losses = [lost for _, lost, _ in results]
            cpu_us = statistics.median(
                1e6 * cpu / max(1, rate * args.seconds - lost) for _, lost, cpu in results
            )
            bar.echo(f"publish {rate:.0f} msgs/s: recorded median {throughput:.0f} msgs/s, "
                     f"lost per run {losses}, recorder CPU {cpu_us:.1f} us/msg "
                     f"({cpu_us * rate * 1e-4:.0f} % of a core)")
            if not any(losses) and (highest is None or rate > highest):
                highest, held = rate, throughput
            if any(losses):
                lossy.append(rate)
        bar.close()
    if highest is None:
        print(f"no rate recorded without loss in all {args.runs} runs ({args.topics} topics, "
              f"publisher depth {args.depth}, load {args.load})")
    else:
        print(f"highest loss-free rate {highest:.0f} msgs/s: recorder holds {held:.0f} msgs/s "
              f"without loss (median of {args.runs} runs; {args.topics} topics, publisher "
              f"depth {args.depth}, load {args.load})"
              + ("".join(f"; but {r:.0f} msgs/s lost some" for r in lossy if r < highest)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
