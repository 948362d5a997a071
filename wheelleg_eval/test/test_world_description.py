"""The boxes of a video come from the bag: the simulator latches its world on
/world_description (JSON), the recorder declares it, ``bag_boxes`` reads it back; a bag
without one falls back to a params file, a malformed one is refused with the reason."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from wheelleg_bag.dict_bag import LATCHED, write_bag

from wheelleg_eval.video import Box, VideoError, bag_boxes
from wheelleg_common.params import config_dir, read_params_file
from wheelleg_sim.sim_config import world_description
from wheelleg_sim.world import SimConfig


def _bag(folder: Path, text: str | None) -> Path:
    rows = [("/clock", "rosgraph_msgs/msg/Clock", 1, {"clock": {"sec": 0, "nanosec": 0}})]
    if text is not None:
        rows.append(("/world_description", "std_msgs/msg/String", 2, {"data": text}))
    write_bag(folder, rows, qos={"/world_description": LATCHED})
    return folder


def test_the_simulators_world_comes_back_from_the_bag(tmp_path):
    """world_description of a world with two boxes, through a bag: the same two boxes
    (near edge, depth, width, height [m]), and the lanes of the robots."""
    config = SimConfig.from_files()
    config = type(config)(**{**config.__dict__, "obstacle_x": (6.0, 11.0),
                             "obstacle_depth": (0.3, 0.2), "obstacle_width": (1.0, 1.0),
                             "obstacle_height": (0.3, 0.25)})
    text = world_description(config, ("robot1", "robot2"))
    assert json.loads(text)["robots"] == ["robot1", "robot2"]
    assert bag_boxes(_bag(tmp_path / "b", text)) == [Box(6.0, 0.3, 1.0, 0.3),
                                                      Box(11.0, 0.2, 1.0, 0.25)]


def test_a_bag_without_it_has_no_boxes_to_give_and_a_bad_one_is_refused(tmp_path):
    assert bag_boxes(_bag(tmp_path / "none", None)) is None
    with pytest.raises(VideoError, match="not a world description"):
        bag_boxes(_bag(tmp_path / "bad", json.dumps({"obstacle_x": [1.0]})))


def test_every_bag_declares_the_world():
    """config/recorder.yaml subscribes /world_description from the start (latched)."""
    declared = read_params_file(config_dir() / "recorder.yaml", "recorder")["declared_topics"]
    assert "/world_description std_msgs/msg/String transient_local" in declared
