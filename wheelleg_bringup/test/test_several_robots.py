"""Several robots in one world: the PyBullet world side by side, the simulator node's
lockstep over every robot, and ``scripts/start.sh --robots 2`` (one simulator, one
/clock, one bag; a second graph on the same domain is refused)."""

from __future__ import annotations

import json
import os
import subprocess
import time

import numpy as np
import pytest

from wheelleg_testing.sim_client import SimClient

from wheelleg_bag.reader import Bag
from wheelleg_common.params import config_dir
from wheelleg_testing.support import REPO, project_params
from wheelleg_description.files import urdf_path
from wheelleg_sim.sim_config import check_robot_namespaces
from wheelleg_sim.world import SimConfig, SimWorld

PERIOD_NS = 2_000_000  # config/sim.yaml: control_rate 500 Hz


def test_robots_stand_in_their_lanes_and_read_like_one_robot():
    """Two robots start robot_spacing apart along +y, each with its own copy of a box;
    driven with the same torques each one's state, relative to its own start, equals
    that of a robot alone in a world."""
    config = SimConfig.from_files()
    config = type(config)(**{**config.__dict__, "obstacle_x": (1.0,), "obstacle_depth": (0.3,),
                             "obstacle_width": (1.0,), "obstacle_height": (0.2,)})
    torques = np.array([5.0, 20.0, 1.0, -5.0, 20.0, 1.0])
    with SimWorld(config, urdf_path(), robots=2) as pair, SimWorld(config, urdf_path()) as alone:
        import pybullet as pb

        assert len(pair.robots) == 2 and len(pair.obstacle_ids) == 2
        starts = [pb.getBasePositionAndOrientation(r.robot_id, physicsClientId=pair.client_id)[0]
                  for r in pair.robots]
        assert starts[1][1] - starts[0][1] == pytest.approx(config.robot_spacing)
        boxes = [pb.getBasePositionAndOrientation(b, physicsClientId=pair.client_id)[0]
                 for b in pair.obstacle_ids]
        assert sorted(round(b[1], 6) for b in boxes) == [0.0, config.robot_spacing]
        for robot in pair.robots:
            robot.apply_torques(torques)
        alone.apply_torques(torques)
        for _ in range(100):
            pair.step(2)
            alone.step(2)
        for robot in pair.robots:
            s, a = robot.state(), alone.state()
            assert np.allclose(s.base_position, a.base_position, atol=1e-9)
            assert np.allclose(s.q, a.q, atol=1e-9)
            assert np.allclose(s.wheel_centers, a.wheel_centers, atol=1e-9)


def test_robot_namespaces_are_checked():
    """[""] is one robot; names must be distinct ROS names without slashes."""
    check_robot_namespaces(("",))
    check_robot_namespaces(("robot1", "robot2"))
    for bad in (("robot1", "robot1"), ("/robot1",), ("1robot",), ("a", ""), ()):
        with pytest.raises(ValueError):
            check_robot_namespaces(bad)


def _spin_for(ros_client, seconds: float) -> None:
    """Spin the test client for ``seconds`` (to see that nothing comes)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        ros_client.executor.spin_once(timeout_sec=0.02)


@pytest.mark.dds
def test_lockstep_waits_for_every_robot(launch, ros_client):
    """With two robots, sim time starts when both have answered and each state waits
    for both answers (robot 1 alone does not step the world); each robot's frames are
    prefixed and /tf_static places robot2/odom robot_spacing to the left of robot1's."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from tf2_msgs.msg import TFMessage

    launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
           "-p", "robot_namespaces:=['robot1','robot2']", "-p", "lockstep_timeout:=30.0",
           "-p", "duration:=0.0")
    latched = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    statics: list = []
    ros_client.node.create_subscription(TFMessage, "/tf_static", statics.append, latched)
    one, two = SimClient(ros_client, "robot1/"), SimClient(ros_client, "robot2/")
    for c in (one, two):
        ros_client.spin_until(lambda c=c: c.states and c.description and c.imus, 30.0,
                              "each robot's first state and description")
        ros_client.spin_until(lambda c=c: c.pub.get_subscription_count() > 0, 10.0,
                              "the simulator to match each joint_commands")
    assert two.imus[-1].header.frame_id == "robot2/imu_link"
    ros_client.spin_until(lambda: statics, 10.0, "/tf_static")
    lanes = {t.child_frame_id: t.transform.translation.y for t in statics[-1].transforms}
    assert lanes == {"robot1/odom": 0.0, "robot2/odom": SimConfig.from_files().robot_spacing}

    one.answer(np.zeros(6))
    _spin_for(ros_client, 1.0)
    assert SimClient.stamp_ns(one.states[-1]) == 0, "robot1 alone must not start sim time"
    waiting = [d["_message"] for d in two.diag_values()]
    assert any("waiting for the first joint command" in m for m in waiting), waiting
    two.answer(np.zeros(6))
    for _ in range(10):
        for c in (one, two):
            c.next_state()
        stamps = {SimClient.stamp_ns(c.states[-1]) for c in (one, two)}
        assert len(stamps) == 1, "both robots' states are of one sim time"
        one.answer(np.zeros(6))
        _spin_for(ros_client, 0.05)
        assert SimClient.stamp_ns(one.states[-1]) == stamps.pop(), \
            "one answer of two must not step the world"
        two.answer(np.zeros(6))
    two.next_state()
    assert SimClient.stamp_ns(two.states[-1]) == 11 * PERIOD_NS


