"""Fixtures shared by every package's tests: the robot (its URDF and model, from
wheelleg_description) and, for tests that run nodes in other processes and talk to them
over DDS, a ROS domain of their own, nodes and a test-side client (wheelleg_testing).
Each fixture imports what it needs, so that a package's tests need only the packages
they use.

A DDS test gets its own ROS_DOMAIN_ID and keeps discovery on this machine
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), so that other DDS users of the machine and
other test runs do not interfere. Tests wait for messages or matches, never sleep.
"""

from __future__ import annotations

import fcntl
import os
import random
import tempfile
import time
from pathlib import Path
from typing import Callable, Iterator

import pytest


#: Domain ids the tests take (inclusive); each is held with a lock file while in use.
DOMAINS = (20, 200)


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> Iterator[int]:
    """A ROS_DOMAIN_ID of this test's own, set in the environment with LOCALHOST discovery.

    Several test runs on one machine (two checkouts, a CI job beside a developer) must not
    share a domain: a random start, then the first id whose lock file in the temp
    directory this process can lock (fcntl, released when the test ends or the process
    dies)."""
    start = random.Random(os.getpid() * 7919 + time.time_ns()).randint(*DOMAINS)
    low, high = DOMAINS
    for k in range(high - low + 1):
        domain = low + (start - low + k) % (high - low + 1)
        lock = open(Path(tempfile.gettempdir()) / f"wheelleg-ros-domain-{domain}.lock", "w")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.close()
            continue
        break
    else:
        raise RuntimeError(f"every ROS domain in {DOMAINS} is taken by other test runs")
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    try:
        yield domain
    finally:
        fcntl.flock(lock, fcntl.LOCK_UN)
        lock.close()


@pytest.fixture
def launch(ros_domain: int, tmp_path: Path, request) -> Iterator[Callable[..., object]]:
    """``launch(module, *ros_args, nice=0)`` starts a node in the test's domain (at CPU
    priority ``nice``); stopped at teardown.

    On failure, the nodes' output is printed so the reason is in the test report.
    """
    from wheelleg_testing.support import NodeProcess

    started: list[NodeProcess] = []

    def start(module: str, *ros_args: str, nice: int = 0) -> NodeProcess:
        log = tmp_path / f"{module.rsplit('.', 1)[-1]}_{len(started)}.log"
        node = NodeProcess(module, list(ros_args), log, dict(os.environ), nice)
        started.append(node)
        return node

    yield start
    for node in started:
        node.stop()
        print(f"----- output of {node.module} -----\n{node.output()[-4000:]}")


@pytest.fixture
def ros_client(ros_domain: int) -> Iterator[object]:
    """A test-side rclpy node in the test's domain (wheelleg_testing.support.RosClient)."""
    from wheelleg_testing.support import RosClient

    client = RosClient("wheelleg_test_client")
    yield client
    client.close()


@pytest.fixture(scope="session")
def urdf_xml() -> str:
    """Text of the robot's URDF (wheelleg_description's)."""
    from wheelleg_description.files import urdf_path

    return urdf_path().read_text()


@pytest.fixture(scope="session")
def urdf(urdf_xml: str) -> str:
    """Text of the robot's URDF (the controller tests' name)."""
    return urdf_xml


@pytest.fixture(scope="session")
def robot_model(urdf_xml: str):
    """The robot's model read from the URDF (wheelleg_description.RobotModel)."""
    from wheelleg_description.robot_model import RobotModel

    return RobotModel.from_urdf(urdf_xml)


def pytest_sessionfinish(session, exitstatus) -> None:
    """The controlling process removes the session's shared closed-loop runs
    (wheelleg_eval/test/shared_runs.py: a folder named after this process)."""
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        import shutil

        shutil.rmtree(Path(tempfile.gettempdir()) / f"wheelleg-shared-runs-{os.getpid()}",
                      ignore_errors=True)
