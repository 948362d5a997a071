"""Joint-hold node: answers every ``joint_states`` with a ``joint_commands`` message.

Holds hips and knees at the angles of the first state received (see
:mod:`wheelleg_control.joint_hold`). Each command is stamped with the state it answers,
which is what the simulator's lockstep waits for. Parameters: ``config/joint_hold.yaml``.
"""

from __future__ import annotations

import sys

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_ros.node_runner import run_node
from wheelleg_ros.parameters import declare_config
from wheelleg_control.joint_hold import JointHold, JointHoldConfig

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class JointHoldNode(Node):
    """Thin ROS glue around :class:`JointHold`."""

    def __init__(self) -> None:
        super().__init__("joint_hold")
        self.config = declare_config(self, JointHoldConfig, "joint_hold parameters")
        self.controller: JointHold | None = None
        self.pub = self.create_publisher(JointState, "joint_commands", RELIABLE)
        self.create_subscription(JointState, "joint_states", self._on_state, RELIABLE)

    def _on_state(self, msg: JointState) -> None:
        try:
            index = [msg.name.index(n) for n in JOINT_NAMES]
        except ValueError:
            self.get_logger().error(f"joint_states lacks one of {JOINT_NAMES}: {list(msg.name)}")
            return
        q = np.asarray(msg.position)[index]
        dq = np.asarray(msg.velocity)[index]
        if self.controller is None:
            self.controller = JointHold(self.config, q)
            self.get_logger().info(f"holding joints at {np.round(q, 3).tolist()} rad")
        out = JointState()
        out.header.stamp = msg.header.stamp
        out.name = list(JOINT_NAMES)
        out.effort = self.controller.torques(q, dq).tolist()
        self.pub.publish(out)


def main(args: list[str] | None = None) -> int:
    """Entry point: ``joint_hold_node --ros-args --params-file config/joint_hold.yaml``."""
    return run_node(JointHoldNode, "joint_hold", __doc__, args)


if __name__ == "__main__":
    sys.exit(main())
