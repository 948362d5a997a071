"""Fault injection over DDS on the controller node.

- Bad sensor messages of each kind (joint_states: negative, malformed, far-future and
  far-past stamps, NaN/inf, wrong sizes, missing joints; imu/data: NaN, a non-unit
  quaternion, no orientation, bad stamps; /clock: negative, 1e9 s): the node stays up and
  controls the next good state, each refusal is counted on ``diagnostics`` and its reason
  is in ``wbc/status``.
- Bad body_plan messages of each kind: refused with the reason, the previous plan kept.
- A rogue second body_plan publisher: reported at ERROR within 1 s naming both nodes,
  its absurd plans (speed 1e6, FLIGHT on the ground, vertical acceleration 1e6) and its
  plausible ones (not a continuation of the planner's) refused; the planner's own next
  plan is tracked.
- A killed planner, in lockstep with the simulator: a controlled stop at ERROR (the
  speed reference ramps to 0 within the planner's bounds), the robot stays up; the
  planner restarted: tracked again, no step in speed, height or yaw rate over it all.
"""

from __future__ import annotations

import math
import signal
import time

import numpy as np
import pytest

from wheelleg_description.robot_model import RobotModel
from wheelleg_common.joints import JOINT_NAMES

from wheelleg_description.files import urdf_path
from wheelleg_testing.support import project_params, write_scenario

pytestmark = pytest.mark.dds

S = 1_000_000_000
TICK_NS = 2_000_000


def _ns(stamp) -> int:
    return stamp.sec * S + stamp.nanosec


class Rig:
    """This process as the controller's world: robot_description, sensors, plans (as the
    node ``ros``; not with ``feed`` False: the simulator and the planner do), its outputs
    (joint_commands, wbc/status, diagnostics) collected."""

    def __init__(self, ros, feed: bool = True) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import Imu, JointState
        from std_msgs.msg import String
        from wheelleg_msgs.msg import BodyPlan, WbcStatus

        self.ros, self.JointState, self.Imu, self.Clock = ros, JointState, Imu, Clock
        self.WbcStatus, self.BodyPlan = WbcStatus, BodyPlan
        reliable = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
        self.latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                  durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node = ros.node
        if feed:
            self.pub_urdf = node.create_publisher(String, "robot_description", self.latched)
            self.pub_urdf.publish(String(data=urdf_path().read_text()))
            self.pub_state = node.create_publisher(JointState, "joint_states", reliable)
            self.pub_imu = node.create_publisher(Imu, "imu/data", reliable)
            self.pub_clock = node.create_publisher(Clock, "/clock", reliable)
            self.pub_plan = node.create_publisher(BodyPlan, "body_plan", self.latched)
        self.commands: list = []
        self.status: list = []
        self.diagnostics: list = []
        many = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
        node.create_subscription(JointState, "joint_commands", self.commands.append, many)
        node.create_subscription(WbcStatus, "wbc/status", self.status.append, many)
        node.create_subscription(DiagnosticArray, "diagnostics", self._on_diagnostics, many)
        robot_model = RobotModel.from_urdf(urdf_path().read_text())
        hip, knee, _ = robot_model.stance_joint_angles(0.85, 0.032)
        self.q = [hip, knee, 0.0, hip, knee, 0.0]
        self.k = 0  # the last good tick sent

    def _on_diagnostics(self, msg) -> None:
        self.diagnostics += [s for s in msg.status if s.name == "controller"]

    def wait_matched(self, node, what: str = "the controller") -> None:
        self.ros.spin_until(
            lambda: self.pub_state.get_subscription_count() > 0
            and self.pub_imu.get_subscription_count() > 0
            and self.pub_plan.get_subscription_count() > 0
            and len(self.ros.node.get_publishers_info_by_topic("diagnostics")) > 0
            and "robot_description received" in node.output(), 30.0, what)

    def state(self, k: int | None = None, sec: int | None = None, nanosec: int | None = None,
              **fields):
        """A joint state of the robot standing (tick k, or the stamp given), fields
        replaced."""
        js = self.JointState()
        if sec is None:
            sec, nanosec = divmod(k * TICK_NS, S)
        js.header.stamp.sec, js.header.stamp.nanosec = sec, nanosec
        js.name = fields.pop("name", list(JOINT_NAMES))
        js.position = fields.pop("position", list(self.q))
        js.velocity = fields.pop("velocity", [0.0] * 6)
        js.effort = fields.pop("effort", [0.0] * 6)
        assert not fields
        return js

    def imu(self, k: int | None = None, sec: int | None = None, nanosec: int | None = None,
            orientation=(0.0, 0.0, 0.0, 1.0), covariance0: float = 0.0):
        imu = self.Imu()
        if sec is None:
            sec, nanosec = divmod(k * TICK_NS, S)
        imu.header.stamp.sec, imu.header.stamp.nanosec = sec, nanosec
        o = imu.orientation
        o.x, o.y, o.z, o.w = orientation
        imu.orientation_covariance[0] = covariance0
        imu.linear_acceleration.z = 9.81
        return imu

    def send(self, state=None, imu=None) -> None:
        """One state (a good next tick by default) and its IMU sample."""
        if state is None:
            self.k += 1
            state, imu = self.state(self.k), self.imu(self.k)
        if imu is not None:
            self.pub_imu.publish(imu)
        self.pub_state.publish(state)

    def good_tick(self, what: str) -> None:
        """The next good tick is answered (the node is up and controlling)."""
        self.send()
        stamp = self.k * TICK_NS
        self.ros.spin_until(lambda: any(_ns(c.header.stamp) == stamp for c in self.commands)
                            and any(_ns(s.header.stamp) == stamp for s in self.status),
                            10.0, f"the answer to the good tick after {what}")

    def status_after(self, k: int):
        return [s for s in self.status if _ns(s.header.stamp) >= k * TICK_NS]

    def counts(self) -> dict[str, str]:
        last = self.diagnostics[-1]
        return {kv.key: kv.value for kv in last.values}

    def wait_count(self, key: str, n: int, timeout: float = 5.0) -> None:
        self.ros.spin_until(lambda: self.diagnostics and int(self.counts().get(key, 0)) >= n,
                            timeout, f"diagnostics '{key}' >= {n}")


