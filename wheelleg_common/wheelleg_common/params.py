"""Read ROS 2 parameter YAML files into typed dataclasses, without rclpy.

The files in ``config/`` are the single source of every parameter value: the nodes get
them with ``--ros-args --params-file``, and the rclpy-free cores (tests, the in-process
loop, benchmarks) read the same files through :func:`load_config`. Config dataclasses
therefore carry no default values; a missing or unknown key is an error that names the
key and the file. A node started without ``--params-file`` (``ros2 run wheelleg_sim
sim_node``) gets its project file first (:func:`with_project_params`), so that ``-p``
still overrides single values.
"""

from __future__ import annotations

import dataclasses
import os
import typing
from pathlib import Path
from typing import Any, Mapping, Sequence, TypeVar

import yaml

T = TypeVar("T")


class ParameterError(ValueError):
    """A parameter is missing, unknown, of the wrong type or out of range."""


def config_dir() -> Path:
    """The folder holding the project's parameter files.

    ``$WHEELLEG_CONFIG_DIR`` if set; else ``config/`` of the source checkout this module
    lives in; else the copy installed in ``share/wheelleg_common/config``.
    """
    env = os.environ.get("WHEELLEG_CONFIG_DIR")
    if env:
        return Path(env)
    root = Path(__file__).resolve().parents[2]  # the checkout, if this file is in one
    if (root / "config").is_dir() and (root / "wheelleg_common" / "package.xml").is_file():
        return root / "config"
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory("wheelleg_common")) / "config"
    except Exception as exc:  # pragma: no cover - only without any install
        raise ParameterError(
            "cannot find the wheelleg config folder; set WHEELLEG_CONFIG_DIR"
        ) from exc


#: The project's parameter file (in :func:`config_dir`) of each node, by node name.
NODE_PARAMS_FILES: dict[str, str] = {
    "simulator": "sim.yaml",
    "planner": "planner.yaml",
    "scenario": "scenario.yaml",
    "controller": "controller.yaml",
    "joint_hold": "joint_hold.yaml",
    "recorder": "recorder.yaml",
    "player": "player.yaml",
}

#: rcl options inside ``--ros-args`` that take one value (the value is skipped).
_ROS_OPTIONS_WITH_VALUE = frozenset({
    "-p", "--param", "-r", "--remap", "-e", "--enclave", "--params-file", "--log-level",
    "--log-config-file", "--log-file-name",
})


def gives_params_file(argv: Sequence[str]) -> bool:
    """True if the command line ``argv`` has a ``--params-file`` in a ``--ros-args``
    section (sections end at ``--``, as rcl reads them)."""
    inside = False
    tokens = iter(argv)
    for token in tokens:
        if token == "--ros-args":
            inside = True
        elif token == "--":
            inside = False
        elif inside and token == "--params-file":
            return True
        elif inside and token in _ROS_OPTIONS_WITH_VALUE:
            next(tokens, None)
    return False


