"""The whole node graph over DDS (simulator, planner, controller, scenario player) in
lockstep: the robot balances and drives, and the run equals the in-process loop's."""

from __future__ import annotations


import numpy as np
import pytest


from wheelleg_common.scenario import Scenario
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig
from wheelleg_testing.support import project_params, write_scenario

pytestmark = pytest.mark.dds

DURATION = 2.0  # [s] sim time
SPEED = 0.5  # [m/s]


@pytest.fixture
def scenario_file(tmp_path):
    """A short scenario: 0.5 m/s from t = 0, no jump, 2 s."""
    return write_scenario(tmp_path / "scenario.yaml", DURATION, SPEED)


@pytest.mark.slow
def test_graph_balances_and_matches_the_in_process_loop(launch, ros_client, scenario_file):
    """Over DDS in lockstep the robot stands at 0.85 m while driving at 0.5 m/s, and its
    ground-truth trajectory equals the in-process loop's (same cores, same order) to
    within 1 mm in height and 5 mm along x (the speed command's arrival tick may differ)."""
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    odom: list = []
    qos = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE)
    sub = ros_client.node.create_subscription(Odometry, "ground_truth/odom", odom.append, qos)
    sim_time = ("-p", "use_sim_time:=true")
    launch("wheelleg_planner.ros.planner_node", *project_params("planner.yaml"), *sim_time)
    sim = launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
                 "-p", f"duration:={DURATION}")
    scenario = launch("wheelleg_planner.ros.scenario_node", *project_params(scenario_file),
                      *sim_time)
    # Sim time starts with the controller's first command: before that, everyone else
    # must be matched (the scenario player says so once it sees the planner and /clock).
    ros_client.spin_until(lambda: sub.get_publisher_count() > 0, 30.0, "the odometry publisher")
    ros_client.spin_until(lambda: "ready: planner matched" in scenario.output(), 30.0,
                          "the scenario player to match the planner and /clock")
    launch("wheelleg_control.ros.controller_node", *project_params("controller.yaml"),
           *sim_time)
    ros_client.spin_until(lambda: sim.proc.poll() is not None, 120.0, "the simulator to finish")
    try:
        ros_client.spin_until(lambda: odom and _t(odom[-1]) >= DURATION - 0.1, 5.0, "odometry")
    finally:
        print(f"{len(odom)} odometry messages, last at {_t(odom[-1]) if odom else None} s")
    assert sim.proc.returncode == 0, sim.output()[-2000:]

    graph = {round(_t(m) * 500): (m.pose.pose.position.x, m.pose.pose.position.z) for m in odom}
    loop = InProcessLoop(LoopConfig.from_files())
    try:
        trace = loop.run(Scenario(DURATION, (0.0,), (SPEED,))).arrays()
    finally:
        loop.close()
    ticks = [k for k in range(len(trace["t"])) if k in graph]
    assert len(ticks) > 0.95 * len(trace["t"]), "odometry of almost every tick was received"
    x_graph = np.array([graph[k][0] for k in ticks])
    z_graph = np.array([graph[k][1] for k in ticks])
    # trace rows hold the state at the start of each tick (stamp k / 500 s)
    x_loop, z_loop = trace["x"][ticks], trace["z"][ticks]
    assert np.all(np.abs(z_graph - 0.85) < 0.01), "the robot stands at its stand height"
    assert x_graph[-1] > 0.3, "the robot drove forward"
    print(f"max |dz| = {np.max(np.abs(z_graph - z_loop)):.2e} m, "
          f"max |dx| = {np.max(np.abs(x_graph - x_loop)):.2e} m over {len(ticks)} ticks")
    assert np.max(np.abs(z_graph - z_loop)) < 1e-3
    assert np.max(np.abs(x_graph - x_loop)) < 5e-3


def _t(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
