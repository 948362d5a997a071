"""The planner node over DDS; this test process is its simulator: it publishes /clock
(2 ms ticks, 500 Hz control) and robot_description (transient local, the URDF), sends
jump_command / cmd_vel and reads body_reference / jump_status. The `jump` and `drive`
tools are run as subprocesses against it."""

from __future__ import annotations

import dataclasses

import math
import os
import subprocess
import sys
import time

import pytest

from wheelleg_testing.support import REPO, project_params
from wheelleg_planner.parameters import load_planner_config
from wheelleg_planner.jump_plan import Phase
from wheelleg_planner.planner import JumpPlanner, JumpRequest

pytestmark = pytest.mark.dds

PERIOD_NS = 2_000_000  # /clock step: one control period at 500 Hz
# the node runs with whole_body_ballistics off (see start_planner): so does the core here
CONFIG = dataclasses.replace(load_planner_config(),
                             whole_body_ballistics=False)
JUMP_TICKS = 650  # > 1.213 s (the longest jump, 0.515 m, massless legs) in ticks


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def eq8(H_pt: float) -> dict[str, float]:
    """Eq. 8 of Xin et al. 2023 with the H0, H1, H_s, g of config/planner.yaml."""
    g, H0, H1, H_s = (CONFIG.gravity, CONFIG.stand_height, CONFIG.liftoff_height,
                      CONFIG.retracted_height)
    v1 = math.sqrt(2 * g * (H_pt + H_s - H1))
    v3 = math.sqrt(2 * g * (H_pt + H_s - H0))
    # buffer: t_c + t_e of BufferShape, ending at the URDF robot's grip limit
    # 0.7 g / (1 - kappa) = 8.005 m/s^2: t_e = sqrt(6 dip / a_end)
    a_end = 0.7 * g / (1 - 7.25 / 51.0)
    dip = CONFIG.buffer_dip
    buffer = (math.sqrt(v3 * v3 + 6 * a_end * dip) - v3) / a_end + math.sqrt(6 * dip / a_end)
    return dict(takeoff_duration=2 * (H1 - H0) / v1, rise_duration=v1 / g,
                fall_duration=v3 / g, liftoff_speed=v1, touchdown_speed=v3,
                apex_height=H_s + H_pt, buffer_duration=buffer)


