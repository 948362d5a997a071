#!/usr/bin/env python3
"""How many messages per second the recorder holds on this machine.

Each run starts the recorder (config/recorder.yaml, its own ROS_DOMAIN_ID, LOCALHOST
discovery) and, in another process, a publisher that sends ``--count`` sensor_msgs/
JointState messages (6 joints, 284 bytes of CDR, the simulator's joint_states) on one
reliable topic (publisher keep-last depth ``--depth``), paced at ``--rate`` msgs/s
(0 = as fast as it can). Then it stops the recorder and counts what the bag holds.
A run's throughput is the recorded messages over the span of their receive times; the
script prints each run and the median of ``--runs`` runs, with the messages lost.

Usage: scripts/bench_recorder.py [--runs 5] [--count 20000] [--rate 0] [--depth 10]
   or: python scripts/bench_recorder.py --publisher ...   (internal: the publisher side)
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

ROOT = Path(__file__).resolve().parents[1]
TOPIC = "/bench/joint_states"


def publish(count: int, rate: float, depth: int) -> None:
    """Publisher process: wait for the recorder to match, send ``count`` messages."""
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node("bench_publisher")
    pub = node.create_publisher(
        JointState, TOPIC, QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
    )
    deadline = time.monotonic() + 30.0
    while pub.get_subscription_count() == 0:
        if time.monotonic() > deadline:
            sys.exit("bench publisher: the recorder did not subscribe within 30 s")
        time.sleep(0.01)
    msg = JointState(name=[f"j{i}" for i in range(6)], position=[0.1] * 6,
                     velocity=[0.2] * 6, effort=[0.3] * 6)
    start = time.monotonic()
    for i in range(count):
        msg.header.stamp.nanosec = i
        if rate > 0:
            delay = start + i / rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        pub.publish(msg)
    elapsed = time.monotonic() - start
    print(f"published {count} in {elapsed:.3f} s ({count / elapsed:.0f} msgs/s); "
          f"payload {len(serialize_message(msg))} B", flush=True)
    pub.wait_for_all_acked(Duration(seconds=10))  # before the writer goes away
    node.destroy_node()
    rclpy.try_shutdown()


def run_once(count: int, rate: float, depth: int, workdir: Path, index: int) -> tuple[float, int]:
    """One recorder + publisher run: (recorded msgs/s, messages lost)."""
    from wheelleg_bag.reader import Bag

    env = dict(os.environ, ROS_DOMAIN_ID=str(random.randint(100, 200)),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    bag = workdir / f"run{index}"
    log = open(workdir / f"recorder{index}.log", "w")
    recorder = subprocess.Popen(
        [sys.executable, "-m", "wheelleg_bag.recorder_node", "--ros-args",
         "--params-file", str(ROOT / "config/recorder.yaml"), "-p", f"output:={bag}",
         "-p", f"include_regex:={TOPIC}", "-p", f"declared_topics:=['{TOPIC} sensor_msgs/msg/JointState']"],
        stdout=log, stderr=subprocess.STDOUT, env=env, cwd=ROOT,
    )
    try:
        subprocess.run(
            [sys.executable, __file__, "--publisher", "--count", str(count), "--rate", str(rate),
             "--depth", str(depth)],
            check=True, env=env, cwd=ROOT, timeout=300,
        )
    finally:
        recorder.send_signal(2)
        recorder.wait(30)
        log.close()
    with Bag(bag) as b:
        times = [m.log_time_ns for m in b.messages([TOPIC])]
    span = (times[-1] - times[0]) * 1e-9 if len(times) > 1 else float("nan")
    return len(times) / span, count - len(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=5, help="runs (default 5)")
    parser.add_argument("--count", type=int, default=20000, help="messages per run (default 20000)")
    parser.add_argument("--rate", type=float, default=0.0, help="publish rate [msgs/s], 0 = max")
    parser.add_argument("--depth", type=int, default=10,
                        help="publisher keep-last depth (default 10, as the simulator's)")
    parser.add_argument("--publisher", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.publisher:
        publish(args.count, args.rate, args.depth)
        return 0
    rates, losses = [], []
    with tempfile.TemporaryDirectory(prefix="bench_recorder_") as tmp:
        for i in range(args.runs):
            rate, lost = run_once(args.count, args.rate, args.depth, Path(tmp), i)
            rates.append(rate)
            losses.append(lost)
            print(f"run {i + 1}: recorder held {rate:.0f} msgs/s, lost {lost} of {args.count}",
                  flush=True)
    print(f"median: recorder holds {statistics.median(rates):.0f} msgs/s "
          f"(publish rate {'max' if args.rate <= 0 else f'{args.rate:g}/s'}, "
          f"publisher depth {args.depth}); lost per run {losses}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
