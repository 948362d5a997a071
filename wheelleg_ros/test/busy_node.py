"""A node for test_node_runner.py: a 2 kHz timer that publishes 200 messages a tick (a
callback that publishes is running when a signal comes, nearly always)."""

from __future__ import annotations

import sys

from rclpy.node import Node
from std_msgs.msg import String

from wheelleg_ros.node_runner import run_node


class BusyNode(Node):
    """Publishes as fast as it can."""

    def __init__(self) -> None:
        super().__init__("busy")
        self.pub = self.create_publisher(String, "busy", 10)
        self.create_timer(0.0005, self._tick)
        self.get_logger().info("ready: publishing")

    def _tick(self) -> None:
        for _ in range(200):
            self.pub.publish(String(data="x" * 100))


if __name__ == "__main__":
    sys.exit(run_node(BusyNode, "busy", __doc__))
