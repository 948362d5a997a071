"""What every node of the graph shares: the keys of ``config/robot.yaml`` (no rclpy).

One file holds each robot-wide value once: start.sh and the launch files pass it to
every node before the node's own file (``wheelleg_common.params.SHARED_PARAMS_FILE``),
and the in-process loop reads it the same way. A node declares the shared keys it uses,
with the same names and meanings everywhere; the ones it does not use are no error in
its parameters (:data:`SHARED_KEYS`).

The motion envelope (:class:`EnvelopeSettings`) is given in the robot's natural units
and derived for a robot by ``wheelleg_description.RobotModel.envelope``: the stand
height H0 and the speed, acceleration, jerk and yaw-rate limits that the planner plans
within and the controller stops within.
"""

from __future__ import annotations

import dataclasses
import math
import os
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, TypeVar

from wheelleg_common.params import (SHARED_PARAMS_FILE, config_dir, dataclass_from_params,
                                    read_params_file, spec)

T = TypeVar("T")


@dataclass(frozen=True)
class EnvelopeDesign:
    """The envelope's size-independent choices (``envelope.design.*``), in the robot's
    units: L = L1 + L2 (thigh + shank), g, rate sqrt(g / L), speed sqrt(g L)."""

    stand_leg_extension: float = spec(
        "H0, the stand height: hip-to-axle distance in stance as a fraction of L", "L",
        low=0.0, high=1.0)
    max_forward_speed: float = spec(
        "largest forward speed (cmd_vel is clamped to it), a Froude number", "sqrt(g L)",
        low=0.0)
    max_forward_acceleration: float = spec(
        "bound of the forward speed ramp's acceleration", "g", low=0.0)
    max_forward_jerk: float = spec("bound of the forward speed ramp's jerk",
                                   "g sqrt(g / L)", low=0.0)
    max_yaw_rate: float = spec("largest yaw rate (cmd_vel is clamped to it)",
                               "sqrt(g / L)", low=0.0)
    max_yaw_acceleration: float = spec("the yaw-rate reference ramps at this",
                                       "g / L", low=0.0)

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"envelope.design.{field.name} must be finite and > 0, "
                                 f"got {value}")


@dataclass(frozen=True)
class EnvelopeSettings:
    """``envelope.*``: the design block and, per limit, 0 = derived from the URDF and the
    design, another value = that value (SI units)."""

    design: EnvelopeDesign
    stand_height: float = spec("H0, torso CoM height in stance; 0 = derived", "m", low=0.0)
    max_forward_speed: float = spec("0 = derived", "m/s", low=0.0)
    max_forward_acceleration: float = spec("0 = derived", "m/s^2", low=0.0)
    max_forward_jerk: float = spec("0 = derived", "m/s^3", low=0.0)
    max_yaw_rate: float = spec("0 = derived", "rad/s", low=0.0)
    max_yaw_acceleration: float = spec("0 = derived", "rad/s^2", low=0.0)

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if field.name != "design" and not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"envelope.{field.name} must be finite and >= 0 (0 = "
                                 f"derived), got {value}")


@dataclass(frozen=True)
class SharedSettings:
    """Every key of ``config/robot.yaml``."""

    gravity: float = spec("gravity along -z of the world", "m/s^2", low=0.0)
    ground_friction: float = spec(
        "Coulomb friction coefficient of the wheels on the default world's ground and "
        "boxes; the controller's friction cone and the planner's turn limits use it", "",
        low=0.0)
    odom_frame: str = spec("REP-105 odometry frame")
    base_frame: str = spec("the torso frame (the URDF's root link)")
    imu_frame: str = spec("the IMU's frame")
    world_frame: str = spec("several robots: the frame of /tf_static world -> <name>/odom")
    reference_frame: str = spec(
        "frame of the references: the natural frame (x heading, z up, on the ground under "
        "the torso CoM)")
    safe_damping: float = spec("hip/knee damping of the safe command", "N m s/rad",
                               low=0.0)
    max_clock_jump: float = spec(
        "largest forward step of /clock (and of sensor stamps) from the last accepted "
        "one; a larger one is refused", "s of sim time", low=0.0)
    clock_resync_count: int = spec(
        "consecutive refused stamps forming a timeline of their own that are followed "
        "(a restarted simulator, a replayed bag)", "", low=1)
    diagnostics_period: float = spec("between two diagnostics messages", "s of wall time",
                                     low=0.0)
    diagnostics_warn_hold: float = spec(
        "diagnostics level WARN this long after a refused input", "s of wall time",
        low=0.0)
    envelope: EnvelopeSettings


def _flat_names(cls: type, prefix: str = "") -> frozenset[str]:
    names: set[str] = set()
    for name, hint in typing.get_type_hints(cls).items():
        if dataclasses.is_dataclass(hint):
            names |= _flat_names(hint, prefix + name + ".")
        else:
            names.add(prefix + name)
    return frozenset(names)


#: The dotted names of every shared key.
SHARED_KEYS: frozenset[str] = _flat_names(SharedSettings)


def shared_settings(params: Mapping[str, Any], source: str = "parameters") -> SharedSettings:
    """:class:`SharedSettings` from flat parameters that hold them (and maybe others)."""
    return dataclass_from_params(SharedSettings, {k: v for k, v in params.items()
                                                  if k in SHARED_KEYS}, source=source)


def load_shared_settings(path: str | os.PathLike | None = None) -> SharedSettings:
    """:class:`SharedSettings` of ``config/robot.yaml`` (or ``path``)."""
    path = Path(path) if path is not None else config_dir() / SHARED_PARAMS_FILE
    return dataclass_from_params(SharedSettings, read_params_file(path), source=str(path))


def shared_field(name: str) -> Any:
    """A config dataclass field for the shared key ``name`` (a top-level field of
    :class:`SharedSettings`): the same spec, so that every node describes it alike."""
    for field in dataclasses.fields(SharedSettings):
        if field.name == name:
            return dataclasses.field(metadata=field.metadata)
    raise KeyError(f"no shared setting '{name}'")


def load_node_config(cls: type[T], node_name: str) -> T:
    """``cls`` from what the node ``node_name`` gets from the project's files (the shared
    file and its own, ``wheelleg_common.params.read_project_params``), the way the node
    builds it: the shared keys it has no field for are no error."""
    from wheelleg_common.params import read_project_params

    names = {f.name for f in dataclasses.fields(cls)}
    params = {k: v for k, v in read_project_params(node_name).items()
              if k not in SHARED_KEYS or k.split(".")[0] in names}
    return dataclass_from_params(cls, params, source=f"the project's {node_name} files")
