"""Read ROS 2 parameter YAML files into typed dataclasses, without rclpy.

The files in ``config/`` are the single source of every parameter value: the nodes get
them with ``--ros-args --params-file``, the shared one (:data:`SHARED_PARAMS_FILE`,
``config/robot.yaml``: gravity, ground friction, frames, the clock guard, the motion
envelope) before each node's own, and the rclpy-free cores (tests, the in-process loop,
benchmarks) read the same files through :func:`read_params_files`, merged the way rcl
merges them. Config dataclasses carry no default values; a missing or unknown key is an
error that names the key and the file. Each field may describe itself (:func:`spec`: what
it is, its unit and range), which the nodes turn into parameter descriptors. A node
started without ``--params-file`` (``ros2 run wheelleg_sim sim_node``) gets the project's
files first (:func:`with_project_params`), so that ``-p`` still overrides single values.

Derived parameters: a size-dependent value given as 0 in a file is derived from the
robot's URDF at start (:func:`unchecked` gives the shape of such a file, :func:`resolve`
fills the zeros); :func:`rounded` keeps derived values to :data:`SIGNIFICANT_DIGITS`.

A study (``scripts/sweep``) changes values without touching the files:
:func:`overriding` lays flat dotted parameters over what :func:`read_project_params`
gives every node, as one more ``--params-file`` with a ``/**`` section would.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import math
import os
import typing
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence, TypeVar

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


#: The project's file of the settings every node shares (in :func:`config_dir`): passed to
#: every node before its own file.
SHARED_PARAMS_FILE = "robot.yaml"

#: The project's parameter file (in :func:`config_dir`) of each node, by node name.
NODE_PARAMS_FILES: dict[str, str] = {
    "simulator": "sim.yaml",
    "planner": "planner.yaml",
    "scenario": "scenario.yaml",
    "controller": "controller.yaml",
    "joint_hold": "joint_hold.yaml",
    "recorder": "recorder.yaml",
    "player": "player.yaml",
    "path_follower": "path_follower.yaml",
    "obstacle_detector": "perception.yaml",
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
    """``argv`` (a node's command line) with the project's parameter files of
    ``node_name`` put first, if it gives no ``--params-file``: the shared
    :data:`SHARED_PARAMS_FILE`, then the node's own (:data:`NODE_PARAMS_FILES`), in
    :func:`config_dir`; and the node's own file (None if ``argv`` is unchanged: it gave
    one, or the node has no project file).

    The files go in a ``--ros-args --params-file SHARED --params-file FILE --`` section
    right after the program name (``has_program``) or at the front: rcl applies
    parameter overrides in order, so every ``-p NAME:=VALUE`` of ``argv`` still wins over
    the files' values. Raises ParameterError if a project file is not there."""
    argv = list(argv)
    stem = NODE_PARAMS_FILES.get(node_name)
    if stem is None or gives_params_file(argv):
        return argv, None
    paths = [config_dir() / SHARED_PARAMS_FILE, config_dir() / stem]
    for path in paths:
        if not path.is_file():
            raise ParameterError(
                f"no --params-file given and the project's {path} is missing "
                "(set WHEELLEG_CONFIG_DIR or pass --ros-args --params-file FILE)")
    files = [arg for path in paths for arg in ("--params-file", str(path))]
    cut = 1 if has_program and argv else 0
    return [*argv[:cut], "--ros-args", *files, "--", *argv[cut:]], paths[-1]


def project_params_files(node_name: str) -> list[Path]:
    """The project's parameter files of ``node_name``, in the order a node gets them:
    the shared file, then the node's own (:data:`NODE_PARAMS_FILES`)."""
    return [config_dir() / SHARED_PARAMS_FILE, config_dir() / NODE_PARAMS_FILES[node_name]]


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


def read_params_files(paths: Sequence[str | os.PathLike], node_name: str | None = None
                      ) -> dict[str, Any]:
    """The flat parameters of several params files for one node, merged in order (a
    later file's value wins, as rcl applies ``--params-file`` after ``--params-file``)."""
    merged: dict[str, Any] = {}
    for path in paths:
        merged.update(read_params_file(path, node_name))
    return merged


#: Flat dotted parameters laid over every node's project parameters (:func:`overriding`).
_OVERRIDES: contextvars.ContextVar[Mapping[str, Any]] = contextvars.ContextVar(
    "wheelleg_params_overrides", default={})


def read_project_params(node_name: str) -> dict[str, Any]:
    """What the node ``node_name`` gets from the project's files: the shared file and its
    own, merged (:func:`project_params_files`), and the values of :func:`overriding` that
    are the node's: a key its files give, or a dotted key in a group its files have
    (``world.ground_friction`` is the simulator's: sim.yaml has ``world.*``)."""
    params = read_params_files(project_params_files(node_name), node_name)
    groups = {k.split(".", 1)[0] for k in params if "." in k}
    params.update({k: v for k, v in _OVERRIDES.get().items()
                   if k in params or ("." in k and k.split(".", 1)[0] in groups)})
    return params


@contextlib.contextmanager
def overriding(values: Mapping[str, Any]) -> Iterator[None]:
    """Within the block, :func:`read_project_params` gives every node that has one of the
    flat dotted parameters ``values`` that value instead of its files' (as a last
    ``--params-file`` with a ``/**`` section: each node takes the keys it declares).
    Blocks nest, the inner value winning; one context (thread, task) at a time."""
    token = _OVERRIDES.set({**_OVERRIDES.get(), **values})
    try:
        yield
    finally:
        _OVERRIDES.reset(token)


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
        kwargs[field.name] = convert(params[name], hint, name, source)
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{source}: {exc}") from exc


