"""What a robot's size sets: its natural scales and the values derived from its URDF.

Every size-dependent parameter of the planner and the controller is derived at start from
the URDF (:class:`~wheelleg_description.robot_model.RobotGeometry`) and a *design* choice in
the config that does not depend on the size: a fraction of the leg length, a Froude
number, a natural frequency in units of the robot's own, a damping ratio, a fraction of
the static wheel load. The robot's natural units (dimensional analysis, gravity g):

- length L = L1 + L2 (thigh + shank: hip to axle with the leg straight),
- time sqrt(L / g), rate sqrt(g / L), speed sqrt(g L), acceleration g,
- force M g (M the whole robot's mass), torque M g L, static wheel load M g / 2.

A geometrically scaled copy (lengths x s, masses x s^3, inertias x s^5, efforts x s^4,
``wheelleg_description.scaling``) then gets the dynamically similar values, and a robot
changed otherwise (a heavier torso, other link lengths) gets values from its own masses,
inertias and limits. The default robot (L = 1 m, M = 51 kg) reproduces the project's
tuned figures: derived values are rounded to :data:`SIGNIFICANT_DIGITS` significant
digits, so that the config's design numbers (given to 7 digits) give them exactly.

Pure functions here (no rclpy); the planner's (``wheelleg_planner.config``) and the
controller's (``wheelleg_control.controller_parameters``) derivations use them.
"""

from __future__ import annotations

import dataclasses
import math
import os
import typing
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pinocchio

from wheelleg_description.robot_model import RobotGeometry
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.params import ParameterError, config_dir, read_params_file

#: Derived values are rounded to this many significant digits (see the module docstring).
SIGNIFICANT_DIGITS = 6


def rounded(value: float, digits: int = SIGNIFICANT_DIGITS) -> float:
    """``value`` to ``digits`` significant digits (0 and non-finite values unchanged)."""
    if value == 0.0 or not math.isfinite(value):
        return float(value)
    return float(f"{value:.{digits - 1}e}")


def world_gravity(path: str | os.PathLike | None = None) -> float:
    """Gravity [m/s^2]: ``world.gravity`` of config/sim.yaml (or ``path``), the simulator's,
    the one source of g (the planner and the controller take it from there)."""
    path = Path(path) if path is not None else config_dir() / "sim.yaml"
    params = read_params_file(path, "simulator")
    if "world.gravity" not in params:
        raise ParameterError(f"{path}: missing parameter 'world.gravity'")
    g = float(params["world.gravity"])
    if not g > 0.0:
        raise ParameterError(f"{path}: world.gravity must be > 0 m/s^2, got {g}")
    return g


@dataclass(frozen=True)
class RobotScales:
    """The natural units of a robot (see the module docstring) and the inertias its loops
    move. Lengths [m], masses [kg], inertias [kg m^2] about the torso CoM's axes."""

    gravity: float  # g [m/s^2]
    length: float  # L = L1 + L2 [m]
    total_mass: float  # M [kg]
    torso_mass: float  # m_b [kg]
    leg_mass: float  # one leg, thigh + shank + wheel [kg]
    torso_inertia: tuple[float, float, float]  # (Ixx, Iyy, Izz) of the torso alone
    wheel_inertia: float  # one wheel about its axle [kg m^2]

    @classmethod
    def of(cls, geometry: RobotGeometry, urdf_xml: str, gravity: float) -> RobotScales:
        """The scales of the robot ``urdf_xml`` (whose geometry is ``geometry``)."""
        return cls(gravity=gravity, length=geometry.leg_length,
                   total_mass=geometry.total_mass, torso_mass=geometry.torso_mass,
                   leg_mass=geometry.leg_mass, torso_inertia=torso_inertia(urdf_xml),
                   wheel_inertia=geometry.wheel_inertia)

    @property
    def time(self) -> float:
        """sqrt(L / g) [s]."""
        return math.sqrt(self.length / self.gravity)

    @property
    def rate(self) -> float:
        """sqrt(g / L) [1/s]: the pendulum rate of the leg length."""
        return math.sqrt(self.gravity / self.length)

    @property
    def speed(self) -> float:
        """sqrt(g L) [m/s] (a speed over this is a Froude number)."""
        return math.sqrt(self.gravity * self.length)

    @property
    def weight(self) -> float:
        """M g [N]."""
        return self.total_mass * self.gravity

    @property
    def static_wheel_load(self) -> float:
        """M g / 2 [N]: what each wheel carries standing still."""
        return 0.5 * self.weight