def _start(tmp_path, domain: int, *args: str) -> subprocess.Popen:
    env = dict(os.environ, WHEELLEG_RUNS_DIR=str(tmp_path / "out"),
               WHEELLEG_BAGS_DIR=str(tmp_path / "bags"))
    return subprocess.Popen(["bash", str(REPO / "scripts" / "start.sh"), "--domain-id",
                             str(domain), *args], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env, cwd=REPO,
                            start_new_session=True)


@pytest.mark.slow
@pytest.mark.dds
def test_start_sh_runs_two_robots_in_one_world_and_refuses_a_second_graph(ros_domain, tmp_path):
    """start.sh --robots 2: one simulator, a controller per robot, one bag with both
    robots' topics from t = 0; metrics per robot, neither fell. Meanwhile a second
    start.sh on the same domain refuses to start (exit 2), naming the simulator."""
    run = _start(tmp_path / "a", ros_domain, "--robots", "2", "--duration", "1.5")
    try:
        deadline = time.monotonic() + 90.0
        log = tmp_path / "a" / "out"
        # sim time runs (start.sh no longer holds the simulator: a stopped process
        # does not answer a new participant's discovery)
        while not any(log.glob("*/simulator.log")) or "claims" not in next(
                log.glob("*/simulator.log")).read_text():
            assert run.poll() is None, run.stdout.read()
            assert time.monotonic() < deadline, "the simulator did not start"
            time.sleep(0.1)  # polling a log file
        second = _start(tmp_path / "b", ros_domain, "--no-record", "--duration", "1")
        out, _ = second.communicate(timeout=60)
        assert second.returncode == 2, out
        assert "already has a simulator" in out and "/simulator" in out, out
        assert not (tmp_path / "b" / "bags").exists() or not any((tmp_path / "b" / "bags").iterdir())
        out, _ = run.communicate(timeout=120)
    finally:
        if run.poll() is None:
            os.killpg(run.pid, 9)
    assert run.returncode == 0, out
    assert "/robot1: deadline summary" in out and "/robot2: deadline summary" in out, out
    metrics = json.loads(next((tmp_path / "a" / "out").glob("*/metrics.json")).read_text())
    robots = metrics["robots"]
    assert set(robots) == {"/robot1", "/robot2"}, robots
    bag = Bag(next((tmp_path / "a" / "bags").iterdir()))
    for ns in ("/robot1", "/robot2"):
        for topic in ("joint_states", "joint_commands", "wbc/status", "ground_truth/odom"):
            assert f"{ns}/{topic}" in bag.topics, (ns, topic, sorted(bag.topics))
        first = next(bag.decoded([f"{ns}/joint_commands"]))[2]
        assert first.header.stamp.sec == 0 and first.header.stamp.nanosec == 0
    assert "/clock" in bag.topics and "/joint_states" not in bag.topics


@pytest.mark.dds
def test_a_second_clock_publisher_is_an_error(launch, ros_client):
    """Another node publishing /clock on the domain (a second simulator, a replay with
    /clock): the simulator says so at ERROR on diagnostics, naming the node."""
    from rosgraph_msgs.msg import Clock

    launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
           "-p", "duration:=0.0")
    client = SimClient(ros_client)
    ros_client.spin_until(lambda: client.states, 30.0, "the first joint_states")
    ros_client.node.create_publisher(Clock, "/clock", 10)

    def reported() -> bool:
        return any(d["_level"] == b"\x02" and "/wheelleg_test_client" in d["_message"]
                   for d in client.diag_values())

    ros_client.spin_until(reported, 10.0, "an ERROR naming the second /clock publisher")
