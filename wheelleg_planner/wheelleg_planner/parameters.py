"""The planner's configuration for one robot (no rclpy): the file's parameters, the
shared settings and the robot's envelope, derived into :class:`PlannerConfig`.

:func:`planner_config_for` turns :data:`~wheelleg_planner.config.PlannerParameters`
(``planner.*`` of ``config/planner.yaml``) into the PlannerConfig of a
:class:`~wheelleg_description.robot_model.RobotModel`: each 0 derived from the design
block in the robot's units (rounded), the given fields from the shared settings and the
envelope, and a derived max_jump_height lowered to the highest jump the robot can fly.
:func:`planner_for_urdf` does it for the URDF text of robot_description (the planner
node), :func:`load_planner_config` from the project's files for a URDF file.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path

from wheelleg_common.params import (dataclass_from_params, read_project_params, resolve,
                                    rounded)
from wheelleg_common.settings import EnvelopeSettings, SharedSettings, shared_settings
from wheelleg_description.envelope import RobotEnvelope
from wheelleg_description.files import urdf_path
from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.config import (PARAM_PREFIX, PlannerConfig, PlannerDesign,
                                     PlannerParameters)
from wheelleg_planner.flyable import highest_flyable_jump


def derived_planner_values(design: PlannerDesign, robot: RobotModel, gravity: float
                           ) -> dict[str, float]:
    """Every derivable PlannerConfig value of ``robot`` under ``gravity`` [m/s^2] (before
    the torque rule's cap on max_jump_height, see :func:`planner_config_for`). ValueError
    if a height is beyond the leg's reach or its joint limits."""
    L, g = robot.leg_length, gravity
    for name in ("liftoff_leg_extension", "retracted_leg_extension", "buffer_leg_extension"):
        problem = robot.reach_problem(name, getattr(design, name))
        if problem is not None:
            raise ValueError(problem)
    speed = math.sqrt(g * L)
    units = {
        "buffer_dip": L, "min_jump_height": L, "max_jump_height": L,
        "wheel_height_tracking_error": L, "wheel_x_tracking_error": L, "wheel_x": L,
        "max_jump_speed": speed, "min_timed_jump_speed": speed,
    }
    values = {name: rounded(getattr(design, name) * unit) for name, unit in units.items()}
    values.update(
        liftoff_height=rounded(robot.height_at_extension(design.liftoff_leg_extension)),
        retracted_height=rounded(robot.height_at_extension(design.retracted_leg_extension)),
        min_buffer_torso_height=rounded(robot.height_at_extension(design.buffer_leg_extension)),
    )
    return values


def given_planner_values(envelope: RobotEnvelope, ground_friction: float) -> dict[str, float]:
    """The PlannerConfig fields that are not the planner's own (config.GIVEN_FIELDS)."""
    return {
        "gravity": envelope.gravity, "ground_friction": ground_friction,
        "stand_height": envelope.stand_height,
        "max_forward_speed": envelope.max_forward_speed,
        "max_forward_acceleration": envelope.max_forward_acceleration,
        "max_forward_jerk": envelope.max_forward_jerk,
        "max_yaw_rate": envelope.max_yaw_rate,
        "max_yaw_acceleration": envelope.max_yaw_acceleration,
    }


def planner_config_for(params: PlannerParameters, robot: RobotModel, envelope: RobotEnvelope,
                       ground_friction: float, source: str = "planner parameters"
                       ) -> PlannerConfig:
    """The PlannerConfig of ``params`` for ``robot`` within its ``envelope``: each 0
    replaced by its derived value.

    A derived max_jump_height is lowered (to the mm) to the highest H_pt whose plan passes
    the reach, grip and knee torque rules, when that is lower (a heavier torso, weaker
    knees); jumps above it are refused with the reason anyway. ValueError (ParameterError)
    with the reason if the robot cannot be planned for."""
    values = derived_planner_values(params.design, robot, envelope.gravity)
    config = resolve(params, values, PlannerConfig, skip=("design",), source=source,
                     given=given_planner_values(envelope, ground_friction))
    if params.max_jump_height == 0.0:
        flyable = highest_flyable_jump(config, robot)
        if flyable < config.max_jump_height and flyable > config.min_jump_height:
            config = dataclasses.replace(
                config, max_jump_height=math.floor(flyable * 1000.0 + 1e-9) / 1000.0)
    return config


def planner_for_urdf(urdf: str, params: PlannerParameters, envelope: EnvelopeSettings,
                     gravity: float, ground_friction: float
                     ) -> tuple[RobotModel, PlannerConfig]:
    """The robot of the URDF text ``urdf`` and its PlannerConfig (:func:`planner_config_for`)
    within the envelope of ``envelope`` (the shared settings) under ``gravity`` [m/s^2];
    ValueError (or the URDF reader's error) if the robot cannot be planned for."""
    robot = RobotModel.from_urdf(urdf)
    envelope_of_robot = robot.envelope(envelope, gravity)
    return robot, planner_config_for(params, robot, envelope_of_robot, ground_friction)


def planner_parameters(params: dict, source: str = "planner parameters") -> PlannerParameters:
    """:data:`PlannerParameters` from flat parameters (the keys under ``planner.``)."""
    return dataclass_from_params(PlannerParameters, params, prefix=PARAM_PREFIX, source=source)


def load_planner_config(urdf: str | os.PathLike | None = None,
                        settings: SharedSettings | None = None) -> PlannerConfig:
    """:class:`PlannerConfig` from the project's files (config/robot.yaml, planner.yaml)
    for the robot of the URDF file ``urdf`` (default: the package's wheelleg.urdf), with
    ``settings`` in place of the shared file's if given."""
    params = read_project_params("planner")
    settings = settings or shared_settings(params, source="config/robot.yaml")
    robot = RobotModel.from_file(Path(urdf) if urdf is not None else urdf_path())
    envelope = robot.envelope(settings.envelope, settings.gravity)
    return planner_config_for(planner_parameters(params, "config/planner.yaml"), robot,
                              envelope, settings.ground_friction)
