"""Tests of the planner parameters and their validation."""

from __future__ import annotations

import dataclasses
import re

import pytest
import yaml

from wheelleg_common.params import ParameterError
from wheelleg_planner.config import PlannerConfig, load_planner_config


def test_yaml_loads_every_field(config):
    """config/planner.yaml gives every PlannerConfig field, with the DESIGN.md §3 constants."""
    assert (config.stand_height, config.liftoff_height, config.retracted_height) == (0.85, 1.0, 0.8)
    assert (config.min_jump_height, config.max_jump_height) == (0.25, 0.515)
    assert (config.buffer_dip, config.min_wheel_load_fraction) == (0.17, 0.3)


def test_every_key_has_a_comment(planner_yaml):
    """Each planner key line of the YAML carries a comment (unit and source)."""
    keys = [line for line in planner_yaml.read_text().splitlines()
            if re.match(r"^\s{6}\w+:\s*\S", line)]
    assert len(keys) == len(dataclasses.fields(PlannerConfig))
    assert all("#" in line and "[" in line for line in keys)


def test_node_level_keys_are_ignored(tmp_path, planner_yaml):
    """Keys outside `planner:` (e.g. a node's `rate`) do not disturb the planner's config."""
    document = yaml.safe_load(planner_yaml.read_text())
    document["/**"]["ros__parameters"]["rate"] = 500.0
    path = tmp_path / "planner.yaml"
    path.write_text(yaml.safe_dump(document))
    assert load_planner_config(path).stand_height == 0.85


@pytest.mark.parametrize("change, error", [("drop", "missing parameter 'planner.gravity'"),
                                           ("typo", "unknown parameter(s) planner.gravty")])
def test_missing_and_unknown_keys(tmp_path, planner_yaml, change, error):
    """A missing or misspelt key is an error naming it."""
    document = yaml.safe_load(planner_yaml.read_text())
    planner = document["/**"]["ros__parameters"]["planner"]
    value = planner.pop("gravity")
    if change == "typo":
        planner["gravity"] = value
        planner["gravty"] = value
    path = tmp_path / "planner.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(ParameterError, match=re.escape(error)):
        load_planner_config(path)


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(retracted_height=0.9), "H_s < H0 < H1 < H_s + min_jump_height violated: 0.9 < 0.85"),
        (dict(liftoff_height=0.8), "violated: 0.8 < 0.85 < 0.8 < 1.05"),
        (dict(min_jump_height=0.2), "violated: 0.8 < 0.85 < 1.0 < 1.0"),
        (dict(max_jump_height=0.24), "min_jump_height <= max_jump_height violated: 0.25 > 0.24"),
        (dict(min_buffer_torso_height=0.9), "0 < min_buffer_torso_height < stand_height"),
        (dict(torque_safety_factor=1.2), "0 < torque_safety_factor <= 1 violated: 1.2"),
        (dict(required_obstacle_clearance=-0.1), "required_obstacle_clearance >= 0 violated"),
        (dict(wheel_height_tracking_error=0.5),
         "wheel_height_tracking_error + required_obstacle_clearance < max_jump_height"),
        (dict(lateral_friction_fraction=0.0), "0 < lateral_friction_fraction <= 1 violated"),
        (dict(max_yaw_acceleration=0.0), "max_yaw_acceleration > 0 violated"),
        (dict(min_timed_jump_speed=3.0), "0 < min_timed_jump_speed <= max_jump_speed"),
        (dict(buffer_dip=0.0), "0 < buffer_dip < stand_height violated: 0.0"),
        (dict(min_wheel_load_fraction=1.0), "0 <= min_wheel_load_fraction < 1 violated: 1.0"),
        (dict(max_forward_jerk=-1.0), "max_forward_jerk > 0 violated: -1.0"),
        (dict(timing_grid_step=0.0), "timing_grid_step > 0 violated"),
        (dict(gravity=float("nan")), "gravity must be finite"),
    ],
)
def test_config_validation(config, changes, message):
    """Each violated inequality raises ValueError naming it with the numbers."""
    with pytest.raises(ValueError, match=re.escape(message)):
        dataclasses.replace(config, **changes)


def test_robot_validation(robot):
    """Robot data must be finite and > 0."""
    with pytest.raises(ValueError, match="knee_torque_limit > 0 violated"):
        dataclasses.replace(robot, knee_torque_limit=0.0)
    with pytest.raises(ValueError, match="torso_mass must be finite"):
        dataclasses.replace(robot, torso_mass=float("inf"))
    with pytest.raises(ValueError, match="wheel_mass >= 0 violated"):
        dataclasses.replace(robot, wheel_mass=-1.0)
    with pytest.raises(ValueError, match="track_width > 0 violated"):
        dataclasses.replace(robot, track_width=0.0)


def test_robot_from_the_urdf(urdf_robot):
    """The URDF's robot: masses per leg, M = 40 + 2 (2 + 1.5 + 2) = 51 kg, the track from
    the hips' y offsets (+-0.15 m, wheels under the hips)."""
    r = urdf_robot
    assert (r.torso_mass, r.thigh_mass, r.shank_mass, r.wheel_mass) == (40.0, 2.0, 1.5, 2.0)
    assert r.total_mass == pytest.approx(51.0) and r.track_width == pytest.approx(0.3)
