"""The simulator's depth camera over DDS: with camera.enabled, realsense2_camera's topic
names and types at the camera's rate of sim time, the intrinsics of the config, and the
mount on /tf_static (REP-103 optical frame)."""

from __future__ import annotations

import numpy as np
import pytest

from wheelleg_common.params import dataclass_from_params, read_project_params
from wheelleg_sim.depth_camera import DepthCameraConfig
from wheelleg_testing.sim_client import SimClient
from wheelleg_testing.support import project_params

pytestmark = pytest.mark.dds

CONFIG = dataclass_from_params(DepthCameraConfig, read_project_params("simulator"),
                               prefix="camera.", source="config/sim.yaml")


def test_the_camera_publishes_depth_images_and_intrinsics_in_lockstep(launch, ros_client):
    """Lockstep, the test answering every state for 0.4 s of sim time: an image and a
    camera_info at every state past a multiple of 1/30 s (12 frames after 0), 16UC1
    in mm, the config's size and intrinsics (K, P), frame camera_depth_optical_frame;
    the ground fills the lower rows (about 1-9 m), the sky above reads 0 (no data); the
    frames base_link -> camera_link -> camera_depth_optical_frame are on /tf_static."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import CameraInfo, Image
    from tf2_msgs.msg import TFMessage

    launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
           "-p", "camera.enabled:=true", "-p", "duration:=0.0")
    many = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    images, infos, statics = [], [], []
    node = ros_client.node
    node.create_subscription(Image, "camera/depth/image_rect_raw", images.append, many)
    node.create_subscription(CameraInfo, "camera/depth/camera_info", infos.append, many)
    node.create_subscription(TFMessage, "/tf_static", statics.append, QoSProfile(
        depth=10, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    client = SimClient(ros_client)
    ros_client.spin_until(lambda: client.states, 30.0, "the first joint_states")
    ros_client.spin_until(lambda: client.pub.get_subscription_count() > 0, 10.0,
                          "the simulator to match joint_commands")
    for _ in range(200):  # 0.4 s at 500 Hz
        client.answer(np.zeros(6))
        client.next_state()
    period = round(1e9 / CONFIG.rate)
    expected = sorted({-(-k * period // 2_000_000) * 2_000_000 for k in range(1, 13)})
    ros_client.spin_until(lambda: {client.stamp_ns(m) for m in images} >= set(expected)
                          and len(infos) >= 12, 10.0, "12 frames")
    stamps = sorted({client.stamp_ns(m) for m in images if client.stamp_ns(m) > 0})
    assert stamps[:12] == expected, stamps  # (the frame at 0 may precede the match)
    image = images[-1]
    assert (image.encoding, image.width, image.height, image.step) == (
        "16UC1", CONFIG.width, CONFIG.height, 2 * CONFIG.width)
    assert image.header.frame_id == "camera_depth_optical_frame"
    depth = np.frombuffer(bytes(image.data), dtype=np.uint16).reshape(
        CONFIG.height, CONFIG.width) * 1e-3
    lower, upper = depth[-10:], depth[:5]
    assert np.mean(lower > 0) > 0.9 and 0.8 < np.median(lower[lower > 0]) < 2.0
    assert np.all(upper == 0.0), "the sky is no data"
    fx, fy, cx, cy = CONFIG.intrinsics()
    info = infos[-1]
    assert list(info.k) == pytest.approx([fx, 0, cx, 0, fy, cy, 0, 0, 1])
    assert list(info.p) == pytest.approx([fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0])
    ros_client.spin_until(lambda: any(t.child_frame_id == "camera_depth_optical_frame"
                                      for m in statics for t in m.transforms), 10.0,
                          "the camera's frames on /tf_static")
    frames = {(t.header.frame_id, t.child_frame_id): t for m in statics for t in m.transforms}
    mount = frames[("base_link", "camera_link")].transform.translation
    assert (mount.x, mount.y, mount.z) == pytest.approx(CONFIG.mount_xyz)
    q = frames[("camera_link", "camera_depth_optical_frame")].transform.rotation
    assert (q.x, q.y, q.z, q.w) == pytest.approx((-0.5, 0.5, -0.5, 0.5), abs=1e-9)
