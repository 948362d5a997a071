"""The simulator node's parameters (wheelleg_sim.sim_config, no DDS): every field
described, the derived periods, the world's description."""

from __future__ import annotations

import dataclasses
import json
import typing

import pytest

from wheelleg_sim.sim_config import SimNodeConfig, world_description
from wheelleg_sim.world import SimConfig


def leaves(cls: type, prefix: str = ""):
    """(dotted name, field) of every parameter ``cls`` declares (nested flattened)."""
    hints = typing.get_type_hints(cls)
    for field in dataclasses.fields(cls):
        if dataclasses.is_dataclass(hints[field.name]):
            yield from leaves(hints[field.name], prefix + field.name + ".")
        else:
            yield prefix + field.name, field


def test_every_parameter_says_what_it_is_and_its_unit():
    names = []
    for name, field in leaves(SimNodeConfig):
        names.append(name)
        assert field.metadata.get("text"), f"{name} has no spec"
        assert "unit" in field.metadata, name
    assert names[:3] == ["control_rate", "lockstep", "lockstep_timeout"], "field order"
    assert "world.imu_bmi088.gyro_noise_density" in names and "gate.hold_time" in names
    specs = dict(leaves(SimNodeConfig))
    assert "0 = derived" in specs["world.initial_torso_height"].metadata["text"]
    assert "derived" in specs["world.initial_wheel_x"].metadata["text"]
    assert (specs["deadline.warn_ratio"].metadata["low"],
            specs["deadline.warn_ratio"].metadata["high"]) == (0.0, 1.0)
    for box in ("obstacle_x", "obstacle_depth", "obstacle_width", "obstacle_height"):
        assert specs["world." + box].default == (), "no boxes unless given"


def test_derived_periods(node_config):
    assert node_config.period_ns == 2_000_000 and node_config.steps_per_command == 2
    assert node_config.clock_period_ns == 10_000_000 and node_config.clock_text == "100 Hz"
    every = dataclasses.replace(node_config, clock_rate=0.0)
    assert every.clock_period_ns == 0 and every.clock_text == "every period"
    assert dataclasses.replace(node_config, clock_rate=500.0).clock_period_ns == 0
    fast = dataclasses.replace(node_config, real_time_factor=2.0, lockstep=False)
    assert fast.wall_period == pytest.approx(0.001) and fast.mode == "free-running"
    assert node_config.mode == "lockstep"


def test_config_errors(node_config):
    with pytest.raises(ValueError, match="whole multiple"):
        dataclasses.replace(node_config, control_rate=300.0)
    with pytest.raises(ValueError, match="lockstep_timeout"):
        dataclasses.replace(node_config, lockstep_timeout=0.0)
    with pytest.raises(ValueError, match="distinct"):
        dataclasses.replace(node_config, robot_namespaces=("a", "a"))


def test_world_description(sim_config: SimConfig):
    world = dataclasses.replace(sim_config, obstacle_x=(6.0,), obstacle_depth=(0.3,),
                                obstacle_width=(1.0,), obstacle_height=(0.3,))
    text = json.loads(world_description(world, ("robot1", "robot2")))
    assert text["obstacle_x"] == [6.0] and text["robots"] == ["robot1", "robot2"]
    assert text["robot_spacing"] == world.robot_spacing and text["gravity"] == world.gravity
