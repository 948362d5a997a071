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

from wheelleg_common.params import unchecked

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
class PlannerDesign:
    """The planner's size-independent design choices (``planner.design.*``), in the
    robot's units (L = L1 + L2, g; see wheelleg_description.robot_model). Heights of the
    torso CoM are given by the hip-to-axle distance they need, as a fraction of L."""

    liftoff_leg_extension: float  # H1: ... at liftoff
    retracted_leg_extension: float  # H_s: ... with the legs retracted in flight
    buffer_leg_extension: float  # min_buffer_torso_height: ... at the buffer's lowest
    buffer_dip: float  # [L]
    min_jump_height: float  # [L]
    max_jump_height: float  # [L]; lowered to what the torque rule allows
    wheel_height_tracking_error: float  # [L]
    wheel_x_tracking_error: float  # [L]
    wheel_x: float  # [L]
    max_jump_speed: float  # [sqrt(g L)]
    min_timed_jump_speed: float  # [sqrt(g L)]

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
