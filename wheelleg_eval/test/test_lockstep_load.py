"""Lockstep is the same run whatever the machine does: the node graph over DDS beside CPU
hogs (busy-loop processes), with the planner and the scenario player starved (every
thread at nice 19 once they are up), gives the in-process loop's trajectory, jump
included, to the last digit, and the jump takes off at its scenario time."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from wheelleg_common.scenario import Scenario
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig
from wheelleg_testing.support import project_params, write_scenario

pytestmark = pytest.mark.dds

DURATION = 2.0  # [s] sim time: the jump is over (back in stance at 1.68 s)
SPEED = 0.5  # [m/s]
JUMP_AT = 0.6  # [s] sim time
CLEARANCE = 0.3  # [m] H_pt
STARVED = 19  # the planner's and the scenario player's priority during the run
TAKEOFF = 1  # wheelleg_msgs/BodyReference.PHASE_TAKEOFF


@pytest.fixture
def scenario_file(tmp_path):
    return write_scenario(tmp_path / "scenario.yaml", DURATION, SPEED, JUMP_AT, CLEARANCE)


@pytest.fixture
def hogs(request):
    """``request.param`` busy-loop shells (`while :; do :; done`) for the test's length."""
    procs = [subprocess.Popen(["sh", "-c", "while :; do :; done"])
             for _ in range(request.param)]
    yield request.param
    for proc in procs:
        proc.kill()
        proc.wait()


@pytest.fixture(scope="module")
def in_process_trace():
    loop = InProcessLoop(LoopConfig.from_files())
    try:
        return loop.run(Scenario(DURATION, (0.0,), (SPEED,), (JUMP_AT,), (CLEARANCE,)))
    finally:
        loop.close()


@pytest.mark.slow
@pytest.mark.realtime  # its CPU hogs would load the other tests: run alone
@pytest.mark.timeout(400)
@pytest.mark.parametrize("hogs", [2, 6], indirect=True, ids=["2-hogs", "6-hogs"])
def test_lockstep_beside_cpu_hogs_is_the_in_process_run(launch, ros_client, scenario_file,
                                                         hogs, in_process_trace):
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from wheelleg_msgs.msg import JumpStatus

    odom: list = []
    statuses: list = []
    qos = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
    sub = ros_client.node.create_subscription(Odometry, "ground_truth/odom", odom.append, qos)
    ros_client.node.create_subscription(JumpStatus, "jump_status", statuses.append, qos)
    sim_time = ("-p", "use_sim_time:=true")
    planner = launch("wheelleg_planner.ros.planner_node", *project_params("planner.yaml"),
                     *sim_time)
    sim = launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
                 "-p", f"duration:={DURATION}", "-p", "real_time_factor:=0.0")
    scenario = launch("wheelleg_planner.ros.scenario_node", *project_params(scenario_file))
    ros_client.spin_until(lambda: sub.get_publisher_count() > 0, 60.0, "the odometry publisher")
    ros_client.spin_until(lambda: "ready: planner matched" in scenario.output(), 60.0,
                          "the scenario player to match the planner and /clock")
    for peer in (planner, scenario):
        renice_threads(peer.proc.pid, STARVED)
    launch("wheelleg_control.ros.controller_node", *project_params("controller.yaml"))
    ros_client.spin_until(lambda: sim.proc.poll() is not None, 300.0, "the simulator to finish")
    ros_client.spin_until(lambda: odom and _t(odom[-1]) >= DURATION - 0.01, 10.0, "odometry")
    assert sim.proc.returncode == 0, sim.output()[-2000:]

    phases = [(s.phase, _t(s)) for s in statuses if s.event == JumpStatus.EVENT_PHASE_CHANGE]
    print(f"{hogs} hogs: {len(odom)} odometry messages; phase changes {phases}; "
          f"simulator: {[line for line in sim.output().splitlines() if 'peer' in line][-3:]}")
    takeoff = [t for phase, t in phases if phase == TAKEOFF]
    assert takeoff and takeoff[0] == pytest.approx(JUMP_AT, abs=1e-9), \
        "the jump takes off at its scenario time"

    graph = {round(_t(m) * 500): m.pose.pose.position for m in odom}
    trace = in_process_trace.arrays()
    ticks = [k for k in range(len(trace["t"])) if k in graph]
    assert len(ticks) == len(trace["t"]), "odometry of every tick was received"
    x = np.array([graph[k].x for k in ticks])
    z = np.array([graph[k].z for k in ticks])
    dx, dz = np.max(np.abs(x - trace["x"])), np.max(np.abs(z - trace["z"]))
    print(f"max |dx| = {dx:.1e} m, max |dz| = {dz:.1e} m; apex z {z.max():.4f} m")
    assert z.max() > 1.0, "the robot jumped"
    assert dx < 1e-9 and dz < 1e-9, "the graph's run is the in-process run"


def renice_threads(pid: int, nice: int) -> None:
    """Every thread of process ``pid`` (the DDS threads too) at CPU priority ``nice``."""
    for task in Path(f"/proc/{pid}/task").iterdir():
        os.setpriority(os.PRIO_PROCESS, int(task.name), nice)


def _t(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