def torso_inertia(urdf_xml: str) -> tuple[float, float, float]:
    """(Ixx, Iyy, Izz) [kg m^2] of ``base_link`` and what is fixed to it, about its CoM
    (Pinocchio; the torso frame's axes)."""
    model = _model(urdf_xml)
    inertia = model.inertias[1].inertia  # joint 1: the free flyer, the torso's body
    return float(inertia[0, 0]), float(inertia[1, 1]), float(inertia[2, 2])


@lru_cache(maxsize=8)
def _model(urdf_xml: str) -> pinocchio.Model:
    return pinocchio.buildModelFromXML(urdf_xml, pinocchio.JointModelFreeFlyer())


def leg_height(geometry: RobotGeometry, extension: float) -> float:
    """Torso CoM height [m] with the hip-to-axle distance ``extension`` x L (wheel on flat
    ground straight below the hip, torso level)."""
    return geometry.torso_height_for_leg_length(extension * geometry.leg_length)


def knee_angle(geometry: RobotGeometry, reach: float) -> float:
    """Knee angle [rad] (0 = straight) that makes the hip-to-axle distance ``reach`` [m]."""
    l1, l2 = geometry.thigh_length, geometry.shank_length
    cos_knee = (reach * reach - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    return math.acos(max(-1.0, min(1.0, cos_knee)))


def knee_lever(geometry: RobotGeometry, reach: float) -> float:
    """Knee torque per newton of vertical leg force [m] at hip-to-axle distance ``reach``
    [m], the axle under the hip: L1 L2 sin(q) / d (the planner's torque rule)."""
    q = knee_angle(geometry, reach)
    return geometry.thigh_length * geometry.shank_length * math.sin(q) / reach


def leg_reach_problem(geometry: RobotGeometry, name: str, extension: float) -> str | None:
    """Why the hip-to-axle distance ``extension`` x L cannot be held (the leg's range and
    the knee's and hip's angle limits), None if it can."""
    l1, l2 = geometry.thigh_length, geometry.shank_length
    reach = extension * geometry.leg_length
    if not abs(l1 - l2) < reach <= l1 + l2:
        return (f"{name}: hip-to-axle {reach:.4f} m ({extension:g} L) is outside the leg's "
                f"reach ({abs(l1 - l2):.4f}, {l1 + l2:.4f}] m")
    try:
        geometry.stance_joint_angles(geometry.torso_height_for_leg_length(reach))
    except ValueError as exc:
        return f"{name} ({extension:g} L = {reach:.4f} m hip to axle): {exc}"
    return None


def whole_com(geometry: RobotGeometry, urdf_xml: str, torso_height: float,
              wheel_x: float) -> np.ndarray:
    """Whole-robot CoM (x, y, z) [m] in the torso frame (torso level) with both legs in the
    stance that puts the axles ``wheel_x`` [m] ahead of the hips at ``torso_height``."""
    model = _model(urdf_xml)
    data = model.createData()
    hip, knee, _ = geometry.stance_joint_angles(torso_height, wheel_x)
    q = pinocchio.neutral(model)
    for name, angle in zip(JOINT_NAMES, (hip, knee, 0.0) * 2):
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 2:  # continuous: (cos, sin)
            q[joint.idx_q:joint.idx_q + 2] = (math.cos(angle), math.sin(angle))
        else:
            q[joint.idx_q] = angle
    return np.asarray(pinocchio.centerOfMass(model, data, q), dtype=float)


def balanced_wheel_x(geometry: RobotGeometry, urdf_xml: str, torso_height: float) -> float:
    """Axle x ahead of the hip [m] (torso frame, level) that puts the whole robot's CoM
    over the axles at ``torso_height`` (Pinocchio), so that the robot starts balanced.

    Rounded to 1e-3 L (the CoM then within ~0.1 mm of the axle on the default robot).
    ValueError if no such stance is within the leg's reach and joint limits."""
    hip_x = geometry.hip_offsets[0][0]

    def ahead(x: float) -> float:  # CoM x minus axle x, torso frame
        return float(whole_com(geometry, urdf_xml, torso_height, x)[0]) - (hip_x + x)

    # the legs' mass moves with the axle (partly): the CoM follows it by less than 1
    low, high = -0.5 * geometry.leg_length, 0.5 * geometry.leg_length
    try:
        f_low, f_high = ahead(low), ahead(high)
    except ValueError:
        low, high = -0.2 * geometry.leg_length, 0.2 * geometry.leg_length
        f_low, f_high = ahead(low), ahead(high)
    if f_low * f_high > 0.0:
        raise ValueError(f"no axle position within +-{high:.3f} m of the hip puts the CoM "
                         f"over the axles at torso height {torso_height:.4f} m")
    for _ in range(60):
        mid = 0.5 * (low + high)
        f_mid = ahead(mid)
        if f_mid * f_low > 0.0:
            low, f_low = mid, f_mid
        else:
            high = mid
    x = 0.5 * (low + high)
    step = 1e-3 * geometry.leg_length
    return round(round(x / step) * step, 9)


# -- parameters with derived defaults ------------------------------------------------------


@lru_cache(maxsize=None)
def unchecked(cls: type, name: str | None = None,
              extra: tuple[tuple[str, type], ...] = ()) -> type:
    """A frozen dataclass with the fields of dataclass ``cls`` (nested dataclasses copied
    the same way) and none of its checks, plus the ``extra`` (name, type) fields: the
    shape of a params file in which a derived value may be 0 (= derived).
    :func:`resolve` turns it into ``cls``."""
    hints = typing.get_type_hints(cls)
    fields = []
    for field in dataclasses.fields(cls):
        hint = hints[field.name]
        if dataclasses.is_dataclass(hint):
            hint = unchecked(hint)
        fields.append((field.name, hint))
    made = dataclasses.make_dataclass(name or cls.__name__ + "Parameters",
                                      [*fields, *extra], frozen=True)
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
            source: str = "parameters") -> Any:
    """``cls`` from ``params`` (an :func:`unchecked` instance) with every key of
    ``derived`` whose value in ``params`` is 0 replaced by the derived value (a value
    other than 0 is an explicit override and stays). Fields named in ``skip`` (e.g. the
    design block) are left out. ParameterError (with the checks' message) if the result
    is inconsistent."""
    from wheelleg_common.params import dataclass_from_params

    flat = {k: v for k, v in flat_values(params).items()
            if not any(k == s or k.startswith(s + ".") for s in skip)}
    for key, value in derived.items():
        if key not in flat:
            raise ParameterError(f"{source}: derived parameter '{key}' is not a field")
        if flat[key] == 0.0:
            flat[key] = value
    return dataclass_from_params(cls, flat, source=source)