def _spin(ros, seconds: float) -> None:
    """Spin for ``seconds`` (a wait on something that cannot be awaited as a condition)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        ros.executor.spin_once(timeout_sec=0.02)


def _controller(launch, *params: str):
    return launch("wheelleg_control.ros.controller_node", *project_params("controller.yaml"), "-p", "status_rate:=0.0",
                  "-p", "diagnostics_period:=0.2", *params)


def test_bad_sensor_messages_are_refused_counted_and_survived(launch, ros_client):
    """Every bad kind on joint_states, imu/data and /clock (use_sim_time: the node's
    /clock goes through SimClock): the node answers the next good state, counts the
    refusal on diagnostics per topic and kind, and says why in wbc/status (a state with
    bad content is answered with the safe command and an ERROR status naming it)."""
    node = _controller(launch, "-p", "require_reference:=false", "-p", "use_sim_time:=true")
    rig = Rig(ros_client)
    rig.wait_matched(node)
    rig.good_tick("the start")
    rig.good_tick("the start")
    from builtin_interfaces.msg import Time

    # each bad one counted before the next message (the sensors are keep-last 1: a
    # message the node had no time for is skipped, as the simulator's would be)
    for sec, nanosec, key, n in ((-1, 0, "stamp", 1), (0, 2_000_000_000, "stamp", 2),
                                 (1_000_000_000, 0, "jump", 1)):
        rig.send(rig.state(sec=sec, nanosec=nanosec))  # refused: no answer
        rig.wait_count(f"refused joint_states {key}", n)
        rig.good_tick(f"a joint state stamped ({sec}, {nanosec})")
    rig.k += 400  # 0.8 s on (within max_clock_jump): tick 2 is now well in the past
    rig.good_tick("a 0.8 s gap")
    rig.send(rig.state(2))
    rig.wait_count("refused joint_states backward", 1)
    rig.good_tick("a far-past joint state")
    for sec, key in ((-5, "stamp"), (2_000_000_000, "jump")):
        rig.k += 1
        rig.send(rig.state(rig.k), rig.imu(sec=sec, nanosec=0))  # no IMU sample for it
        rig.wait_count(f"refused imu/data {key}", 1)
        rig.good_tick(f"an IMU sample stamped {sec} s")
    content_faults = [  # answered with the safe command, ERROR naming the problem
        (dict(position=[math.nan] + rig.q[1:]), {}, "joint position is not finite"),
        (dict(velocity=[0.0, math.inf, 0.0, 0.0, 0.0, 0.0]), {}, "joint velocity is not finite"),
        (dict(position=rig.q[:5]), {}, "5 positions"),
        (dict(name=["left_hip", "left_knee", "left_wheel", "right_hip", "right_knee", "tail"]),
         {}, "missing or repeated"),
        ({}, dict(orientation=(math.nan, 0.0, 0.0, 1.0)), "IMU orientation is not finite"),
        ({}, dict(orientation=(0.0, 0.0, 0.0, 2.0)), "not a unit quaternion"),
        ({}, dict(covariance0=-1.0), "no orientation"),
    ]
    for state_fields, imu_fields, reason in content_faults:
        rig.k += 1
        rig.send(rig.state(rig.k, **state_fields), rig.imu(rig.k, **imu_fields))
        stamp = rig.k * TICK_NS
        rig.ros.spin_until(lambda: any(_ns(s.header.stamp) == stamp and reason in s.message
                                       for s in rig.status), 10.0, f"the status of '{reason}'")
        bad = [s for s in rig.status if _ns(s.header.stamp) == stamp][-1]
        assert bad.level == rig.WbcStatus.LEVEL_ERROR and "safe command" in bad.message
        command = [c for c in rig.commands if _ns(c.header.stamp) == stamp][-1]
        wheels = [JOINT_NAMES.index("left_wheel"), JOINT_NAMES.index("right_wheel")]
        assert np.all(np.asarray(command.effort)[wheels] == 0.0), "the safe command"
        rig.good_tick(reason)
    # /clock (best effort, newest only at the node: one at a time); rclpy's TimeSource
    # would have died on -1
    for sec, key in ((-1, "refused /clock stamp"), (1_000_000_000, "refused /clock jump")):
        rig.pub_clock.publish(rig.Clock(clock=Time(sec=sec, nanosec=0)))
        rig.wait_count(key, 1)
    rig.good_tick("bad /clock messages")
    rig.wait_count("refused imu/data quaternion", 1)
    counts = rig.counts()
    expected = {"refused joint_states stamp": 2, "refused joint_states jump": 1,
                "refused joint_states backward": 1, "refused imu/data stamp": 1,
                "refused imu/data jump": 1, "refused joint_states non_finite": 2,
                "refused joint_states size": 1, "refused joint_states names": 1,
                "refused imu/data non_finite": 1, "refused imu/data quaternion": 1,
                "refused imu/data orientation": 1}
    assert {k: int(counts.get(k, 0)) for k in expected} == expected, counts
    assert rig.diagnostics[-1].level in (b"\x01", b"\x02")  # WARN after refusals
    notes = " ".join(s.message for s in rig.status)
    for reason in ("negative stamp", "outside [0, 1e9)", "joint_states stamp 1000000000.000 s jumps",
                   "before the last accepted", "imu/data stamp 2000000000.000 s jumps"):
        assert reason in notes, f"'{reason}' in a wbc/status"
    assert node.proc.poll() is None, "the controller is up"


def _standing_message(revision: int, **change):
    import dataclasses

    from wheelleg_common.plan import ReferencePlan
    from wheelleg_ros.plan_message import plan_to_message

    plan = dataclasses.replace(ReferencePlan.standing(0.0, 0.85, 0.0, 0.0), **change)
    return plan_to_message(plan, revision, 0.0, 0, "base_footprint")


def _bad_plans():
    """(message, refusal kind, reason) of each kind of malformed or absurd body_plan."""
    from wheelleg_common.plan import PiecewiseCubic
    from wheelleg_common.reference import Phase

    cases = []
    m = _standing_message(2)
    m.header.stamp.sec = -1
    cases.append((m, "stamp", "negative stamp"))
    m = _standing_message(3)
    m.changed_from = math.nan
    cases.append((m, "stamp", "changed_from is not finite"))
    m = _standing_message(4)
    m.phases = [9]
    cases.append((m, "structure", "unknown phase"))
    m = _standing_message(5)
    m.torso_height.knots = [0.0, 0.0]
    m.torso_height.coefficients = [0.85, 0, 0, 0] * 2
    cases.append((m, "structure", "do not strictly increase"))
    m = _standing_message(6)
    m.forward_speed.coefficients = [0.0, 1.0, 0.0, 0.0]
    cases.append((m, "structure", "last segment is not constant"))
    m = _standing_message(7)
    m.yaw_rate.coefficients = [math.inf, 0.0, 0.0, 0.0]
    cases.append((m, "non_finite", "non-finite coefficient"))
    cases.append((_standing_message(8, phase_starts=(0.0, 1.0, 2.0),
                                    phases=(Phase.STANCE, Phase.FLIGHT, Phase.STANCE),
                                    jump_ids=(0, 1, 0)), "limits", "nothing took off"))
    cases.append((_standing_message(9, forward_speed=PiecewiseCubic.constant(0.0, 1e6)),
                  "limits", "forward_speed reaches 1e+06"))
    cases.append((_standing_message(10, torso_height=PiecewiseCubic(
        (1.0, 1.001), (0.85, 0.0, 5e5, -1e6 / 0.003, 0.85, 0.0, 0.0, 0.0))),
        "limits", "vertical acceleration 1e+06"))
    return cases


def test_bad_plans_are_refused_with_the_reason_and_the_plan_kept(launch, ros_client):
    """Each kind of malformed or absurd body_plan (a negative stamp, a NaN changed_from,
    an unknown phase, times that do not increase, a last segment that grows, an inf
    coefficient, FLIGHT with no takeoff, 1e6 m/s, 1e6 m/s^2): refused with the reason in
    wbc/status and counted; the standing plan is still tracked."""
    node = _controller(launch, "-p", "planner_timeout:=0.0")
    rig = Rig(ros_client)
    rig.wait_matched(node)
    rig.pub_plan.publish(_standing_message(1))
    rig.good_tick("the first plan")
    cases = _bad_plans()
    for msg, kind, reason in cases:
        rig.pub_plan.publish(msg)
        rig.ros.spin_until(lambda: rig.diagnostics and int(rig.counts().get(
            f"refused body_plan {kind}", 0)) >= sum(1 for _, k, _ in cases[:cases.index(
                (msg, kind, reason)) + 1] if k == kind), 10.0, f"the count of '{reason}'")
        rig.good_tick(reason)
        assert any(reason in s.message for s in rig.status_after(rig.k)), reason
    rig.good_tick("the refusals")  # a refusal is on the next wbc/status only
    last = rig.status[-1]
    assert last.reference.torso_height == 0.85 and last.reference.forward_speed == 0.0
    assert last.reference.phase == 0 and last.level == rig.WbcStatus.LEVEL_OK
    assert rig.counts()["plan_revision"] == "1"
    assert node.proc.poll() is None


#: [s] Fast DDS's heartbeat period of its builtin discovery writers: a lost endpoint
#: announcement reaches another participant this much later.
DISCOVERY_RESEND = 3.0


@pytest.mark.parametrize("attribute", [True, False], ids=["by_gid", "by_content"])
def test_a_rogue_planner_is_reported_and_cannot_drive(launch, ros_client, attribute):
    """A second node publishing body_plan: ERROR in the log, on diagnostics and in
    wbc/status within 1 s of the controller's participant seeing it (which may be one
    discovery resend after the test's), naming both nodes; its absurd plans and a
    plausible one that does not continue the planner's are refused (by GID: even a copy of the planner's
    plan); the planner's next plan is tracked."""
    from wheelleg_ros.plan_message import plan_to_message
    from wheelleg_testing.support import RosClient
    from wheelleg_planner.parameters import load_planner_config
    from wheelleg_planner.planner import JumpPlanner

    node = _controller(launch, "-p", "planner_timeout:=0.0",
                       "-p", f"attribute_plans:={str(attribute).lower()}")
    rig = Rig(ros_client)
    rig.wait_matched(node)
    assert ("attributed by content" in node.output()) != attribute
    robot_model = RobotModel.from_urdf(urdf_path().read_text())
    planner = JumpPlanner(load_planner_config(), robot_model)
    rig.pub_plan.publish(plan_to_message(planner.reference, planner.revision, 0.0, 0, "base_footprint"))
    rig.good_tick("the planner's first plan")
    rogue = RosClient("rogue_planner")
    try:
        created = time.monotonic()
        pub = rogue.node.create_publisher(rig.BodyPlan, "body_plan", rig.latched)
        # timed from when the ROS graph shows it (DDS discovery is not the controller's)
        rig.ros.spin_until(lambda: any(i.node_name == "rogue_planner" for i in
                                       ros_client.node.get_publishers_info_by_topic("body_plan")),
                           10.0, "the rogue in the graph")
        start = time.monotonic()
        named = "2 publishers on body_plan: /wheelleg_test_client, /rogue_planner"
        rig.ros.spin_until(lambda: named in node.output(), 8.0, "the ERROR line")
        detected = time.monotonic() - start
        line = [x for x in node.output().splitlines() if named in x][0]
        assert "[ERROR]" in line and "/wheelleg_test_client" in line and "/rogue_planner" in line
        rig.ros.spin_until(lambda: rig.diagnostics and rig.diagnostics[-1].level == b"\x02"
                           and "/rogue_planner" in rig.diagnostics[-1].message, 5.0,
                           "diagnostics at ERROR")
        detected_diag = time.monotonic() - start
        print(f"rogue in the test's graph {start - created:.2f} s after its creation; "
              f"reported {detected:.2f} s (log), {detected_diag:.2f} s (diagnostics) later")
        # graph_period 0.5 s + a status, and the controller's own participant may learn of
        # the endpoint one resend of the builtin discovery writers (3 s) after the test's
        # when a discovery packet is lost on a loaded machine
        assert detected_diag < 1.0 + DISCOVERY_RESEND
        rig.good_tick("the rogue's arrival")
        status = rig.status[-1]
        assert status.level == rig.WbcStatus.LEVEL_ERROR and "/rogue_planner" in status.message
        rogue.spin_until(lambda: pub.get_subscription_count() > 0, 10.0, "the rogue's match")
        absurd = [c for c in _bad_plans() if c[2] in ("nothing took off", "forward_speed "
                                                      "reaches 1e+06", "vertical acceleration 1e+06")]
        for msg, kind, reason in absurd:
            pub.publish(msg)
            rig.ros.spin_until(lambda: reason in rig.counts().get(f"last refused body_plan {kind}", ""),
                               10.0, f"the refusal of '{reason}'")
            rig.good_tick(reason)
            assert any(reason in s.message for s in rig.status_after(rig.k))
        other = JumpPlanner(load_planner_config(), robot_model)
        other.set_velocity_command(2.5, 1.0, 0.0)  # plausible, not the planner's
        pub.publish(plan_to_message(other.reference, 7, 0.0, 0, "base_footprint"))
        rig.wait_count("refused body_plan publisher", 1)
        rig.good_tick("the rogue's plausible plan")
        assert rig.status[-1].reference.forward_speed == 0.0, "the planner's plan kept"
        if "attributed by content" not in node.output():  # plans carry their publisher GID:
            # even the planner's own plan, re-sent by the rogue as a newer revision, is
            # not taken
            planner.set_velocity_command(1.5, 0.0, rig.k * TICK_NS * 1e-9 + 0.03)
            pub.publish(plan_to_message(planner.reference, 50, planner.changed_from, 0,
                                        "base_footprint"))
            rig.wait_count("refused body_plan publisher", 2)
            assert "/rogue_planner" in rig.counts()["last refused body_plan publisher"]
            rig.good_tick("the rogue's copy")
            assert rig.status[-1].reference.forward_speed == 0.0
        # the planner's own continuation is taken, the rogue still there
        planner.set_velocity_command(0.5, 0.0, rig.k * TICK_NS * 1e-9 + 0.03)
        rig.pub_plan.publish(plan_to_message(planner.reference, planner.revision,
                                             planner.changed_from, 0, "base_footprint"))
        revision = str(planner.revision)
        rig.ros.spin_until(lambda: rig.counts().get("plan_revision") == revision, 10.0,
                           f"the planner's revision {revision}")
        for _ in range(100):
            rig.good_tick(f"the planner's revision {revision}")
        assert rig.status[-1].reference.forward_speed > 0.0
    finally:
        rogue.close()
    assert node.proc.poll() is None


