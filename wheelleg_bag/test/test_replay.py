"""Replay over DDS into a subscriber in another process: the bytes received are the
recorded ones, in order, with the recorded spacing scaled by --rate; latched topics are
offered transient local. Re-simulation sends the commands when the live /clock reaches
their recorded sim time."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from dds_helpers import PLAYER, player_args, wait_for_output
from wheelleg_bag.dict_bag import LATCHED, stamp, write_bag

pytestmark = pytest.mark.dds

JOINTS = "/replay/joint_states"
LATCHED_TOPIC = "/replay/description"
COUNT = 300
SPACING_NS = 2_000_000  # recorded spacing [ns]
RATE = 2.0


def _qos(transient_local: bool = False):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if transient_local
                      else DurabilityPolicy.VOLATILE)


def test_replay_is_byte_identical_and_in_order(launch, ros_client, tmp_path: Path):
    """See the module docstring (normal mode)."""
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    rows = [(LATCHED_TOPIC, "std_msgs/msg/String", 1_000, {"data": "<robot name='x'/>"})]
    rows += [(JOINTS, "sensor_msgs/msg/JointState", 2_000 + k * SPACING_NS,
              {"header": {"stamp": stamp(k)}, "name": ["a", "b"], "position": [k * 0.5, -1.0]})
             for k in range(COUNT)]
    payloads = write_bag(tmp_path / "bag", rows, qos={LATCHED_TOPIC: LATCHED})

    received: dict[str, list[tuple[float, bytes]]] = {JOINTS: [], LATCHED_TOPIC: []}
    for topic, cls, latched in ((JOINTS, JointState, False), (LATCHED_TOPIC, String, True)):
        ros_client.node.create_subscription(
            cls, topic, lambda data, t=topic: received[t].append((time.monotonic(), data)),
            _qos(latched), raw=True)
    player = launch(PLAYER, *player_args(tmp_path / "bag", "-p", f"rate:={RATE}",
                                         "-p", "wait_for_subscribers:=1"))
    ros_client.spin_until(lambda: len(received[JOINTS]) == COUNT, 30.0, "the replayed messages")

    assert [d for _, d in received[LATCHED_TOPIC]] == payloads[:1]
    assert [d for _, d in received[JOINTS]] == payloads[1:], "bytes and order as recorded"
    span = received[JOINTS][-1][0] - received[JOINTS][0][0]
    expected = (COUNT - 1) * SPACING_NS * 1e-9 / RATE
    assert expected * 0.8 < span < expected + 0.5, f"spacing: {span:.3f} s for {expected:.3f} s"
    wait_for_output(ros_client, player, f"sent {COUNT + 1} messages", 20.0)
    assert player.proc.wait(timeout=20) == 0
    assert f"{LATCHED_TOPIC} [std_msgs/msg/String] reliable/transient_local" in player.output()


def test_resim_follows_the_live_clock(launch, ros_client, tmp_path: Path):
    """--resim sends only cmd_vel and jump_command, each once the live /clock has reached
    the sim time it was recorded at (the /clock value last received before it)."""
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import Twist
    from rosgraph_msgs.msg import Clock
    from wheelleg_msgs.msg import JumpCommand

    rows = []
    commands = {200: "/cmd_vel", 500: "/cmd_vel", 600: "/jump_command", 800: "/cmd_vel"}
    for ms in range(0, 1001, 10):  # recorded /clock every 10 ms, log time = sim time + 1 s
        rows.append(("/clock", "rosgraph_msgs/msg/Clock", 10**9 + ms * 10**6, {"clock": stamp(ms * 10**6)}))
        rows.append(("/joint_states", "sensor_msgs/msg/JointState", 10**9 + ms * 10**6 + 1, {}))
        if ms in commands:
            kind = commands[ms]
            fields = ({"linear": {"x": ms / 1000}} if kind == "/cmd_vel"
                      else {"obstacle_height": 0.3, "header": {"stamp": stamp(ms * 10**6)}})
            rows.append((kind, "geometry_msgs/msg/Twist" if kind == "/cmd_vel"
                         else "wheelleg_msgs/msg/JumpCommand", 10**9 + ms * 10**6 + 2, fields))
    write_bag(tmp_path / "session", rows)

    live = [0]
    arrivals: list[tuple[str, int]] = []
    for topic, cls in (("/cmd_vel", Twist), ("/jump_command", JumpCommand)):
        ros_client.node.create_subscription(
            cls, topic, lambda _m, t=topic: arrivals.append((t, live[0])), _qos())
    clock = ros_client.node.create_publisher(Clock, "/clock", _qos())
    launch(PLAYER, *player_args(tmp_path / "session", "-p", "resim:=true",
                                "-p", "wait_for_subscribers:=1"))
    ros_client.spin_until(lambda: clock.get_subscription_count() > 0, 30.0, "the player on /clock")
    for ms in range(0, 1201, 5):  # the live sim: 5 ms of sim time per 5 ms of wall time
        live[0] = ms
        clock.publish(Clock(clock=Time(sec=0, nanosec=ms * 10**6)))
        time.sleep(0.004)  # pacing the fake simulator's clock, not synchronizing
        ros_client.executor.spin_once(timeout_sec=0.001)
    ros_client.spin_until(lambda: len(arrivals) == 4, 10.0, "the re-simulated commands")

    assert [t for t, _ in arrivals] == [commands[ms] for ms in sorted(commands)]
    for (_, at), due in zip(arrivals, sorted(commands)):
        assert due <= at <= due + 100, f"command due at {due} ms arrived at live {at} ms"


def test_loop_and_clock_from_bag_time(launch, ros_client, tmp_path: Path):
    """loop replays the bag again and again until SIGINT (then the player exits 0);
    clock publishes /clock from the bag's log times instead of the recorded /clock."""
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String

    start_ns = 5 * 10**9
    rows = [("/clock", "rosgraph_msgs/msg/Clock", start_ns + k * 10**7, {"clock": stamp(777)})
            for k in range(20)]
    rows += [("/replay/text", "std_msgs/msg/String", start_ns + k * 5 * 10**7, {"data": str(k)})
             for k in range(4)]
    write_bag(tmp_path / "loop", rows)
    texts: list[str] = []
    clocks: list[int] = []
    ros_client.node.create_subscription(String, "/replay/text", lambda m: texts.append(m.data), _qos())
    ros_client.node.create_subscription(
        Clock, "/clock", lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec), _qos())
    player = launch(PLAYER, *player_args(tmp_path / "loop", "-p", "loop:=true",
                                         "-p", "clock:=100.0", "-p", "wait_for_subscribers:=1"))
    ros_client.spin_until(lambda: len(texts) >= 10, 30.0, "two loops of the bag")
    assert texts[:8] == ["0", "1", "2", "3"] * 2
    assert clocks and 777 not in clocks, "the recorded /clock is not replayed"
    assert all(start_ns <= c <= start_ns + 2 * 10**8 for c in clocks), "bag time [ns]"
    assert player.stop() == 0