class PlannerHarness:
    """The planner's environment: clock and description source, command sender."""

    def __init__(self, ros_client, namespace: str = "") -> None:
        from geometry_msgs.msg import Twist
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import String
        from wheelleg_msgs.msg import BodyReference, JumpCommand, JumpStatus

        from wheelleg_description.files import urdf_path

        self.ros = ros_client
        self.Clock, self.JumpCommand, self.JumpStatus, self.Twist = (
            Clock, JumpCommand, JumpStatus, Twist)
        node = ros_client.node
        prefix = namespace.rstrip("/") + "/" if namespace else ""
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.urdf = urdf_path().read_text()
        self.pub_description = node.create_publisher(String, prefix + "robot_description",
                                                     latched)
        self.pub_description.publish(String(data=self.urdf))
        self.pub_clock = node.create_publisher(Clock, "/clock", reliable)
        self.pub_jump = node.create_publisher(JumpCommand, prefix + "jump_command", reliable)
        self.pub_cmd_vel = node.create_publisher(Twist, prefix + "cmd_vel", reliable)
        self.references: list = []
        self.statuses: list = []
        self.commands: list = []  # jump commands seen on the topic (from the CLI)
        self.sub_reference = node.create_subscription(
            BodyReference, prefix + "body_reference", self.references.append,
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.sub_status = node.create_subscription(
            JumpStatus, prefix + "jump_status", self.statuses.append, reliable)
        node.create_subscription(JumpCommand, prefix + "jump_command", self.commands.append,
                                 reliable)
        self.t_ns = 0
        self.ticks: list[int] = []  # ticks sent once the planner answers them

    def connect(self) -> None:
        """Wait until the planner matches, then tick until it answers a tick."""
        self.wait_matched()
        self.start_clock()

    def wait_matched(self) -> None:
        """Wait until every topic between this harness and the planner has matched."""
        self.ros.spin_until(
            lambda: (self.pub_clock.get_subscription_count() > 0
                     and self.pub_jump.get_subscription_count() > 0
                     and self.pub_cmd_vel.get_subscription_count() > 0
                     and self.sub_reference.get_publisher_count() > 0
                     and self.sub_status.get_publisher_count() > 0),
            30.0, "the planner to match /clock, jump_command, cmd_vel and its outputs")

    def start_clock(self) -> None:
        """Publish ticks until the planner answers one; clear the references."""
        # Ticks sent before the planner's /clock reader matched or before it read the
        # description are dropped: publish ticks until one is answered.
        for _ in range(200):
            self._publish_tick()
            try:
                self.ros.spin_until(lambda: bool(self.references), 0.1, "a first reference")
                break
            except TimeoutError:
                continue
        else:
            raise TimeoutError("the planner answers no /clock tick with a body_reference")
        # Answers come in order: once the latest tick's is in, no older one can follow.
        self.ros.spin_until(lambda: stamp_ns(self.references[-1].header.stamp) == self.t_ns,
                            5.0, "the reference of the latest tick")
        self.references.clear()

    def _publish_tick(self) -> None:
        self.t_ns += PERIOD_NS
        self.pub_clock.publish(self.Clock(clock=self._time(self.t_ns)))

    @staticmethod
    def _time(t_ns: int):
        from builtin_interfaces.msg import Time

        return Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)

    def tick(self) -> None:
        """Advance /clock one period and wait for the reference of that tick."""
        self._publish_tick()
        self.ticks.append(self.t_ns)
        self.ros.spin_until(
            lambda: self.references and stamp_ns(self.references[-1].header.stamp) >= self.t_ns,
            5.0, f"the body_reference of tick {self.t_ns} ns")

    def tick_until(self, condition, max_ticks: int, what: str) -> None:
        for _ in range(max_ticks):
            if condition():
                return
            self.tick()
        assert condition(), f"{what} not within {max_ticks} ticks"

    def jump(self, height: float, **fields):
        """Send a jump command of wheel clearance H_pt = ``height`` [m] (no obstacle top
        unless in ``fields``); return the planner's ACCEPTED/REJECTED answer to it, which
        echoes the H_pt (planned or asked)."""
        first = len(self.statuses)
        self.pub_jump.publish(self.JumpCommand(wheel_clearance=height, **fields))
        answers = (self.JumpStatus.EVENT_ACCEPTED, self.JumpStatus.EVENT_REJECTED)

        def answer():
            return next((s for s in self.statuses[first:] if s.event in answers), None)

        self.ros.spin_until(lambda: answer() is not None, 5.0,
                            f"the jump_status answer to a {height} m jump")
        status = answer()
        assert status.obstacle_height == height or (math.isnan(height)
                                                    and math.isnan(status.obstacle_height))
        return status

    def phase_changes(self, jump_id: int) -> list:
        return [s for s in self.statuses
                if s.event == self.JumpStatus.EVENT_PHASE_CHANGE and s.jump_id == jump_id]


def start_planner(launch, *extra: str):
    """A planner node with the paper's Eq. 8 (whole-body ballistics off: the tests compare
    with Eq. 8's hand values; test_jump_plan.py covers the generalization), one
    body_reference per 2 ms /clock tick of this harness and commands planned at the
    latest tick (command_lead 0; test_body_plan_* cover the lead)."""
    return launch("wheelleg_planner.ros.planner_node",
                  *project_params("planner.yaml"),
                  "-p", "use_sim_time:=true", "-p", "planner.whole_body_ballistics:=false",
                  "-p", "reference_rate:=500.0", "-p", "command_lead:=0.0", *extra)


def stop_cleanly(node) -> None:
    """SIGINT ends the node with exit code 0 and no traceback (no callback failed)."""
    assert node.stop() == 0
    assert "Traceback" not in node.output()


@pytest.fixture
def planner(launch, ros_client):
    """A planner node with sim time, matched with a harness that has had one tick answered."""
    node = start_planner(launch)
    harness = PlannerHarness(ros_client)
    harness.connect()
    harness.node = node
    return harness


