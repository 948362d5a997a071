"""The architecture as written down, checked: every import declared in its package's
package.xml, the nodes thin, every node parameter described, the README short, no issue
numbers in code or docs. (The layers contract, ``.importlinter``, is checked by
``lint-imports``, the first step of scripts/test.sh.)"""

from __future__ import annotations

import importlib
import re

import pytest

from wheelleg_testing.dependencies import REPO, declared, package_imports, python_packages

#: A node module's length limit [lines]: convert -> core -> publish.
NODE_LINES = 350
#: The README's length limit [lines]: a newcomer's five minutes.
README_LINES = 300
#: Each node's module and its config dataclass (every parameter it declares).
NODE_CONFIGS = {
    "wheelleg_sim.ros.sim_node": "SimNodeConfig",
    "wheelleg_planner.ros.planner_node": "PlannerNodeConfig",
    "wheelleg_planner.ros.scenario_node": "ScenarioNodeConfig",
    "wheelleg_control.ros.controller_node": "ControllerNodeConfig",
    "wheelleg_control.ros.joint_hold_node": "JointHoldConfig",
    "wheelleg_bag.ros.recorder_node": "RecorderConfig",
    "wheelleg_bag.ros.player_node": "PlayerConfig",
    "wheelleg_navigation.ros.path_follower_node": "PathFollowerConfig",
    "wheelleg_perception.ros.obstacle_detector_node": "ObstacleDetectorConfig",
}


@pytest.mark.parametrize("package", python_packages())
def test_every_import_is_declared_in_package_xml(package):
    """What a package's code imports (its rosdep keys) is an exec_depend of its
    package.xml, what its tests import an exec_depend or test_depend, and it declares no
    wheelleg package it does not use (launch files' packages count as used)."""
    imports, deps = package_imports(package), declared(package)
    assert not imports.code - deps["exec"], f"{package}: undeclared {imports.code - deps['exec']}"
    missing = imports.tests - deps["exec"] - deps["test"]
    assert not missing, f"{package}: tests import undeclared {missing}"
    launched = set(re.findall(r'package="(wheelleg_\w+)"', "".join(
        p.read_text() for p in (REPO / package).glob("launch/*.py"))))
    unused = {d for d in deps["exec"] if d.startswith("wheelleg_")} - imports.code - launched
    assert not unused, f"{package}: declares but does not use {unused}"


def test_nodes_are_thin():
    """Every node module is at most NODE_LINES lines."""
    nodes = sorted(REPO.glob("wheelleg_*/wheelleg_*/**/*_node.py"))
    assert len(nodes) >= len(NODE_CONFIGS)
    long = {str(p.relative_to(REPO)): n for p in nodes
            if (n := len(p.read_text().splitlines())) > NODE_LINES}
    assert not long, long


@pytest.mark.parametrize("module, config", NODE_CONFIGS.items())
def test_every_node_parameter_is_described(module, config):
    """Every parameter a node declares has a description with its unit for
    ``ros2 param describe`` (wheelleg_common.params.spec on its config field)."""
    from wheelleg_common.params import describe
    from wheelleg_ros.parameters import leaf_fields

    cls = getattr(importlib.import_module(module), config)
    bare = [name for name, field, _ in leaf_fields(cls) if not describe(field)]
    assert not bare, f"{module}.{config}: no spec for {bare}"


def test_the_readme_is_short():
    """README.md is at most README_LINES lines: the rest is in docs/."""
    assert len((REPO / "README.md").read_text().splitlines()) <= README_LINES


def test_no_issue_numbers_in_code_or_docs():
    """Code, configs and docs speak of the project, not of issues: no 'issue N' anywhere
    but the history (docs/CHANGELOG.md)."""
    pattern = re.compile(r"\bissues? #?\d+", re.IGNORECASE)
    files = [p for p in REPO.rglob("*") if p.is_file() and p.suffix in (
        ".py", ".md", ".yaml", ".sh", ".xml", ".cfg", ".txt", ".json")
        and ".venv" not in p.parts and "bags" not in p.parts and "out" not in p.parts
        and p.name != "CHANGELOG.md"]
    scripts = [p for p in (REPO / "scripts").iterdir() if p.is_file() and not p.suffix]
    found = [f"{p.relative_to(REPO)}:{i}" for p in files + scripts
             for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1)
             if pattern.search(line)]
    assert not found, found
