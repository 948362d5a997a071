"""Planner parameters (``config/planner.yaml``, keys under ``planner.``) and robot limits.

No field has a default: every value comes from the params file (or, for
:class:`PlannerRobot`, from the URDF the node reads), and ``__post_init__`` rejects
inconsistent values with a ValueError naming the violated inequality.

The file holds :class:`PlannerParameters`: the design choices (``planner.design.*``,
:class:`PlannerDesign`: heights as fractions of the leg length, speeds as Froude numbers,
...), the size-independent values, and every size-dependent value of
:class:`PlannerConfig` as 0 = derived from the URDF (another value overrides it).
:func:`planner_config_for` derives them for a robot (``wheelleg_description.robot_parameters``
has the units); :func:`load_planner_config` does it for the package URDF by default.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from pathlib import Path

from wheelleg_description.robot_model import RobotGeometry
from wheelleg_common.params import config_dir, dataclass_from_params, read_params_file
from wheelleg_description.robot_parameters import (leg_height, leg_reach_problem, resolve,
                                              rounded, unchecked, world_gravity)

#: Parameter prefix of the planner's keys in its params file.
PARAM_PREFIX = "planner."


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise ValueError(message)


def _require_finite(obj: object) -> None:
    for field in dataclasses.fields(obj):  # type: ignore[arg-type]
        value = getattr(obj, field.name)
        _require(math.isfinite(value), f"{field.name} must be finite, got {value}")


@dataclass(frozen=True)
class PlannerConfig:
    """Jump, speed and timing parameters. Heights in m, times in s, speeds in m/s."""

    gravity: float  # g [m/s²]
    stand_height: float  # H0, torso CoM in stance
    liftoff_height: float  # H1, torso CoM at liftoff
    retracted_height: float  # H_s, torso CoM to wheel bottom, legs retracted
    min_jump_height: float  # smallest H_pt accepted
    max_jump_height: float  # largest H_pt accepted
    buffer_dip: float  # the buffer's lowest torso height is H0 minus this [m]
    min_wheel_load_fraction: float  # ground phases keep this share of the static wheel load
    min_buffer_torso_height: float  # the buffer's lowest torso height may not be below
    torque_safety_factor: float  # planned knee torque <= limit * factor, in (0, 1]
    wheel_x: float  # wheel bottom x relative to the torso CoM (natural frame)
    pitch_reference: float  # torso pitch reference [rad]
    max_forward_speed: float  # |cmd_vel forward| is clamped to this
    max_forward_acceleration: float  # speed ramp |a| bound [m/s²]
    max_forward_jerk: float  # speed ramp |da/dt| bound [m/s³]
    max_yaw_rate: float  # |cmd_vel yaw rate| is clamped to this [rad/s]
    max_yaw_acceleration: float  # the yaw-rate reference ramps at this [rad/s²]
    ground_friction: float  # mu of the wheels on the ground [-]
    lateral_friction_fraction: float  # turning may use this share of mu g [-]
    max_turn_lean: float  # the controller leans into a turn at most this much [rad]
    max_jump_speed: float  # no jump above this forward speed
    min_timed_jump_speed: float  # no obstacle-timed jump below this forward speed
    max_takeoff_delay: float  # an obstacle-timed takeoff may wait at most this
    wheel_height_tracking_error: float  # wheels may fly this much below the plan [m]
    wheel_x_tracking_error: float  # ... and this far off their modelled x [m]
    required_obstacle_clearance: float  # the wheel disc keeps this from the box [m]
    timing_grid_step: float  # time step of the numerical clearance check
    whole_body_ballistics: bool  # plan with the legs' mass (see JumpKeyPoints); False: Eq. 8

    def __post_init__(self) -> None:
        _require_finite(self)
        H0, H1, H_s = self.stand_height, self.liftoff_height, self.retracted_height
        h_min, h_max = self.min_jump_height, self.max_jump_height
        _require(self.gravity > 0.0, f"gravity > 0 violated: {self.gravity}")
        _require(
            H_s < H0 < H1 < H_s + h_min,
            "H_s < H0 < H1 < H_s + min_jump_height violated: "
            f"{H_s} < {H0} < {H1} < {H_s + h_min}",
        )
        _require(h_min <= h_max, f"min_jump_height <= max_jump_height violated: {h_min} > {h_max}")
        _require(
            0.0 < self.min_buffer_torso_height < H0,
            "0 < min_buffer_torso_height < stand_height violated: "
            f"{self.min_buffer_torso_height}, {H0}",
        )
        _require(
            0.0 <= self.min_wheel_load_fraction < 1.0,
            f"0 <= min_wheel_load_fraction < 1 violated: {self.min_wheel_load_fraction}",
        )
        _require(
            0.0 < self.buffer_dip < H0,
            f"0 < buffer_dip < stand_height violated: {self.buffer_dip}, {H0}",
        )
        _require(
            0.0 < self.torque_safety_factor <= 1.0,
            f"0 < torque_safety_factor <= 1 violated: {self.torque_safety_factor}",
        )
        for name in ("wheel_height_tracking_error", "wheel_x_tracking_error",
                     "required_obstacle_clearance"):
            _require(getattr(self, name) >= 0.0, f"{name} >= 0 violated: {getattr(self, name)}")
        margin = self.wheel_height_tracking_error + self.required_obstacle_clearance
        _require(
            margin < h_max,
            "wheel_height_tracking_error + required_obstacle_clearance < max_jump_height "
            f"violated: {margin}, {h_max}",
        )
        _require(
            0.0 < self.min_timed_jump_speed <= self.max_jump_speed,
            "0 < min_timed_jump_speed <= max_jump_speed violated: "
            f"{self.min_timed_jump_speed}, {self.max_jump_speed}",
        )
        _require(
            0.0 < self.lateral_friction_fraction <= 1.0,
            f"0 < lateral_friction_fraction <= 1 violated: {self.lateral_friction_fraction}",
        )
        _require(
            0.0 <= self.max_turn_lean < 0.5 * math.pi,
            f"0 <= max_turn_lean < pi/2 violated: {self.max_turn_lean}",
        )
        for name in (
            "max_yaw_acceleration",
            "ground_friction",
            "max_forward_speed",
            "max_forward_acceleration",
            "max_forward_jerk",
            "max_yaw_rate",
            "max_takeoff_delay",
            "timing_grid_step",
        ):
            value = getattr(self, name)
            _require(value > 0.0, f"{name} > 0 violated: {value}")


@dataclass(frozen=True)
class PlannerRobot:
    """Robot data the jump checks need; the node takes them from the URDF.

    Each leg is a planar two-link chain in the sagittal plane: hip joint ``hip_drop`` below
    the torso CoM (and under it in x), thigh L1 to the knee, shank L2 to the wheel axle, the
    wheel of radius R on it; the thigh's and the shank's CoM at mid-link (as in the URDF).
    Leg masses are per leg; zero masses are the paper's massless legs.
    """

    torso_mass: float  # [kg]
    thigh_length: float  # hip to knee, L1 [m]
    shank_length: float  # knee to wheel axle, L2 [m]
    wheel_radius: float  # R [m]
    hip_drop: float  # the hip joints sit this far below the torso CoM [m] (URDF)
    knee_torque_limit: float  # actuator limit [N·m]
    thigh_mass: float  # one thigh [kg]
    shank_mass: float  # one shank [kg]
    wheel_mass: float  # one wheel [kg]
    track_width: float  # lateral distance between the two wheels' contact points [m]

    def __post_init__(self) -> None:
        _require_finite(self)
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if field.name in ("thigh_mass", "shank_mass", "wheel_mass"):
                _require(value >= 0.0, f"{field.name} >= 0 violated: {value}")
            else:
                _require(value > 0.0, f"{field.name} > 0 violated: {value}")

    @property
    def total_mass(self) -> float:
        """M, torso and both legs [kg]."""
        return self.torso_mass + 2.0 * (self.thigh_mass + self.shank_mass + self.wheel_mass)

    @property
    def leg_momentum_factor(self) -> float:
        """kappa = m_legs rho / M: the whole CoM moves by kappa times the wheel's vertical
        motion relative to the torso (0: massless legs, the paper's Eq. 8).

        Folding the leg with the wheel under the hip (L1 = L2, CoMs mid-link), the knee is
        half-way down, so the thigh's CoM moves 1/4, the shank's 3/4 and the wheel's all of
        the wheel's vertical motion relative to the torso; two legs: kappa =
        2 (m_thigh/4 + 3 m_shank/4 + m_wheel) / M (exact for L1 = L2; whole_body.com_offset
        gives the general case). On the ground (wheel still, torso moving) the whole CoM
        moves by 1 - kappa times the torso's motion."""
        return 2.0 * (self.thigh_mass / 4 + 3 * self.shank_mass / 4
                      + self.wheel_mass) / self.total_mass

    @classmethod
    def from_geometry(cls, geometry: RobotGeometry) -> PlannerRobot:
        """The robot data of a URDF (the weakest knee's torque limit; the track from the
        hips' lateral offsets, the wheels being under the hips; the hips' height below the
        torso CoM from the hip joints' origins)."""
        return cls(
            torso_mass=geometry.torso_mass,
            thigh_length=geometry.thigh_length,
            shank_length=geometry.shank_length,
            wheel_radius=geometry.wheel_radius,
            hip_drop=geometry.hip_drop,
            knee_torque_limit=geometry.effort_limit("knee"),
            thigh_mass=geometry.thigh_mass,
            shank_mass=geometry.shank_mass,
            wheel_mass=geometry.wheel_mass,
            track_width=geometry.track_width,
        )


@dataclass(frozen=True)
class PlannerDesign:
    """The planner's size-independent design choices (``planner.design.*``), in the
    robot's units (L = L1 + L2, g; see wheelleg_description.robot_parameters). Heights of the
    torso CoM are given by the hip-to-axle distance they need, as a fraction of L."""

    stand_leg_extension: float  # H0: hip-to-axle / L in stance
    liftoff_leg_extension: float  # H1: ... at liftoff
    retracted_leg_extension: float  # H_s: ... with the legs retracted in flight
    buffer_leg_extension: float  # min_buffer_torso_height: ... at the buffer's lowest
    buffer_dip: float  # [L]
    min_jump_height: float  # [L]
    max_jump_height: float  # [L]; lowered to what the torque rule allows
    wheel_height_tracking_error: float  # [L]
    wheel_x_tracking_error: float  # [L]
    wheel_x: float  # [L]
    max_forward_speed: float  # [sqrt(g L)] (a Froude number)
    max_jump_speed: float  # [sqrt(g L)]
    min_timed_jump_speed: float  # [sqrt(g L)]
    max_forward_acceleration: float  # [g]
    max_forward_jerk: float  # [g sqrt(g / L)]
    max_yaw_rate: float  # [sqrt(g / L)]
    max_yaw_acceleration: float  # [g / L]

    def __post_init__(self) -> None:
        _require_finite(self)
        for field in dataclasses.fields(self):
            if field.name not in ("wheel_x", "wheel_x_tracking_error"):
                value = getattr(self, field.name)
                _require(value > 0.0, f"design.{field.name} > 0 violated: {value}")


#: ``planner.*`` of the params file: PlannerConfig's fields unchecked (a size-dependent
#: one may be 0 = derived) and the design block.
PlannerParameters = unchecked(PlannerConfig, "PlannerParameters",
                              (("design", PlannerDesign),))

#: The PlannerConfig fields derived from the URDF when the file gives 0.
DERIVED_FIELDS: tuple[str, ...] = (
    "gravity", "stand_height", "liftoff_height", "retracted_height",
    "min_buffer_torso_height", *(f.name for f in dataclasses.fields(PlannerDesign)
                                 if not f.name.endswith("_leg_extension")))


def derived_planner_values(design: PlannerDesign, geometry: RobotGeometry, gravity: float
                           ) -> dict[str, float]:
    """Every derivable PlannerConfig value of the robot ``geometry`` under ``gravity``
    [m/s^2] (before the torque rule's cap on max_jump_height, see
    :func:`planner_config_for`). ValueError if a height is beyond the leg's reach or its
    joint limits."""
    L, g = geometry.leg_length, gravity
    for name in ("stand_leg_extension", "liftoff_leg_extension", "retracted_leg_extension",
                 "buffer_leg_extension"):
        problem = leg_reach_problem(geometry, name, getattr(design, name))
        if problem is not None:
            raise ValueError(problem)
    speed, rate = math.sqrt(g * L), math.sqrt(g / L)
    units = {
        "buffer_dip": L, "min_jump_height": L, "max_jump_height": L,
        "wheel_height_tracking_error": L, "wheel_x_tracking_error": L, "wheel_x": L,
        "max_forward_speed": speed, "max_jump_speed": speed, "min_timed_jump_speed": speed,
        "max_forward_acceleration": g, "max_forward_jerk": g * rate, "max_yaw_rate": rate,
        "max_yaw_acceleration": g / L,
    }
    values = {name: rounded(getattr(design, name) * unit) for name, unit in units.items()}
    values.update(
        gravity=g,
        stand_height=rounded(leg_height(geometry, design.stand_leg_extension)),
        liftoff_height=rounded(leg_height(geometry, design.liftoff_leg_extension)),
        retracted_height=rounded(leg_height(geometry, design.retracted_leg_extension)),
        min_buffer_torso_height=rounded(leg_height(geometry, design.buffer_leg_extension)),
    )
    return values


def planner_config_for(params: PlannerParameters, geometry: RobotGeometry,
                       gravity: float | None = None, source: str = "planner parameters"
                       ) -> PlannerConfig:
    """The PlannerConfig of ``params`` for the robot ``geometry``: each 0 replaced by its
    derived value (gravity: ``gravity`` if given, else config/sim.yaml world.gravity).

    A derived max_jump_height is lowered (to the mm) to the highest H_pt whose plan passes
    the reach, grip and knee torque rules, when that is lower (a heavier torso, weaker
    knees); jumps above it are refused with the reason anyway. ValueError (ParameterError)
    with the reason if the robot cannot be planned for."""
    from wheelleg_planner.planner import JumpPlanner  # the planner imports this module

    if gravity is None:
        gravity = params.gravity if params.gravity != 0.0 else world_gravity()
    values = derived_planner_values(params.design, geometry, gravity)
    config = resolve(params, values, PlannerConfig, skip=("design",), source=source)
    if params.max_jump_height == 0.0:
        flyable = JumpPlanner(config, PlannerRobot.from_geometry(geometry))._highest_flyable()
        if flyable < config.max_jump_height and flyable > config.min_jump_height:
            config = dataclasses.replace(
                config, max_jump_height=math.floor(flyable * 1000.0 + 1e-9) / 1000.0)
    return config


def load_planner_parameters(path: str | os.PathLike | None = None,
                            node_name: str | None = "planner") -> PlannerParameters:
    """:data:`PlannerParameters` from a ROS 2 params file (default config/planner.yaml)."""
    path = Path(path) if path is not None else config_dir() / "planner.yaml"
    params = read_params_file(path, node_name)
    return dataclass_from_params(PlannerParameters, params, prefix=PARAM_PREFIX,
                                 source=str(path))


def load_planner_config(
    path: str | os.PathLike | None = None, node_name: str | None = "planner",
    urdf: str | os.PathLike | None = None, gravity: float | None = None,
) -> PlannerConfig:
    """:class:`PlannerConfig` from a ROS 2 params file (default ``config/planner.yaml``)
    for the robot of the URDF file ``urdf`` (default: the package's wheelleg.urdf)."""
    if urdf is None:
        from wheelleg_description.files import urdf_path

        urdf = urdf_path()
    params = load_planner_parameters(path, node_name)
    geometry = RobotGeometry.from_urdf(Path(urdf).read_text())
    return planner_config_for(params, geometry, gravity, source=str(path or "planner.yaml"))