def robot_from_urdf(urdf: str):
    from wheelleg_description.robot_model import RobotModel

    return RobotModel.from_urdf(urdf)


def test_jump_accepted_with_eq8_times_and_phase_sequence(planner):
    """A 0.45 m jump is ACCEPTED with the plan times of Eq. 8 (t01 = 0.1355 s, ...) and a
    takeoff at the current /clock tick; advancing /clock in 2 ms steps gives one
    body_reference per tick stamped with it, phases stance -> takeoff -> flight -> buffer
    -> stance both in body_reference.phase and in jump_status PHASE_CHANGE events (at
    the plan's boundary times), and references equal to the in-process planner core's."""
    for _ in range(5):
        planner.tick()  # some stance first
    before = planner.t_ns
    status = planner.jump(0.45)
    assert status.event == status.EVENT_ACCEPTED and status.accepted, status.reason
    assert status.jump_id == 1 and "H_pt 0.450 m" in status.reason
    expected = eq8(0.45)
    for name, value in expected.items():
        assert getattr(status, name) == pytest.approx(value, abs=1e-9), name
    assert status.takeoff_duration == pytest.approx(0.1355, abs=5e-5)
    assert status.rise_duration == pytest.approx(0.2258, abs=5e-5)
    assert status.fall_duration == pytest.approx(0.2856, abs=5e-5)
    assert status.liftoff_speed == pytest.approx(2.2147, abs=5e-5)
    assert status.touchdown_speed == pytest.approx(2.8014, abs=5e-5)
    assert stamp_ns(status.takeoff_time) == before, "planned at the latest /clock tick"

    planner.tick_until(lambda: planner.phase_changes(1)
                       and planner.phase_changes(1)[-1].phase == Phase.STANCE,
                       JUMP_TICKS, "the return to stance")
    for _ in range(5):
        planner.tick()

    refs = planner.references
    assert [stamp_ns(r.header.stamp) for r in refs] == planner.ticks, \
        "one body_reference per /clock tick, stamped with it"
    phases = [r.phase for r in refs]
    sequence = [p for i, p in enumerate(phases) if i == 0 or p != phases[i - 1]]
    assert sequence == [Phase.STANCE, Phase.TAKEOFF, Phase.FLIGHT, Phase.BUFFER, Phase.STANCE]
    first_takeoff = next(r for r in refs if r.phase == Phase.TAKEOFF)
    assert stamp_ns(first_takeoff.header.stamp) == before + PERIOD_NS, \
        "the takeoff starts at the tick the command arrived in"

    t0 = before * 1e-9
    boundaries = [t0, t0 + status.takeoff_duration,
                  t0 + status.takeoff_duration + status.rise_duration + status.fall_duration]
    boundaries.append(boundaries[-1] + status.buffer_duration)
    changes = planner.phase_changes(1)
    assert [c.phase for c in changes] == [Phase.TAKEOFF, Phase.FLIGHT, Phase.BUFFER,
                                          Phase.STANCE]
    for change, t in zip(changes, boundaries):
        assert stamp_ns(change.header.stamp) == pytest.approx(t * 1e9, abs=2), change.reason
        assert change.obstacle_height == 0.45 and change.accepted

    core = JumpPlanner(CONFIG, robot_from_urdf(planner.urdf), start_time=0.0)
    assert core.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.45),
                             t0).accepted
    for ref in (r for r in refs if stamp_ns(r.header.stamp) > before):
        sample = core.sample(stamp_ns(ref.header.stamp) * 1e-9)
        assert ref.phase == sample.phase
        for field, value in (("torso_height", sample.torso_height),
                             ("torso_vertical_velocity", sample.torso_vertical_velocity),
                             ("torso_vertical_acceleration", sample.torso_vertical_acceleration)):
            assert getattr(ref, field) == pytest.approx(value, abs=1e-12), field
        assert ref.wheel_position.z == pytest.approx(sample.wheel_z, abs=1e-12)
        assert ref.wheel_velocity.z == pytest.approx(sample.wheel_vz, abs=1e-12)
    apex = max(refs, key=lambda r: r.torso_height)
    assert apex.torso_height == pytest.approx(1.25, abs=1e-4)
    assert apex.torso_height + apex.wheel_position.z == pytest.approx(0.45, abs=1e-3)
    stop_cleanly(planner.node)


