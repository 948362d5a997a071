"""What each package of the repository imports, and what its package.xml declares.

Read from the source tree by parsing (``ast``, every ``import`` at any depth, nothing is
imported): the top-level modules a package's code and its tests use, mapped to the
rosdep keys a package.xml names them by (:data:`ROSDEP_KEYS`; a module of the standard
library needs none). ``wheelleg_testing/test/test_package_dependencies.py`` checks that
each package declares what it imports, and no wheelleg package it does not use.
"""

from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

#: The source checkout.
REPO = Path(__file__).resolve().parents[2]

#: Top-level Python module -> its rosdep key (the name in package.xml). ROS packages are
#: their own key; the Python libraries have the keys of rosdep's python.yaml where there
#: is one. ``None``: pip only (requirements.txt), no rosdep key to declare.
ROSDEP_KEYS: dict[str, str | None] = {
    "numpy": "python3-numpy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "pytest": "python3-pytest",
    "pybullet": "python3-pybullet",
    "pinocchio": "pinocchio",
    "proxsuite": "proxsuite",
    "scipy": "python3-scipy",
    "imageio": None,
    "imageio_ffmpeg": None,
    "distributed": None,
    "cloudpickle": None,
    "mcap": None,
    "mcap_ros2": None,
    "rosbags": None,
    "zstandard": None,
    "lz4": None,
    "importlinter": None,
    "grimp": None,
    "setuptools": "python3-setuptools",
    "PIL": "python3-pil",
}

#: ROS 2 packages: a module of this name is the package of the same name.
ROS_PACKAGES = frozenset({
    "rclpy", "ament_index_python", "launch", "launch_ros", "rosidl_runtime_py",
    "action_msgs", "builtin_interfaces", "diagnostic_msgs", "geometry_msgs", "nav_msgs",
    "rcl_interfaces", "rosgraph_msgs", "sensor_msgs", "std_msgs", "tf2_msgs",
    "unique_identifier_msgs", "visualization_msgs", "wheelleg_msgs",
})


@dataclass(frozen=True)
class PackageImports:
    """The rosdep keys one package's code and its tests import."""

    package: str
    code: frozenset[str]
    tests: frozenset[str]


def python_packages() -> list[str]:
    """The repository's ament_python packages (a folder with setup.py), sorted."""
    return sorted(p.parent.name for p in REPO.glob("wheelleg_*/setup.py"))


def imported_modules(paths: list[Path]) -> set[str]:
    """Top-level names of every absolute import in the files ``paths``."""
    found: set[str] = set()
    for path in paths:
        tree = ast.parse(path.read_text(), str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                found.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split(".")[0])
    return found


def rosdep_key(module: str) -> str | None:
    """The package.xml name of the top-level module ``module``; None for the standard
    library, a pip-only library, or a test helper module beside the tests."""
    if module in sys.stdlib_module_names or module == "__future__":
        return None
    if module.startswith("wheelleg_") or module in ROS_PACKAGES:
        return module
    if module in ROSDEP_KEYS:
        return ROSDEP_KEYS[module]
    raise KeyError(f"no rosdep key known for the module '{module}': add it to "
                   "wheelleg_testing.dependencies.ROSDEP_KEYS")


def package_imports(package: str) -> PackageImports:
    """What ``package`` imports (its own name left out), as rosdep keys."""
    root = REPO / package
    code = sorted((root / package).rglob("*.py")) + sorted((root / "launch").glob("*.py"))
    tests = sorted((root / "test").rglob("*.py"))
    local = {p.stem for p in REPO.glob("wheelleg_*/test/*.py")}  # helpers beside tests

    def keys(paths: list[Path]) -> frozenset[str]:
        names = imported_modules(paths) - local - {package}
        return frozenset(k for k in map(rosdep_key, names) if k is not None)

    return PackageImports(package, keys(code), keys(tests))


def declared(package: str) -> dict[str, set[str]]:
    """package.xml's dependencies by tag: 'exec' (depend, exec_depend), 'test'
    (test_depend)."""
    root = ET.parse(REPO / package / "package.xml").getroot()
    run = {e.text.strip() for tag in ("depend", "exec_depend") for e in root.findall(tag)}
    test = {e.text.strip() for e in root.findall("test_depend")}
    return {"exec": run, "test": test}
