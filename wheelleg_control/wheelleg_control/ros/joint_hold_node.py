"""Joint-hold node: answers every ``joint_states`` with a ``joint_commands`` message.

Holds hips and knees at the angles of the first state received (see
:mod:`wheelleg_control.joint_hold`). Each command is stamped with the state it answers,
which is what the simulator's lockstep waits for. Parameters: ``config/joint_hold.yaml``.
"""

from __future__ import annotations

import sys

from rclpy.node import Node
from sensor_msgs.msg import JointState

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.levels import ERROR
from wheelleg_control.joint_hold import JointHoldConfig, JointHoldSession
from wheelleg_ros import qos
from wheelleg_ros.node_runner import run_node
from wheelleg_ros.parameters import declare_config


class JointHoldNode(Node):
    """ROS glue around :class:`JointHoldSession`."""

    def __init__(self, **node_options: object) -> None:
        super().__init__("joint_hold", **node_options)  # options: a container's cli_args
        self.config = declare_config(self, JointHoldConfig, "joint_hold parameters")
        self.session = JointHoldSession(self.config)
        self.pub = self.create_publisher(JointState, "joint_commands", qos.reliable(10))
        self.create_subscription(JointState, "joint_states", self._on_state, qos.reliable(10))

    def _on_state(self, msg: JointState) -> None:
        answer = self.session.answer(msg.name, msg.position, msg.velocity)
        if answer.text:
            log = self.get_logger()
            (log.error if answer.level >= ERROR else log.info)(answer.text)
        if answer.torques is None:
            return
        out = JointState()
        out.header.stamp = msg.header.stamp
        out.name = list(JOINT_NAMES)
        out.effort = answer.torques.tolist()
        self.pub.publish(out)


def main(args: list[str] | None = None) -> int:
    """Entry point: ``joint_hold_node --ros-args --params-file config/joint_hold.yaml``."""
    return run_node(JointHoldNode, "joint_hold", __doc__, args)


if __name__ == "__main__":
    sys.exit(main())
