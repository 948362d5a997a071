"""The cmd_vel time-out over DDS, as a navigation stack relies on it: the commanding node
dies (SIGKILL, no last word) while the robot drives at 2 m/s, and the robot stops by
itself within the distance its limits allow, judged from the simulator's ground truth;
the planner says so on diagnostics."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry

from wheelleg_common.params import config_dir, read_params_file
from wheelleg_planner.limits import stopping_distance
from wheelleg_planner.parameters import load_planner_config
from wheelleg_ros.qos import reliable
from wheelleg_testing.support import REPO, IdleGraph

pytestmark = [pytest.mark.dds, pytest.mark.slow]

SPEED = 2.0  # [m/s]


@pytest.mark.slow
def test_a_dead_commander_stops_the_robot_within_its_limits(ros_domain, ros_client, tmp_path):
    """``scripts/drive 2.0`` (cmd_vel at 10 Hz) until the torso moves at >= 1.95 m/s
    (ground truth), then SIGKILL: the robot comes to rest (< 0.02 m/s) having gone at most
    v (cmd_vel_timeout + 0.1 s between two cmd_vel + 0.1 s of latency) + the jerk-limited
    stopping distance of the planner's limits (3.0 m from 2 m/s) + 0.25 m of tracking, and
    at least that stopping distance - 0.5 m (it ramps down, no sudden stop); the planner's
    diagnostics say "cmd_vel timed out"; no fall (torso height > 0.6 m)."""
    planner = read_params_file(config_dir() / "planner.yaml", "planner")
    timeout = planner["cmd_vel_timeout"]
    assert timeout > 0.0
    odom: list[tuple[float, float, float, float]] = []  # x, y, z [m], forward speed [m/s]
    diagnostics: list[str] = []

    def on_odom(msg: Odometry) -> None:
        p = msg.pose.pose.position
        odom.append((p.x, p.y, p.z, msg.twist.twist.linear.x))

    def on_diagnostics(msg: DiagnosticArray) -> None:
        diagnostics.extend(s.message for s in msg.status if s.name == "planner")

    with IdleGraph(ros_domain, tmp_path) as graph:
        ros_client.node.create_subscription(Odometry, "/ground_truth/odom", on_odom,
                                            reliable(1000))
        ros_client.node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics,
                                            reliable(100))
        drive = subprocess.Popen([sys.executable, "-m", "wheelleg_planner.ros.drive_cli",
                                  f"{SPEED}"], env=graph.env, cwd=REPO,
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            ros_client.spin_until(lambda: odom and odom[-1][3] >= SPEED - 0.05, 60.0,
                                  f"the torso at {SPEED - 0.05} m/s (ground truth)")
        finally:
            drive.kill()
            out = drive.communicate(timeout=30)[0]
        assert "sent: forward speed 2 m/s" in out, out
        killed = len(odom) - 1
        v0 = odom[killed][3]
        ros_client.spin_until(lambda: len(odom) > killed + 500
                              and all(abs(o[3]) < 0.02 for o in odom[-100:]), 60.0,
                              "the robot at rest after the commander died")
        ros_client.spin_until(lambda: any("cmd_vel timed out" in m for m in diagnostics),
                              10.0, "the planner's diagnostics about the time-out")
    x0, y0 = odom[killed][:2]
    x1, y1 = odom[-1][:2]
    travelled = math.hypot(x1 - x0, y1 - y0)
    config = load_planner_config()  # the limits the planner derives for the default robot
    stop = stopping_distance(v0, config.max_forward_acceleration, config.max_forward_jerk)
    allowed = v0 * (timeout + 0.1 + 0.1) + stop + 0.25
    print(f"killed at {v0:.3f} m/s; travelled {travelled:.3f} m after it; allowed "
          f"{allowed:.3f} m (stopping distance {stop:.3f} m)")
    assert travelled <= allowed
    assert travelled >= stop - 0.5, "braked harder than the limits"
    assert min(o[2] for o in odom) > 0.6, "no fall"
