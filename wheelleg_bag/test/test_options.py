"""The rclpy-free option handling of recorder and player: topic selection, declared
topics, parameter checks, replay timing and the bag-time -> sim-time map; ``info``."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from wheelleg_bag.dict_bag import stamp, write_bag
from wheelleg_bag.info import format_info
from wheelleg_bag.reader import Bag
from wheelleg_bag.playback import PlayerConfig, SimTimeline, select_topics, topic_matches, wall_offset
from wheelleg_bag.recording import RecorderConfig, TopicSelector, declared, declared_entries
from wheelleg_common.params import config_dir, dataclass_from_params, describe, read_params_file
from wheelleg_common.settings import load_node_config


def test_config_files_load():
    """config/recorder.yaml and config/player.yaml hold exactly the two configs' keys
    (the player's bag is left empty there: scripts/replay sets it)."""
    recorder = load_node_config(RecorderConfig, "recorder")
    assert recorder.flush_period <= 0.5, "kill -9 must lose at most ~1 s"
    assert ("/clock", "rosgraph_msgs/msg/Clock") in declared(recorder.declared_topics)
    entries = declared_entries(recorder.declared_topics)
    assert ("body_plan", "wheelleg_msgs/msg/BodyPlan", True) in entries, "latched: transient local"
    assert ("joint_states", "sensor_msgs/msg/JointState", False) in entries
    params = read_params_file(config_dir() / "player.yaml")
    assert params["bag"] == ""
    player = dataclass_from_params(PlayerConfig, {**params, "bag": "bags/x"})
    assert player.rate == 1.0 and not player.resim


def test_recorder_config_is_checked():
    """Bad compression, periods, regexes or declared entries are refused with a reason."""
    good = load_node_config(RecorderConfig, "recorder")
    for change, reason in (
        ({"compression": "lz4"}, "compression"),
        ({"flush_period": 0.0}, "flush_period"),
        ({"include_regex": "("}, "regex"),
        ({"declared_topics": ("joint_states",)}, "declared_topics"),
        ({"declared_topics": ("body_plan wheelleg_msgs/msg/BodyPlan latched",)}, "declared_topics"),
    ):
        with pytest.raises(ValueError, match=reason):
            dataclasses.replace(good, **change)


def test_topic_selection():
    """Recorder: include then exclude, full-name match. Player: relative names match in
    any namespace, absolute ones exactly."""
    selector = TopicSelector(r"/robot/.*", r".*/diagnostics")
    assert selector.matches("/robot/joint_states")
    assert not selector.matches("/robot/diagnostics") and not selector.matches("/clock")
    assert TopicSelector("", "").matches("/anything")
    assert topic_matches("/r1/cmd_vel", "cmd_vel") and topic_matches("/cmd_vel", "cmd_vel")
    assert not topic_matches("/r1/cmd_vel", "/cmd_vel") and not topic_matches("/xcmd_vel", "cmd_vel")
    assert select_topics(["/b", "/a"], None) == ["/a", "/b"]
    assert PlayerConfig("x", 1.0, "", False, 0.0, 10, 0, True, "").wanted_topics() == ["cmd_vel", "jump_command"]


def test_replay_timing_and_sim_time_map():
    """A message is due (log time - first) / rate after the start; a command's sim time is
    the /clock value last received before it."""
    assert wall_offset(3_000_000_000, 1_000_000_000, 2.0) == pytest.approx(1.0)
    timeline = SimTimeline([(100, 0), (200, 2_000_000), (300, 4_000_000)])
    assert timeline.sim_time_at(50) == 0
    assert timeline.sim_time_at(250) == 2_000_000
    assert timeline.sim_time_at(300) == 4_000_000
    with pytest.raises(ValueError, match="/clock"):
        SimTimeline([])


def test_info_lists_topics_counts_and_duration(tmp_path: Path):
    """``bag info``'s text is ros2-bag-info-like: storage, duration, each topic."""
    rows = [("/clock", "rosgraph_msgs/msg/Clock", 10**9 + k * 10**7, {"clock": stamp(k)})
            for k in range(11)]
    write_bag(tmp_path / "b", rows)
    with Bag(tmp_path / "b") as bag:
        out = format_info(bag)
    assert "Storage id:        mcap" in out and "Duration:          0.100s" in out
    assert "Topic: /clock | Type: rosgraph_msgs/msg/Clock | Count: 11 | Serialization Format: cdr" in out


def test_every_parameter_is_described():
    """Each field of both configs has a spec (what it is, its unit, its range) for the
    node's parameter descriptors; the fields keep the files' order."""
    for cls, stem in ((RecorderConfig, "recorder.yaml"), (PlayerConfig, "player.yaml")):
        fields = dataclasses.fields(cls)
        assert all(f.metadata.get("text") for f in fields), cls.__name__
        assert [f.name for f in fields] == list(read_params_file(config_dir() / stem))
    assert describe(next(f for f in dataclasses.fields(RecorderConfig)
                         if f.name == "subscription_depth")).endswith("[messages]; >= 1")
