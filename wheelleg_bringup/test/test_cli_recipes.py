"""The README's ``ros2`` command-line recipes, run as written with the real ros2 CLI
against ``scripts/start.sh --idle`` (skipped where no ros2 CLI is installed).

Checks that every command given by topic or action is answered (the jump_status in the
bag answers each jump command; ``ros2 action send_goal`` prints the result), the
standard topics and the action are listed with their types, a parameter reads back, is
described (unit, read-only, read at start) and a change is refused, the planner's SI
limits are parameters, a cmd_vel publisher that stops stops the robot, and ``scripts/bag
info`` lists /tf.
"""

from __future__ import annotations

import re
import subprocess

import pytest

from wheelleg_bag.reader import Bag
from diagnostic_msgs.msg import DiagnosticArray
from wheelleg_msgs.msg import JumpStatus, WbcStatus
from wheelleg_ros.qos import reliable
from wheelleg_common.params import config_dir, read_params_file
from wheelleg_testing.support import NO_ROS2_CLI, REPO, IdleGraph, ros2_cli, ros2_run, ros2_until

CLI = ros2_cli()
pytestmark = [pytest.mark.dds, pytest.mark.skipif(CLI is None, reason=NO_ROS2_CLI)]
#: scripts/jump's H_pt for a 0.25 m top: top + the derived margin (config/planner.yaml).
TOPIC_JUMPS = 2
#: BodyReference.PHASE_STANCE: a jump's last phase change (the buffer has ended).
STANCE = 0


@pytest.mark.slow
def test_readme_cli_recipes_are_answered_every_time(ros_domain, ros_client, tmp_path):
    """The graph idle; then, with the real CLI: topic/action lists, param get and a
    refused param set, the planner's read-only SI limits, drive by topic (``-r 10``: cmd_vel
    must keep coming) and jump by topic (``--once -w 2 --keep-alive 1``: the planner and
    the recorder matched, and the writer alive 1 s to resend to a reader that matched it
    late) and by action, echo; once the cmd_vel publisher is stopped, the robot stops by
    itself (cmd_vel_timeout); every jump command has its answer in the bag."""
    with IdleGraph(ros_domain, tmp_path) as graph:
        env = graph.env
        drive = None
        try:
            listed = ["/tf [tf2_msgs/msg/TFMessage]", "/tf_static [tf2_msgs/msg/TFMessage]",
                      "/jump_command [wheelleg_msgs/msg/JumpCommand]",
                      "/joint_states [sensor_msgs/msg/JointState]"]
            topics = ros2_until(CLI, env, listed, "topic", "list", "-t")
            for line in listed:
                assert line in topics, topics
            jump = "/jump [wheelleg_msgs/action/Jump]"
            assert jump in ros2_until(CLI, env, [jump], "action", "list", "-t")
            # param get refuses a node the daemon has not discovered yet ("Node not found")
            assert "/controller" in ros2_until(CLI, env, ["/controller"], "node", "list")
            tf_rate = read_params_file(config_dir() / "controller.yaml", "controller")["tf_rate"]
            got = ros2_run(CLI, env, "param", "get", "/controller", "tf_rate")
            assert f"Double value is: {float(tf_rate)}" in got, got
            refused = subprocess.run([str(CLI), "param", "set", "/controller", "tf_rate", "10.0"],
                                     env=env, capture_output=True, text=True, timeout=60, cwd=REPO)
            assert "Setting parameter failed" in refused.stdout + refused.stderr, refused
            assert "read-only" in refused.stdout + refused.stderr, refused
            described = ros2_run(CLI, env, "param", "describe", "/controller", "tf_rate")
            assert "Read only: true" in described and "read at start" in described, described
            assert "[Hz of sim time]" in described, described

            limit = ros2_run(CLI, env, "param", "get", "/planner", "limits.max_forward_speed")
            assert "Double value is: 3.0" in limit, limit
            publish = ("topic", "pub", "--once", "-w", "2", "--keep-alive", "1")
            drive = subprocess.Popen([str(CLI), "topic", "pub", "-r", "10", "/cmd_vel",
                                      "geometry_msgs/msg/Twist", "{linear: {x: 0.5}}"],
                                     env=env, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL, cwd=REPO)
            result = ros2_run(CLI, env, "action", "send_goal", "/jump",
                              "wheelleg_msgs/action/Jump", "{obstacle_height: 0.30}")
            assert "Goal accepted" in result and "accepted: true" in result, result
            clearance = float(re.search(r"apex_clearance: ([-0-9.e]+)", result).group(1))
            assert clearance >= 0.30, result
            diagnostics: list = []
            ros_client.node.create_subscription(DiagnosticArray, "/diagnostics",
                                                diagnostics.append, reliable(100))
            statuses: list = []
            ros_client.node.create_subscription(JumpStatus, "/jump_status", statuses.append,
                                                reliable(100))
            for k in range(TOPIC_JUMPS):
                ros2_run(CLI, env, *publish, "/jump_command", "wheelleg_msgs/msg/JumpCommand",
                         "{obstacle_height: 0.25}")
                # the jump ends (back in stance) before the next one is sent
                ros_client.spin_until(lambda: any(
                    s.event == JumpStatus.EVENT_PHASE_CHANGE and s.phase == STANCE
                    and s.jump_id == 2 + k for s in statuses), 60.0, f"jump {2 + k} to end")
            speed = ros2_run(CLI, env, "topic", "echo", "--once", "--field", "forward_speed",
                             "/wbc/status")
            assert abs(float(speed.split()[0]) - 0.5) < 0.1, speed
            drive.terminate()  # Ctrl-C: the robot stops cmd_vel_timeout later, by itself
            drive.wait(30)
            ros_client.spin_until(lambda: any(
                st.name == "planner" and "cmd_vel timed out" in st.message
                for d in diagnostics for st in d.status), 30.0,
                "the planner's diagnostics to say that cmd_vel timed out")
            wbc: list = []
            ros_client.node.create_subscription(WbcStatus, "/wbc/status", wbc.append,
                                                reliable(100))
            ros_client.spin_until(lambda: wbc and abs(wbc[-1].forward_speed) < 0.05, 20.0,
                                  "the robot to stop after the cmd_vel time-out")
        finally:  # the ros2 daemon this test started
            if drive is not None and drive.poll() is None:
                drive.kill()
            subprocess.run([str(CLI), "daemon", "stop"], env=env, capture_output=True,
                           timeout=30)
    bag_dir = graph.bag()
    bag = Bag(bag_dir)
    answers = [m for _, _, m in bag.decoded(["/jump_status"]) if m.event in (0, 1)]
    assert len(answers) == 1 + TOPIC_JUMPS, [(m.event, m.reason) for m in answers]
    assert all(m.accepted for m in answers), [m.reason for m in answers]
    info = subprocess.run([str(REPO / "scripts" / "bag"), "info", str(bag_dir)], env=env,
                          capture_output=True, text=True, timeout=120, cwd=REPO)
    assert info.returncode == 0 and "/tf " in info.stdout, info.stdout + info.stderr
