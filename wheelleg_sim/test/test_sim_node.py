"""The simulator node over DDS: a client in this process drives it in lockstep."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from wheelleg_common.params import config_dir
from wheelleg_common.testing import REPO
from wheelleg_common.joints import JOINT_NAMES

pytestmark = pytest.mark.dds

PERIOD_NS = 2_000_000  # config/sim.yaml: control_rate 500 Hz
TIMEOUT = 0.3  # lockstep_timeout for these tests [s wall]
HOLD = 0.005  # gate.hold_time for these tests [s sim]: 2.5 control periods


class SimClient:
    """Subscribes to the simulator's outputs and answers its states."""

    def __init__(self, ros_client) -> None:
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
        node.create_subscription(JointState, "joint_states", self.states.append, reliable)
        node.create_subscription(Imu, "imu/data", self.imus.append, reliable)
        node.create_subscription(Clock, "/clock", self.clocks.append, reliable)
        node.create_subscription(DiagnosticArray, "diagnostics", self.diagnostics.append, reliable)
        node.create_subscription(String, "robot_description", self.description.append, latched)
        self.pub = node.create_publisher(JointState, "joint_commands", reliable)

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

    def warnings(self) -> list[str]:
        from diagnostic_msgs.msg import DiagnosticStatus

        return [s.message for d in self.diagnostics for s in d.status
                if s.level == DiagnosticStatus.WARN]


@pytest.fixture
def sim(launch, ros_client):
    """A lockstep simulator node and a client that is matched with it."""
    node = launch(
        "wheelleg_sim.sim_node",
        "--params-file", str(config_dir() / "sim.yaml"),
        "-p", f"lockstep_timeout:={TIMEOUT}",
        "-p", f"gate.hold_time:={HOLD}",
        "-p", "duration:=0.0",
    )
    client = SimClient(ros_client)
    ros_client.spin_until(lambda: client.states and client.description, 30.0,
                          "the first joint_states and robot_description")
    ros_client.spin_until(lambda: client.pub.get_subscription_count() > 0, 10.0,
                          "the simulator to match joint_commands")
    return node, client


def test_lockstep_publishes_and_steps_one_period_per_answer(sim):
    """Sim time stands until answered, then advances exactly one control period per
    command; joint_states, imu/data, /clock and robot_description flow."""
    _, client = sim
    start = client.states[-1]
    assert client.stamp_ns(start) == 0, "sim time must not run before the first command"
    assert list(start.name) == list(JOINT_NAMES)
    assert "<robot" in client.description[0].data
    stamps = []
    for _ in range(25):
        client.answer(np.zeros(6))
        stamps.append(client.stamp_ns(client.next_state()))
    assert np.all(np.diff(stamps) == PERIOD_NS), stamps
    assert stamps[0] == PERIOD_NS
    client.ros.spin_until(lambda: client.imus and client.clocks, 5.0, "imu/data and /clock")
    clock_ns = [c.clock.sec * 1_000_000_000 + c.clock.nanosec for c in client.clocks]
    assert stamps[-1] in clock_ns, "a /clock message per published state"
    accel = client.imus[0].linear_acceleration
    assert accel.z == pytest.approx(9.81, abs=0.5), "IMU at rest measures +g along base z"


def test_bad_commands_are_rejected_held_then_safe(sim):
    """A NaN, unknown-name or wrong-size command is rejected with a warning; the last
    valid command is held for gate.hold_time, then the safe command (zero wheel torque,
    hip/knee damping) is applied, also when the controller falls silent."""
    _, client = sim
    valid = np.array([5.0, -5.0, 1.0, 5.0, -5.0, 1.0])
    client.answer(valid)
    state = client.next_state()
    np.testing.assert_allclose(state.effort, valid)

    client.answer([np.nan] * 6)  # rejected: held command applied at once
    state = client.next_state()
    np.testing.assert_allclose(state.effort, valid)
    client.answer(np.zeros(5), names=JOINT_NAMES[:5])  # wrong size/missing joint: held
    state = client.next_state()
    np.testing.assert_allclose(state.effort, valid)
    client.answer(np.zeros(6), names=[*JOINT_NAMES[:5], "tail"])  # unknown name
    state = client.next_state()
    wheels = [JOINT_NAMES.index("left_wheel"), JOINT_NAMES.index("right_wheel")]
    np.testing.assert_array_equal(np.asarray(state.effort)[wheels], 0.0)
    assert not np.allclose(state.effort, valid), "older than hold_time: safe command"

    # Silence: the sim waits lockstep_timeout, then steps with the safe command.
    silent = client.next_state(timeout=TIMEOUT * 10)
    np.testing.assert_array_equal(np.asarray(silent.effort)[wheels], 0.0)
    client.ros.spin_until(lambda: any("rejected" in w for w in client.warnings()), 5.0,
                          "a diagnostics warning about the rejected command")


def test_sigint_stops_the_node_cleanly(sim):
    """SIGINT ends the node with exit code 0 and no traceback."""
    node, _ = sim
    assert node.stop() == 0
    assert "Traceback" not in node.output()


def test_config_error_exits_with_a_clear_message(ros_domain):
    """Started without its parameter file the node names the missing parameter and exits 2."""
    result = subprocess.run(
        [sys.executable, "-m", "wheelleg_sim.sim_node"],
        capture_output=True, text=True, timeout=60, cwd=REPO,
    )
    assert result.returncode == 2
    assert "missing parameter" in result.stderr
