"""Fault injection into the simulator node over DDS: hostile joint_commands, a
second commander, huge efforts, a commander that leaves or is killed, and lockstep
determinism on a loaded machine. Each test checks that the node stays up, that the
fault is reported (log line and diagnostics) and what the robot got."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from wheelleg_testing.sim_client import SimClient

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.params import config_dir
from wheelleg_testing.support import project_params

pytestmark = pytest.mark.dds

PERIOD_NS = 2_000_000  # config/sim.yaml: control_rate 500 Hz
VALID = np.array([5.0, -5.0, 1.0, 5.0, -5.0, 1.0])
WHEELS = [JOINT_NAMES.index("left_wheel"), JOINT_NAMES.index("right_wheel")]


def start_sim(launch, ros_client, *params: str):
    """A lockstep simulator (config/sim.yaml and ``params``) and a client matched with it."""
    node = launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
                  "-p", "duration:=0.0", *params)
    client = SimClient(ros_client)
    ros_client.spin_until(lambda: client.states, 30.0, "the first joint_states")
    ros_client.spin_until(lambda: client.pub.get_subscription_count() > 0, 10.0,
                          "the simulator to match joint_commands")
    return node, client


def latest(client) -> dict[str, str]:
    values = client.diag_values()
    return values[-1] if values else {}


def wait_diag(client, condition, timeout: float, what: str) -> dict[str, str]:
    """Spin until the simulator's latest diagnostics satisfy ``condition``; return them."""
    client.ros.spin_until(lambda: bool(latest(client)) and condition(latest(client)),
                          timeout, what)
    return latest(client)


def stamp_of(ns: int):
    from builtin_interfaces.msg import Time

    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def publish(client, efforts, names=JOINT_NAMES, sec=None, nanosec=None, pub=None):
    """A joint_commands message answering the latest state, with the stamp's fields
    replaced where given (raw ints, as a hostile sender can put them on the wire)."""
    msg = client.JointState()
    msg.header.stamp = stamp_of(now_ns(client))  # a copy: the state's stamp stays as it is
    if sec is not None:
        msg.header.stamp.sec = sec
    if nanosec is not None:
        msg.header.stamp.nanosec = nanosec
    msg.name = list(names)
    msg.effort = [float(e) for e in efforts]
    (pub or client.pub).publish(msg)


def now_ns(client) -> int:
    return client.stamp_ns(client.states[-1])


# Bad stamps: the message answers no state, the simulator keeps waiting for the answer.
BAD_STAMPS = [
    ("negative sec (the issue's message)", dict(sec=-1)),
    ("most negative sec", dict(sec=-2**31)),
    ("nanosec >= 1e9", dict(nanosec=1_500_000_000)),
    ("far future (sec 2^31 - 1)", dict(sec=2**31 - 1)),
    ("one period ahead", "ahead"),
    ("between two periods", "between"),
]
# Late stamps: an answer to a state already stepped (stale), never applied.
STALE_STAMPS = [("zero (the start state)", dict(sec=0, nanosec=0)), ("one period back", "back")]
# Bad content stamped now: an answer, but refused: the held command is applied.
BAD_CONTENT = [
    ("non-finite", "NaN", [np.nan] * 6, JOINT_NAMES),
    ("non-finite", "inf", [0.0] * 5 + [np.inf], JOINT_NAMES),
    ("non-finite", "-inf in another order", [-np.inf] + [0.0] * 5, list(reversed(JOINT_NAMES))),
    ("size", "5 efforts for 6 names", [0.0] * 5, JOINT_NAMES),
    ("size", "no efforts", [], JOINT_NAMES),
    ("names", "unknown name", [0.0] * 6, [*JOINT_NAMES[:5], "tail"]),
    ("names", "a name twice", [0.0] * 6, [*JOINT_NAMES[:5], JOINT_NAMES[0]]),
    ("names", "a joint missing", [0.0] * 5, JOINT_NAMES[:5]),
    ("names", "empty message", [], []),
    ("names", "10000 unknown names", [0.0] * 10000, [f"j{i}" for i in range(10000)]),
]


