"""The controller node over DDS, fed by this test: it answers each state with a command
of the same stamp, and sends the safe command with an error status on bad or stale input."""

from __future__ import annotations

import numpy as np
import pytest

from wheelleg_description.robot_model import RobotModel
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.params import config_dir
from wheelleg_description.files import urdf_path
from wheelleg_testing.support import project_params

pytestmark = pytest.mark.dds

STALE = 0.3  # stale_timeout for the test [s wall]


class Feeder:
    """Publishes robot_description, joint_states and imu/data; collects the answers."""

    def __init__(self, ros) -> None:
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import Imu, JointState
        from std_msgs.msg import String
        from wheelleg_msgs.msg import WbcStatus

        self.ros, self.JointState, self.Imu = ros, JointState, Imu
        reliable = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node = ros.node
        self.pub_urdf = node.create_publisher(String, "robot_description", latched)
        self.pub_urdf.publish(String(data=urdf_path().read_text()))
        self.pub_state = node.create_publisher(JointState, "joint_states", reliable)
        self.pub_imu = node.create_publisher(Imu, "imu/data", reliable)
        self.commands: list = []
        self.status: list = []
        self.WbcStatus = WbcStatus
        node.create_subscription(JointState, "joint_commands", self.commands.append, reliable)
        node.create_subscription(WbcStatus, "wbc/status", self.status.append, reliable)
        robot_model = RobotModel.from_urdf(urdf_path().read_text())
        hip, knee, _ = robot_model.stance_joint_angles(0.85, 0.032)
        self.q = [hip, knee, 0.0, hip, knee, 0.0]

    def send(self, k: int, velocity: list[float] | None = None) -> None:
        """The state of tick k (2 ms apart): the robot standing still."""
        stamp = self._stamp(k)
        js = self.JointState()
        js.header.stamp = stamp
        js.name = list(JOINT_NAMES)
        js.position = list(self.q)
        js.velocity = velocity if velocity is not None else [0.0] * 6
        js.effort = [0.0] * 6
        imu = self.Imu()
        imu.header.stamp = stamp
        imu.orientation.w = 1.0
        imu.linear_acceleration.z = 9.81
        self.pub_imu.publish(imu)
        self.pub_state.publish(js)

    @staticmethod
    def _stamp(k: int):
        from rclpy.time import Time

        return Time(nanoseconds=k * 2_000_000).to_msg()


@pytest.fixture
def feeder(launch, ros_client):
    """A controller node (no planner: it balances in place) matched with the feeder."""
    node = launch("wheelleg_control.ros.controller_node",
                  *project_params("controller.yaml"),
                  "-p", f"stale_timeout:={STALE}", "-p", "require_reference:=false",
                  "-p", "status_rate:=0.0")  # a wbc/status every tick
    feeder = Feeder(ros_client)
    ros_client.spin_until(
        lambda: feeder.pub_state.get_subscription_count() > 0
        and feeder.pub_imu.get_subscription_count() > 0
        and len(ros_client.node.get_publishers_info_by_topic("joint_commands")) > 0,
        30.0, "the controller to match")
    return node, feeder


def test_answers_each_state_with_its_stamp_then_goes_safe_when_inputs_stop(feeder):
    """Each state gets one command with the same stamp and an OK status with the wrench
    that holds the torso up (F_z ~ m_b g); with no state for stale_timeout the node sends
    the safe command (zero wheel torque) and an ERROR status, and logs why."""
    node, f = feeder
    for k in range(5):
        f.send(k)
        f.ros.spin_until(lambda: len(f.commands) > k, 10.0, f"the answer to state {k}")
    stamps = [c.header.stamp.nanosec for c in f.commands]
    assert stamps == [k * 2_000_000 for k in range(5)]
    ok = [s for s in f.status if s.level == f.WbcStatus.LEVEL_OK]
    assert ok and ok[-1].virtual_wrench.force.z == pytest.approx(40.0 * 9.81, rel=0.05)
    assert all(np.isfinite(c.effort).all() for c in f.commands)
    f.ros.spin_until(lambda: any(s.level == f.WbcStatus.LEVEL_ERROR for s in f.status),
                     STALE * 20, "the stale-input error status")
    safe = f.commands[-1]
    wheels = [JOINT_NAMES.index("left_wheel"), JOINT_NAMES.index("right_wheel")]
    assert np.all(np.asarray(safe.effort)[wheels] == 0.0)
    f.ros.spin_until(lambda: "no joint_states" in node.output(), 5.0, "the log line")


def test_bad_sensor_input_gets_the_safe_command(feeder):
    """A joint state with a NaN velocity is answered with the safe command and an ERROR
    status saying the input was bad; a good state afterwards is controlled again."""
    _, f = feeder
    f.send(0)
    f.ros.spin_until(lambda: len(f.commands) >= 1, 10.0, "the first answer")
    f.send(1, velocity=[float("nan")] + [0.0] * 5)
    f.ros.spin_until(lambda: any(s.level == f.WbcStatus.LEVEL_ERROR for s in f.status),
                     10.0, "the bad-input error status")
    assert "bad sensor input" in f.status[-1].message
    assert f.commands[-1].header.stamp.nanosec == 2_000_000, "the safe command answers tick 1"
    f.send(2)
    f.ros.spin_until(lambda: f.status[-1].header.stamp.nanosec == 4_000_000, 10.0,
                     "the status of tick 2")
    assert f.status[-1].level == f.WbcStatus.LEVEL_OK
    assert f.commands[-1].header.stamp.nanosec == 4_000_000


