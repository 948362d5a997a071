"""The ROS 2 packaging of every wheelleg package, read from the source tree (no colcon):
each node module is a console entry point (``ros2 run PKG EXE``) whose target imports
and answers ``--help``; each setup.py installs what its nodes read at run time (URDF,
parameter files, the ament resource marker, package.xml, launch files) into the places
the code looks; the launch files of wheelleg_bringup name only executables and parameter
files that exist."""

from __future__ import annotations

import ast
import configparser
import contextlib
import importlib
import io
import os
import runpy
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import setuptools

from wheelleg_common.params import NODE_PARAMS_FILES
from wheelleg_testing.support import REPO

PYTHON_PACKAGES = sorted(p.parent.name for p in REPO.glob("wheelleg_*/setup.py"))
LAUNCH_FILES = sorted((REPO / "wheelleg_bringup" / "launch").glob("*.launch.py"))


def setup_kwargs(package: str) -> dict:
    """The keyword arguments ``package``'s setup.py gives setuptools.setup (run in its
    folder, as colcon and pip do)."""
    captured: dict = {}
    here = os.getcwd()
    original = setuptools.setup
    setuptools.setup = lambda **kwargs: captured.update(kwargs)
    try:
        os.chdir(REPO / package)
        runpy.run_path("setup.py", run_name="__main__")
    finally:
        setuptools.setup = original
        os.chdir(here)
    return captured


def console_scripts(package: str) -> dict[str, str]:
    """Executable name -> ``module:function`` of the package's console entry points."""
    scripts = setup_kwargs(package).get("entry_points", {}).get("console_scripts", [])
    pairs = (line.split("=", 1) for line in scripts)
    return {name.strip(): target.strip() for name, target in pairs}


def installed_files(package: str) -> dict[str, set[str]]:
    """Install folder (relative to the prefix) -> the source paths setup.py puts there."""
    files: dict[str, set[str]] = {}
    for folder, paths in setup_kwargs(package).get("data_files", []):
        files.setdefault(folder, set()).update(os.path.normpath(p) for p in paths)
    return files


def main_modules(package: str) -> list[str]:
    """Modules of ``package`` that run as programs: a top-level ``main`` function and an
    ``if __name__ == "__main__"`` block (found by parsing, not importing)."""
    found = []
    for path in sorted((REPO / package / package).rglob("*.py")):
        tree = ast.parse(path.read_text(), str(path))
        has_main = any(isinstance(n, ast.FunctionDef) and n.name == "main" for n in tree.body)
        runs = any(isinstance(n, ast.If) and "__main__" in ast.unparse(n.test)
                   for n in tree.body)
        if has_main and runs:
            module = path.relative_to(REPO / package).with_suffix("")
            found.append(".".join(module.parts))
    return found


def test_the_packages_are_found():
    """The ament_python packages are there (a glob that finds none tests nothing)."""
    assert PYTHON_PACKAGES == ["wheelleg_bag", "wheelleg_bringup", "wheelleg_common",
                               "wheelleg_control", "wheelleg_description", "wheelleg_eval",
                               "wheelleg_navigation", "wheelleg_perception",
                               "wheelleg_planner", "wheelleg_ros",
                               "wheelleg_sim", "wheelleg_testing"]
    assert [p.name for p in LAUNCH_FILES] == ["idle.launch.py", "paper_scenario.launch.py"]


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_every_node_module_is_an_entry_point(package):
    """Each node module (``*_node.py`` with main() and a __main__ block) is the target
    ``module:main`` of a console entry point of its own package, with the module's name
    as executable (``ros2 run wheelleg_sim sim_node``)."""
    scripts = console_scripts(package)
    nodes = [m for m in main_modules(package) if m.endswith("_node")]
    missing = [m for m in nodes if scripts.get(m.rsplit(".", 1)[1]) != f"{m}:main"]
    assert not missing, f"{package}/setup.py has no console_scripts entry for {missing}"
    if package in ("wheelleg_sim", "wheelleg_planner", "wheelleg_control", "wheelleg_bag"):
        assert nodes, f"no node module found in {package}: the search is broken"


def test_the_nodes_have_their_usual_executable_names():
    """The names README and the launch files use: ros2 run wheelleg_control
    controller_node, wheelleg_planner scenario_node, ..."""
    expected = {
        "wheelleg_sim": {"sim_node"},
        "wheelleg_planner": {"planner_node", "scenario_node", "jump", "drive"},
        "wheelleg_control": {"controller_node", "joint_hold_node"},
        "wheelleg_bag": {"recorder_node", "player_node"},
        "wheelleg_navigation": {"path_follower_node"},
        "wheelleg_perception": {"obstacle_detector_node"},
        "wheelleg_eval": {"bag", "metrics_report", "robot_check"},
        "wheelleg_bringup": {"wheelleg_container"},
    }
    for package, names in expected.items():
        assert names <= set(console_scripts(package)), package


