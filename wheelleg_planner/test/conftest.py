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
    """DESIGN.md §2: 40 kg torso 0.2 m high, 0.5 m links, 0.15 m wheels; 400 N·m knee."""
    return PlannerRobot(
        torso_mass=40.0,
        thigh_length=0.5,
        shank_length=0.5,
        wheel_radius=0.15,
        torso_height=0.2,
        knee_torque_limit=400.0,
    )