def _plan_message(plan, revision: int):
    from wheelleg_ros.plan_message import plan_to_message

    return plan_to_message(plan, revision, 0.0, 0, "base_footprint")


def test_plans_it_cannot_track_are_refused(launch, ros_client):
    """An all-zero body_plan (no knots), one with a NaN coefficient, one asking 1e6 m/s and
    one with the torso on the ground (height 0) are refused with the reason in the next
    wbc/status (and a throttled log line per kind): the controller keeps tracking the
    last valid plan (finite torques that hold the torso, F_z ~ m_b g, and the tracked
    reference in wbc/status is the valid plan's), instead of crouching to the ground or
    driving off."""
    import dataclasses

    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from wheelleg_msgs.msg import BodyPlan

    from wheelleg_common.plan import PiecewiseCubic, ReferencePlan

    node = launch("wheelleg_control.ros.controller_node",
                  *project_params("controller.yaml"),
                  "-p", "status_rate:=0.0")
    f = Feeder(ros_client)
    pub = ros_client.node.create_publisher(
        BodyPlan, "body_plan", QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                          durability=DurabilityPolicy.TRANSIENT_LOCAL))
    ros_client.spin_until(
        lambda: pub.get_subscription_count() > 0 and f.pub_state.get_subscription_count() > 0
        and f.pub_imu.get_subscription_count() > 0, 30.0, "the controller to match")
    ros_client.spin_until(lambda: "robot_description received" in node.output(), 30.0,
                          "the controller to read the URDF")
    good = ReferencePlan.standing(0.0, 0.85, 0.0, 0.0)
    pub.publish(_plan_message(good, 1))
    f.send(0)
    f.ros.spin_until(lambda: len(f.commands) >= 1, 10.0, "the answer to tick 0")
    nan = _plan_message(good, 3)
    nan.torso_height.coefficients[0] = float("nan")
    fast = dataclasses.replace(good, forward_speed=PiecewiseCubic.constant(0.0, 1e6))
    ground = ReferencePlan.standing(0.0, 0.0, 0.0, 0.0)
    bad = [(BodyPlan(), "phases: 0 starts"), (nan, "non-finite coefficient"),
           (_plan_message(fast, 4), "forward_speed reaches 1e+06 m/s"),
           (_plan_message(ground, 5), "outside the legs' reach")]
    for k, (msg, reason) in enumerate(bad, start=1):
        pub.publish(msg)
        f.ros.spin_until(lambda: f"body_plan: refused" in node.output(), 10.0, "a refusal")
        f.send(k)
        f.ros.spin_until(lambda: len(f.commands) > k and any(
            reason in s.message for s in f.status), 10.0, f"the refusal of '{reason}'")
    f.ros.spin_until(lambda: len(f.status) >= len(bad) + 1, 5.0, "the statuses")
    assert all(np.isfinite(c.effort).all() for c in f.commands)
    last = f.status[-1]
    assert last.virtual_wrench.force.z == pytest.approx(40.0 * 9.81, rel=0.1), \
        "still holding the torso up at the last valid plan"
    assert last.reference.torso_height == 0.85 and last.reference.forward_speed == 0.0
    assert "phases: 0 starts" in node.output()  # the first line of its kind


def test_only_the_newest_state_is_answered(feeder):
    """States sent faster than the controller answers are not queued: the answers' stamps
    strictly increase, the newest state is answered, and older ones may be skipped
    (never answered after a newer one): no backlog."""
    _, f = feeder
    f.send(0)
    f.ros.spin_until(lambda: len(f.commands) >= 1, 10.0, "the first answer")
    for k in range(1, 40):
        f.send(k)
    f.ros.spin_until(lambda: f.commands[-1].header.stamp.nanosec == 39 * 2_000_000, 10.0,
                     "the answer to the newest state")
    stamps = [c.header.stamp.nanosec for c in f.commands]
    assert all(b > a for a, b in zip(stamps, stamps[1:])), stamps


def test_status_at_status_rate(launch, ros_client):
    """With status_rate 100 Hz, 25 states 2 ms apart get a joint command each but a
    wbc/status only on the first tick of each 10 ms (stamps 0, 10, 20, 30, 40 ms)."""
    launch("wheelleg_control.ros.controller_node", *project_params("controller.yaml"), "-p", "require_reference:=false",
           "-p", "status_rate:=100.0")
    f = Feeder(ros_client)
    ros_client.spin_until(
        lambda: f.pub_state.get_subscription_count() > 0 and f.pub_imu.get_subscription_count() > 0
        and len(ros_client.node.get_publishers_info_by_topic("wbc/status")) > 0,
        30.0, "the controller to match")
    for k in range(25):
        f.send(k)
        f.ros.spin_until(lambda: len(f.commands) > k, 10.0, f"the answer to state {k}")
    f.ros.spin_until(lambda: len(f.status) >= 5, 5.0, "five statuses")
    assert [s.header.stamp.nanosec for s in f.status] == [k * 10_000_000 for k in range(5)]
