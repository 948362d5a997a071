"""Path follower node: drives the robot along a nav_msgs/Path in ``odom`` on the robot's
own odometry, and asks for a jump at each marked obstacle on it.

Subscribes ``odom`` (nav_msgs/Odometry, the controller's estimate; never ground truth)
and ``path`` (nav_msgs/Path in the odom frame, transient local: a new path replaces the
one followed); until a path comes it follows the one of its parameters (``square.*``; 0 =
none). On each odom message it runs the regulated pure pursuit
(wheelleg_navigation.path_follower) and publishes ``cmd_vel`` (geometry_msgs/Twist: at
the odom rate, so the planner's cmd_vel_timeout holds) and, at a mark's trigger point,
``jump_command`` (wheelleg_msgs/JumpCommand, stamped with the odom stamp, the distance
along the path). A refusal on ``jump_status`` stops the robot, as does a jump it cannot
ask for on a straight approach in time. ``followed_path`` (transient local) shows the path
followed; ``diagnostics`` (status ``path_follower``) its progress, lap, cross-track error
(from odom), jumps and why it stopped.

A lockstep peer: it reports on ``lockstep_progress`` each odom stamp once the commands
for it are out, so that a lockstep simulator waits for it (the odom period, 0.02 s at 50
Hz, must stay below the simulator's ``peer_lag``), and "done" at the goal, where it exits.
"""

from __future__ import annotations

import math
import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry, Path
from rclpy.clock import Clock as RclpyClock
from rclpy.clock_type import ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from wheelleg_msgs.msg import BodyPlan, JumpCommand, JumpStatus

from wheelleg_common.levels import ERROR, OK, WARN
from wheelleg_common.rotations import quat_to_rpy
from wheelleg_navigation.follower_config import PathFollowerConfig
from wheelleg_navigation.jump_marks import describe
from wheelleg_navigation.path import PlanarPath
from wheelleg_navigation.path_follower import PathFollower
from wheelleg_ros.diagnostics import diagnostic_array
from wheelleg_ros.lockstep_progress import ProgressReporter
from wheelleg_ros.node_runner import run_node
from wheelleg_ros.parameters import declare_config
from wheelleg_ros.qos import reliable, transient_local


