"""Shared fixtures of the wheelleg_sim tests: the node and world configs, and worlds."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest

from wheelleg_common.settings import load_node_config
from wheelleg_description.files import urdf_path
from wheelleg_sim.sim_config import SimNodeConfig
from wheelleg_sim.world import SimConfig, SimWorld


@pytest.fixture(scope="session")
def sim_config() -> SimConfig:
    """The default world configuration, config/sim.yaml."""
    return SimConfig.from_files()


@pytest.fixture(scope="session")
def node_config() -> SimNodeConfig:
    """The simulator node's configuration, config/robot.yaml and sim.yaml (lockstep)."""
    return load_node_config(SimNodeConfig, "simulator")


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
