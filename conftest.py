"""Fixtures for tests that run nodes in other processes and talk to them over DDS.

Each such test gets its own ROS_DOMAIN_ID and keeps discovery on this machine
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), so that other DDS users of the machine and
other test runs do not interfere. Tests wait for messages or matches, never sleep.
"""

from __future__ import annotations

import os
import random
import time
from pathlib import Path
from typing import Callable, Iterator

import pytest

from wheelleg_common.testing import NodeProcess, RosClient


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """A ROS_DOMAIN_ID of this test's own, set in the environment with LOCALHOST discovery."""
    domain = random.Random(os.getpid() * 7919 + time.time_ns()).randint(20, 200)
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return domain


@pytest.fixture
def launch(ros_domain: int, tmp_path: Path, request) -> Iterator[Callable[..., NodeProcess]]:
    """``launch(module, *ros_args)`` starts a node in the test's domain; stopped at teardown.

    On failure, the nodes' output is printed so the reason is in the test report.
    """
    started: list[NodeProcess] = []

    def start(module: str, *ros_args: str) -> NodeProcess:
        log = tmp_path / f"{module.rsplit('.', 1)[-1]}_{len(started)}.log"
        node = NodeProcess(module, list(ros_args), log, dict(os.environ))
        started.append(node)
        return node

    yield start
    for node in started:
        node.stop()
        print(f"----- output of {node.module} -----\n{node.output()[-4000:]}")


@pytest.fixture
def ros_client(ros_domain: int) -> Iterator[RosClient]:
    """A test-side rclpy node in the test's domain."""
    client = RosClient("wheelleg_test_client")
    yield client
    client.close()
