"""Scenario node: plays a scripted run (config/scenario.yaml) into a live graph.

Publishes each ``cmd_vel`` (geometry_msgs/Twist) and ``jump_command``
(wheelleg_msgs/JumpCommand) of the scenario at its sim time, following ``/clock``. Jump
commands go out ``lead_time`` s early, stamped with their due time: the planner holds a
command stamped in the future until its clock gets there, so the jump starts on the
same control tick as in the in-process loop, whatever the DDS latency. Commands wait
until the planner's subscriptions are matched and it runs (its body_plan, transient
local, has come; a command sent while it starts up can be lost) and /clock flows; the node logs "ready: planner matched, clock at T s" then, so
that a launcher can start the controller (and with it sim time) after it. Exits once the scenario's duration has passed.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

from geometry_msgs.msg import Twist
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from wheelleg_msgs.msg import BodyPlan, JumpCommand

from wheelleg_common.node_runner import run_node
from wheelleg_common.params import dataclass_from_params, node_parameters
from wheelleg_common.scenario import Scenario

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


@dataclass(frozen=True)
class ScenarioNodeConfig:
    """lead_time: how early jump commands are sent, stamped with their due time [s]."""

    lead_time: float
    scenario: Scenario


class ScenarioNode(Node):
    """Publishes the scenario's commands as sim time passes."""

    def __init__(self) -> None:
        super().__init__("scenario", automatically_declare_parameters_from_overrides=True)
        self.config = dataclass_from_params(
            ScenarioNodeConfig, node_parameters(self), source="scenario parameters")
        self.events = self.config.scenario.events()
        self.next = 0
        self.finished = False
        self.pub_twist = self.create_publisher(Twist, "cmd_vel", RELIABLE)
        self.pub_jump = self.create_publisher(JumpCommand, "jump_command", RELIABLE)
        self.create_subscription(Clock, "/clock", self._on_clock, RELIABLE)
        self.matched = False
        self.planner_running = False
        self.create_subscription(BodyPlan, "body_plan", self._on_plan, LATCHED)

    def _planner_matched(self) -> bool:
        """The planner listens (both subscriptions matched) and runs: its body_plan came
        (a command sent while the planner is still starting up can be lost)."""
        return (self.planner_running and self.pub_twist.get_subscription_count() > 0
                and self.pub_jump.get_subscription_count() > 0)

    def _on_plan(self, _msg: BodyPlan) -> None:
        self.planner_running = True

    def _on_clock(self, msg: Clock) -> None:
        now = (msg.clock.sec * 1_000_000_000 + msg.clock.nanosec) * 1e-9  # never raises
        if not self.matched:
            if not self._planner_matched():
                return
            self.matched = True
            self.get_logger().info(f"ready: planner matched, clock at {now:.3f} s")
        while self.next < len(self.events):
            due, kind, value = self.events[self.next]
            lead = self.config.lead_time if kind == "jump" else 0.0
            if now + lead + 1e-9 < due:
                break
            self.next += 1
            if kind == "speed":
                twist = Twist()
                twist.linear.x = float(value)
                self.pub_twist.publish(twist)
                self.get_logger().info(f"t={now:.3f} s: cmd_vel {value:g} m/s")
            else:
                cmd = JumpCommand()
                cmd.header.stamp = Time(nanoseconds=round(due * 1e9)).to_msg()
                cmd.wheel_clearance = float(value)  # the paper's H_pt; no obstacle given
                self.pub_jump.publish(cmd)
                self.get_logger().info(f"t={now:.3f} s: jump H_pt {value:g} m due at {due:g} s")
        if now >= self.config.scenario.duration:
            self.finished = True


def main(args: list[str] | None = None) -> int:
    """Entry point: ``scenario_node --ros-args --params-file config/scenario.yaml``."""
    return run_node(ScenarioNode, "scenario", __doc__, args, done=lambda node: node.finished)


if __name__ == "__main__":
    sys.exit(main())
