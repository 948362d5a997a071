"""A node started without ``--params-file`` gets the project's parameter file for it
(``ros2 run wheelleg_sim sim_node``), and ``-p`` still overrides single values."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from wheelleg_common.params import (NODE_PARAMS_FILES, ParameterError, config_dir,
                                    gives_params_file, read_params_file, with_project_params)
from wheelleg_testing.support import REPO


def test_every_node_has_an_existing_project_file():
    """Each node name maps to a parameter file of config/ that has a /** section."""
    for node, stem in NODE_PARAMS_FILES.items():
        path = config_dir() / stem
        assert path.is_file(), (node, path)
        assert read_params_file(path, node), f"{path} gives {node} no parameters"


@pytest.mark.parametrize("argv, given", [
    (["prog"], False),
    (["prog", "--ros-args", "-p", "lockstep:=false"], False),
    (["prog", "--ros-args", "-r", "__ns:=/robot1", "--params-file", "x.yaml"], True),
    (["prog", "--ros-args", "-p", "a:=1", "--", "--params-file", "x.yaml"], False),
    (["prog", "--params-file", "x.yaml"], False),  # outside --ros-args: not rcl's
    (["prog", "--ros-args", "-p", "--params-file"], False),  # the value of -p
    (["prog", "--", "--ros-args", "--params-file", "x.yaml"], True),
])
def test_params_file_is_found_only_inside_ros_args(argv, given):
    """--params-file counts only inside a --ros-args section, as rcl reads it."""
    assert gives_params_file(argv) is given


def test_project_file_goes_first_and_only_without_params_file():
    """Without --params-file the project's files, the shared one (config/robot.yaml) then
    the node's own, are put right after the program name (so that later -p values win);
    with one, the command line is unchanged."""
    shared = str(config_dir() / "robot.yaml")
    argv, path = with_project_params(["sim_node", "--ros-args", "-p", "gui:=true"], "simulator")
    assert path == config_dir() / "sim.yaml"
    assert argv == ["sim_node", "--ros-args", "--params-file", shared, "--params-file",
                    str(path), "--", "--ros-args", "-p", "gui:=true"]
    argv, path = with_project_params(["--ros-args", "-p", "a:=1"], "planner", has_program=False)
    assert argv[:6] == ["--ros-args", "--params-file", shared, "--params-file",
                        str(config_dir() / "planner.yaml"), "--"]
    given = ["sim_node", "--ros-args", "--params-file", "mine.yaml"]
    assert with_project_params(given, "simulator") == (given, None)


def test_missing_project_file_is_a_parameter_error(tmp_path, monkeypatch):
    """No project file (an empty WHEELLEG_CONFIG_DIR): a ParameterError that says what to
    do; a node the project has no file for (a test's own) keeps its command line."""
    monkeypatch.setenv("WHEELLEG_CONFIG_DIR", str(tmp_path))
    with pytest.raises(ParameterError, match="--params-file"):
        with_project_params(["sim_node"], "simulator")
    assert with_project_params(["busy"], "busy") == (["busy"], None)


CHECK = """
import json, sys
from rclpy.node import Node
import rclpy
from wheelleg_ros.node_runner import init_rclpy
init_rclpy("controller", None)
node = Node("controller", automatically_declare_parameters_from_overrides=True)
print(json.dumps({n: p.value for n, p in node.get_parameters_by_prefix("").items()
                  if n in ("control_rate", "status_rate", "use_sim_time")}))
node.destroy_node()
rclpy.shutdown()
"""


def test_node_gets_project_file_and_p_overrides_win(ros_domain, tmp_path: Path):
    """rclpy initialised the nodes' way with only ``-p`` gives the node every key of
    config/controller.yaml, the -p value over the file's, and logs the file it used."""
    project = read_params_file(config_dir() / "controller.yaml", "controller")
    key = "status_rate"
    assert key in project, "config/controller.yaml changed: pick another key"
    result = subprocess.run(
        [sys.executable, "-c", CHECK, "--ros-args", "-p", f"{key}:=7.5"],
        capture_output=True, text=True, timeout=60, cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    values = json.loads(result.stdout.strip().splitlines()[-1])
    assert values[key] == 7.5 != project[key]
    log = result.stderr + result.stdout
    assert (f"parameters from {config_dir() / 'robot.yaml'} and "
            f"{config_dir() / 'controller.yaml'}" in log.splitlines()[0]), log
    assert str(REPO) in str(config_dir())
