"""wheelleg_container: its command line, and the simulator, the controller and the
planner composed in one process over DDS: the same nodes on the graph (names, one
process) and the same run as the in-process loop, to the last digit."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from wheelleg_bringup.container import main, parse
from wheelleg_common.scenario import Scenario
from wheelleg_testing.support import REPO, project_params, write_scenario


def test_the_short_form_gives_each_kind_no_arguments_and_the_rest_to_all():
    common, specs = parse(["sim", "controller", "--ros-args", "-r", "__ns:=/robot1"])
    assert common == ["--ros-args", "-r", "__ns:=/robot1"]
    assert specs == [("sim", []), ("controller", [])]


def test_each_node_gets_the_arguments_after_its_kind():
    common, specs = parse(["--ros-args", "-r", "__ns:=/a", "--node", "sim", "--ros-args",
                           "-p", "duration:=2.0", "--node", "planner"])
    assert common == ["--ros-args", "-r", "__ns:=/a"]
    assert specs == [("sim", ["--ros-args", "-p", "duration:=2.0"]), ("planner", [])]


@pytest.mark.parametrize("argv, why", [
    (["sim", "teleop"], "unknown node kind 'teleop'"),
    (["sim", "sim"], "each kind at most once"),
    ([], "no node given"),
    (["--node"], "--node needs a kind"),
])
def test_bad_command_lines_are_refused_with_the_reason(argv, why, capsys):
    assert main(argv) == 2
    assert why in capsys.readouterr().err


def test_help_lists_the_kinds(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "sim, controller, joint_hold, planner, scenario" in out


@pytest.fixture
def fast_announcements(monkeypatch):
    """The test's participant announces itself every 0.2 s (the recorder's Fast DDS
    profile), so that the container, started after it, finds it at once (with Fast DDS's
    3 s it can take seconds: the run would be over)."""
    from wheelleg_bag.ros.recorder_node import FASTDDS_PROFILE

    monkeypatch.setenv("FASTRTPS_DEFAULT_PROFILES_FILE", str(FASTDDS_PROFILE))


@pytest.mark.dds
@pytest.mark.slow
def test_composed_nodes_keep_their_names_and_the_run_is_the_in_process_run(
        ros_domain, fast_announcements, ros_client, launch, tmp_path):
    from builtin_interfaces.msg import Time
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Header

    from wheelleg_common.lockstep import DONE_SEC, PROGRESS_TOPIC

    from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig

    duration = 1.6
    scenario_file = write_scenario(tmp_path / "scenario.yaml", duration, 0.5, 0.4, 0.3)
    odom: list = []
    sub = ros_client.node.create_subscription(
        Odometry, "ground_truth/odom", odom.append,
        QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE))
    # The test is a lockstep peer too (named in lockstep_peers: sim time waits for its
    # first report): it reports "done" once it has matched the odometry and its graph
    # shows the four nodes, so that it records the run and sees every name.
    progress = ros_client.node.create_publisher(Header, PROGRESS_TOPIC, QoSProfile(
        depth=10, reliability=ReliabilityPolicy.RELIABLE))
    scenario = launch("wheelleg_planner.ros.scenario_node", *project_params(scenario_file))
    log = open(tmp_path / "container.log", "w")
    container = subprocess.Popen(
        [sys.executable, "-m", "wheelleg_bringup.container",
         "--node", "sim", "--ros-args", *project_params("sim.yaml"),
         "-p", f"duration:={duration}", "-p", "real_time_factor:=0.0",
         "-p", "lockstep_peers:=planner,scenario,wheelleg_test_client",
         "--node", "planner", "--ros-args", *project_params("planner.yaml"),
         "-p", "use_sim_time:=true",
         "--node", "controller"],
        stdout=log, stderr=subprocess.STDOUT, env=dict(os.environ), cwd=REPO)
    seen: set[str] = set()  # the graph's node names while the container runs
    expected = {"/simulator", "/planner", "/controller", "/scenario"}

    def ended() -> bool:
        seen.update(f"{ns.rstrip('/')}/{n}"
                    for n, ns in ros_client.node.get_node_names_and_namespaces())
        # the test is a lockstep peer: sim time waits for it until the graph shows all
        if sub.get_publisher_count() > 0 and expected <= seen:
            progress.publish(Header(frame_id="/wheelleg_test_client",
                                    stamp=Time(sec=DONE_SEC)))
        return container.poll() is not None

    try:
        ros_client.spin_until(ended, 120.0, "the container to end with the simulator's "
                                            "duration")
        assert container.returncode == 0, (tmp_path / "container.log").read_text()[-3000:]
    finally:
        if container.poll() is None:
            container.send_signal(signal.SIGINT)
            container.wait(timeout=20)
        log.close()
    assert expected <= seen, seen
    text = (tmp_path / "container.log").read_text()
    assert "3 nodes in one process, one executor: /simulator, /planner, /controller" in text
    ros_client.spin_until(lambda: odom and odom[-1].header.stamp.sec >= 1, 10.0, "odometry")
    assert scenario.proc.wait(timeout=20) == 0

    loop = InProcessLoop(LoopConfig.from_files())
    try:
        trace = loop.run(Scenario(duration, (0.0,), (0.5,), (0.4,), (0.3,))).arrays()
    finally:
        loop.close()
    graph = {round((m.header.stamp.sec + m.header.stamp.nanosec * 1e-9) * 500):
             m.pose.pose.position for m in odom}
    # every tick from the first one received: the simulator's writer can match the test's
    # reader after the test's reader matched it (discovery is not symmetric under load),
    # so the very first ticks may be missed; the jump (0.4 s) is in any case
    first = min(graph)
    assert first <= 0.2 * 500, f"odometry only from tick {first}"
    ticks = range(first, len(trace["t"]))
    missing = [k for k in ticks if k not in graph]
    assert not missing, f"odometry of every tick: {len(missing)} missing, from {missing[:5]}"
    z = np.array([graph[k].z for k in ticks])
    x = np.array([graph[k].x for k in ticks])
    assert z.max() > 1.0, "the robot jumped"
    want_z, want_x = trace["z"][first:], trace["x"][first:]
    assert np.max(np.abs(z - want_z)) < 1e-9 and np.max(np.abs(x - want_x)) < 1e-9
