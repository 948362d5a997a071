"""The planner's parameters (no rclpy): :class:`PlannerConfig` and what a file holds.

No field has a default: every value comes from the params files, the robot's URDF or
its motion envelope, and ``__post_init__`` rejects inconsistent values with a
ValueError naming the violated inequality.

``config/planner.yaml`` (keys under ``planner.``) holds :data:`PlannerParameters`: the
design choices (``planner.design.*``, :class:`PlannerDesign`: heights as fractions of the
leg length, speeds as Froude numbers, ...), the size-independent values, and every
size-dependent value as 0 = derived from the URDF (another value overrides it).
Gravity, the ground friction, the stand height H0 and the speed, acceleration, jerk and
yaw limits are not the planner's own: they come from the shared settings
(``config/robot.yaml``) and the robot's envelope (:data:`GIVEN_FIELDS`).
``wheelleg_planner.parameters`` derives the PlannerConfig of a robot.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from wheelleg_common.params import spec, unchecked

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

    gravity: float = spec("g, from the shared settings (config/robot.yaml)", "m/s^2",
                          low=0.0)
    stand_height: float = spec("H0, torso CoM height in stance, from the robot's envelope",
                               "m", low=0.0)
    liftoff_height: float = spec(
        "H1, torso CoM height at liftoff; 0 = derived from the URDF "
        "(design.liftoff_leg_extension)", "m", low=0.0)
    retracted_height: float = spec(
        "H_s, torso CoM to wheel bottom with the legs retracted in flight; 0 = derived "
        "from the URDF (design.retracted_leg_extension)", "m", low=0.0)
    min_jump_height: float = spec(
        "smallest wheel clearance H_pt accepted; 0 = derived from the URDF (design x L)",
        "m", low=0.0)
    max_jump_height: float = spec(
        "largest wheel clearance H_pt accepted; 0 = derived from the URDF (design x L, "
        "lowered to what the knee torque rule allows)", "m", low=0.0)
    buffer_dip: float = spec(
        "the buffer's lowest torso CoM height is H0 minus this; 0 = derived from the URDF "
        "(design x L)", "m", low=0.0)
    min_wheel_load_fraction: float = spec(
        "ground phases (takeoff, buffer, stance) keep at least this share of the static "
        "wheel load", "", low=0.0, high=1.0)
    min_buffer_torso_height: float = spec(
        "the buffer's lowest torso CoM height may not be below this; 0 = derived from the "
        "URDF (design.buffer_leg_extension)", "m", low=0.0)
    torque_safety_factor: float = spec(
        "planned knee torque <= the URDF's limit x this factor", "", low=0.0, high=1.0)
    wheel_x: float = spec(
        "wheel bottom x relative to the torso CoM in the references (natural frame); 0 = "
        "derived from the URDF (design x L)", "m")
    pitch_reference: float = spec("torso pitch reference", "rad")
    max_forward_speed: float = spec(
        "|cmd_vel forward speed| is clamped to this, from the robot's envelope", "m/s",
        low=0.0)
    max_forward_acceleration: float = spec(
        "bound of the forward speed ramp's |acceleration|, from the robot's envelope",
        "m/s^2", low=0.0)
    max_forward_jerk: float = spec(
        "bound of the forward speed ramp's |jerk|, from the robot's envelope", "m/s^3",
        low=0.0)
    max_yaw_rate: float = spec("|cmd_vel yaw rate| is clamped to this, from the robot's "
                               "envelope", "rad/s", low=0.0)
    max_yaw_acceleration: float = spec(
        "the yaw-rate reference ramps at this, from the robot's envelope", "rad/s^2",
        low=0.0)
    ground_friction: float = spec(
        "mu of the wheels on the ground, from the shared settings (config/robot.yaml)", "",
        low=0.0)
    lateral_friction_fraction: float = spec(
        "turning (lateral acceleration v x yaw rate) may use at most this share of mu g",
        "", low=0.0, high=1.0)
    max_turn_lean: float = spec("the controller leans into a turn at most this much",
                                "rad", low=0.0, high=0.5 * math.pi)
    max_jump_speed: float = spec(
        "no jump above this forward speed; 0 = derived from the URDF (design x sqrt(g L))",
        "m/s", low=0.0)
    min_timed_jump_speed: float = spec(
        "no obstacle-timed jump below this forward speed; 0 = derived from the URDF "
        "(design x sqrt(g L))", "m/s", low=0.0)
    max_takeoff_delay: float = spec(
        "an obstacle-timed takeoff waits at most this (velocity commands are held "
        "meanwhile)", "s", low=0.0)
    wheel_height_tracking_error: float = spec(
        "the wheels may fly this much below their plan; 0 = derived from the URDF "
        "(design x L)", "m", low=0.0)
    wheel_x_tracking_error: float = spec(
        "... and this far before or behind their modelled x (the box is widened by it at "
        "both ends); 0 = derived from the URDF (design x L)", "m", low=0.0)
    required_obstacle_clearance: float = spec(
        "the wheel disc keeps at least this from the box", "m", low=0.0)
    timing_grid_step: float = spec(
        "time step of the numerical clearance check and of the takeoff delay search", "s",
        low=0.0)
    whole_body_ballistics: bool = spec(
        "true: plan the flight with the legs' mass (the whole CoM ballistic, see "
        "JumpKeyPoints); false: the paper's Eq. 8 (the torso ballistic)")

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
class PlannerDesign:
    """The planner's size-independent design choices (``planner.design.*``), in the
    robot's units (L = L1 + L2, g; see wheelleg_description.robot_model). Heights of the
    torso CoM are given by the hip-to-axle distance they need, as a fraction of L."""

    liftoff_leg_extension: float = spec(
        "H1: the hip-to-axle distance at liftoff, as a fraction of L", "L", low=0.0,
        high=1.0)
    retracted_leg_extension: float = spec(
        "H_s: the hip-to-axle distance with the legs retracted in flight, as a fraction "
        "of L", "L", low=0.0, high=1.0)
    buffer_leg_extension: float = spec(
        "min_buffer_torso_height: the hip-to-axle distance at the buffer's lowest, as a "
        "fraction of L", "L", low=0.0, high=1.0)
    buffer_dip: float = spec("the buffer's dip below H0", "L", low=0.0)
    min_jump_height: float = spec("smallest H_pt accepted", "L", low=0.0)
    max_jump_height: float = spec(
        "largest H_pt accepted (a derived max_jump_height is lowered to what the knee "
        "torque rule allows)", "L", low=0.0)
    wheel_height_tracking_error: float = spec(
        "the wheels may fly this much below their plan", "L", low=0.0)
    wheel_x_tracking_error: float = spec(
        "... and this far before or behind their modelled x", "L", low=0.0)
    wheel_x: float = spec("wheel bottom x relative to the torso CoM in the references", "L")
    max_jump_speed: float = spec("no jump above this forward speed, a Froude number",
                                 "sqrt(g L)", low=0.0)
    min_timed_jump_speed: float = spec(
        "no obstacle-timed jump below this forward speed, a Froude number", "sqrt(g L)",
        low=0.0)

    def __post_init__(self) -> None:
        _require_finite(self)
        for field in dataclasses.fields(self):
            if field.name not in ("wheel_x", "wheel_x_tracking_error"):
                value = getattr(self, field.name)
                _require(value > 0.0, f"design.{field.name} > 0 violated: {value}")


#: PlannerConfig fields that are not the planner's own: gravity and the ground friction
#: (the shared settings), H0 and the speed, acceleration, jerk and yaw limits (the
#: robot's envelope).
GIVEN_FIELDS: tuple[str, ...] = (
    "gravity", "ground_friction", "stand_height", "max_forward_speed",
    "max_forward_acceleration", "max_forward_jerk", "max_yaw_rate", "max_yaw_acceleration")

#: ``planner.*`` of the params file: PlannerConfig's own fields unchecked (a
#: size-dependent one may be 0 = derived) and the design block.
PlannerParameters = unchecked(PlannerConfig, "PlannerParameters",
                              (("design", PlannerDesign),), GIVEN_FIELDS)

#: The PlannerConfig fields derived from the URDF when the file gives 0.
DERIVED_FIELDS: tuple[str, ...] = (
    "liftoff_height", "retracted_height", "min_buffer_torso_height",
    *(f.name for f in dataclasses.fields(PlannerDesign) if not f.name.endswith("_leg_extension")))
