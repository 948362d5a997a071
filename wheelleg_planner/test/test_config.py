"""Tests of the planner parameters and their validation."""

from __future__ import annotations

import dataclasses
import re

import pytest
import yaml

from wheelleg_common.params import ParameterError
from wheelleg_planner.config import GIVEN_FIELDS, PlannerConfig
from wheelleg_planner.parameters import planner_config_for, planner_parameters


def test_yaml_loads_every_field(config):
    """The project's files give every PlannerConfig field, with the paper's constants
    (H0 0.85, H1 1.0, H_s 0.8 m; jumps 0.25-0.515 m)."""
    assert (config.stand_height, config.liftoff_height, config.retracted_height) == (0.85, 1.0, 0.8)
    assert (config.min_jump_height, config.max_jump_height) == (0.25, 0.515)
    assert (config.buffer_dip, config.min_wheel_load_fraction) == (0.17, 0.3)


def test_every_key_has_a_comment(planner_yaml):
    """Each planner key line of the YAML carries a comment (unit and source)."""
    keys = [line for line in planner_yaml.read_text().splitlines()
            if re.match(r"^\s{6}\w+:\s*\S", line)]
    assert len(keys) == len(dataclasses.fields(PlannerConfig)) - len(GIVEN_FIELDS)
    assert all("#" in line and "[" in line for line in keys)


def _config_of(planner_yaml, urdf_robot, edit=None) -> PlannerConfig:
    """The PlannerConfig of the planner.yaml ``planner_yaml`` (its ``planner:`` block
    edited by ``edit``) for the package URDF, with the project's shared settings."""
    from wheelleg_common.params import flatten
    from wheelleg_common.settings import load_shared_settings

    document = yaml.safe_load(planner_yaml.read_text())
    if edit is not None:
        edit(document["/**"]["ros__parameters"])
    shared = load_shared_settings()
    envelope = urdf_robot.envelope(shared.envelope, shared.gravity)
    params = flatten(document["/**"]["ros__parameters"])
    return planner_config_for(planner_parameters(params, "planner.yaml"), urdf_robot,
                              envelope, shared.ground_friction)


def test_node_level_keys_are_ignored(planner_yaml, urdf_robot):
    """Keys outside `planner:` (e.g. a node's `rate`) do not disturb the planner's config."""
    config = _config_of(planner_yaml, urdf_robot,
                        lambda params: params.update(rate=500.0))
    assert config.stand_height == 0.85


@pytest.mark.parametrize("change, error", [("drop", "missing parameter 'planner.buffer_dip'"),
                                           ("typo", "unknown parameter(s) planner.bufer_dip")])
def test_missing_and_unknown_keys(planner_yaml, urdf_robot, change, error):
    """A missing or misspelt key is an error naming it."""
    def edit(params):
        value = params["planner"].pop("buffer_dip")
        if change == "typo":
            params["planner"]["buffer_dip"] = value
            params["planner"]["bufer_dip"] = value

    with pytest.raises(ParameterError, match=re.escape(error)):
        _config_of(planner_yaml, urdf_robot, edit)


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


def test_robot_from_the_urdf(urdf_robot):
    """The URDF's robot as the planner models it: masses per leg, torso and legs 40 + 2 (2
    + 1.5 + 2) = 51 kg, the track from the hips' y offsets (+-0.15 m, wheels under the
    hips), the knee limit 400 N m."""
    r = urdf_robot
    assert (r.torso_mass, r.thigh_mass, r.shank_mass, r.wheel_mass) == (40.0, 2.0, 1.5, 2.0)
    assert r.torso_and_legs_mass == 51.0 and r.track_width == pytest.approx(0.3)
    assert r.knee_torque_limit == 400.0