def start_pose(urdf_xml: str, planner_params: str | os.PathLike | None = None
               ) -> tuple[float, float]:
    """(initial_torso_height, initial_wheel_x) [m] of the robot ``urdf_xml`` for the
    simulator: the torso CoM at the planner's stand height H0 (config/planner.yaml, or
    ``planner_params``: ``planner.stand_height`` if not 0, else
    ``planner.design.stand_leg_extension`` of the leg length) and the axles where the
    whole robot's CoM is over them (:func:`balanced_wheel_x`). config/sim.yaml's
    world.initial_* are these for the default robot (0.85, 0.032)."""
    path = Path(planner_params) if planner_params is not None else config_dir() / "planner.yaml"
    params = read_params_file(path, "planner")
    geometry = RobotGeometry.from_urdf(urdf_xml)
    height = float(params.get("planner.stand_height", 0.0))
    if height == 0.0:
        key = "planner.design.stand_leg_extension"
        if key not in params:
            raise ParameterError(f"{path}: missing parameter '{key}'")
        extension = float(params[key])
        problem = leg_reach_problem(geometry, "stand_leg_extension", extension)
        if problem is not None:
            raise ValueError(problem)
        height = rounded(leg_height(geometry, extension))
    return height, balanced_wheel_x(geometry, urdf_xml, height)