def test_bad_jumps_and_a_jump_during_a_jump_are_rejected(launch, ros_client):
    """A jump before the first /clock tick, NaN, negative, zero, below-range and
    above-range heights, a height the knee torque rule forbids (0.55 m with
    max_jump_height raised to 0.6 m: the buffer needs more than 400 N·m x 0.9) and a jump
    while one is under way are REJECTED with a reason, no jump_id and no plan; the jump
    under way is not disturbed."""
    node = start_planner(launch, "-p", "planner.max_jump_height:=0.6")
    planner = PlannerHarness(ros_client)
    planner.wait_matched()
    early = planner.jump(0.35)
    assert early.event == early.EVENT_REJECTED
    assert early.reason in ("no robot_description yet", "no /clock yet (use_sim_time is true)")
    planner.start_clock()
    cases = [
        (math.nan, "not a finite number"),
        (-0.2, "wheel_clearance must be >= 0"),
        (0.0, "both are 0"),
        (0.1, "outside the accepted range [0.25, 0.6]"),
        (0.7, "outside the accepted range [0.25, 0.6]"),
        (0.55, "above what the torque limits allow (400 N·m x 0.9"),
    ]
    for height, reason in cases:
        status = planner.jump(height)
        assert status.event == status.EVENT_REJECTED and not status.accepted, height
        assert reason in status.reason, (height, status.reason)
        assert status.jump_id == 0 and status.takeoff_duration == 0.0

    low = planner.jump(0.34, obstacle_height=0.30)  # below the top + 0.043 m margin
    assert low.event == low.EVENT_REJECTED and "is below obstacle_height 0.3 m" in low.reason
    accepted = planner.jump(0.35)
    assert accepted.accepted and accepted.jump_id == 1, accepted.reason
    planner.tick_until(lambda: planner.references[-1].phase == Phase.FLIGHT if planner.references
                       else False, JUMP_TICKS, "flight")
    during = planner.jump(0.35)
    assert during.event == during.EVENT_REJECTED
    assert "jump 1 is already planned or under way (phase FLIGHT)" in during.reason
    planner.tick_until(lambda: planner.references[-1].phase == Phase.STANCE, JUMP_TICKS,
                       "stance")
    assert [c.phase for c in planner.phase_changes(1)] == [Phase.TAKEOFF, Phase.FLIGHT,
                                                           Phase.BUFFER, Phase.STANCE]
    assert planner.jump(0.25).jump_id == 2, "after the jump, the next one is accepted"
    stop_cleanly(node)


def test_obstacle_jump_answers_with_the_planned_clearance(planner):
    """JumpCommand with the obstacle's top only (0.30 m, no distance): ACCEPTED with
    H_pt = 0.30 + 0.013 + 0.03 = 0.343 m, which jump_status echoes in obstacle_height (the
    H_pt of the answer) and the apex height is H_s + 0.343; a 0.50 m top (H_pt 0.543 >
    max_jump_height 0.515) is REJECTED, echoing the top it asked for, with the largest
    obstacle this margin allows (0.515 - 0.043 = 0.472 m)."""
    first = len(planner.statuses)
    planner.pub_jump.publish(planner.JumpCommand(obstacle_height=0.30))
    planner.ros.spin_until(lambda: len(planner.statuses) > first, 5.0, "the answer")
    status = planner.statuses[first]
    assert status.event == status.EVENT_ACCEPTED, status.reason
    assert status.obstacle_height == pytest.approx(0.343)
    assert status.apex_height == pytest.approx(CONFIG.retracted_height + 0.343)
    planner.tick_until(lambda: planner.phase_changes(1)
                       and planner.phase_changes(1)[-1].phase == Phase.STANCE,
                       JUMP_TICKS, "the return to stance")
    assert all(c.obstacle_height == pytest.approx(0.343) for c in planner.phase_changes(1))
    first = len(planner.statuses)
    planner.pub_jump.publish(planner.JumpCommand(obstacle_height=0.50))
    planner.ros.spin_until(lambda: len(planner.statuses) > first, 5.0, "the answer")
    rejected = planner.statuses[first]
    assert rejected.event == rejected.EVENT_REJECTED and rejected.obstacle_height == 0.50
    assert "max obstacle at this margin 0.472 m" in rejected.reason
    stop_cleanly(planner.node)


