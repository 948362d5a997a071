"""Obstacle detector node: the boxes ahead of the robot from its depth camera.

Subscribes ``camera/depth/image_rect_raw`` (sensor_msgs/Image, 16UC1 [mm], 0 = no data,
as realsense2_camera and the simulator publish it), ``camera/depth/camera_info`` (the
intrinsics), ``odom`` (nav_msgs/Odometry: the robot's own pose, never ground truth) and
``/tf_static`` (the camera's mount). For each image it finds the ground and the obstacles
in the robot's corridor (wheelleg_perception.obstacle_detector) and publishes
``obstacles`` (wheelleg_msgs/ObstacleArray: distance, height, depth with their
uncertainty, in the heading frame) and ``obstacle_markers`` (visualization_msgs/
MarkerArray in the odom frame, for RViz and Foxglove). ``diagnostics`` (status
``obstacle_detector``) counts the images used and skipped and says why one was skipped.
"""

from __future__ import annotations

import sys

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.clock import Clock as RclpyClock
from rclpy.clock_type import ClockType
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray
from wheelleg_msgs.msg import Obstacle as ObstacleMsg
from wheelleg_msgs.msg import ObstacleArray

from wheelleg_common.levels import OK, WARN
from wheelleg_perception.camera_pose import CameraPose, Transform
from wheelleg_perception.detector_config import ObstacleDetectorConfig
from wheelleg_perception.obstacle_detector import detect, heading_frame_points
from wheelleg_ros.diagnostics import diagnostic_array
from wheelleg_ros.node_runner import run_node
from wheelleg_ros.parameters import declare_config
from wheelleg_ros.qos import TF_STATIC, reliable


def _ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class ObstacleDetectorNode(Node):
    """depth image -> obstacle_detector.detect -> obstacles, obstacle_markers."""

    def __init__(self, **node_options: object) -> None:
        super().__init__("obstacle_detector", **node_options)
        self.config = c = declare_config(self, ObstacleDetectorConfig, "detector parameters")
        self.pose = CameraPose(c.base_frame)
        self.intrinsics: tuple[float, float, float, float] | None = None
        self.used = self.skipped = 0
        self.last_skip = ""
        self.pub_obstacles = self.create_publisher(ObstacleArray, "obstacles", reliable(10))
        self.pub_markers = self.create_publisher(MarkerArray, "obstacle_markers", reliable(10))
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, "diagnostics", reliable(10))
        self.create_subscription(Image, "camera/depth/image_rect_raw", self._on_image,
                                 reliable(5))
        self.create_subscription(CameraInfo, "camera/depth/camera_info", self._on_info,
                                 reliable(5))
        self.create_subscription(Odometry, "odom", self._on_odom, reliable(50))
        self.create_subscription(TFMessage, "/tf_static", self._on_static, TF_STATIC)
        self.create_timer(c.diagnostics_period, self._publish_diagnostics,
                          clock=RclpyClock(clock_type=ClockType.STEADY_TIME))

    def _on_info(self, msg: CameraInfo) -> None:
        k = msg.k
        self.intrinsics = (k[0], k[4], k[2], k[5])

    def _on_odom(self, msg: Odometry) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        self.pose.add_odometry(_ns(msg.header.stamp), Transform.from_xyz_quat(
            (p.x, p.y, p.z), (q.x, q.y, q.z, q.w)))

    def _on_static(self, msg: TFMessage) -> None:
        for t in msg.transforms:
            r, q = t.transform.translation, t.transform.rotation
            self.pose.add_static(t.header.frame_id, t.child_frame_id, Transform.from_xyz_quat(
                (r.x, r.y, r.z), (q.x, q.y, q.z, q.w)))

    def _on_image(self, msg: Image) -> None:
        if msg.encoding != "16UC1" or msg.step != 2 * msg.width:
            return self._skip(f"image encoding {msg.encoding!r} (step {msg.step}): 16UC1 wanted")
        if self.intrinsics is None:
            return self._skip("no camera_info yet")
        stamp = _ns(msg.header.stamp)
        pose = self.pose.heading_from(msg.header.frame_id, stamp)
        if isinstance(pose, str):
            return self._skip(pose)
        camera, odom_from_heading = pose
        depth = np.frombuffer(bytes(msg.data), dtype=np.uint16).reshape(msg.height, msg.width)
        points = heading_frame_points(depth, self.intrinsics, camera.rotation,
                                      camera.translation)
        found = detect(points, camera.translation, self.config.detector)
        self.used += 1
        out = ObstacleArray()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = self.config.odom_frame
        out.obstacles = [ObstacleMsg(
            distance=o.distance, distance_sigma=o.sigma_distance, height=o.height,
            height_sigma=o.sigma_height, depth=o.depth, depth_known=o.depth_known,
            points=o.points) for o in found]
        self.pub_obstacles.publish(out)
        self.pub_markers.publish(self._markers(found, odom_from_heading, msg.header.stamp))

    def _markers(self, found, odom_from_heading: Transform, stamp) -> MarkerArray:
        """A box per obstacle in odom (its seen extent, the corridor's width) after a
        DELETEALL, so that gone obstacles vanish."""
        markers = [Marker(action=Marker.DELETEALL)]
        width = 2.0 * self.config.detector.corridor_half_width
        yaw_c, yaw_s = odom_from_heading.rotation[0, 0], odom_from_heading.rotation[1, 0]
        for i, o in enumerate(found):
            m = Marker(type=Marker.CUBE, action=Marker.ADD, id=i, ns="obstacles")
            m.header.frame_id, m.header.stamp = self.config.odom_frame, stamp
            depth = max(o.depth, 0.02)
            centre = odom_from_heading.rotation @ np.array(
                [o.distance + depth / 2, 0.0, o.height / 2]) + odom_from_heading.translation
            m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(v) for v in centre)
            half = np.arctan2(yaw_s, yaw_c) / 2  # a rotation about z by the heading
            m.pose.orientation.z, m.pose.orientation.w = float(np.sin(half)), float(np.cos(half))
            m.scale.x, m.scale.y, m.scale.z = float(depth), width, float(max(o.height, 0.01))
            m.color.r, m.color.g, m.color.a = (0.2, 0.8, 0.6) if o.depth_known else (1.0, 0.6, 0.6)
            markers.append(m)
        return MarkerArray(markers=markers)

    def _skip(self, why: str) -> None:
        self.skipped += 1
        if why != self.last_skip:
            self.get_logger().warning(f"depth image skipped: {why}")
        self.last_skip = why

    def _publish_diagnostics(self) -> None:
        level = OK if self.used and not self.skipped else WARN
        message = "ok" if level == OK else (self.last_skip or "no depth image yet")
        self.pub_diagnostics.publish(diagnostic_array(
            self.get_name(), "wheelleg_perception", level, message,
            {"images_used": self.used, "images_skipped": self.skipped}, 0))


def main(args: list[str] | None = None) -> int:
    """Entry point: ``obstacle_detector_node --ros-args --params-file config/perception.yaml``."""
    return run_node(ObstacleDetectorNode, "obstacle_detector", __doc__, args)


if __name__ == "__main__":
    sys.exit(main())