@pytest.mark.parametrize("package", [p for p in PYTHON_PACKAGES if console_scripts(p)])
def test_entry_point_targets_import_and_answer_help(package, monkeypatch):
    """Every entry point's target imports, is callable, and, called as a console script
    is (no arguments, ``sys.argv`` = [EXE, "--help"]), prints a usage and returns 0
    without starting ROS (argparse's SystemExit(0) counts)."""
    for name, target in console_scripts(package).items():
        module_name, function_name = target.split(":")
        function = getattr(importlib.import_module(module_name), function_name)
        assert callable(function), target
        out = io.StringIO()
        monkeypatch.setattr(sys, "argv", [f"/prefix/lib/{package}/{name}", "--help"])
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
            try:
                status = function()
            except SystemExit as exc:
                status = exc.code
        assert status in (0, None), f"{name} --help returned {status}"
        assert "usage" in out.getvalue().lower(), f"{name} --help printed {out.getvalue()!r}"


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_ros_layout_marker_package_xml_and_scripts_folder(package):
    """ros2 run's layout: the ament resource marker (resource/<pkg>) and package.xml
    installed, scripts in lib/<pkg> (setup.cfg), package.xml named as the folder and of
    build type ament_python."""
    files = installed_files(package)
    marker = f"resource/{package}"
    assert (REPO / package / marker).is_file()
    assert marker in files["share/ament_index/resource_index/packages"]
    assert "package.xml" in files[f"share/{package}"]
    cfg = configparser.ConfigParser()
    cfg.read(REPO / package / "setup.cfg")
    assert cfg["install"]["install_scripts"] == f"$base/lib/{package}"
    assert cfg["develop"]["script_dir"] == f"$base/lib/{package}"
    xml = ET.parse(REPO / package / "package.xml").getroot()
    assert xml.findtext("name") == package == setup_kwargs(package)["name"]
    assert xml.find("export/build_type").text == "ament_python"


def test_run_time_files_are_installed_where_the_code_looks():
    """The URDF to share/wheelleg_description/urdf (files.urdf_path), every
    config/*.yaml to share/wheelleg_common/config (params.config_dir), the recorder's
    Fast DDS profile as package data, the launch files to share/wheelleg_bringup/launch."""
    description = installed_files("wheelleg_description")
    assert description["share/wheelleg_description/urdf"] == {"urdf/wheelleg.urdf"}
    assert (REPO / "wheelleg_description" / "urdf" / "wheelleg.urdf").is_file()
    source = (REPO / "wheelleg_description" / "wheelleg_description" / "files.py").read_text()
    assert '"urdf" / "wheelleg.urdf"' in source and '"wheelleg_description"' in source

    config = installed_files("wheelleg_common")["share/wheelleg_common/config"]
    on_disk = {os.path.join("..", "config", p.name) for p in (REPO / "config").glob("*.yaml")}
    assert config == on_disk
    assert {os.path.join("..", "config", f) for f in NODE_PARAMS_FILES.values()} <= config
    params_source = (REPO / "wheelleg_common" / "wheelleg_common" / "params.py").read_text()
    assert 'get_package_share_directory("wheelleg_common")) / "config"' in params_source

    data = setup_kwargs("wheelleg_bag")["package_data"]["wheelleg_bag.ros"]
    assert all((REPO / "wheelleg_bag" / "wheelleg_bag" / "ros" / f).is_file() for f in data)
    assert "fastdds_recorder.xml" in data

    launch = installed_files("wheelleg_bringup")["share/wheelleg_bringup/launch"]
    assert launch == {f"launch/{p.name}" for p in LAUNCH_FILES}