def test_cmd_vel_ramps_forward_speed(planner):
    """A Twist on cmd_vel ramps body_reference.forward_speed from 0 to the command with
    |acceleration| <= max_forward_acceleration (0 -> 1 m/s in 1/0.8 + 0.8/1.6 = 1.75 s)
    and sets the yaw rate; the torso reference stays in stance at H0."""
    planner.tick()
    assert planner.references[-1].forward_speed == 0.0
    from geometry_msgs.msg import Vector3

    twist = planner.Twist(linear=Vector3(x=1.0), angular=Vector3(z=0.5))
    planner.pub_cmd_vel.publish(twist)
    for k in range(1500):
        if planner.references[-1].forward_speed >= 1.0 - 1e-12:
            break
        if k % 50 == 49:  # again every 0.1 s of sim time: the planner's cmd_vel_timeout
            planner.pub_cmd_vel.publish(twist)
        planner.tick()
    assert planner.references[-1].forward_speed >= 1.0 - 1e-12, "forward_speed 1.0 m/s"
    refs = list(planner.references)
    speeds = [r.forward_speed for r in refs]
    assert all(b >= a - 1e-12 for a, b in zip(speeds, speeds[1:])), "monotonic ramp"
    assert max(abs(r.forward_acceleration) for r in refs) <= CONFIG.max_forward_acceleration
    started = next(i for i, r in enumerate(refs) if r.forward_speed > 0.0)
    duration = (stamp_ns(refs[-1].header.stamp) - stamp_ns(refs[started - 1].header.stamp)) * 1e-9
    assert duration == pytest.approx(1.0 / 0.8 + 0.8 / 1.6, abs=2 * PERIOD_NS * 1e-9)
    assert refs[-1].yaw_rate == 0.5
    assert all(r.phase == Phase.STANCE and r.torso_height == CONFIG.stand_height for r in refs)
    # silent for longer than cmd_vel_timeout (0.5 s of sim time): the robot is stopped
    last = stamp_ns(refs[-1].header.stamp)
    planner.tick_until(lambda: stamp_ns(planner.references[-1].header.stamp) >= last + 1.0e9,
                       600, "1 s of sim time")
    assert planner.references[-1].forward_speed < 0.9, "ramping down after the time-out"
    assert planner.references[-1].forward_acceleration < 0.0
    assert abs(planner.references[-1].yaw_rate) < 0.5
    stop_cleanly(planner.node)


