"""The obstacle detector node over DDS, fed as the graph feeds it: a depth image and
camera_info of the simulator's camera (rendered here, a 0.3 m box 2 m ahead), the
camera's mount on /tf_static and the robot's pose on odom; it publishes the box on
obstacles and a marker on obstacle_markers, and skips (with a reason on diagnostics) an
image it has no pose for."""

from __future__ import annotations

import pytest

from wheelleg_testing.support import project_params

pytestmark = pytest.mark.dds


def test_the_node_finds_the_box_in_the_simulators_image(launch, ros_client):
    import math

    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import TransformStamped
    from nav_msgs.msg import Odometry
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import CameraInfo, Image
    from tf2_msgs.msg import TFMessage
    from visualization_msgs.msg import MarkerArray
    from wheelleg_msgs.msg import ObstacleArray

    import dataclasses

    from test_obstacle_detector import CAMERA  # the same camera
    from wheelleg_common.rotations import matrix_to_rpy, rpy_to_quat_xyzw
    from wheelleg_description.files import urdf_path
    from wheelleg_sim.depth_camera import OPTICAL_IN_BODY, DepthCamera, link_pose
    from wheelleg_sim.world import SimConfig, SimWorld

    config = dataclasses.replace(SimConfig.from_files(), obstacle_x=(2.0,),
                                 obstacle_depth=(0.2,), obstacle_width=(1.0,),
                                 obstacle_height=(0.3,))
    world = SimWorld(config, urdf_path())
    try:
        body = world.robots[0].robot_id
        image = DepthCamera(CAMERA, world.client_id, body, ground_body=world.ground_id).render()
        pos, rot = link_pose(world.client_id, body)
    finally:
        world.close()
    launch("wheelleg_perception.ros.obstacle_detector_node", *project_params("perception.yaml"))
    node = ros_client.node
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    found, markers, diagnostics = [], [], []
    node.create_subscription(ObstacleArray, "obstacles", found.append, reliable)
    node.create_subscription(MarkerArray, "obstacle_markers", markers.append, reliable)
    node.create_subscription(DiagnosticArray, "diagnostics", diagnostics.append, reliable)
    pub_image = node.create_publisher(Image, "camera/depth/image_rect_raw", reliable)
    pub_info = node.create_publisher(CameraInfo, "camera/depth/camera_info", reliable)
    pub_odom = node.create_publisher(Odometry, "odom", reliable)
    pub_static = node.create_publisher(TFMessage, "/tf_static", latched)
    ros_client.spin_until(lambda: pub_image.get_subscription_count() > 0
                          and pub_odom.get_subscription_count() > 0
                          and pub_info.get_subscription_count() > 0, 30.0,
                          "the detector to subscribe")

    def transform(parent, child, xyz, rotation):
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = parent, child
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
        q = rpy_to_quat_xyzw(*matrix_to_rpy(rotation))
        (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
         t.transform.rotation.w) = q
        return t

    fx, fy, cx, cy = CAMERA.intrinsics()
    info = CameraInfo(width=CAMERA.width, height=CAMERA.height,
                      k=[fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0])
    msg = Image(width=CAMERA.width, height=CAMERA.height, encoding="16UC1",
                step=2 * CAMERA.width, data=image.tobytes())
    msg.header.frame_id = "camera_depth_optical_frame"
    msg.header.stamp.sec = 1
    pub_info.publish(info)
    pub_image.publish(msg)  # no pose yet: skipped
    ros_client.spin_until(lambda: any(
        s.level == s.WARN and s.message.startswith("no ") and any(
            v.key == "images_skipped" and v.value != "0" for v in s.values)
        for d in diagnostics for s in d.status), 10.0, "the skip on diagnostics")
    pub_static.publish(TFMessage(transforms=[
        transform("base_link", "camera_link", CAMERA.mount_xyz, CAMERA.mount_rotation()),
        transform("camera_link", "camera_depth_optical_frame", (0.0, 0.0, 0.0),
                  OPTICAL_IN_BODY)]))
    odom = Odometry()
    odom.header.stamp.sec = 1
    odom.pose.pose.position.x, odom.pose.pose.position.y, odom.pose.pose.position.z = pos
    q = rpy_to_quat_xyzw(*matrix_to_rpy(rot))
    (odom.pose.pose.orientation.x, odom.pose.pose.orientation.y, odom.pose.pose.orientation.z,
     odom.pose.pose.orientation.w) = q
    pub_odom.publish(odom)
    ros_client.spin_until(lambda: pub_static.get_subscription_count() > 0, 10.0,
                          "the detector on /tf_static")
    for _ in range(50):  # until the pose has arrived
        pub_image.publish(msg)
        try:
            ros_client.spin_until(lambda: found, 0.2, "obstacles")
            break
        except TimeoutError:
            continue
    assert found, "no obstacles message"
    (box,) = found[-1].obstacles
    assert box.distance == pytest.approx(2.0 - pos[0], abs=0.05)
    assert box.height == pytest.approx(0.3, abs=0.03)
    assert math.isfinite(box.distance_sigma) and box.distance_sigma > 0
    ros_client.spin_until(lambda: markers, 5.0, "the markers")
    cube = [m for m in markers[-1].markers if m.type == m.CUBE]
    assert len(cube) == 1 and cube[0].header.frame_id == "odom"
    assert cube[0].pose.position.x == pytest.approx(2.0 + 0.1, abs=0.08)