@pytest.mark.slow
def test_a_killed_planner_stops_the_robot_and_its_restart_resumes_without_a_step(
        launch, ros_client, tmp_path):
    """The graph in lockstep at 1 m/s; the planner killed (SIGKILL) at t ~ 2 s: sim time
    stands still while the simulator waits for the dead peer (its endpoint lingers in the
    graph) up to lockstep_timeout (5 s), then goes on without it; 0.5 s of sim time later
    the controller stops the robot itself (ERROR: speed reference down to 0 within the
    planner's 0.8 m/s^2 / 1.6 m/s^3), the robot stays up; the planner restarted and told
    0.5 m/s: the controller follows it again, with no step in the speed, height or yaw
    rate reference over the whole run."""
    from geometry_msgs.msg import Twist, Vector3
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    duration = 120.0  # an upper bound: the test stops the simulator once it has seen all
    scenario_file = write_scenario(tmp_path / "scenario.yaml", duration, 1.0)
    rig = Rig(ros_client, feed=False)
    odom: list = []
    many = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
    ros_client.node.create_subscription(Odometry, "ground_truth/odom", odom.append, many)
    pub_twist = ros_client.node.create_publisher(Twist, "cmd_vel", QoSProfile(
        depth=10, reliability=ReliabilityPolicy.RELIABLE))
    sim_time = ("-p", "use_sim_time:=true")
    # one cmd_vel holds (no time-out, no keep-alive): the restarted planner gets only the
    # test's, not the scenario player's repeats of its own
    planner_args = (*project_params("planner.yaml"), *sim_time, "-p", "cmd_vel_timeout:=0.0")
    planner = launch("wheelleg_planner.ros.planner_node", *planner_args)
    sim = launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
                 "-p", f"duration:={duration}")
    scenario = launch("wheelleg_planner.ros.scenario_node", *project_params(scenario_file),
                      *sim_time, "-p", "keep_alive_period:=0.0")
    ros_client.spin_until(lambda: "ready: planner matched" in scenario.output(), 30.0,
                          "the scenario player to match the planner and /clock")
    controller = _controller(launch)
    sim_t = lambda: _ns(rig.status[-1].header.stamp) * 1e-9 if rig.status else 0.0  # noqa: E731
    ros_client.spin_until(lambda: sim_t() > 2.0, 60.0, "2 s of sim time")
    planner.proc.send_signal(signal.SIGKILL)
    killed_at = sim_t()
    ros_client.spin_until(lambda: rig.status[-1].level == rig.WbcStatus.LEVEL_ERROR
                          and "controlled stop" in rig.status[-1].message, 20.0,
                          "the controlled stop")
    stop_seen = sim_t()
    assert "[ERROR]" in controller.output() and "planner silent" in controller.output()
    restarted = launch("wheelleg_planner.ros.planner_node", *planner_args)
    ros_client.spin_until(lambda: "tracking the planner's revision" in controller.output(),
                          30.0, "the controller to follow the restarted planner")
    resumed_at = sim_t()
    # the killed planner's cmd_vel reader lingers in the graph: send until one is taken
    deadline = time.monotonic() + 10.0
    while not rig.status[-1].reference.forward_acceleration > 0.0:  # its new ramp
        assert time.monotonic() < deadline, "the restarted planner takes cmd_vel"
        pub_twist.publish(Twist(linear=Vector3(x=0.5)))
        _spin(ros_client, 0.2)
    ros_client.spin_until(lambda: rig.status[-1].reference.forward_speed == 0.5, 30.0,
                          "the restarted planner's 0.5 m/s")
    settled = sim_t()
    ros_client.spin_until(lambda: sim_t() > settled + 0.3, 10.0, "0.3 s more")
    assert sim.stop() == 0 and sim.proc.returncode == 0
    print(f"killed at {killed_at:.2f} s, stop seen at {stop_seen:.2f} s, resumed at "
          f"{resumed_at:.2f} s (sim time)")
    assert restarted.proc.poll() is None and controller.proc.poll() is None

    ticks = sorted({_ns(s.header.stamp): s for s in rig.status  # the simulator's end:
                    if _ns(s.header.stamp) > 0 and "no joint_states" not in s.message}.items())
    t = np.array([k for k, _ in ticks]) * 1e-9
    ref = [s.reference for _, s in ticks]
    v = np.array([r.forward_speed for r in ref])
    h = np.array([r.torso_height for r in ref])
    w = np.array([r.yaw_rate for r in ref])
    dt = np.diff(t)
    assert np.all(np.abs(np.diff(v)) <= 0.8 * dt * 1.01 + 1e-5), "no step in speed"
    assert np.all(np.abs(np.diff(h)) <= 0.1 * dt * 1.01 + 1e-6), "no step in height"
    assert np.all(np.abs(np.diff(w)) <= 0.8 * dt * 1.01 + 1e-5), "no step in yaw rate"
    stopping = np.array(["controlled stop" in s.message for _, s in ticks])
    assert np.all(np.array([s.level for _, s in ticks])[stopping] == rig.WbcStatus.LEVEL_ERROR)
    before = v[t <= killed_at]
    assert before[-1] > 0.7, "driving when the planner died"
    during = v[stopping]
    assert np.all(np.diff(during) <= 1e-9) and during[-1] < before[-1] - 0.2, "ramping down"
    assert np.min(v[t > stop_seen]) < 1e-3, "stopped (1 m/s takes 1.75 s) before the restart"
    assert v[-1] == 0.5, "following the restarted planner"
    z = np.array([m.pose.pose.position.z for m in odom])
    assert len(z) > 1000 and np.all(np.abs(z - 0.85) < 0.05), "the robot stays up"