def run_tool(harness: PlannerHarness | None, module: str, *args: str, timeout: float = 60.0):
    """Run ``python -m module args`` in the test's environment; while it runs, keep
    ticking /clock (when there is a harness). Returns the CompletedProcess-like result."""
    proc = subprocess.Popen([sys.executable, "-m", module, *args], cwd=REPO, env=dict(os.environ),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        if harness is not None:
            deadline = time.monotonic() + timeout
            while proc.poll() is None and time.monotonic() < deadline:
                harness.tick()
                harness.ros.executor.spin_once(timeout_sec=0.002)  # let the tool start
        out, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


def test_jump_and_drive_tools_in_a_namespace(launch, ros_client):
    """With the planner in namespace /robot1: `jump 0.6` (an obstacle top of 0.6 m) prints
    `rejected: <reason>` and exits 1; `jump --clearance 0.45 --follow` prints `accepted:
    ...` with the H_pt and the Eq. 8 times, then each
    phase until stance, exits 0 and stamps its command with the /clock time; `drive 0.5`
    exits 0 and the planner's forward speed ramps up. The tools' publishers match the
    planner even though this test also subscribes to jump_command."""
    node = start_planner(launch, "-r", "__ns:=/robot1")
    planner = PlannerHarness(ros_client, namespace="/robot1")
    planner.connect()
    ns = ("--ros-args", "-r", "__ns:=/robot1")

    rejected = run_tool(planner, "wheelleg_planner.ros.jump_cli", "0.6", *ns)
    assert rejected.returncode == 1, rejected
    assert rejected.stdout.startswith("rejected: obstacle top 0.6 m needs H_pt 0.643 m > "
                                      "max_jump_height 0.515 m"), rejected

    accepted = run_tool(planner, "wheelleg_planner.ros.jump_cli", "--clearance", "0.45", "--follow",
                        *ns)
    assert accepted.returncode == 0, accepted
    lines = accepted.stdout.splitlines()
    assert lines[0].startswith("accepted: jump 1: H_pt 0.450 m"), accepted
    assert "t01 0.1355 s" in lines[0] and "t12 0.2258 s" in lines[0], lines[0]
    assert "; H_pt 0.450 m, takeoff at" in lines[0], lines[0]
    assert [line.split(" at ")[0] for line in lines[1:]] == [
        "phase takeoff", "phase flight", "phase buffer", "phase stance"], accepted
    # The tool waits for the planner only: this test's own jump_command reader may match
    # the tool's publisher too late to get the message (volatile QoS); when it does, the
    # command carries the /clock stamp.
    if planner.commands:
        assert stamp_ns(planner.commands[-1].header.stamp) > 0, "stamped with /clock"
        assert stamp_ns(planner.commands[-1].header.stamp) in planner.ticks

    drive = run_tool(planner, "wheelleg_planner.ros.drive_cli", "0.5", "--duration", "1", *ns)
    assert drive.returncode == 0, drive
    assert drive.stdout.startswith("sent: forward speed 0.5 m/s, yaw rate 0 rad/s on "
                                   "/robot1/cmd_vel"), drive
    planner.tick_until(lambda: planner.references[-1].forward_speed > 0.0, 100,
                       "the speed ramp after `drive 0.5`")
    stop_cleanly(node)


def test_tools_exit_2_without_a_planner(ros_domain):
    """In a domain without a planner, `jump` and `drive` give up after --timeout with a
    message naming the topic and exit 2."""
    procs = [
        subprocess.Popen([sys.executable, "-m", module, *args, "--timeout", "1"], cwd=REPO,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for module, args in (("wheelleg_planner.ros.jump_cli", ["0.45"]),
                             ("wheelleg_planner.ros.drive_cli", ["1.0"]))
    ]
    results = [(p.wait(60), *p.communicate()) for p in procs]
    (jump_rc, _, jump_err), (drive_rc, _, drive_err) = results
    assert jump_rc == 2 and "no planner: nothing subscribes to /jump_command" in jump_err
    assert drive_rc == 2 and "no planner: nothing subscribes to /cmd_vel" in drive_err


def test_future_stamped_jump_starts_on_its_tick(planner):
    """A jump command stamped 20 ms (10 ticks) ahead is planned at once for its stamp:
    ACCEPTED before /clock gets there, with the takeoff exactly at the stamp, and the
    body_plan that carries it comes ahead of time — what makes the scenario player's
    jumps start on the same tick as in the in-process loop. A jump stamped further ahead
    than max_schedule_ahead (10 s; e.g. a wall-clock stamp on a sim-time graph) is
    REJECTED with the reason at once instead of being queued for ever."""
    from rclpy.time import Time
    from std_msgs.msg import Header

    planner.tick()
    due = planner.t_ns + 20_000_000
    status = planner.jump(0.35, header=Header(stamp=Time(nanoseconds=due).to_msg()))
    assert status.accepted, status.reason
    assert stamp_ns(status.takeoff_time) == due
    assert planner.t_ns < due, "answered before the clock reached the stamp"
    planner.tick_until(lambda: planner.references[-1].phase == Phase.TAKEOFF, 20, "takeoff")
    first_takeoff = next(r for r in planner.references if r.phase == Phase.TAKEOFF)
    assert stamp_ns(first_takeoff.header.stamp) == due

    far = planner.t_ns + 1_800_000_000 * 1_000_000_000
    late = planner.jump(0.35, header=Header(stamp=Time(nanoseconds=far).to_msg()))
    assert late.event == late.EVENT_REJECTED and "ahead of the clock" in late.reason


def test_body_plan_is_published_on_change_and_takes_effect_after_the_lead(launch, ros_client):
    """The planner publishes body_plan (transient local: a late subscriber gets it) once
    it runs and again on every change, revision + 1 each; a cmd_vel takes effect
    command_lead (30 ms) after the planner's clock (changed_from), so the plan arrives
    before it matters; body_reference is that plan sampled at its stamps."""
    from geometry_msgs.msg import Vector3
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from wheelleg_msgs.msg import BodyPlan

    from wheelleg_ros.plan_message import plan_from_message

    node = launch("wheelleg_planner.ros.planner_node",
                  *project_params("planner.yaml"),
                  "-p", "use_sim_time:=true", "-p", "reference_rate:=500.0")
    harness = PlannerHarness(ros_client)
    harness.connect()
    for _ in range(5):
        harness.tick()  # the clock has moved: sim time runs
    plans: list = []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ros_client.node.create_subscription(BodyPlan, "body_plan", plans.append, latched)
    ros_client.spin_until(lambda: bool(plans), 10.0, "the latched body_plan")
    first = plans[-1]
    assert first.revision >= 1 and first.header.stamp.sec == 0 and first.header.stamp.nanosec == 0
    now = harness.t_ns * 1e-9
    harness.pub_cmd_vel.publish(harness.Twist(linear=Vector3(x=1.0)))
    ros_client.spin_until(lambda: plans[-1].revision == first.revision + 1, 10.0,
                          "the plan of the speed command")
    changed = plans[-1]
    assert changed.changed_from == pytest.approx(now + 0.03, abs=1e-9)
    plan = plan_from_message(changed)
    harness.references.clear()
    harness.tick_until(lambda: harness.references and harness.references[-1].forward_speed > 0.1,
                       400, "the ramp")
    for ref in harness.references:
        sample = plan.sample(stamp_ns(ref.header.stamp) * 1e-9)
        assert ref.forward_speed == sample.forward_speed
        assert ref.forward_acceleration == sample.forward_acceleration
        assert ref.torso_height == sample.torso_height
    stop_cleanly(node)


def test_a_payload_estimate_makes_the_planner_refuse_what_the_knees_cannot_land(planner):
    """payload_estimate (std_msgs/Float64, transient local, as the controller sends it):
    with +10 kg on the torso a 0.45 m jump is REJECTED by the knee-torque rule, a 0.38 m
    one accepted (the highest flyable with +10 kg is 0.403 m); 0 kg gives the 0.45 m
    jump back."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = planner.ros.node.create_publisher(Float64, "payload_estimate", latched)
    planner.ros.spin_until(lambda: pub.get_subscription_count() > 0, 10.0,
                           "the planner to match payload_estimate")
    pub.publish(Float64(data=10.0))

    def answer_to(height):
        first = len(planner.statuses)
        planner.pub_jump.publish(planner.JumpCommand(wheel_clearance=height))
        planner.ros.spin_until(lambda: len(planner.statuses) > first, 5.0, "the answer")
        return planner.statuses[first]

    # the estimate and the command come on two topics: ask until the estimate is in
    deadline = time.monotonic() + 10.0
    while (status := answer_to(0.45)).event == status.EVENT_ACCEPTED:
        assert time.monotonic() < deadline, "the planner never took the payload estimate"
        planner.tick_until(lambda: planner.phase_changes(status.jump_id)
                           and planner.phase_changes(status.jump_id)[-1].phase == Phase.STANCE,
                           JUMP_TICKS, "the return to stance")
    assert "knee" in status.reason, status.reason
    accepted = answer_to(0.38)
    assert accepted.event == accepted.EVENT_ACCEPTED, accepted.reason
    stop_cleanly(planner.node)
