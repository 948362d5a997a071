"""colcon builds every package of the repository against the project venv's ROS wheels;
each package builds and imports on its own declared dependencies alone (an isolated
install, one package and what its package.xml names); and ``ros2 run`` starts an
installed node from outside the source tree with the installed parameter files.

Skipped unless colcon is there: ``$WHEELLEG_COLCON`` (a colcon command, e.g.
``env PYTHONPATH=/tmp/colcon-pkgs .venv/bin/python -m colcon`` after a throwaway ``pip
install --target /tmp/colcon-pkgs colcon-common-extensions``) or ``colcon`` on PATH; the
suite never installs colcon. The ros2 part needs the real ros2 CLI (support.ros2_cli)."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from wheelleg_testing.dependencies import python_packages
from wheelleg_testing.support import NO_ROS2_CLI, REPO, ros2_cli

pytestmark = pytest.mark.slow

VENV = Path(sys.prefix)
PACKAGES = {"wheelleg_msgs", *python_packages()}


def colcon_command() -> list[str] | None:
    """The colcon command to use, or None."""
    if os.environ.get("WHEELLEG_COLCON"):
        return shlex.split(os.environ["WHEELLEG_COLCON"])
    found = shutil.which("colcon")
    return [found] if found else None


def build_env() -> dict[str, str]:
    """The venv as the ament and CMake prefix (scripts/bootstrap.sh, step 3)."""
    env = dict(os.environ)
    env["PATH"] = f"{VENV / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["AMENT_PREFIX_PATH"] = str(VENV)
    env["CMAKE_PREFIX_PATH"] = str(VENV)
    return env


#: The arguments that make the PyPI wheels' CMake exports usable (docs/tools.md, colcon).
CMAKE_ARGS = [
    "--cmake-args",
    f"-DCMAKE_PROJECT_INCLUDE={REPO / 'scripts' / 'bootstrap' / 'drop_foreign_include_dirs.cmake'}",
    f"-DPython3_EXECUTABLE={VENV / 'bin' / 'python'}",
    "-DBUILD_TESTING=OFF",
]


@pytest.fixture(scope="module")
def colcon() -> list[str]:
    command = colcon_command()
    if command is None:
        pytest.skip("no colcon: set WHEELLEG_COLCON or put colcon on PATH "
                    "(pip install colcon-common-extensions, outside the project venv)")
    return command


@pytest.fixture(scope="module")
def workspace(colcon, tmp_path_factory) -> Path:
    """A colcon workspace whose src/ links to this checkout, built once."""
    ws = tmp_path_factory.mktemp("ws")
    (ws / "src").mkdir()
    (ws / "src" / "wheelleg").symlink_to(REPO)
    listed = subprocess.run([*colcon, "list", "--names-only"], cwd=ws, env=build_env(),
                            capture_output=True, text=True, timeout=120)
    assert listed.returncode == 0, listed.stderr
    assert set(listed.stdout.split()) == PACKAGES, "colcon found other packages (.venv?)"
    result = subprocess.run([*colcon, "build", *CMAKE_ARGS], cwd=ws, env=build_env(),
                            capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return ws


def test_colcon_builds_every_package(workspace):
    """Every package is installed with its executables and share files."""
    install = workspace / "install"
    assert (install / "wheelleg_control" / "lib" / "wheelleg_control" / "controller_node").is_file()
    assert (install / "wheelleg_planner" / "lib" / "wheelleg_planner" / "scenario_node").is_file()
    for name in ("robot.yaml", "sim.yaml"):
        assert (install / "wheelleg_common" / "share" / "wheelleg_common" / "config" / name).is_file()
    assert (install / "wheelleg_description" / "share" / "wheelleg_description" / "urdf"
            / "wheelleg.urdf").is_file()
    launch = install / "wheelleg_bringup" / "share" / "wheelleg_bringup" / "launch"
    assert {p.name for p in launch.glob("*.launch.py")} == {"idle.launch.py",
                                                            "paper_scenario.launch.py"}
    assert (install / "wheelleg_msgs" / "share" / "wheelleg_msgs" / "msg" / "BodyPlan.msg").is_file()


def declared_wheelleg_dependencies(package: str) -> set[str]:
    """The wheelleg packages ``package`` needs at run time, transitively (its package.xml's
    depend / exec_depend and theirs)."""
    found: set[str] = set()
    todo = [package]
    while todo:
        root = ET.parse(REPO / todo.pop() / "package.xml").getroot()
        for tag in ("depend", "exec_depend"):
            for element in root.findall(tag):
                name = element.text.strip()
                if name.startswith("wheelleg_") and name not in found:
                    found.add(name)
                    todo.append(name)
    return found


def package_modules(package: str) -> list[str]:
    """Every module of ``package``'s Python package (dotted names)."""
    base = REPO / package
    return sorted(".".join(p.relative_to(base).with_suffix("").parts).removesuffix(".__init__")
                  for p in (base / package).rglob("*.py"))


