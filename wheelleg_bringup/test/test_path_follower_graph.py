"""The path follower on the graph over DDS, as a user would run it beside an idle robot
(``scripts/start.sh --idle``): it follows a nav_msgs/Path given on ``path`` in the odom
frame, on ``odom`` alone, stops at its goal and exits; judged from ground truth."""

from __future__ import annotations

import math

import pytest

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from wheelleg_ros.qos import reliable
from wheelleg_testing.support import IdleGraph, project_params

pytestmark = [pytest.mark.dds, pytest.mark.slow]


def _path(points: list[tuple[float, float]], frame: str) -> Path:
    msg = Path()
    msg.header.frame_id = frame
    for x, y in points:
        pose = PoseStamped()
        pose.header.frame_id = frame
        pose.pose.position.x, pose.pose.position.y = x, y
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def test_the_follower_drives_a_path_from_the_path_topic_and_stops_at_its_goal(
        ros_domain, ros_client, launch, tmp_path):
    """A 3 m straight, then a quarter circle of 1.5 m radius to the left, published on
    ``path`` (transient local) to a follower started with no path of its own: it says it
    follows it, the robot drives it (ground truth within 0.35 m of the path), stops within
    0.4 m of its end and the follower exits 0 ("goal reached"). Measured: 0.25 m off the
    path at most (the arc at 1.5 m/s, 1 rad/s: the torso leans into it and the odometry
    drifts), stopped 0.26 m from the end (the planner's jerk-limited ramp-down from the
    approach speed goes past the 0.1 m goal tolerance). A path in another frame
    is refused with a log line and changes nothing."""
    r = 1.5
    points = [(0.1 * i, 0.0) for i in range(31)]
    points += [(3.0 + r * math.sin(a), r - r * math.cos(a))
               for a in [k * (math.pi / 2) / 30 for k in range(1, 31)]]
    end = points[-1]
    truth: list[tuple[float, float, float]] = []

    def on_odom(msg: Odometry) -> None:
        p = msg.pose.pose.position
        truth.append((p.x, p.y, msg.twist.twist.linear.x))

    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    with IdleGraph(ros_domain, tmp_path):
        ros_client.node.create_subscription(Odometry, "/ground_truth/odom", on_odom,
                                            reliable(1000))
        follower = launch("wheelleg_navigation.ros.path_follower_node",
                          *project_params("path_follower.yaml"), "-p", "square.side:=0.0")
        pub = ros_client.node.create_publisher(Path, "/path", latched)
        ros_client.spin_until(lambda: pub.get_subscription_count() > 0, 30.0,
                              "the follower to subscribe to path")
        pub.publish(_path([(0.0, 0.0), (1.0, 0.0)], "map"))  # refused: not odom
        ros_client.spin_until(lambda: "path refused: frame 'map'" in follower.output(), 10.0,
                              "the refusal of a path in map")
        pub.publish(_path(points, "odom"))
        ros_client.spin_until(lambda: "following a path of 61 poses" in follower.output(),
                              20.0, "the follower to take the path")
        ros_client.spin_until(lambda: follower.proc.poll() is not None, 60.0,
                              "the follower to reach its goal and exit")
        assert follower.proc.returncode == 0, follower.output()
        assert "goal reached" in follower.output()
        ros_client.spin_until(lambda: truth and all(abs(v) < 0.02 for _, _, v in truth[-100:]),
                              30.0, "the robot at rest")
    x0, y0, _ = truth[0]
    xs = [(x - x0, y - y0) for x, y, _ in truth]

    def off_path(x: float, y: float) -> float:
        straight = abs(y) if x <= 3.0 else math.inf
        arc = abs(math.hypot(x - 3.0, y - r) - r) if x >= 3.0 - 1e-9 else math.inf
        return min(straight, arc, math.hypot(x - end[0], y - end[1]))

    worst = max(off_path(x, y) for x, y in xs)
    final = math.hypot(xs[-1][0] - end[0], xs[-1][1] - end[1])
    print(f"cross-track max {worst:.3f} m, stopped {final:.3f} m from the goal")
    assert worst < 0.35
    assert final < 0.4
