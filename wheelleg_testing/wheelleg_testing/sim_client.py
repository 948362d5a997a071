"""Test helper: a client of the simulator node over DDS (its outputs, and answers)."""

from __future__ import annotations

from wheelleg_common.joints import JOINT_NAMES


class SimClient:
    """Subscribes to the simulator's outputs and answers its states."""

    def __init__(self, ros_client, prefix: str = "") -> None:
        """``prefix``: before the topic names, e.g. "robot2/" (a robot of several)."""
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import Imu, JointState
        from std_msgs.msg import String

        self.ros = ros_client
        node = ros_client.node
        self.JointState = JointState
        self.states: list = []
        self.imus: list = []
        self.clocks: list = []
        self.diagnostics: list = []
        self.description: list = []
        reliable = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(
            depth=1,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        node.create_subscription(JointState, prefix + "joint_states", self.states.append, reliable)
        node.create_subscription(Imu, prefix + "imu/data", self.imus.append, reliable)
        node.create_subscription(Clock, "/clock", self.clocks.append, reliable)
        node.create_subscription(DiagnosticArray, prefix + "diagnostics", self.diagnostics.append, reliable)
        node.create_subscription(String, prefix + "robot_description", self.description.append, latched)
        self.pub = node.create_publisher(JointState, prefix + "joint_commands", reliable)

    @staticmethod
    def stamp_ns(msg) -> int:
        return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec

    def answer(self, efforts, names=JOINT_NAMES, stamp=None) -> None:
        """Publish a command answering the latest state (or ``stamp``)."""
        msg = self.JointState()
        msg.header.stamp = stamp if stamp is not None else self.states[-1].header.stamp
        msg.name = list(names)
        msg.effort = [float(e) for e in efforts]
        self.pub.publish(msg)

    def next_state(self, timeout: float = 5.0):
        """Wait for a state newer than the latest one seen; return it."""
        latest = self.stamp_ns(self.states[-1])
        self.ros.spin_until(
            lambda: self.stamp_ns(self.states[-1]) > latest, timeout, "the next joint_states"
        )
        return self.states[-1]

    def clock_ns(self) -> list[int]:
        return [c.clock.sec * 1_000_000_000 + c.clock.nanosec for c in self.clocks]

    def diag_values(self) -> list[dict[str, str]]:
        """KeyValues of each simulator diagnostics message, with its level and message."""
        out = []
        for d in self.diagnostics:
            for s in d.status:
                if s.hardware_id == "wheelleg_sim":
                    values = {kv.key: kv.value for kv in s.values}
                    values["_level"] = s.level
                    values["_message"] = s.message
                    out.append(values)
        return out

    def warnings(self) -> list[str]:
        from diagnostic_msgs.msg import DiagnosticStatus

        return [s.message for d in self.diagnostics for s in d.status
                if s.level == DiagnosticStatus.WARN]
