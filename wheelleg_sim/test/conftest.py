"""Shared fixtures of the wheelleg_sim tests: the URDF, its geometry, the sim config."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest

from wheelleg_common.description import RobotGeometry
from wheelleg_sim.description_files import urdf_path
from wheelleg_sim.world import SimConfig, SimWorld


@pytest.fixture(scope="session")
def urdf_xml() -> str:
    """Text of the robot's URDF."""
    return urdf_path().read_text()


@pytest.fixture(scope="session")
def geometry(urdf_xml: str) -> RobotGeometry:
    """The robot geometry parsed from the URDF."""
    return RobotGeometry.from_urdf(urdf_xml)


@pytest.fixture(scope="session")
def sim_config() -> SimConfig:
    """The default world configuration, config/sim.yaml."""
    return SimConfig.from_file()


@pytest.fixture
def make_world(sim_config: SimConfig) -> Iterator[Callable[..., SimWorld]]:
    """Factory of worlds (default config unless given), all closed after the test."""
    worlds: list[SimWorld] = []

    def make(config: SimConfig | None = None) -> SimWorld:
        world = SimWorld(config or sim_config, urdf_path())
        worlds.append(world)
        return world

    yield make
    for world in worlds:
        world.close()
