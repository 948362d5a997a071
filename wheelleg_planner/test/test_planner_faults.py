"""Fault injection over DDS: bad messages on every input of the planner and
the scenario player. Each test starts the node(s) alone with sim time; this process is
their simulator (/clock in 10 ms ticks, robot_description) and their user (cmd_vel,
jump_command). It sends the bad messages, then asserts that the node is alive and
answers a valid input afterwards, that the refusal is on jump_status (jumps) and in the
log with its reason, and that it is counted on ``diagnostics``."""

from __future__ import annotations

import math
import time

import pytest

from wheelleg_testing.support import project_params

pytestmark = pytest.mark.dds

S = 1_000_000_000
TICK_NS = 10_000_000  # the simulator's /clock period (clock_rate 100 Hz)


def stamp_ns(stamp) -> int:
    return stamp.sec * S + stamp.nanosec


class Graph:
    """The planner's (and player's) world: /clock and robot_description from here, their
    outputs read here; /clock advances in lockstep with them (as the simulator's: a tick
    waits for the planner's reference of it and for every lockstep peer's progress)."""

    def __init__(self, ros_client) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Twist
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Header, String

        from wheelleg_common.lockstep import PROGRESS_TOPIC
        from wheelleg_msgs.msg import BodyReference, JumpCommand, JumpStatus

        from wheelleg_description.files import urdf_path

        self.ros = ros_client
        self.Clock, self.JumpCommand, self.JumpStatus, self.Twist = (
            Clock, JumpCommand, JumpStatus, Twist)
        self.String = String
        node = ros_client.node
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.urdf = urdf_path().read_text()
        self.pub_description = node.create_publisher(String, "robot_description", latched)
        self.pub_clock = node.create_publisher(Clock, "/clock", reliable)
        self.pub_jump = node.create_publisher(JumpCommand, "jump_command", reliable)
        self.pub_cmd_vel = node.create_publisher(Twist, "cmd_vel", reliable)
        self.references: list = []
        self.statuses: list = []
        self.diagnostics: dict[str, list] = {}  # status name -> statuses, oldest first
        self.cmd_vels: list = []
        self.jump_commands: list = []
        many = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        self.sub_reference = node.create_subscription(
            BodyReference, "body_reference", self.references.append, many)
        self.sub_status = node.create_subscription(JumpStatus, "jump_status",
                                                   self.statuses.append, many)
        node.create_subscription(DiagnosticArray, "diagnostics", self._on_diagnostics, many)
        node.create_subscription(Twist, "cmd_vel", self.cmd_vels.append, many)
        node.create_subscription(JumpCommand, "jump_command", self.jump_commands.append, many)
        self.progress: dict[str, int] = {}  # lockstep peer -> sim time it has handled [ns]
        node.create_subscription(Header, PROGRESS_TOPIC, self._on_progress, many)
        self.t_ns = 0

    def _on_progress(self, msg) -> None:
        self.progress[msg.frame_id] = stamp_ns(msg.stamp)

    def _on_diagnostics(self, msg) -> None:
        for status in msg.status:
            self.diagnostics.setdefault(status.name, []).append(status)

    # -- clock ------------------------------------------------------------------------

    def clock(self, sec: int, nanosec: int = 0) -> None:
        """Publish one /clock as given (no check: bad ones too)."""
        from builtin_interfaces.msg import Time

        self.pub_clock.publish(self.Clock(clock=Time(sec=sec, nanosec=nanosec)))

    def tick(self, step_ns: int = TICK_NS) -> None:
        """Advance /clock by ``step_ns`` and wait for the planner's reference of it."""
        self.t_ns += step_ns
        first = len(self.references)
        self.clock(self.t_ns // S, self.t_ns % S)
        self.ros.spin_until(
            lambda: any(stamp_ns(r.header.stamp) == self.t_ns for r in self.references[first:]),
            5.0, f"the body_reference of /clock {self.t_ns * 1e-9:.3f} s")
        self.ros.spin_until(lambda: all(t >= self.t_ns for t in self.progress.values()), 5.0,
                            f"the lockstep peers' progress to {self.t_ns * 1e-9:.3f} s")

    def connect(self) -> None:
        """Publish the description, wait for the planner to match, tick until it answers."""
        self.pub_description.publish(self.String(data=self.urdf))
        self.ros.spin_until(
            lambda: (self.pub_clock.get_subscription_count() > 0
                     and self.pub_jump.get_subscription_count() > 0
                     and self.pub_cmd_vel.get_subscription_count() > 0
                     and self.sub_reference.get_publisher_count() > 0
                     and self.sub_status.get_publisher_count() > 0),
            30.0, "the planner to match")
        for _ in range(100):  # ticks before the planner read the description go unanswered
            self.t_ns += TICK_NS
            self.clock(self.t_ns // S, self.t_ns % S)
            try:
                self.ros.spin_until(lambda: bool(self.references), 0.1, "a first reference")
                break
            except TimeoutError:
                continue
        self.tick()

    # -- commands ---------------------------------------------------------------------

    def jump(self, stamp: tuple[int, int] | None = None, **fields):
        """Send a jump command (``stamp`` = (sec, nanosec), default 0 = now); return the
        planner's ACCEPTED / REJECTED answer."""
        from builtin_interfaces.msg import Time

        first = len(self.statuses)
        cmd = self.JumpCommand(**fields)
        if stamp is not None:
            cmd.header.stamp = Time(sec=stamp[0], nanosec=stamp[1])
        self.pub_jump.publish(cmd)
        answers = (self.JumpStatus.EVENT_ACCEPTED, self.JumpStatus.EVENT_REJECTED)

        def answer():
            return next((s for s in self.statuses[first:] if s.event in answers), None)

        self.ros.spin_until(lambda: answer() is not None, 5.0, f"the answer to {cmd}")
        return answer()

    def cmd_vel(self, x: float, yaw: float = 0.0) -> None:
        twist = self.Twist()
        twist.linear.x, twist.angular.z = x, yaw
        self.pub_cmd_vel.publish(twist)

    # -- diagnostics ------------------------------------------------------------------

    def diagnostic(self, name: str, key: str, value: str, timeout: float = 10.0):
        """Wait for a diagnostics status ``name`` whose ``key`` reads ``value``."""
        def found():
            for status in reversed(self.diagnostics.get(name, [])):
                values = {kv.key: kv.value for kv in status.values}
                if values.get(key) == value:
                    return status
            return None

        self.ros.spin_until(lambda: found() is not None, timeout,
                            f"diagnostics of {name} with {key} = {value}")
        return found()


def wait_output(node, text: str, ros, timeout: float = 10.0) -> None:
    """Wait until the node's log holds ``text``."""
    ros.spin_until(lambda: text in node.output(), timeout, f"'{text}' in the log")


def alive_and_clean(node) -> None:
    """The node still runs; SIGINT ends it with exit code 0 and no traceback."""
    assert node.proc.poll() is None, "the node died"
    assert node.stop() == 0
    assert "Traceback" not in node.output()


FAST = ("-p", "diagnostics_period:=0.2")  # diagnostics at 5 Hz: the tests wait less


def start_planner(launch, *extra: str):
    return launch("wheelleg_planner.ros.planner_node",
                  *project_params("planner.yaml"),
                  "-p", "use_sim_time:=true", "-p", "command_lead:=0.0", *FAST, *extra)


@pytest.fixture
def graph(launch, ros_client):
    """A planner with sim time, connected; ``graph.node`` is its process."""
    node = start_planner(launch)
    g = Graph(ros_client)
    g.connect()
    g.node = node
    return g


def accepted_jump(graph: Graph):
    """A valid jump now (stamp 0, the README's `ros2 topic pub` line) is accepted."""
    status = graph.jump(wheel_clearance=0.45)
    assert status.event == status.EVENT_ACCEPTED, status.reason
    return status


# -- /clock ------------------------------------------------------------------------------


def test_negative_and_malformed_clock_are_refused(graph):
    """/clock sec = -1 (rclpy's TimeSource would raise out of its callback) and
    nanosec = 1e9 are refused and counted; the clock goes on with the next tick."""
    graph.clock(-1)
    graph.clock(0, S)
    graph.tick()
    graph.tick()
    wait_output(graph.node, "negative stamp (sec -1)", graph.ros)
    status = graph.diagnostic("planner", "refused /clock stamp", "2")
    assert status.level == bytes([1]) and "refused input" in status.message
    assert accepted_jump(graph).takeoff_time == graph.references[-1].header.stamp
    alive_and_clean(graph.node)


def test_clock_jump_far_ahead_is_refused_and_the_references_go_on(graph):
    """One /clock at 1e9 s (followed, it would freeze the references there) is refused; the
    simulator's next ticks are answered with references at their own times, and a jump
    now is planned at the real clock."""
    before = graph.t_ns
    graph.clock(1_000_000_000)
    for _ in range(3):
        graph.tick()
    assert [stamp_ns(r.header.stamp) for r in graph.references[-3:]] == [
        before + k * TICK_NS for k in (1, 2, 3)]
    wait_output(graph.node, "more than max_clock_jump 1 s", graph.ros)
    graph.diagnostic("planner", "refused /clock jump", "1")
    assert stamp_ns(accepted_jump(graph).takeoff_time) == graph.t_ns
    alive_and_clean(graph.node)


def test_clock_step_back_is_refused(graph):
    """A /clock before the last one is refused (it is not a simulator's); the planner's
    time stays monotonic."""
    for _ in range(5):
        graph.tick()
    graph.clock(0, 5_000_000)
    graph.tick()
    stamps = [stamp_ns(r.header.stamp) for r in graph.references]
    assert stamps == sorted(stamps) and stamps[-1] == graph.t_ns
    graph.diagnostic("planner", "refused /clock backward", "1")
    alive_and_clean(graph.node)


def test_restarted_clock_is_followed_after_resync_count_ticks(launch, ros_client):
    """A simulator that starts again from 0 is followed on its clock_resync_count-th tick
    (3 here): the plan starts again from stance and a jump is accepted on the new clock."""
    node = start_planner(launch, "-p", "clock_resync_count:=3")
    graph = Graph(ros_client)
    graph.connect()
    for _ in range(100):
        graph.tick(step_ns=20_000_000)  # 2 s of sim time
    graph.t_ns = 0
    graph.clock(0, 0)
    graph.clock(0, TICK_NS)
    graph.t_ns = TICK_NS
    graph.tick()  # the third tick of the new timeline: followed
    wait_output(node, "planning again from stance", graph.ros)
    graph.tick()
    status = accepted_jump(graph)
    assert stamp_ns(status.takeoff_time) == graph.t_ns
    graph.diagnostic("planner", "refused /clock backward", "2")
    graph.node = node
    alive_and_clean(node)


# -- cmd_vel -----------------------------------------------------------------------------


def test_non_finite_cmd_vel_is_refused_and_a_huge_one_clamped(graph):
    """NaN and inf on cmd_vel are refused (the last command holds), counted; 1e308 m/s is
    clamped to max_forward_speed (counted as clamped); a valid cmd_vel then ramps the
    speed, and every reference stays finite."""
    graph.cmd_vel(math.nan)
    graph.cmd_vel(1.0, math.inf)
    graph.cmd_vel(-math.inf, math.nan)
    graph.diagnostic("planner", "refused cmd_vel value", "3")
    wait_output(graph.node, "cmd_vel (linear.x, angular.z) is not finite (nan)", graph.ros)
    graph.cmd_vel(1e308)
    graph.diagnostic("planner", "cmd_vel_clamped", "1")
    graph.cmd_vel(0.5)
    for _ in range(20):
        graph.tick()
    speeds = [r.forward_speed for r in graph.references]
    assert all(math.isfinite(v) for v in speeds)
    assert 0.0 < speeds[-1] < 0.5
    alive_and_clean(graph.node)


# -- jump_command ------------------------------------------------------------------------


def test_jump_with_a_negative_stamp_is_rejected(graph):
    """A jump stamped sec = -1 (rclpy raises on it) gets EVENT_REJECTED with the
    reason at once; a jump for now is accepted afterwards."""
    status = graph.jump(stamp=(-1, 0), wheel_clearance=0.45)
    assert status.event == status.EVENT_REJECTED and "negative stamp" in status.reason
    status = graph.jump(stamp=(0, S + 5), wheel_clearance=0.45)
    assert status.event == status.EVENT_REJECTED and "nanosec" in status.reason
    graph.diagnostic("planner", "refused jump_command stamp", "2")
    wait_output(graph.node, "jump_command: refused a message: jump (H_pt 0.45 m) rejected: "
                "negative stamp", graph.ros)
    accepted_jump(graph)
    alive_and_clean(graph.node)


def test_jump_due_too_far_ahead_is_rejected_at_once(graph):
    """A jump stamped more than max_schedule_ahead (10 s) ahead is rejected at once (not
    queued for ever without an answer); the reason names the parameter and the fix."""
    due = graph.t_ns + 11 * S
    status = graph.jump(stamp=(due // S, due % S), wheel_clearance=0.45)
    assert status.event == status.EVENT_REJECTED
    assert "ahead of the clock" in status.reason and "max_schedule_ahead 10 s" in status.reason
    assert "stamp 0 (= now)" in status.reason
    graph.diagnostic("planner", "refused jump_command future", "1")
    accepted_jump(graph)
    alive_and_clean(graph.node)


def test_jump_with_a_wall_clock_stamp_is_rejected_with_what_to_do(graph):
    """`ros2 topic pub ... "{header: auto, ...}"` on a sim-time graph stamps wall time
    (~1.8e9 s): rejected, the reason says it is wall-clock time and to send stamp 0 or the
    /clock time."""
    wall = time.time_ns()
    status = graph.jump(stamp=(wall // S, wall % S), wheel_clearance=0.45)
    assert status.event == status.EVENT_REJECTED
    assert "wall-clock time" in status.reason and "header: auto" in status.reason
    assert "send stamp 0 (= now) or the /clock time" in status.reason
    accepted_jump(graph)
    alive_and_clean(graph.node)


def test_stale_jump_is_rejected(graph):
    """A jump stamped more than max_command_age (1 s) before the clock must not fire now:
    rejected as stale; one 0.5 s old is still planned (now)."""
    for _ in range(100):
        graph.tick(step_ns=20_000_000)  # to 2 s
    old = graph.t_ns - 3 * S // 2
    status = graph.jump(stamp=(old // S, old % S), wheel_clearance=0.45)
    assert status.event == status.EVENT_REJECTED
    assert "before the clock" in status.reason and "max_command_age 1 s" in status.reason
    assert "stale" in status.reason
    graph.diagnostic("planner", "refused jump_command stale", "1")
    recent = graph.t_ns - S // 2
    status = graph.jump(stamp=(recent // S, recent % S), wheel_clearance=0.45)
    assert status.event == status.EVENT_ACCEPTED, status.reason
    assert stamp_ns(status.takeoff_time) == graph.t_ns
    alive_and_clean(graph.node)


@pytest.mark.parametrize("fields, reason", [
    (dict(wheel_clearance=math.nan), "wheel_clearance is not a finite number (nan)"),
    (dict(obstacle_height=math.inf), "obstacle_height is not a finite number (inf)"),
    (dict(obstacle_height=-0.3), "obstacle_height must be >= 0"),
    (dict(obstacle_height=0.3, has_distance=True, distance_to_obstacle=math.nan),
     "distance_to_obstacle is not a finite number"),
    (dict(obstacle_height=0.3, obstacle_depth=-math.inf), "obstacle_depth is not a finite"),
], ids=["nan_clearance", "inf_height", "negative_height", "nan_distance", "inf_depth"])
def test_malformed_jump_fields_are_rejected(graph, fields, reason):
    """Non-finite or negative fields: EVENT_REJECTED with the reason, counted as bad
    input; a valid jump is accepted afterwards."""
    status = graph.jump(**fields)
    assert status.event == status.EVENT_REJECTED and reason in status.reason, status.reason
    graph.diagnostic("planner", "refused jump_command value", "1")
    accepted_jump(graph)
    alive_and_clean(graph.node)


def test_absurd_jump_heights_and_distances_are_rejected(graph):
    """Finite but absurd: a 1e300 m obstacle, a clearance of 1e300 m, a box 1e300 m
    away: each answered EVENT_REJECTED with the planner's reason (counted as rejected
    jumps); a valid jump is accepted afterwards."""
    for fields, reason in (
            (dict(obstacle_height=1e300), "max_jump_height"),
            (dict(wheel_clearance=1e300), "outside the accepted range"),
            (dict(obstacle_height=0.3, has_distance=True, distance_to_obstacle=1e300), "")):
        status = graph.jump(**fields)
        assert status.event == status.EVENT_REJECTED and reason in status.reason, status.reason
    graph.diagnostic("planner", "jumps_rejected", "3")
    accepted_jump(graph)
    alive_and_clean(graph.node)


# -- robot_description -------------------------------------------------------------------


def test_bad_robot_description_is_refused_and_a_good_one_used(launch, ros_client):
    """A robot_description that is not a URDF is refused (counted, WARN on diagnostics);
    the real one, published after it, starts the planner."""
    node = start_planner(launch)
    graph = Graph(ros_client)
    graph.ros.spin_until(lambda: graph.pub_description.get_subscription_count() > 0, 30.0,
                         "the planner's robot_description subscription")
    graph.pub_description.publish(graph.String(data="<robot name='x'><link"))
    status = graph.diagnostic("planner", "refused robot_description value", "1")
    assert status.level == bytes([1])
    graph.connect()
    accepted_jump(graph)
    graph.node = node
    alive_and_clean(node)


# -- scenario player ---------------------------------------------------------------------


def test_scenario_player_survives_bad_clocks_and_keeps_its_schedule(launch, ros_client,
                                                                   tmp_path):
    """The player and the planner on this process's /clock: a negative /clock and one at
    1e9 s (not the end of the run) are refused by both; the player
    sends its cmd_vel at 0.1 s (and keeps it alive, every keep_alive_period, 0.1 s, when
    it keeps up with the clock; at least within cmd_vel_timeout) and its jump at
    0.6 s as scheduled, counts the refusals on
    diagnostics, and exits 0 at its end (1 s)."""
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(
        "/**:\n  ros__parameters:\n    lead_time: 0.2\n    keep_alive_period: 0.1\n"
        "    diagnostics_period: 0.2\n"
        "    scenario:\n      duration: 1.0\n      speed_command_times: [0.1]\n"
        "      speed_commands: [0.5]\n      jump_times: [0.6]\n      jump_clearances: [0.3]\n")
    planner = start_planner(launch)
    player = launch("wheelleg_planner.ros.scenario_node", *project_params(scenario))
    graph = Graph(ros_client)
    graph.connect()
    graph.ros.spin_until(lambda: "ready: planner matched" in player.output()
                         or (graph.tick() or False), 20.0, "the player to be ready")
    graph.clock(-1)
    graph.clock(1_000_000_000)
    while graph.t_ns < 1_100_000_000 and player.proc.poll() is None:
        graph.tick()
    graph.ros.spin_until(lambda: player.proc.poll() is not None, 5.0, "the player's exit")
    assert player.proc.returncode == 0 and "Traceback" not in player.output()
    assert "negative stamp" in player.output() and "max_clock_jump 1 s" in player.output()
    speeds = [c.linear.x for c in graph.cmd_vels]
    # at 0.1 s, then every keep_alive_period (0.1 s) of the player's clock; a player that
    # lags under load sees /clock in jumps and its sim-time timer fires once per jump,
    # but it must still beat the planner's cmd_vel_timeout (0.5 s): 3 over 0.1-1.0 s
    assert set(speeds) == {0.5} and 3 <= len(speeds) <= 11, (
        f"{len(speeds)} cmd_vel: at 0.1 s, then kept alive within cmd_vel_timeout")
    assert [stamp_ns(c.header.stamp) for c in graph.jump_commands] == [600_000_000]
    accepted = [s for s in graph.statuses if s.event == s.EVENT_ACCEPTED]
    assert len(accepted) == 1 and stamp_ns(accepted[0].takeoff_time) == 600_000_000
    values = {kv.key: kv.value for kv in graph.diagnostics["scenario"][-1].values}
    assert values["refused /clock stamp"] == "1" and values["refused /clock jump"] == "1"
    graph.diagnostic("planner", "refused /clock jump", "1")
    alive_and_clean(planner)