def with_project_params(argv: Sequence[str], node_name: str,
                        has_program: bool = True) -> tuple[list[str], Path | None]:
    """``argv`` (a node's command line) with the project's parameter file of ``node_name``
    (:data:`NODE_PARAMS_FILES` in :func:`config_dir`) put first, if it gives no
    ``--params-file``; and that file (None if ``argv`` is unchanged: it gave one, or
    the node has no project file).

    The file goes in a ``--ros-args --params-file FILE --`` section right after the
    program name (``has_program``) or at the front: rcl applies parameter overrides in
    order, so every ``-p NAME:=VALUE`` of ``argv`` still wins over the file's value.
    Raises ParameterError if the node's project file is not there."""
    argv = list(argv)
    stem = NODE_PARAMS_FILES.get(node_name)
    if stem is None or gives_params_file(argv):
        return argv, None
    path = config_dir() / stem
    if not path.is_file():
        raise ParameterError(
            f"no --params-file given and the project's {path} is missing "
            "(set WHEELLEG_CONFIG_DIR or pass --ros-args --params-file FILE)")
    cut = 1 if has_program and argv else 0
    return [*argv[:cut], "--ros-args", "--params-file", str(path), "--", *argv[cut:]], path


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten nested mappings into dotted names, as ROS 2 does for parameters."""
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, name + "."))
        else:
            flat[name] = value
    return flat


def read_params_file(path: str | os.PathLike, node_name: str | None = None) -> dict[str, Any]:
    """The flat parameters of a ROS 2 params file for one node.

    Merges the ``/**`` wildcard section and, if given, the section of ``node_name``
    (with or without a leading ``/``); the node's own values win.
    """
    path = Path(path)
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ParameterError(f"cannot read parameter file {path}: {exc}") from exc
    if not isinstance(document, Mapping):
        raise ParameterError(f"{path}: expected a mapping of node names")
    sections = ["/**"]
    if node_name:
        sections += [node_name, "/" + node_name.lstrip("/")]
    merged: dict[str, Any] = {}
    for section in sections:
        body = document.get(section)
        if body is None:
            continue
        if not isinstance(body, Mapping) or "ros__parameters" not in body:
            raise ParameterError(f"{path}: section '{section}' has no ros__parameters")
        merged.update(flatten(body["ros__parameters"] or {}))
    return merged


def dataclass_from_params(
    cls: type[T], params: Mapping[str, Any], prefix: str = "", source: str = "parameters"
) -> T:
    """Build the dataclass ``cls`` from flat dotted parameters.

    Nested dataclass fields read ``<prefix><field>.<subfield>``. Values are converted
    to the annotated type (int -> float, list -> tuple); keys under ``prefix`` that no
    field takes are an error, so a typo never goes unnoticed.
    """
    used: set[str] = set()
    value = _build(cls, params, prefix, source, used)
    unknown = sorted(k for k in params if k.startswith(prefix) and k not in used)
    if unknown:
        raise ParameterError(f"{source}: unknown parameter(s) {', '.join(unknown)}")
    return value


def load_config(cls: type[T], file_stem: str, node_name: str | None = None) -> T:
    """``cls`` from ``config/<file_stem>.yaml`` (see :func:`config_dir`)."""
    path = config_dir() / f"{file_stem}.yaml"
    return dataclass_from_params(cls, read_params_file(path, node_name), source=str(path))


def _build(cls: type, params: Mapping[str, Any], prefix: str, source: str, used: set[str]):
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for field in dataclasses.fields(cls):
        hint = hints[field.name]
        name = prefix + field.name
        if dataclasses.is_dataclass(hint):
            kwargs[field.name] = _build(hint, params, name + ".", source, used)
            continue
        if name not in params:
            if field.default is not dataclasses.MISSING:
                continue
            if field.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
                continue
            raise ParameterError(f"{source}: missing parameter '{name}'")
        used.add(name)
        kwargs[field.name] = _convert(params[name], hint, name, source)
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{source}: {exc}") from exc


def _convert(value: Any, hint: Any, name: str, source: str) -> Any:
    origin = typing.get_origin(hint)
    try:
        if hint is float:
            if isinstance(value, bool):
                raise TypeError
            return float(value)
        if hint is int:
            if isinstance(value, bool) or (isinstance(value, float) and not value.is_integer()):
                raise TypeError
            return int(value)
        if hint is bool:
            if not isinstance(value, bool):
                raise TypeError
            return value
        if hint is str:
            if not isinstance(value, str):
                raise TypeError
            return value
        if origin is tuple:
            args = typing.get_args(hint)
            item = args[0]
            if not isinstance(value, (list, tuple)):
                raise TypeError
            return tuple(_convert(v, item, name, source) for v in value)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{source}: parameter '{name}' = {value!r} is not of type {hint}"
        ) from None
    return value


#: Parameters that rclpy declares on every node itself.
RCLPY_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})


def node_parameters(node: Any) -> dict[str, Any]:
    """Flat values of every parameter an rclpy node holds, but rclpy's own.

    Meant for nodes made with ``automatically_declare_parameters_from_overrides=True``,
    whose parameters are exactly those of the ``--params-file`` they were given.
    """
    return {
        name: parameter.value
        for name, parameter in node.get_parameters_by_prefix("").items()
        if name not in RCLPY_PARAMETERS
    }
