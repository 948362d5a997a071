"""The depth camera's topics for one robot (wheelleg_sim.depth_camera): the image and its
intrinsics at the camera's rate of sim time, and its frames on ``/tf_static``.

``camera/depth/image_rect_raw`` (sensor_msgs/Image, 16UC1 [mm], 0 = no data, frame
``camera_depth_optical_frame``) and ``camera/depth/camera_info`` (sensor_msgs/CameraInfo,
plumb_bob with no distortion), stamped with the state's sim time, as realsense2_camera
names them; ``/tf_static``: ``base_link -> camera_link -> camera_depth_optical_frame``.
"""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import TransformStamped
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image
from tf2_msgs.msg import TFMessage

from wheelleg_common.rotations import matrix_to_rpy, rpy_to_quat_xyzw
from wheelleg_ros.qos import TF_STATIC, reliable
from wheelleg_sim.depth_camera import OPTICAL_IN_BODY, DepthCamera

#: History of the camera publishers: 1 s at 30 Hz.
CAMERA_DEPTH = 30
BODY_FRAME, OPTICAL_FRAME = "camera_link", "camera_depth_optical_frame"


class CameraIO:
    """Publishes ``camera``'s frames for a robot whose topics start with ``prefix`` and
    frames with ``frame_prefix``; ``base_frame``: the torso's frame."""

    def __init__(self, node: Node, camera: DepthCamera, prefix: str, frame_prefix: str,
                 base_frame: str) -> None:
        self.camera = camera
        c = camera.config
        self.pub_image = node.create_publisher(Image, prefix + "camera/depth/image_rect_raw",
                                               reliable(CAMERA_DEPTH))
        self.pub_info = node.create_publisher(CameraInfo, prefix + "camera/depth/camera_info",
                                              reliable(CAMERA_DEPTH))
        optical = frame_prefix + OPTICAL_FRAME
        self.image = Image(height=c.height, width=c.width, encoding="16UC1",
                           is_bigendian=0, step=2 * c.width)
        self.image.header.frame_id = optical
        fx, fy, cx, cy = c.intrinsics()
        self.info = CameraInfo(height=c.height, width=c.width, distortion_model="plumb_bob",
                               d=[0.0] * 5, k=[fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
                               r=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                               p=[fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0])
        self.info.header.frame_id = optical
        body = frame_prefix + BODY_FRAME
        mount = np.asarray(c.mount_xyz, dtype=float)
        self.pub_static = node.create_publisher(TFMessage, "/tf_static", TF_STATIC)
        self.pub_static.publish(TFMessage(transforms=[
            _transform(frame_prefix + base_frame, body, mount, c.mount_rotation()),
            _transform(body, optical, np.zeros(3), OPTICAL_IN_BODY),
        ]))

    def publish(self, now_ns: int, stamp) -> None:
        """A frame if one is due at ``now_ns`` [ns of sim time] (``stamp``: its message)."""
        if not self.camera.due(now_ns):
            return
        self.image.header.stamp = self.info.header.stamp = stamp
        self.image.data = self.camera.render().tobytes()
        self.pub_image.publish(self.image)
        self.pub_info.publish(self.info)


def _transform(parent: str, child: str, xyz: np.ndarray, rotation: np.ndarray
               ) -> TransformStamped:
    t = TransformStamped()
    t.header.frame_id, t.child_frame_id = parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = (
        float(v) for v in xyz)
    q = t.transform.rotation
    q.x, q.y, q.z, q.w = rpy_to_quat_xyzw(*matrix_to_rpy(rotation))
    return t
