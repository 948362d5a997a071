"""Shared fixtures: the project's planner configuration and the robots it plans for."""

from __future__ import annotations

from pathlib import Path

import pytest

from wheelleg_description.files import urdf_path
from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.config import PlannerConfig
from wheelleg_planner.parameters import load_planner_config

REPO = Path(__file__).resolve().parents[2]
PLANNER_YAML = REPO / "config" / "planner.yaml"


@pytest.fixture
def repo_root() -> Path:
    """The source checkout holding this package."""
    return REPO


@pytest.fixture
def planner_yaml() -> Path:
    """config/planner.yaml of the checkout."""
    return PLANNER_YAML


@pytest.fixture
def config() -> PlannerConfig:
    """The planner parameters of the project's files (config/robot.yaml, planner.yaml)
    for the package URDF."""
    return load_planner_config()


@pytest.fixture
def urdf_robot() -> RobotModel:
    """The robot of the package URDF (legs of mass: 2 + 1.5 + 2 kg per leg, kappa 0.142)."""
    return RobotModel.from_file(urdf_path())


@pytest.fixture
def robot(urdf_robot: RobotModel) -> RobotModel:
    """The paper's model of it: 40 kg torso 0.2 m high, 0.5 m links, 0.15 m wheels, 400 N·m
    knee, wheels 0.3 m apart, massless legs (kappa = 0: the whole CoM is the torso's)."""
    return urdf_robot.with_legs(0.0, 0.0, 0.0)