@pytest.mark.parametrize("package", python_packages())
def test_each_package_builds_and_imports_on_its_declared_dependencies(
        colcon, workspace, package, tmp_path):
    """``package`` and the wheelleg packages its package.xml declares (transitively), alone
    in a workspace over the full build's wheelleg_msgs, build with colcon's isolated
    install, and every module of ``package`` imports from that install with the source
    tree off sys.path: an import of a package it does not declare fails here."""
    needed = (declared_wheelleg_dependencies(package) | {package}) - {"wheelleg_msgs"}
    (tmp_path / "src").mkdir()
    for name in needed:
        (tmp_path / "src" / name).symlink_to(REPO / name)
    underlay = workspace / "install" / "wheelleg_msgs" / "share" / "wheelleg_msgs" / \
        "local_setup.bash"
    build = (f"source {shlex.quote(str(underlay))} && "
             f"{shlex.join(colcon)} build --packages-up-to {package}")
    result = subprocess.run(["bash", "-c", build], cwd=tmp_path, env=build_env(),
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    sources = [str(REPO / name) for name in python_packages()]  # the venv's wheelleg.pth
    check = ("import importlib, sys\n"
             f"sys.path[:] = [p for p in sys.path if p not in {sources!r}]\n"
             f"for name in {package_modules(package)!r}:\n"
             "    module = importlib.import_module(name)\n"
             f"    assert not module.__file__.startswith({str(REPO / 'wheelleg_')!r}), name\n")
    script = (f"source {shlex.quote(str(underlay))} && "
              f"source {shlex.quote(str(tmp_path / 'install' / 'local_setup.bash'))} && "
              f"python -c {shlex.quote(check)}")
    imported = subprocess.run(["bash", "-c", script], cwd=tmp_path, env=build_env(),
                              capture_output=True, text=True, timeout=300)
    assert imported.returncode == 0, imported.stderr[-3000:]


def _ros2(workspace: Path, ros2: Path, command: str, cwd: Path, timeout: float):
    script = (f"source {shlex.quote(str(workspace / 'install' / 'setup.bash'))} && "
              f"{shlex.quote(str(ros2))} {command}")
    env = build_env()
    env["PROJECT"] = str(REPO)  # the ros2 wrapper runs with this checkout's venv
    return subprocess.run(["bash", "-c", script], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)


def test_ros2_run_uses_the_installed_parameter_files(workspace, ros_domain, tmp_path):
    """``ros2 pkg executables`` lists the nodes; ``ros2 run wheelleg_planner
    scenario_node --help`` answers, and ``ros2 run wheelleg_control controller_node``,
    started outside the source tree, loads share/wheelleg_common/config/robot.yaml and
    controller.yaml (its first log line) and waits for robot_description."""
    ros2 = ros2_cli()
    if ros2 is None:
        pytest.skip(NO_ROS2_CLI)
    listed = _ros2(workspace, ros2, "pkg executables wheelleg_control", tmp_path, 60)
    assert listed.stdout.split() == ["wheelleg_control", "controller_node",
                                     "wheelleg_control", "joint_hold_node"], listed.stderr
    helped = _ros2(workspace, ros2, "run wheelleg_planner scenario_node --help", tmp_path, 60)
    assert helped.returncode == 0 and "usage" in helped.stdout, helped.stderr
    installed = workspace / "install" / "wheelleg_common" / "share" / "wheelleg_common"
    command = ("run wheelleg_control controller_node --ros-args -r __ns:=/colcon_test")
    script = (f"source {shlex.quote(str(workspace / 'install' / 'setup.bash'))} && "
              f"exec {shlex.quote(str(ros2))} {command}")
    env = build_env()
    env["PROJECT"] = str(REPO)
    proc = subprocess.Popen(["bash", "-c", script], cwd=tmp_path, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)
    lines: list[str] = []
    try:
        for line in proc.stdout:  # ends when the node prints its waiting line
            lines.append(line)
            if "waiting for robot_description" in line:
                break
    finally:
        os.killpg(proc.pid, 2)  # ros2 run forwards nothing: SIGINT to the whole group
        proc.wait(30)
    output = "".join(lines)
    config = installed / "config"
    assert (f"parameters from {config / 'robot.yaml'} and {config / 'controller.yaml'}"
            in lines[0]), output
    assert "waiting for robot_description" in output, output