def test_bad_joint_commands_are_refused_counted_and_the_node_goes_on(launch, ros_client):
    """Every kind of bad joint_commands: none raises (the node lives, no traceback), each
    is refused with a throttled log line naming the reason and counted per kind on
    diagnostics; a bad stamp is no answer (the next valid one is applied at once), bad
    content stamped now is an answer that gets the held command."""
    node, client = start_sim(launch, ros_client)
    publish(client, VALID)
    client.next_state()  # sim time runs; the client is the commander
    for what, change in BAD_STAMPS + STALE_STAMPS:
        t = now_ns(client)
        if change == "ahead":
            change = dict(sec=(t + PERIOD_NS) // 10**9, nanosec=(t + PERIOD_NS) % 10**9)
        elif change == "between":
            change = dict(nanosec=(t + PERIOD_NS // 2) % 10**9)
        elif change == "back":
            change = dict(sec=(t - PERIOD_NS) // 10**9, nanosec=(t - PERIOD_NS) % 10**9)
        publish(client, VALID * 3, **change)
        publish(client, VALID)  # same writer: after the bad one
        state = client.next_state()
        np.testing.assert_allclose(state.effort, VALID, err_msg=what)
        assert client.stamp_ns(state) == t + PERIOD_NS, f"{what}: one step, on the valid answer"
    for kind, what, efforts, names in BAD_CONTENT:
        publish(client, efforts, names=names)
        state = client.next_state()
        np.testing.assert_allclose(state.effort, VALID, err_msg=f"{what}: the held command")
        publish(client, VALID)
        client.next_state()
    expected = {"stamp": len(BAD_STAMPS), "stale": len(STALE_STAMPS), "non-finite": 3,
                "size": 2, "names": 5}
    values = wait_diag(
        client, lambda v: all(v.get(f"refused joint_commands {k}") == str(n)
                              for k, n in expected.items()),
        5.0, f"the refusal counts {expected} on diagnostics")
    print({k: v for k, v in values.items() if k.startswith("refused") or "command" in k})
    assert values["commands_rejected"] == str(sum(expected.values()) - len(STALE_STAMPS))
    assert values["commands_stale"] == str(len(STALE_STAMPS))
    assert node.proc.poll() is None, "the simulator lives"
    out = node.output()
    assert "Traceback" not in out and "Exception" not in out
    # One line per kind and second: the first of each kind is in the log.
    for reason in ("negative stamp (sec -1)", "stamp 0.000 s answers a state already "
                   "stepped", "non-finite effort", "6 names but 5 efforts",
                   "unknown joint name"):
        assert f"joint_commands: refused a message: {reason}" in out, reason
    assert out.count("refused a message: negative stamp") == 1, "throttled"
    assert any("refused" in w for w in client.warnings()), "a WARN on diagnostics"
    assert node.stop() == 0


def _rogue(ros_client, name: str = "rogue"):
    """A second node in the test process with its own joint_commands publisher."""
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    rogue = rclpy.create_node(name, context=ros_client.context)
    pub = rogue.create_publisher(
        client_type(), "joint_commands",
        QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
    return rogue, pub


def client_type():
    from sensor_msgs.msg import JointState

    return JointState


def _gid_of(ros_client, node_name: str) -> str:
    infos = ros_client.node.get_publishers_info_by_topic("joint_commands")
    return next(bytes(i.endpoint_gid[:16]).hex() for i in infos if i.node_name == node_name)


def test_a_second_commander_is_detected_within_1_s_and_not_applied(launch, ros_client):
    """A rogue node publishing joint_commands beside the commander: an ERROR on
    diagnostics and in the log within 1 s of its discovery, naming both nodes and GIDs;
    its answers do not step the lockstep and are never applied; they are counted."""
    node, client = start_sim(launch, ros_client)
    publish(client, VALID)
    client.next_state()  # the client claims joint_commands
    rogue, rogue_pub = _rogue(ros_client)
    try:
        ros_client.spin_until(lambda: rogue_pub.get_subscription_count() > 0, 10.0,
                              "the simulator to match the rogue publisher")
        matched = time.monotonic()
        values = wait_diag(client, lambda v: "2 publishers on joint_commands" in v["_message"],
                           5.0, "the second publisher on diagnostics")
        detected = time.monotonic() - matched
        print(f"detected {detected:.3f} s after the match: {values['_message']}")
        assert detected < 1.0
        assert values["_level"] == b"\x02" or values["level"] == "ERROR"
        assert values["joint_commands_publishers"] == "2"
        rogue_label = f"/rogue (gid {_gid_of(ros_client, 'rogue')})"
        client_label = f"/wheelleg_test_client (gid {_gid_of(ros_client, 'wheelleg_test_client')})"
        assert rogue_label in values["_message"] and client_label in values["_message"]
        assert values["commander"] == client_label
        assert "[ERROR]" in node.output() and rogue_label in node.output()

        # The rogue answers alone: no step.
        t = now_ns(client)
        publish(client, np.full(6, 50.0), pub=rogue_pub)
        wait_diag(client, lambda v: v["commands_foreign"] == "1", 5.0, "one foreign command")
        assert now_ns(client) == t, "the rogue's answer does not step the simulator"
        # The rogue answers first, the commander second: the commander's torques apply.
        for _ in range(5):
            publish(client, np.full(6, 50.0), pub=rogue_pub)
            publish(client, VALID)
            state = client.next_state()
            np.testing.assert_allclose(state.effort, VALID)
        wait_diag(client, lambda v: v["commands_foreign"] == "6"
                  and v["refused joint_commands foreign"] == "6", 5.0, "6 foreign commands")
        assert "not the commander /wheelleg_test_client" in node.output()
    finally:
        rogue.destroy_node()
    wait_diag(client, lambda v: v["joint_commands_publishers"] == "1", 5.0,
              "one publisher again")
    assert "one publisher on joint_commands again" in node.output()
    assert node.proc.poll() is None


def test_commands_not_attributable_are_reported(launch, ros_client):
    """With attribute_commands false (publishers cannot be told apart) a second
    publisher is an ERROR saying that the commands are not attributable."""
    node, client = start_sim(launch, ros_client, "-p", "attribute_commands:=false")
    publish(client, VALID)
    client.next_state()
    rogue, rogue_pub = _rogue(ros_client)
    try:
        ros_client.spin_until(lambda: rogue_pub.get_subscription_count() > 0, 10.0,
                              "the simulator to match the rogue publisher")
        values = wait_diag(client, lambda v: "commands not attributable" in v["_message"],
                           5.0, "'commands not attributable' on diagnostics")
        assert values["level"] == "ERROR" and values["commands_attributable"] == "false"
        assert "publishers cannot be told apart" in node.output()
    finally:
        rogue.destroy_node()


def test_huge_efforts_are_clamped_and_reported(launch, ros_client):
    """Efforts beyond the URDF limits (1e6, -1e300): the robot gets the limits, and the
    clamping is counted per joint, a WARN on diagnostics and a log line."""
    node, client = start_sim(launch, ros_client)
    publish(client, VALID)
    client.next_state()
    publish(client, [0.0, 1e6, 0.0, 0.0, 0.0, -1e300])
    state = client.next_state()
    np.testing.assert_allclose(state.effort, [0.0, 400.0, 0.0, 0.0, 0.0, -60.0])
    values = wait_diag(client, lambda v: v["clamped_commands"] == "1", 5.0,
                       "the clamped command on diagnostics")
    assert values["clamped left_knee"] == values["clamped right_wheel"] == "1"
    assert values["level"] == "WARN" and "clamped efforts (beyond the URDF limits)" \
        in values["_message"]
    assert "left_knee 1e+06 to 400 N m" in node.output()


def test_a_commander_that_leaves_gets_the_safe_command_at_error(launch, ros_client):
    """The commander's publisher leaves the graph: the simulator steps on at real time,
    holds the last command (WARN), then the safe command (ERROR, with the time it
    began); a new publisher then claims and commands again."""
    node, client = start_sim(launch, ros_client)
    for _ in range(3):
        publish(client, VALID)
        client.next_state()
    ros_client.node.destroy_publisher(client.pub)
    values = wait_diag(client, lambda v: v["command_source"] == "safe", 5.0,
                       "the safe command on diagnostics")
    print(values["_message"])
    assert values["level"] == "ERROR"
    assert "no publisher on joint_commands" in values["_message"]
    assert "no valid command for 20 ms: safe command (damping 20 N m s/rad" in values["_message"]
    out = node.output()
    assert "[WARN]" in out and "no valid command: holding the last one (of t = 0.004 s" in out
    assert "[ERROR]" in out and "safe command (damping 20 N m s/rad, zero wheel torque) " \
        "since t = 0.02" in out
    ros_client.spin_until(lambda: np.all(np.asarray(client.states[-1].effort)[WHEELS] == 0.0),
                          5.0, "a state stepped with the safe command (wheels free)")

    from rclpy.qos import QoSProfile, ReliabilityPolicy
    client.pub = ros_client.node.create_publisher(
        client.JointState, "joint_commands",
        QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
    ros_client.spin_until(lambda: client.pub.get_subscription_count() > 0, 10.0,
                          "the simulator to match the new publisher")

    def answered() -> bool:  # the simulator steps at real time: answer the newest state
        publish(client, VALID)
        return np.allclose(client.states[-1].effort, VALID)

    ros_client.spin_until(answered, 5.0, "the new publisher's command applied")
    wait_diag(client, lambda v: v["command_source"] == "command", 5.0, "commands again")
    assert "valid commands again at t = " in node.output()
    assert node.proc.poll() is None


def _controller(launch, *params: str):
    return launch("wheelleg_control.ros.controller_node",
                  *project_params("controller.yaml"),
                  "-p", "require_reference:=false", *params)


def test_a_killed_controller_gets_the_safe_command_at_error(launch, ros_client):
    """The controller is killed (SIGKILL: its publisher stays in the graph until DDS
    notices): the lockstep wait times out after lockstep_timeout (1 s here), then the
    simulator steps at real time on the held, then the safe command, at ERROR."""
    node, client = start_sim(launch, ros_client, "-p", "lockstep_timeout:=1.0")
    ros_client.node.destroy_publisher(client.pub)  # the controller alone commands
    controller = _controller(launch)
    ros_client.spin_until(lambda: now_ns(client) >= 100_000_000, 60.0,
                          "0.1 s of sim time with the controller")
    wait_diag(client, lambda v: v["commander"].startswith("/controller (gid "), 5.0,
              "the controller named as the commander")
    controller.proc.send_signal(signal.SIGKILL)
    controller.proc.wait(10)
    values = wait_diag(client, lambda v: v["command_source"] == "safe", 10.0,
                       "the safe command on diagnostics")
    assert values["level"] == "ERROR" and "safe command" in values["_message"]
    out = node.output()
    assert "no joint command for 1 s at t = " in out and "from the commander /controller" in out
    assert "[ERROR]" in out and "no valid command for 20 ms: safe command" in out
    assert node.proc.poll() is None


def _lockstep_run(launch, ros_client, duration: float, busy: int):
    """Simulator + controller in lockstep for ``duration`` s of sim time, with ``busy``
    busy-loop processes running from before the first command to the end: the
    ground-truth pose and joint angles of every tick, and the simulator's summary."""
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    ticks: dict[int, list[float]] = {}
    joints: dict[int, list[float]] = {}
    qos = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)

    def on_odom(m) -> None:
        p, q = m.pose.pose.position, m.pose.pose.orientation
        ticks[SimClient.stamp_ns(m) // PERIOD_NS] = [p.x, p.y, p.z, q.x, q.y, q.z, q.w]

    def on_joints(m) -> None:
        joints[SimClient.stamp_ns(m) // PERIOD_NS] = list(m.position) + list(m.velocity)

    subs = [ros_client.node.create_subscription(Odometry, "ground_truth/odom", on_odom, qos),
            ros_client.node.create_subscription(JointState, "joint_states", on_joints, qos)]
    sim = launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
                 "-p", f"duration:={duration}")
    ros_client.spin_until(lambda: subs[0].get_publisher_count() > 0, 30.0, "the simulator")
    loads = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
             for _ in range(busy)]
    try:
        controller = _controller(launch)
        ros_client.spin_until(lambda: sim.proc.poll() is not None, 120.0,
                              "the simulator to finish")
        controller.stop()  # before the next run in this domain
        last = round(duration * 500)
        ros_client.spin_until(lambda: last in ticks and last in joints, 10.0,
                              "the last tick's odometry and joint state")
    finally:
        for p in loads:
            p.kill()
            p.wait()
        for sub in subs:
            ros_client.node.destroy_subscription(sub)
    assert sim.proc.returncode == 0, sim.output()[-2000:]
    summary = [line for line in sim.output().splitlines() if "summary:" in line]
    return ticks, joints, summary


@pytest.mark.slow
def test_lockstep_trajectory_is_the_same_under_load(launch, ros_client):
    """Simulator + controller in lockstep, 1 s of sim time, on a quiet machine and with
    6 busy-loop processes (on this 2-core machine each process then gets ~1/4 of a
    core): every period is fresh in both, and the trajectories are equal to the last
    digit (the same inputs in the same order give the same floats: nothing in the loop
    depends on wall time while the answers come)."""
    if os.cpu_count() and os.cpu_count() > 16:
        pytest.skip("6 busy processes do not load a machine this size")
    duration = 1.0
    quiet = _lockstep_run(launch, ros_client, duration, busy=0)
    loaded = _lockstep_run(launch, ros_client, duration, busy=6)
    for name, (ticks, joints, summary) in (("quiet", quiet), ("loaded", loaded)):
        print(name, *summary, sep="\n  ")
        assert any("500 periods, fresh 500 (100.0 %)" in line for line in summary), name
    for quiet_run, loaded_run, what in ((quiet[0], loaded[0], "odometry"),
                                        (quiet[1], loaded[1], "joint states")):
        common = sorted(set(quiet_run) & set(loaded_run))
        assert len(common) > 0.95 * 501, f"{what} of almost every tick received"
        a = np.array([quiet_run[k] for k in common])
        b = np.array([loaded_run[k] for k in common])
        print(f"{what}: {len(common)} ticks, max |difference| {np.max(np.abs(a - b)):.3g}")
        np.testing.assert_array_equal(a, b, err_msg=what)
