"""One recorder, one bag, several robots, over DDS: with ``namespaces:=['/robot1',
'/robot2']`` the recorder subscribes at start to every relative declared topic in each
robot's namespace and to the absolute ones (/clock) once, with the log lines start.sh
waits for per namespace (``subscribed to /robot2/joint_states ``, ``/robot2/joint_states:
1 publisher(s) matched``); what two publishers in /robot1 and /robot2 send lands on each
robot's own topic, and the bag tools see two robots."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

from dds_helpers import RECORDER, recorder_args, wait_for_output
from wheelleg_bag import robots
from wheelleg_bag.reader import Bag
from wheelleg_bag.recording import RecorderConfig, declared_entries, in_namespaces
from wheelleg_common.settings import load_node_config

NAMESPACES = ("/robot1", "/robot2")
COUNT = 20


def test_declared_topics_per_namespace():
    """Relative entries once per namespace (in order), absolute ones once; "" keeps them
    relative (the recorder's namespace: one robot as before); a relative namespace stays
    inside the recorder's; a bad or empty list is refused."""
    entries = [("/clock", "rosgraph_msgs/msg/Clock", False),
               ("joint_states", "sensor_msgs/msg/JointState", False),
               ("body_plan", "wheelleg_msgs/msg/BodyPlan", True)]
    topics = [t for t, _, _ in in_namespaces(entries, NAMESPACES)]
    assert topics == ["/clock", "/robot1/joint_states", "/robot1/body_plan",
                      "/robot2/joint_states", "/robot2/body_plan"]
    assert in_namespaces(entries, ("",)) == entries
    assert [t for t, _, _ in in_namespaces(entries, ("fleet/r1",))][1] == "fleet/r1/joint_states"
    assert in_namespaces(entries, ("/robot1",))[2] == ("/robot1/body_plan",
                                                       "wheelleg_msgs/msg/BodyPlan", True)
    config = load_node_config(RecorderConfig, "recorder")
    assert config.namespaces == ("",), "config/recorder.yaml: one robot by default"
    assert config.declared_subscriptions() == declared_entries(config.declared_topics)
    import dataclasses

    for bad in ((), ("/robot 1",)):
        with pytest.raises(ValueError, match="namespaces"):
            dataclasses.replace(config, namespaces=bad)


@pytest.mark.dds
def test_recorder_subscribes_each_robots_topics(launch, ros_client, tmp_path: Path):
    """See the module docstring."""
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    bag = tmp_path / "robots"
    config = load_node_config(RecorderConfig, "recorder")
    absolute = [n for n, _, _ in declared_entries(config.declared_topics) if n.startswith("/")]
    recorder = launch(RECORDER, *recorder_args(
        bag, "-p", "namespaces:=['/robot1','/robot2']",
        "-p", f"include_regex:={'|'.join(absolute)}|/robot[12]/.*"))
    wait_for_output(ros_client, recorder, "ready: recording", 30.0)
    out = recorder.output()
    for name, _, _ in declared_entries(config.declared_topics):
        if name.startswith("/"):
            assert out.count(f"subscribed to {name} ") == 1, name
            continue
        for ns in NAMESPACES:
            assert f"subscribed to {ns}/{name} " in out, f"{ns}/{name}"
        assert f"subscribed to /{name} " not in out, "not in the root namespace"

    pubs = {ns: ros_client.node.create_publisher(
        JointState, robots.join(ns, "joint_states"),
        QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)) for ns in NAMESPACES}
    for ns, pub in pubs.items():
        wait_for_output(ros_client, recorder, f"{ns}/joint_states: 1 publisher(s) matched", 30.0)
        ros_client.spin_until(lambda p=pub: p.get_subscription_count() > 0, 30.0, f"{ns} matched")
    for k in range(COUNT):
        for i, (ns, pub) in enumerate(pubs.items()):
            msg = JointState(name=["j"], position=[float(100 * (i + 1) + k)])
            msg.header.stamp.nanosec = k * 2_000_000
            pub.publish(msg)
    for pub in pubs.values():
        assert pub.wait_for_all_acked(Duration(seconds=10.0))
    recorder.proc.send_signal(signal.SIGINT)
    assert recorder.proc.wait(timeout=30) == 0, recorder.output()[-3000:]

    with Bag(bag) as b:
        assert robots.robot_namespaces(b.topics) == list(NAMESPACES)
        for i, ns in enumerate(NAMESPACES):
            got = [m.position[0] for _, _, m in b.decoded([robots.join(ns, "joint_states")])]
            assert got == [float(100 * (i + 1) + k) for k in range(COUNT)], ns


@pytest.mark.dds
def test_replay_takes_one_robot(launch, ros_client, tmp_path: Path):
    """The player refuses a bag of two robots without a namespace (exit 2, the message
    naming both); with namespace robot2 it plays robot2's joint_states and /clock, and
    nothing of robot1's."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from dds_helpers import PLAYER, player_args
    from wheelleg_bag.dict_bag import stamp, write_bag

    rows = []
    for k in range(COUNT):
        rows.append(("/clock", "rosgraph_msgs/msg/Clock", 10**9 + k * 10**6, {"clock": stamp(k)}))
        for i, ns in enumerate(NAMESPACES):
            rows.append((robots.join(ns, "joint_states"), "sensor_msgs/msg/JointState",
                         10**9 + k * 10**6 + i + 1, {"position": [float(100 * (i + 1) + k)]}))
    write_bag(tmp_path / "two", rows)

    refused = launch(PLAYER, *player_args(tmp_path / "two"))
    assert refused.proc.wait(timeout=30) == 2
    assert ("the bag holds robots /robot1, /robot2: choose one with --ns"
            in refused.output()), refused.output()[-2000:]
    assert "Traceback" not in refused.output()

    got: dict[str, list] = {"/robot1/joint_states": [], "/robot2/joint_states": [], "/clock": []}
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    for name in got:
        cls = Clock if name == "/clock" else JointState
        ros_client.node.create_subscription(cls, name, lambda m, n=name: got[n].append(m), qos)
    player = launch(PLAYER, *player_args(tmp_path / "two", "-p", "namespace:=robot2",
                                         "-p", "wait_for_subscribers:=1"))
    ros_client.spin_until(lambda: len(got["/robot2/joint_states"]) == COUNT
                          and len(got["/clock"]) == COUNT, 30.0, "robot2's replay")
    assert player.proc.wait(timeout=30) == 0, player.output()[-2000:]
    assert [m.position[0] for m in got["/robot2/joint_states"]] == [
        float(200 + k) for k in range(COUNT)]
    assert got["/robot1/joint_states"] == [] and "/robot1/" not in player.output()
