"""A bag written by BagWriter has the rosbag2 (Jazzy) layout and the readers accept it:
metadata.yaml fields, MCAP profile/schemas/channels/metadata record, definitions, hashes."""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from wheelleg_bag.dict_bag import LATCHED, stamp, write_bag
from wheelleg_bag import msgdefs
from wheelleg_bag.qos import QosChoice, offer_for_recorded, profiles_from_yaml, request_for_offers
from wheelleg_bag.reader import Bag

JOINTS = "sensor_msgs/msg/JointState"
ODOM = "nav_msgs/msg/Odometry"
WBC = "wheelleg_msgs/msg/WbcStatus"


@pytest.fixture
def bag(tmp_path: Path) -> Path:
    """A small bag: joint states, odometry, a latched string, a wheelleg message."""
    rows = []
    for k in range(20):
        t = 1_700_000_000_000_000_000 + k * 2_000_000
        rows.append(("/joint_states", JOINTS, t, {"header": {"stamp": stamp(k * 2_000_000)},
                                                   "name": ["left_hip"], "position": [0.1 * k]}))
        rows.append(("/ground_truth/odom", ODOM, t + 1000, {"header": {"stamp": stamp(k * 2_000_000)}}))
    rows.append(("/robot_description", "std_msgs/msg/String", rows[-1][2] + 1, {"data": "<robot/>"}))
    rows.append(("/wbc/status", WBC, rows[-1][2] + 1, {"right_leg_wrench": [1.0, 2.0, 3.0],
                                                       "left_leg_wrench": [4.0, 5.0, 6.0]}))
    folder = tmp_path / "run"
    write_bag(folder, rows, qos={"/robot_description": LATCHED})
    return folder


def test_metadata_yaml_is_rosbag2_version_9(bag: Path):
    """Every field Jazzy's rosbag2 writes is there with the right types and counts; the
    offered QoS profiles are a YAML list with policy names (version 9)."""
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert list(info) == [
        "version", "storage_identifier", "duration", "starting_time", "message_count",
        "topics_with_message_count", "compression_format", "compression_mode",
        "relative_file_paths", "files", "custom_data", "ros_distro",
    ]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["ros_distro"] == "jazzy" and info["custom_data"] is None
    assert info["relative_file_paths"] == ["run_0.mcap"]
    assert info["message_count"] == 42 == info["files"][0]["message_count"]
    assert info["starting_time"]["nanoseconds_since_epoch"] == 1_700_000_000_000_000_000
    assert info["duration"]["nanoseconds"] == 19 * 2_000_000 + 1002
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert topics["/joint_states"]["message_count"] == 20
    meta = topics["/robot_description"]["topic_metadata"]
    assert meta["serialization_format"] == "cdr"
    assert meta["offered_qos_profiles"][0]["durability"] == "transient_local"
    assert meta["offered_qos_profiles"][0]["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert meta["type_description_hash"].startswith("RIHS01_")


def test_mcap_layout_and_decoding(bag: Path):
    """Profile ros2, ros2msg schemas with full definitions, cdr channels carrying
    offered_qos_profiles/topic_type_hash, a rosbag2 metadata record; mcap_ros2 decodes."""
    with open(bag / "run_0.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        for schema in summary.schemas.values():
            assert schema.encoding == "ros2msg"
            assert schema.data.decode() == msgdefs.full_definition(schema.name)
        for channel in summary.channels.values():
            assert channel.message_encoding == "cdr"
            schema = summary.schemas[channel.schema_id]
            assert channel.metadata["topic_type_hash"] == msgdefs.type_hash(schema.name)
            assert profiles_from_yaml(channel.metadata["offered_qos_profiles"])
        records = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
        assert len(records) == 1 and records[0].metadata["ROS_DISTRO"] == "jazzy"
        assert yaml.safe_load(records[0].metadata["serialized_metadata"])["version"] == 9
        decoded = list(reader.iter_decoded_messages())
    assert len(decoded) == 42
    wbc = [d.decoded_message for d in decoded if d.channel.topic == "/wbc/status"][0]
    assert list(wbc.left_leg_wrench) == [4.0, 5.0, 6.0]


def test_rosbags_reads_the_folder(bag: Path):
    """rosbags' rosbag2 Reader opens the folder, and AnyReader decodes every message
    from the definitions stored in the bag (empty typestore)."""
    with Reader(bag) as reader:
        assert reader.message_count == 42
        assert {c.topic for c in reader.connections} >= {"/joint_states", "/wbc/status"}
    with AnyReader([bag], default_typestore=get_typestore(Stores.EMPTY)) as reader:
        positions = [reader.deserialize(raw, c.msgtype).position[0]
                     for c, _, raw in reader.messages() if c.topic == "/joint_states"]
    assert positions == pytest.approx([0.1 * k for k in range(20)])


def test_definitions_follow_rosbag2():
    """The .msg text, then each dependency once, depth first in sorted order, each after
    80 '=' and 'MSG: <type as written>'; the hash is the one rosidl installed."""
    text = msgdefs.full_definition(ODOM)
    blocks = text.split("\n" + "=" * 80 + "\n")
    assert blocks[0] == msgdefs.msg_text(ODOM)
    names = [b.splitlines()[0] for b in blocks[1:]]
    assert names == [
        "MSG: geometry_msgs/PoseWithCovariance", "MSG: geometry_msgs/Pose",
        "MSG: geometry_msgs/Point", "MSG: geometry_msgs/Quaternion",
        "MSG: geometry_msgs/TwistWithCovariance", "MSG: geometry_msgs/Twist",
        "MSG: geometry_msgs/Vector3", "MSG: std_msgs/Header", "MSG: builtin_interfaces/Time",
    ]
    share = Path(sys.prefix) / "share" / "nav_msgs" / "msg" / "Odometry.json"
    assert msgdefs.type_hash(ODOM) == json.loads(share.read_text())["type_hashes"][0]["hash_string"]


def test_qos_rules_follow_rosbag2():
    """Recorder: reliable/transient local only if every publisher offers it. Player: the
    recorded profile if all agree, else reliable/volatile."""
    both = [LATCHED, LATCHED]
    assert request_for_offers(both) == QosChoice(reliable=True, transient_local=True)
    mixed = [LATCHED, dataclasses.replace(LATCHED, reliability="best_effort", durability="volatile")]
    assert request_for_offers(mixed) == QosChoice(reliable=False, transient_local=False)
    assert offer_for_recorded(both) == QosChoice(reliable=True, transient_local=True)
    assert offer_for_recorded(mixed) == QosChoice(reliable=True, transient_local=False)
    assert offer_for_recorded([]) == QosChoice(reliable=True, transient_local=False)


def test_reader_summary(bag: Path):
    """The project's reader gives topics, counts, QoS and times from the MCAP summary."""
    with Bag(bag) as b:
        assert b.message_count == 42 and b.ros_distro == "jazzy"
        assert b.topics["/joint_states"].message_count == 20
        assert b.topics["/robot_description"].offered_qos_profiles == [LATCHED]
        assert [m.topic for m in b.messages(["/wbc/status"])] == ["/wbc/status"]