def _ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class PathFollowerNode(Node):
    """odom -> PathFollower -> cmd_vel, jump_command."""

    def __init__(self, **node_options: object) -> None:
        super().__init__("path_follower", **node_options)
        self.config = declare_config(self, PathFollowerConfig, "path follower parameters")
        c = self.config
        self.follower: PathFollower | None = None
        self.finished = False
        self.planner_running = False
        self.ready = False
        self.awaiting_answer = False
        self.last = None  # the last FollowerStep
        self.stamp_ns = 0
        self.odom_seen = False  # an odom came (the simulator runs)
        self.pub_twist = self.create_publisher(Twist, "cmd_vel", reliable(10))
        self.pub_jump = self.create_publisher(JumpCommand, "jump_command", reliable(10))
        self.pub_path = self.create_publisher(Path, "followed_path", transient_local(1))
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, "diagnostics", reliable(10))
        self.progress = ProgressReporter(self)
        self.create_subscription(Odometry, "odom", self._on_odom, reliable(10))
        self.create_subscription(Path, "path", self._on_path, transient_local(1))
        self.create_subscription(JumpStatus, "jump_status", self._on_jump_status, reliable(10))
        self.create_subscription(BodyPlan, "body_plan", self._on_plan, transient_local(1))
        square = c.square.path()
        if square is not None:
            self._follow(square, c.square.laps, f"the {c.square.side:g} m square "
                         f"(corners r {c.square.corner_radius:g} m) x {c.square.laps}")
        self.create_timer(c.diagnostics_period, self._publish_diagnostics,
                          clock=RclpyClock(clock_type=ClockType.STEADY_TIME))
        self.create_timer(0.05, self._check_ready, clock=RclpyClock(clock_type=ClockType.STEADY_TIME))

    # -- inputs ------------------------------------------------------------------------
    def _on_plan(self, _msg: BodyPlan) -> None:
        self.planner_running = True

    def _check_ready(self) -> None:
        """Ready once the planner runs and takes cmd_vel and jump_command: then sim time
        may start (the first progress report, sent again until the first odom: the
        simulator may not have matched the first)."""
        if self.ready and not self.odom_seen and not self.finished:
            self.progress.report(0, again=True)
        if self.ready or not (self.planner_running and self.pub_twist.get_subscription_count()
                              and self.pub_jump.get_subscription_count()):
            return
        self.ready = True
        self.get_logger().info("ready: planner matched")
        self.progress.report(0)

    def _on_path(self, msg: Path) -> None:
        if msg.header.frame_id.rsplit("/", 1)[-1] != self.config.odom_frame:
            self.get_logger().error(f"path refused: frame '{msg.header.frame_id}' is not "
                                    f"the odometry frame '{self.config.odom_frame}'")
            return
        try:
            path = PlanarPath([(p.pose.position.x, p.pose.position.y) for p in msg.poses])
        except ValueError as exc:
            self.get_logger().error(f"path refused: {exc}")
            return
        self._follow(path, 1, f"a path of {len(msg.poses)} poses from the path topic")

    def _on_jump_status(self, msg: JumpStatus) -> None:
        if not self.awaiting_answer or msg.event == JumpStatus.EVENT_PHASE_CHANGE:
            return
        self.awaiting_answer = False
        if msg.event == JumpStatus.EVENT_REJECTED and self.follower is not None:
            self.follower.jump_refused(f"jump refused by the planner: {msg.reason}")
            self.get_logger().error(f"{self.follower.stopped}: stopping")

    def _on_odom(self, msg: Odometry) -> None:
        self.stamp_ns = _ns(msg.header.stamp)
        self.odom_seen = True
        if self.follower is None or self.finished or not self.ready:
            self.progress.report(self.stamp_ns)
            return
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        heading = quat_to_rpy((q.x, q.y, q.z, q.w))[2]
        values = (p.x, p.y, heading, msg.twist.twist.linear.x)
        if not all(map(math.isfinite, values)):
            self.get_logger().error("odom not finite: stopping", throttle_duration_sec=1.0)
            self._send(0.0, 0.0)
            self.progress.report(self.stamp_ns)
            return
        was_stopped = self.follower.stopped
        step = self.follower.step(self.stamp_ns * 1e-9, *values)
        self.last = step
        self._send(step.forward_speed, step.yaw_rate)
        if step.jump is not None:
            self._ask_jump(msg, step)
        if step.stopped and not was_stopped:
            self.get_logger().error(step.stopped)
        if step.done:
            self.get_logger().info(f"goal reached at t = {self.stamp_ns * 1e-9:.2f} s "
                                   f"({step.progress:.2f} m)")
            self._finish()  # "done" to the simulator: no progress report after it
            return
        self.progress.report(self.stamp_ns)

    # -- outputs -----------------------------------------------------------------------
    def _follow(self, path: PlanarPath, laps: int, what: str) -> None:
        c = self.config
        self.follower = PathFollower(path, c.pursuit, c.jumps, laps)
        self.finished = False
        msg = Path()
        msg.header.frame_id = c.odom_frame
        for x, y in path.xy[:: max(1, len(path.xy) // 2000)]:
            pose = PoseStamped()
            pose.header.frame_id = c.odom_frame
            pose.pose.position.x, pose.pose.position.y = float(x), float(y)
            pose.pose.orientation.w = 1.0
            msg.poses.append(pose)
        self.pub_path.publish(msg)
        jumps = "; ".join(describe(p) for p in self.follower.passes) or "no jumps"
        self.get_logger().info(f"following {what}: {path.length:.2f} m; {jumps}")

    def _send(self, speed: float, yaw_rate: float) -> None:
        twist = Twist()
        twist.linear.x, twist.angular.z = float(speed), float(yaw_rate)
        self.pub_twist.publish(twist)

    def _ask_jump(self, odom: Odometry, step) -> None:
        cmd = JumpCommand()
        cmd.header.stamp = odom.header.stamp
        cmd.header.frame_id = odom.child_frame_id
        cmd.obstacle_height = float(step.jump.obstacle_height)
        cmd.wheel_clearance = float(step.jump.wheel_clearance)
        cmd.has_distance = True
        cmd.distance_to_obstacle = float(step.distance_to_obstacle)
        cmd.obstacle_depth = float(step.obstacle_depth)
        self.pub_jump.publish(cmd)
        self.awaiting_answer = True
        self.get_logger().info(f"t = {self.stamp_ns * 1e-9:.2f} s: {describe(step.jump)}, "
                               f"{step.distance_to_obstacle:.2f} m ahead")

    def _finish(self) -> None:
        """The goal: the simulator waits for this node no more, then the last command and
        the totals are out before it exits."""
        self.finished = True
        self.progress.done()
        self._publish_diagnostics()
        self.pub_twist.wait_for_all_acked(Duration(seconds=0.5))

    def _publish_diagnostics(self) -> None:
        f, step = self.follower, self.last
        if f is None:
            level, message = WARN, "no path: waiting for one on the path topic"
        elif f.stopped:
            level, message = ERROR, f.stopped
        elif not self.ready:
            level, message = WARN, "waiting for the planner"
        else:
            level, message = OK, "goal reached" if f.done else "following"
        values = {} if f is None else {
            "progress": f"{f.progress:.2f}", "path_length": f"{f.path.length:.2f}",
            "lap": f.lap, "jumps_asked": f"{f.jumps_asked} of {len(f.passes)}",
            "cross_track": "-" if step is None else f"{step.projection.cross_track:.3f}"}
        self.pub_diagnostics.publish(diagnostic_array(
            self.get_name(), "wheelleg_navigation", level, message, values, self.stamp_ns))


def main(args: list[str] | None = None) -> int:
    """Entry point: ``path_follower_node --ros-args --params-file config/path_follower.yaml``."""
    return run_node(PathFollowerNode, "path_follower", __doc__, args,
                    done=lambda node: node.finished)


if __name__ == "__main__":
    sys.exit(main())
