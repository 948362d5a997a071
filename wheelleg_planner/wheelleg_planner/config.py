"""Planner parameters (``config/planner.yaml``, keys under ``planner.``) and robot limits.

No field has a default: every value comes from the params file (or, for
:class:`PlannerRobot`, from the URDF the node reads), and ``__post_init__`` rejects
inconsistent values with a ValueError naming the violated inequality.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from pathlib import Path

from wheelleg_common.description import RobotGeometry
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.params import config_dir, dataclass_from_params, read_params_file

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
    buffer_duration: float  # p3 -> p4
    min_buffer_torso_height: float  # the buffer cubic's lowest torso height may not be below
    torque_safety_factor: float  # planned knee torque <= limit * factor, in (0, 1]
    wheel_x: float  # wheel bottom x relative to the torso CoM (natural frame)
    pitch_reference: float  # torso pitch reference [rad]
    max_forward_speed: float  # |cmd_vel forward| is clamped to this
    max_forward_acceleration: float  # speed ramp |a| bound [m/s²]
    max_forward_jerk: float  # speed ramp |da/dt| bound [m/s³]
    max_yaw_rate: float  # |cmd_vel yaw rate| is clamped to this [rad/s]
    max_jump_speed: float  # no jump above this forward speed
    min_timed_jump_speed: float  # no obstacle-timed jump below this forward speed
    max_takeoff_delay: float  # an obstacle-timed takeoff may wait at most this
    obstacle_margin: float  # obstacle top = H_pt - margin in the timing check [m]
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
            0.0 < self.torque_safety_factor <= 1.0,
            f"0 < torque_safety_factor <= 1 violated: {self.torque_safety_factor}",
        )
        _require(
            0.0 <= self.obstacle_margin < h_min,
            f"0 <= obstacle_margin < min_jump_height violated: {self.obstacle_margin}, {h_min}",
        )
        _require(
            0.0 < self.min_timed_jump_speed <= self.max_jump_speed,
            "0 < min_timed_jump_speed <= max_jump_speed violated: "
            f"{self.min_timed_jump_speed}, {self.max_jump_speed}",
        )
        for name in (
            "buffer_duration",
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
    """Robot data the jump checks need; the node takes them from the URDF."""

    torso_mass: float  # [kg]
    thigh_length: float  # hip to knee, L1 [m]
    shank_length: float  # knee to wheel axle, L2 [m]
    wheel_radius: float  # R [m]
    torso_height: float  # torso box height h; the hips sit h/2 below the CoM [m]
    knee_torque_limit: float  # actuator limit [N·m]
    # kappa = m_legs rho / M: the legs' CoM moves by kappa times the wheel's motion relative
    # to the torso, scaled to the whole robot (0: massless legs, the paper's Eq. 8)
    leg_momentum_factor: float = 0.0

    def __post_init__(self) -> None:
        _require_finite(self)
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if field.name == "leg_momentum_factor":
                _require(0.0 <= value < 1.0, f"0 <= leg_momentum_factor < 1 violated: {value}")
            else:
                _require(value > 0.0, f"{field.name} > 0 violated: {value}")

    @classmethod
    def from_geometry(cls, geometry: RobotGeometry) -> PlannerRobot:
        """The robot data of a URDF (the weakest knee's torque limit)."""
        knees = [lim for name, lim in zip(JOINT_NAMES, geometry.effort_limits) if "knee" in name]
        return cls(
            torso_mass=geometry.torso_mass,
            thigh_length=geometry.thigh_length,
            shank_length=geometry.shank_length,
            wheel_radius=geometry.wheel_radius,
            torso_height=geometry.torso_size[2],
            knee_torque_limit=min(knees),
            # Folding the leg with the wheel under the hip (L1 = L2, CoMs mid-link), the
            # thigh's CoM moves 1/4, the shank's 3/4 and the wheel's all of the wheel's
            # vertical motion relative to the torso; two legs.
            leg_momentum_factor=2.0 * (geometry.thigh_mass / 4 + 3 * geometry.shank_mass / 4
                                       + geometry.wheel_mass) / geometry.total_mass,
        )


def load_planner_config(
    path: str | os.PathLike | None = None, node_name: str | None = "planner"
) -> PlannerConfig:
    """:class:`PlannerConfig` from a ROS 2 params file (default ``config/planner.yaml``)."""
    path = Path(path) if path is not None else config_dir() / "planner.yaml"
    params = read_params_file(path, node_name)
    return dataclass_from_params(PlannerConfig, params, prefix=PARAM_PREFIX, source=str(path))