def convert(value: Any, hint: Any, name: str, source: str) -> Any:
    """``value`` as the type ``hint`` (int -> float, list -> tuple); ParameterError naming
    the parameter ``name`` if it is not of that type."""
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
            return tuple(convert(v, item, name, source) for v in value)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{source}: parameter '{name}' = {value!r} is not of type {hint}"
        ) from None
    return value


# -- describing a parameter ------------------------------------------------------------


def spec(text: str, unit: str = "", *, low: float | None = None, high: float | None = None,
         default: Any = dataclasses.MISSING) -> Any:
    """A dataclass field that says what the parameter it holds is: ``text``, its
    ``unit`` ('' for a name, a flag or a count without one) and its range (``low`` /
    ``high``, inclusive; None = open), for the node's ParameterDescriptor
    (wheelleg_ros.parameters) and ``ros2 param describe``. No default unless ``default``
    is given (values come from the files)."""
    metadata = {"text": text, "unit": unit, "low": low, "high": high}
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def describe(field: dataclasses.Field) -> str:
    """One line for a parameter from its field's :func:`spec`: 'text [unit]; range'
    ('' without a spec)."""
    meta = field.metadata
    if "text" not in meta:
        return ""
    line = meta["text"] + (f" [{meta['unit']}]" if meta["unit"] else "")
    low, high = meta["low"], meta["high"]
    if low is not None and high is not None:
        line += f"; {low:g} to {high:g}"
    elif low is not None:
        line += f"; >= {low:g}"
    elif high is not None:
        line += f"; <= {high:g}"
    return line


# -- parameters with derived defaults ------------------------------------------------------

#: Derived values are rounded to this many significant digits: the config's design numbers
#: (given to 7 digits) then give the default robot's tuned figures exactly.
SIGNIFICANT_DIGITS = 6


def rounded(value: float, digits: int = SIGNIFICANT_DIGITS) -> float:
    """``value`` to ``digits`` significant digits (0 and non-finite values unchanged)."""
    if value == 0.0 or not math.isfinite(value):
        return float(value)
    return float(f"{value:.{digits - 1}e}")


@lru_cache(maxsize=None)
def unchecked(cls: type, name: str | None = None,
              extra: tuple[tuple[str, type], ...] = (),
              exclude: tuple[str, ...] = ()) -> type:
    """A frozen dataclass with the fields of dataclass ``cls`` (nested dataclasses copied
    the same way; each field's :func:`spec` kept) and none of its checks, without the
    fields named in ``exclude`` (given from elsewhere, see :func:`resolve`), plus the
    ``extra`` (name, type) fields: the shape of a params file in which a derived value
    may be 0 (= derived). :func:`resolve` turns it into ``cls``."""
    hints = typing.get_type_hints(cls)
    fields = []
    for field in dataclasses.fields(cls):
        if field.name in exclude:
            continue
        hint = hints[field.name]
        if dataclasses.is_dataclass(hint):
            hint = unchecked(hint)
        copy = (dataclasses.field(default=field.default, metadata=field.metadata)
                if field.default is not dataclasses.MISSING
                else dataclasses.field(metadata=field.metadata))
        fields.append((field.name, hint, copy))
    made = dataclasses.make_dataclass(name or cls.__name__ + "Parameters",
                                      [*fields, *extra], frozen=True, kw_only=True)
    made.__doc__ = (f"{cls.__name__}'s fields, unchecked (0 = derived)"
                    + (f", and {', '.join(n for n, _ in extra)}" if extra else ""))
    return made


def flat_values(obj: Any, prefix: str = "") -> dict[str, Any]:
    """The dotted field values of a (nested) dataclass instance."""
    out: dict[str, Any] = {}
    for field in dataclasses.fields(obj):
        value = getattr(obj, field.name)
        if dataclasses.is_dataclass(value):
            out.update(flat_values(value, prefix + field.name + "."))
        else:
            out[prefix + field.name] = value
    return out


def resolve(params: Any, derived: Mapping[str, float], cls: type, skip: tuple[str, ...] = (),
            source: str = "parameters", given: Mapping[str, Any] | None = None) -> Any:
    """``cls`` from ``params`` (an :func:`unchecked` instance) with every key of
    ``derived`` whose value in ``params`` is 0 replaced by the derived value (a value
    other than 0 is an explicit override and stays), and the fields ``params`` leaves out
    (:func:`unchecked`'s ``exclude``) from ``given``. Fields named in ``skip`` (e.g. the
    design block) are left out. ParameterError (with the checks' message) if the result
    is inconsistent."""
    flat = {k: v for k, v in flat_values(params).items()
            if not any(k == s or k.startswith(s + ".") for s in skip)}
    for key, value in (given or {}).items():
        if key in flat:
            raise ParameterError(f"{source}: parameter '{key}' is given twice")
        flat[key] = value
    for key, value in derived.items():
        if key not in flat:
            raise ParameterError(f"{source}: derived parameter '{key}' is not a field")
        if flat[key] == 0.0:
            flat[key] = value
    return dataclass_from_params(cls, flat, source=source)
