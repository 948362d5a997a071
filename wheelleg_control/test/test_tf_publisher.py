"""/tf and /tf_static of the controller: the transforms and their rate (tf_frames.py), the
messages (tf_publisher.py), the frame names
against config/sim.yaml and the URDF, and a live simulator + controller over DDS (an rclpy
subscriber, a late /tf_static subscriber, and the real ros2 CLI where it is present)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.params import config_dir, read_params_file
from wheelleg_control.tf_frames import TfFrames
from wheelleg_testing.support import NO_ROS2_CLI, REPO, ros2_cli, ros2_run, ros2_until, project_params
from wheelleg_description.tf_tree import TfTree
from wheelleg_description.files import urdf_path

LINKS = ["left_thigh", "left_shank", "left_wheel_link",
         "right_thigh", "right_shank", "right_wheel_link"]
PARENTS = ["base_link", "left_thigh", "left_shank", "base_link", "right_thigh", "right_shank"]


def _pose(x: float = 0.0, height: float = 0.85) -> tuple[float, ...]:
    """A pose for TfFrames: (x, y, z [m], roll, pitch, yaw [rad])."""
    return (x, 0.0, height, 0.01, -0.02, 0.0)


def test_messages_at_tf_rate_with_odometry():
    """25 ticks 2 ms apart at tf_rate 50 Hz give /tf at 0, 20 and 40 ms, each with odom ->
    base_link (the given pose: x of 1 m/s, the height, prefixed names) then the six
    joints' links; /tf_static has base_link -> imu_link; after reset the schedule starts
    over."""
    from wheelleg_control.ros.tf_publisher import TfMessages

    frames = TfFrames(TfTree(urdf_path().read_text(), "robot1/"), "odom", 50.0, JOINT_NAMES)
    tf = TfMessages()
    sent = []
    for k in range(25):
        transforms = frames.update(_pose(k * 0.002), [0.1] * 6, k * 2_000_000)
        if transforms is not None:
            msg = tf.message(transforms, k * 2_000_000)
            sent.append((k, [(t.header.frame_id, t.child_frame_id) for t in msg.transforms],
                         msg.transforms[0].transform.translation.x,
                         msg.transforms[0].transform.translation.z,
                         msg.transforms[0].header.stamp.nanosec))
    assert [s[0] for s in sent] == [0, 10, 20]
    assert [s[4] for s in sent] == [0, 20_000_000, 40_000_000]
    assert sent[0][1] == [("robot1/odom", "robot1/base_link")] + [
        (f"robot1/{p}", f"robot1/{c}") for p, c in zip(PARENTS, LINKS)]
    assert [s[2] for s in sent] == pytest.approx([0.0, 0.02, 0.04])
    assert sent[0][3] == pytest.approx(0.85)
    static = tf.static_message(frames.static_transforms(), 0)
    assert [(t.header.frame_id, t.child_frame_id) for t in static.transforms] == [
        ("robot1/base_link", "robot1/imu_link")]
    frames.reset()
    transforms = frames.update(_pose(), [0.1] * 6, 1_000_000_000)
    assert transforms is not None and transforms[0].translation[0] == 0.0
    assert tf.message(transforms, 1_000_000_000).transforms[0].transform.translation.x == 0.0


def test_frame_names_are_the_urdfs():
    """The shared base_frame (config/robot.yaml: the simulator's and the controller's) is
    the URDF's root link (the child of odom -> base_link) and its imu_frame a fixed child
    of it (on /tf_static): one tree for tf2, RViz, Foxglove."""
    shared = read_params_file(config_dir() / "robot.yaml")
    controller = read_params_file(config_dir() / "controller.yaml", "controller")
    tree = TfTree(urdf_path().read_text())
    assert tree.root_link == shared["base_frame"]
    assert (shared["base_frame"], shared["imu_frame"]) in [
        (t.parent, t.child) for t in tree.fixed_transforms()]
    assert controller["frame_prefix"] == ""


def test_bad_rate_joints_and_estimates_refused():
    """tf_rate 0 and a URDF joint the joint states lack are ValueErrors that say so; a NaN
    height is a ValueError naming the pose (no /tf with NaN, which tf2 would drop) and
    the next finite estimate is sent."""
    tree = TfTree(urdf_path().read_text())
    with pytest.raises(ValueError, match="tf_rate"):
        TfFrames(tree, "odom", 0.0, JOINT_NAMES)
    with pytest.raises(ValueError, match="right_wheel"):
        TfFrames(tree, "odom", 50.0, JOINT_NAMES[:-1])
    tf = TfFrames(tree, "odom", 50.0, JOINT_NAMES)
    with pytest.raises(ValueError, match="non-finite estimate"):
        tf.update(_pose(height=math.nan), [0.0] * 6, 0)
    assert tf.update(_pose(), [0.0] * 6, 20_000_000) is not None


def test_every_bag_declares_tf_with_a_standard_schema():
    """config/recorder.yaml declares /tf and /tf_static (transient local, so a bag gets the
    latched message sent before the recorder matched), once for all robots (absolute
    names), and the ros2msg schema the bag writes for tf2_msgs/msg/TFMessage is the
    standard one, which the mcap_ros2 decoder and rosbags read back from CDR."""
    from mcap.records import Schema
    from mcap_ros2.decoder import DecoderFactory
    from rclpy.serialization import serialize_message
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg

    from wheelleg_bag.msgdefs import SEPARATOR, full_definition
    from wheelleg_bag.recording import declared_entries, in_namespaces
    from wheelleg_control.ros.tf_publisher import TfMessages

    entries = declared_entries(tuple(read_params_file(
        config_dir() / "recorder.yaml", "recorder")["declared_topics"]))
    subscribed = in_namespaces(entries, ("/robot1", "/robot2"))
    assert ("/tf", "tf2_msgs/msg/TFMessage", False) in subscribed
    assert ("/tf_static", "tf2_msgs/msg/TFMessage", True) in subscribed
    assert sum(topic == "/tf" for topic, *_ in subscribed) == 1

    definition = full_definition("tf2_msgs/msg/TFMessage")
    assert definition.startswith("geometry_msgs/TransformStamped[] transforms")
    frames = TfFrames(TfTree(urdf_path().read_text()), "odom", 50.0, JOINT_NAMES)
    transforms = frames.update(_pose(), [0.2] * 6, 1_500_000_000)
    raw = serialize_message(TfMessages().message(transforms, 1_500_000_000))
    decode = DecoderFactory().decoder_for("cdr", Schema(
        id=1, name="tf2_msgs/msg/TFMessage", encoding="ros2msg", data=definition.encode()))
    decoded = decode(raw)
    assert [t.child_frame_id for t in decoded.transforms] == ["base_link"] + LINKS
    assert decoded.transforms[0].transform.translation.z == pytest.approx(0.85)
    store = get_typestore(Stores.EMPTY)
    parts = definition.split(f"\n{SEPARATOR}\n")
    types = get_types_from_msg(parts[0], "tf2_msgs/msg/TFMessage")
    for part in parts[1:]:
        header, _, body = part.partition("\n")
        package, name = header.removeprefix("MSG: ").split("/")
        types.update(get_types_from_msg(body, f"{package}/msg/{name}"))
    store.register(types)
    msg = store.deserialize_cdr(raw, "tf2_msgs/msg/TFMessage")
    assert msg.transforms[0].header.stamp.sec == 1
    assert msg.transforms[0].header.stamp.nanosec == 500_000_000
    assert [t.header.frame_id for t in msg.transforms] == ["odom"] + PARENTS


@pytest.mark.dds
def test_live_graph_publishes_tf_odom_and_latched_tf_static(launch, ros_client, ros_domain):
    """Simulator (1 s of sim time, lockstep) + controller (balancing, no planner): /tf
    comes at tf_rate (config/controller.yaml) of sim time from stamp 0 with odom ->
    base_link at the estimated height (~0.85 m) and base_link -> left_thigh ...
    right_wheel_link; /odom (nav_msgs/Odometry, odom -> base_link) at odom_rate with
    non-zero covariances (the heading's grows) and, at every stamp /tf has too, the same
    pose to the last digit; a /tf_static subscriber made after that (transient local)
    still gets base_link -> imu_link; the ros2 CLI, where present, lists /tf and /odom
    and echoes /tf_static once."""
    from nav_msgs.msg import Odometry
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from tf2_msgs.msg import TFMessage

    tf_msgs: list = []
    odom_msgs: list = []
    reliable = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
    sub = ros_client.node.create_subscription(TFMessage, "/tf", tf_msgs.append, reliable)
    odom_sub = ros_client.node.create_subscription(Odometry, "/odom", odom_msgs.append,
                                                   reliable)
    cfg = config_dir()
    controller = launch("wheelleg_control.ros.controller_node", *project_params("controller.yaml"), "-p", "require_reference:=false")
    # sim time starts with the controller's first answer: match /tf before it
    ros_client.spin_until(lambda: sub.get_publisher_count() > 0
                          and odom_sub.get_publisher_count() > 0, 30.0,
                          "the /tf and /odom publishers")
    sim = launch("wheelleg_sim.ros.sim_node", *project_params("sim.yaml"),
                 "-p", "duration:=1.0")
    params = read_params_file(cfg / "controller.yaml", "controller")
    rate, odom_rate = params["tf_rate"], params["odom_rate"]
    ros_client.spin_until(lambda: sim.proc.poll() is not None, 60.0, "the simulator's 1 s")
    ros_client.spin_until(lambda: len(tf_msgs) >= round(rate)
                          and len(odom_msgs) >= round(odom_rate), 5.0,
                          f"{round(rate)} /tf and {round(odom_rate)} /odom messages (1 s)")
    stamps = [m.transforms[0].header.stamp.sec + m.transforms[0].header.stamp.nanosec * 1e-9
              for m in tf_msgs]
    assert stamps[0] == 0.0
    assert all(b - a == pytest.approx(1 / rate, abs=1e-9) for a, b in zip(stamps, stamps[1:])), \
        "one /tf per 1 / tf_rate of sim time"
    last = tf_msgs[-1].transforms
    assert [(t.header.frame_id, t.child_frame_id) for t in last] == [("odom", "base_link")] + [
        (p, c) for p, c in zip(PARENTS, LINKS)]
    odom = last[0].transform
    assert odom.translation.z == pytest.approx(0.85, abs=0.02)
    assert math.hypot(odom.translation.x, odom.translation.y) < 0.05, "it balanced in place"
    q = odom.rotation
    assert math.isclose(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2, 1.0, rel_tol=1e-9)

    def stamp_ns(header) -> int:
        return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec

    odom_stamps = [stamp_ns(m.header) for m in odom_msgs]
    assert odom_stamps[0] == 0 and all(
        b - a == round(1e9 / odom_rate) for a, b in zip(odom_stamps, odom_stamps[1:]))
    assert (odom_msgs[-1].header.frame_id, odom_msgs[-1].child_frame_id) == ("odom",
                                                                             "base_link")
    by_stamp = {stamp_ns(m.header): m for m in odom_msgs}
    shared = [(m.transforms[0], by_stamp[stamp_ns(m.transforms[0].header)]) for m in tf_msgs
              if stamp_ns(m.transforms[0].header) in by_stamp]
    assert len(shared) >= 10, "/tf and /odom share stamps (tf_rate divides odom_rate)"
    for t, o in shared:  # the same digits: ==, not approx
        tr, ro = t.transform.translation, t.transform.rotation
        p, r = o.pose.pose.position, o.pose.pose.orientation
        assert (tr.x, tr.y, tr.z, ro.x, ro.y, ro.z, ro.w) == (p.x, p.y, p.z, r.x, r.y, r.z,
                                                             r.w)
    first, last_odom = odom_msgs[1], odom_msgs[-1]
    for m in (first, last_odom):
        assert all(m.pose.covariance[i * 7] > 0.0 for i in (2, 3, 4, 5)), "z, roll, pitch, yaw"
        assert all(m.twist.covariance[i * 7] > 0.0 for i in range(6))
    assert last_odom.pose.covariance[35] > first.pose.covariance[35], "heading drifts"

    static: list = []
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ros_client.node.create_subscription(TFMessage, "/tf_static", static.append, latched)
    ros_client.spin_until(lambda: static, 10.0, "the latched /tf_static")
    assert [(t.header.frame_id, t.child_frame_id) for t in static[0].transforms] == [
        ("base_link", "imu_link")]
    assert "/tf_static: imu_link" in controller.output()

    cli = ros2_cli()
    if cli is None:
        pytest.skip(f"{NO_ROS2_CLI}: rclpy checks passed")
    env = dict(os.environ, PATH=f"{Path(REPO) / '.venv' / 'bin'}:{os.environ['PATH']}",
               ROS_DOMAIN_ID=str(ros_domain), PROJECT=str(REPO))
    # --no-daemon: a ros2 daemon would outlive the test
    echo = ros2_run(cli, env, "topic", "echo", "--once", "--no-daemon", "--qos-durability",
                    "transient_local", "--qos-reliability", "reliable", "/tf_static",
                    "tf2_msgs/msg/TFMessage", timeout=20)
    assert "child_frame_id: imu_link" in echo and "frame_id: base_link" in echo, echo
    # what 2 s of discovery found: on a loaded machine, ask again (as a user would)
    listed = ["/tf [tf2_msgs/msg/TFMessage]", "/tf_static [tf2_msgs/msg/TFMessage]",
              "/odom [nav_msgs/msg/Odometry]"]
    listing = ros2_until(cli, env, listed, "topic", "list", "-t", "--no-daemon",
                         "--spin-time", "2")
    for line in listed:
        assert line in listing, listing