def _launch_nodes(path: Path) -> list[dict[str, object]]:
    """The constant keywords of every ``Node(...)`` call in a launch file, and the
    ``params_file("...")`` names each passes."""
    nodes = []
    for call in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(call, ast.Call) and getattr(call.func, "id", None) == "Node":
            node: dict[str, object] = {k.arg: k.value.value for k in call.keywords
                                       if isinstance(k.value, ast.Constant)}
            node["params"] = [c.args[0].value for c in ast.walk(call)
                              if isinstance(c, ast.Call)
                              and getattr(c.func, "id", None) == "params_file"]
            nodes.append(node)
    return nodes


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda p: p.name)
def test_launch_files_name_existing_executables_and_parameter_files(path):
    """A launch file compiles; each Node it starts is an entry point of its package,
    named after its node, with the project's parameter file for that node; its package
    is an exec_depend of wheelleg_bringup."""
    compile(path.read_text(), str(path), "exec")
    nodes = _launch_nodes(path)
    names = {node["name"] for node in nodes}
    expected = {"simulator", "planner", "controller", "recorder"}
    if path.name == "paper_scenario.launch.py":
        expected.add("scenario")
    assert names == expected
    depends = {e.text for e in ET.parse(REPO / "wheelleg_bringup" / "package.xml")
               .getroot().findall("exec_depend")}
    assert {"launch", "launch_ros", "wheelleg_common"} <= depends
    for node in nodes:
        assert node["executable"] in console_scripts(node["package"]), node
        assert node["params"] == [node["name"]], node
        assert node["name"] in NODE_PARAMS_FILES
        assert node["package"] in depends, node


@pytest.fixture
def bringup_on_path(monkeypatch):
    """wheelleg_bringup importable from the source tree (the venv's path file lists the
    other packages)."""
    monkeypatch.syspath_prepend(str(REPO / "wheelleg_bringup"))


def test_launch_defaults_come_from_the_config_files(bringup_on_path):
    """The launch arguments' defaults are read from config/ (the scenario's duration, the
    recorder's output), not written again."""
    from wheelleg_bringup import project
    from wheelleg_common.params import config_dir, read_params_file

    scenario = read_params_file(config_dir() / "scenario.yaml", "scenario")
    assert project.scenario_duration() == float(scenario["scenario.duration"]) > 0
    recorder = read_params_file(config_dir() / "recorder.yaml", "recorder")
    assert project.project_value("recorder", "output") == recorder["output"]
    assert project.params_file("simulator") == str(config_dir() / "sim.yaml")
    assert project.is_true(" True") and not project.is_true("false")


#: The log lines the launch files wait for (the nodes' own "ready" lines).
READY_LINES = b"ready: recording to bags/x (...) ready: planner matched, clock at 0.000 s"


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda p: p.name)
def test_launch_description_builds(path, bringup_on_path):
    """With launch_ros (a full Jazzy install): the LaunchDescription builds, and its
    graph, with the default arguments and with record:=false, starts the nodes the file
    names (those started after a ready line too), the recorder only when recording."""
    pytest.importorskip("launch_ros", reason="launch_ros is not installed (not on PyPI): "
                        "needs a full ROS 2 Jazzy install")
    from launch import LaunchContext
    from launch.actions import DeclareLaunchArgument, OpaqueFunction

    module = runpy.run_path(str(path))
    description = module["generate_launch_description"]()
    arguments = {a.name: a.default_value for a in description.entities
                 if isinstance(a, DeclareLaunchArgument)}
    assert {"namespace", "use_sim_time", "record", "bag"} <= set(arguments)
    graph = next(a for a in description.entities if isinstance(a, OpaqueFunction))
    named = {(n["package"], n["executable"], n["name"]) for n in _launch_nodes(path)}
    for record in ("true", "false"):
        context = LaunchContext()
        for name, default in arguments.items():
            context.launch_configurations[name] = "".join(s.perform(context) for s in default)
        context.launch_configurations["record"] = record
        started = _all_nodes(graph.execute(context), context)
        expected = {n for n in named if record == "true" or n[2] != "recorder"}
        assert started == expected


def _all_nodes(actions, context, processes=()) -> set[tuple[str, str, str]]:
    """(package, executable, name) of the Nodes among ``actions``, and of those that
    their event handlers start when a node (of these or ``processes``) prints its ready
    line (after_log_line)."""
    from launch.actions import RegisterEventHandler
    from launch.events.process import ProcessStderr
    from launch_ros.actions import Node

    actions = list(actions or [])
    nodes = [a for a in actions if isinstance(a, Node)] + list(processes)
    found = {(n.node_package, n.node_executable, n._Node__node_name) for n in nodes}
    for action in actions:
        if not isinstance(action, RegisterEventHandler):
            continue
        for node in nodes:
            event = ProcessStderr(text=READY_LINES, action=node, name="x", cmd=["x"],
                                  cwd=None, env=None, pid=0)
            if action.event_handler.matches(event):
                found |= _all_nodes(action.event_handler.handle(event, context), context, nodes)
    return found
