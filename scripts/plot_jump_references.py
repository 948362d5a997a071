#!/usr/bin/env python3
"""Fig. 2 / Fig. 4 of Xin et al. 2023 from the planner node's body_reference stream.

Starts a planner node (a subprocess with use_sim_time, in a ROS_DOMAIN_ID of its own,
LOCALHOST discovery), acts as its simulator (publishes /clock in control-period steps
and robot_description, the URDF), sends one jump per height (each after the previous
one is back in stance), collects the body_reference messages the node publishes and
plots the torso height and the wheel-bottom height (torso_height + wheel_position.z)
against the time since takeoff, one colour per height.

Usage: .venv/bin/python scripts/plot_jump_references.py [--output out/jump_references.png]
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PERIOD_NS = 2_000_000  # one control period at 500 Hz (config/sim.yaml control_rate)
MARGIN_TICKS = 50  # stance shown before the takeoff and after the buffer: 0.1 s


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=(
            "Plot the planner's torso and wheel-bottom height references of jumps over "
            "0.25, 0.35 and 0.45 m (paper Figs. 2 and 4), recorded from the planner node's "
            "body_reference topic over DDS. Needs no simulator: this script publishes "
            "/clock and robot_description itself."
        ),
    )
    parser.add_argument("--output", type=Path, default=ROOT / "out" / "jump_references.png",
                        help="PNG to write (default: out/jump_references.png)")
    parser.add_argument("--heights", type=float, nargs="+", default=[0.25, 0.35, 0.45],
                        metavar="H", help="wheel clearances H_pt to jump [m] "
                        "(default: 0.25 0.35 0.45)")
    parser.add_argument("--params-file", type=Path, default=ROOT / "config" / "planner.yaml",
                        help="planner parameters (default: config/planner.yaml)")
    parser.add_argument("--domain-id", type=int,
                        help="ROS_DOMAIN_ID to use (default: a random one in 100-199)")
    parser.add_argument("--timeout", type=float, default=30.0,
                        help="wall-clock bound of each wait [s] (default 30)")
    return parser.parse_args(argv)


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class ReferenceRecorder:
    """The planner's simulator stand-in: /clock and robot_description out, references in."""

    def __init__(self, timeout: float) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import String
        from wheelleg_msgs.msg import BodyReference, JumpCommand, JumpStatus

        from wheelleg_description.files import urdf_path

        self.timeout = timeout
        self.Clock, self.JumpCommand, self.JumpStatus = Clock, JumpCommand, JumpStatus
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("plot_jump_references", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node = self.node
        self.pub_description = node.create_publisher(String, "robot_description", latched)
        self.pub_description.publish(String(data=urdf_path().read_text()))
        self.pub_clock = node.create_publisher(Clock, "/clock", reliable)
        self.pub_jump = node.create_publisher(JumpCommand, "jump_command", reliable)
        self.references: list = []
        self.statuses: list = []
        self.sub_reference = node.create_subscription(
            BodyReference, "body_reference", self.references.append,
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.sub_status = node.create_subscription(JumpStatus, "jump_status",
                                                   self.statuses.append, reliable)
        self.t_ns = 0

    def spin_until(self, condition, what: str, timeout: float | None = None) -> None:
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while not condition():
            if time.monotonic() > deadline:
                raise TimeoutError(f"timed out waiting for {what}")
            self.executor.spin_once(timeout_sec=0.01)

    def _publish_tick(self) -> None:
        from builtin_interfaces.msg import Time

        self.t_ns += PERIOD_NS
        self.pub_clock.publish(self.Clock(clock=Time(sec=self.t_ns // 1_000_000_000,
                                                     nanosec=self.t_ns % 1_000_000_000)))

    def connect(self) -> None:
        """Wait for the planner to match; tick until it answers a tick."""
        self.spin_until(lambda: (self.pub_clock.get_subscription_count() > 0
                                 and self.pub_jump.get_subscription_count() > 0
                                 and self.sub_reference.get_publisher_count() > 0
                                 and self.sub_status.get_publisher_count() > 0),
                        "the planner node to match")
        deadline = time.monotonic() + self.timeout
        while not self.references:
            if time.monotonic() > deadline:
                raise TimeoutError("the planner answers no /clock tick")
            self._publish_tick()
            try:
                self.spin_until(lambda: bool(self.references), "a reference", timeout=0.1)
            except TimeoutError:
                pass
        self.spin_until(lambda: stamp_ns(self.references[-1].header.stamp) == self.t_ns,
                        "the reference of the latest tick")

    def tick(self) -> None:
        """One control period of sim time; wait for its body_reference."""
        self._publish_tick()
        self.spin_until(lambda: stamp_ns(self.references[-1].header.stamp) >= self.t_ns,
                        f"the body_reference of tick {self.t_ns} ns")

    def jump(self, height: float):
        """Send a jump; return its ACCEPTED status (RuntimeError if rejected)."""
        first = len(self.statuses)
        self.pub_jump.publish(self.JumpCommand(wheel_clearance=height))  # H_pt, no obstacle
        answers = (self.JumpStatus.EVENT_ACCEPTED, self.JumpStatus.EVENT_REJECTED)

        def answer():
            return next((s for s in self.statuses[first:] if s.event in answers), None)

        self.spin_until(lambda: answer() is not None, f"the answer to a {height} m jump")
        status = answer()
        if not status.accepted:
            raise RuntimeError(f"the planner rejected the {height} m jump: {status.reason}")
        return status

    def record_jump(self, height: float):
        """(time since takeoff [s], torso [m], wheel bottom [m], phase) of one jump."""
        for _ in range(MARGIN_TICKS):
            self.tick()
        first = len(self.references)
        status = self.jump(height)

        def back_in_stance() -> bool:
            return any(s.event == s.EVENT_PHASE_CHANGE and s.jump_id == status.jump_id
                       and s.phase == 0 for s in self.statuses)

        deadline = time.monotonic() + self.timeout
        while not back_in_stance():
            if time.monotonic() > deadline:
                raise TimeoutError(f"jump {status.jump_id} does not return to stance")
            self.tick()
        for _ in range(MARGIN_TICKS):
            self.tick()
        refs = self.references[first - MARGIN_TICKS:]
        t0 = stamp_ns(status.takeoff_time)
        return (
            [(stamp_ns(r.header.stamp) - t0) * 1e-9 for r in refs],
            [r.torso_height for r in refs],
            [r.torso_height + r.wheel_position.z for r in refs],
            [r.phase for r in refs],
        ), status

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    domain = args.domain_id if args.domain_id is not None else random.randint(100, 199)
    os.environ["ROS_DOMAIN_ID"] = str(domain)  # before rclpy.init, for node and us
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

    from wheelleg_eval.jump_plot import plot_jump_profiles

    log = tempfile.NamedTemporaryFile("w+", prefix="planner_", suffix=".log", delete=False)
    planner = subprocess.Popen(
        [sys.executable, "-m", "wheelleg_planner.ros.planner_node", "--ros-args",
         "--params-file", str(args.params_file), "-p", "use_sim_time:=true",
         # one body_reference per control period of this script's /clock, and jumps
         # planned at the tick they are sent in
         "-p", f"reference_rate:={1e9 / PERIOD_NS:g}", "-p", "command_lead:=0.0"],
        stdout=log, stderr=subprocess.STDOUT, cwd=ROOT, env=dict(os.environ),
    )
    recorder = None
    try:
        recorder = ReferenceRecorder(args.timeout)
        recorder.connect()
        profiles = {}
        for height in args.heights:
            profiles[height], status = recorder.record_jump(height)
            print(f"H_pt {height:.2f} m: t01 {status.takeoff_duration:.4f} s, "
                  f"flight {status.rise_duration + status.fall_duration:.4f} s, "
                  f"{len(profiles[height][0])} references")
        args.output.parent.mkdir(parents=True, exist_ok=True)
        path = plot_jump_profiles(profiles, args.output)
    except (TimeoutError, RuntimeError) as exc:
        log.flush()
        print(f"plot_jump_references: {exc} (domain {domain})\n--- planner output ---\n"
              f"{Path(log.name).read_text()[-3000:]}", file=sys.stderr)
        return 1
    finally:
        if recorder is not None:
            recorder.close()
        planner.send_signal(signal.SIGINT)
        try:
            planner.wait(10)
        except subprocess.TimeoutExpired:
            planner.kill()
            planner.wait()
        log.close()
        os.unlink(log.name)
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
