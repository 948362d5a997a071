"""Shared fixtures: the project's planner.yaml and the robot of DESIGN.md §2."""

from __future__ import annotations

from pathlib import Path

import pytest

from wheelleg_planner.config import PlannerConfig, PlannerRobot, load_planner_config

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
    """The planner parameters of config/planner.yaml."""
    return load_planner_config(PLANNER_YAML)


@pytest.fixture
def robot() -> PlannerRobot:
    """DESIGN.md §2: 40 kg torso 0.2 m high, 0.5 m links, 0.15 m wheels; 400 N·m knee;
    massless legs (the paper's model: kappa = 0, the whole CoM is the torso's); wheels
    0.3 m apart."""
    return PlannerRobot(
        torso_mass=40.0,
        thigh_length=0.5,
        shank_length=0.5,
        wheel_radius=0.15,
        hip_drop=0.1,
        knee_torque_limit=400.0,
        thigh_mass=0.0,
        shank_mass=0.0,
        wheel_mass=0.0,
        track_width=0.3,
    )


@pytest.fixture
def urdf_robot() -> PlannerRobot:
    """The robot of the package URDF (legs of mass: 2 + 1.5 + 2 kg per leg, kappa 0.142)."""
    from wheelleg_description.robot_model import RobotGeometry
    from wheelleg_description.files import urdf_path

    return PlannerRobot.from_geometry(RobotGeometry.from_urdf(urdf_path().read_text()))
