"""Fixtures shared by the controller tests: the robot's URDF and its geometry."""

from __future__ import annotations

import pytest

from wheelleg_common.description import RobotGeometry
from wheelleg_sim.description_files import urdf_path


@pytest.fixture(scope="session")
def urdf() -> str:
    """Text of the robot's URDF."""
    return urdf_path().read_text()


@pytest.fixture(scope="session")
def geometry(urdf: str) -> RobotGeometry:
    """The robot geometry parsed from the URDF."""
    return RobotGeometry.from_urdf(urdf)
