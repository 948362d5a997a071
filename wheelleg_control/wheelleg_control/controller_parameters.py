"""The controller's size-dependent parameters, derived from the URDF (no rclpy).

config/controller.yaml holds :class:`ControllerDesign` (``controller.design.*``): every
gain as a natural frequency (in units of the robot's pendulum rate sqrt(g / L), L = L1 +
L2) and a damping ratio applied to the mass or inertia the loop moves, thresholds as
fractions of the static wheel load, speeds as Froude numbers, forces as fractions of the
weight or of what the knee can hold. The gains' keys themselves (``controller.wrench.
height_kp``, ...) are 0 = derived; another value overrides the derivation.
:func:`controller_configs_for` turns the file's parameters and a URDF into the
ControllerConfig, PlanLimits and StopConfig the cores take.

The masses and inertias (URDF, Pinocchio; ``wheelleg_description.robot_model``):

- height: the torso mass m_b, kp = m_b w^2, kd = 2 zeta m_b w;
- roll, pitch: the torso's I_xx, I_yy about its CoM;
- speed: the sliding-mode gain k_s [kg] as a share of m_b (above m_b, with one tick of
  delay, it oscillates), the switching gains as shares of M g;
- swing legs (flight foot PD): one leg's mass;
- yaw: the whole robot's I_zz at the stand pose (a rate bandwidth w, k = I w; integral
  k_i = I w_i^2); N_z bound as a share of M g x track / 2;
- leg symmetry: the torso's I_zz about the whole CoM, through the axles' lever
  track^2 / 2 (k (b/2) b = I w^2);
- lean balance (tau = M R (kp lean + kd lean') / 2): kp in g / L, kd in sqrt(g / L);
- traction allowance: the torque that spins a wheel up at g / R;
- f_z_max: a multiple of the vertical leg force the knee's torque limit holds at H0.

H0 and the speed, acceleration, jerk and yaw limits the controller needs (stop.*,
plan_limits' speeds, the yaw inertia's pose) are the robot's motion envelope
(``RobotModel.envelope``, from the shared settings of config/robot.yaml), as the
planner's: one source. Gravity and the ground friction are the shared settings'.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass

from wheelleg_common.params import (dataclass_from_params, read_project_params, resolve,
                                    rounded, spec, unchecked)
from wheelleg_common.settings import SharedSettings, shared_settings
from wheelleg_control.plan_check import PlanLimits
from wheelleg_control.stop_plan import StopConfig
from wheelleg_control.whole_body_controller import ControllerConfig
from wheelleg_control.yaw_control import yaw_inertias
from wheelleg_description.envelope import RobotEnvelope
from wheelleg_description.files import urdf_path
from wheelleg_description.robot_model import NaturalUnits, RobotModel


@dataclass(frozen=True)
class ControllerDesign:
    """Size-independent design of the controller (``controller.design.*``); units in
    brackets: [w0] = sqrt(g / L), [L], [g], [M g], ..., see the module docstring."""

    contact_on_load: float = spec(
        "contact_on as a share of the static wheel load", "M g / 2", low=0.0)
    contact_off_load: float = spec(
        "contact_off as a share of the static wheel load", "M g / 2", low=0.0)
    contact_height: float = spec("estimator.contact_height over L", "L", low=0.0)
    contact_rise_speed: float = spec("estimator.contact_rise_speed over sqrt(g L)",
                                      "sqrt(g L)", low=0.0)
    speed_lambda: float = spec("lambda of the Eq. 12 sliding surface", "w0", low=0.0)
    speed_gain: float = spec("k_s as a share of the torso mass m_b", "m_b", low=0.0)
    switching_gain: float = spec("switching gain c at the start", "M g", low=0.0)
    switching_gain_max: float = spec("bound of the adapted switching gain c", "M g", low=0.0)
    switching_rate: float = spec("gamma of the switching gain's adaptation", "M w0", low=0.0)
    height_frequency: float = spec(
        "torso height PD's natural frequency, on m_b", "w0", low=0.0)
    height_damping: float = spec("torso height PD's damping ratio", "", low=0.0)
    roll_frequency: float = spec(
        "roll PD's natural frequency, on the torso's I_xx", "w0", low=0.0)
    roll_damping: float = spec("roll PD's damping ratio", "", low=0.0)
    pitch_frequency: float = spec(
        "pitch PD's natural frequency, on the torso's I_yy", "w0", low=0.0)
    pitch_damping: float = spec("pitch PD's damping ratio", "", low=0.0)
    f_z_max: float = spec(
        "per-leg f_z bound as a share of the vertical leg force the knee's "
        "torque limit holds at H0", "", low=0.0)
    foot_frequency_x: float = spec(
        "flight foot PD's natural frequency along x, on one leg's mass", "w0", low=0.0)
    foot_damping_x: float = spec("flight foot PD's damping ratio along x", "", low=0.0)
    foot_frequency_z: float = spec("flight foot PD's natural frequency along z", "w0", low=0.0)
    foot_damping_z: float = spec("flight foot PD's damping ratio along z", "", low=0.0)
    min_flight_time: float = spec(
        "flight.min_flight_time over sqrt(L / g)", "sqrt(L / g)", low=0.0)
    yaw_bandwidth: float = spec("k_w / I_zz (the whole robot's at H0)", "w0", low=0.0)
    yaw_integral: float = spec("yaw k_i / I_zz", "w0^2", low=0.0)
    yaw_moment_max: float = spec("yaw |N_z| bound", "M g track / 2", low=0.0)
    legs_frequency: float = spec(
        "leg symmetry spring's natural frequency, torso I_zz through the "
        "track^2 / 2 lever", "w0", low=0.0)
    legs_damping: float = spec("leg symmetry spring's damping ratio", "", low=0.0)
    torque_allowance: float = spec("traction allowance: the torque that spins a wheel up at g / R",
                                   "I_wheel g / R", low=0.0)
    lean_kp: float = spec("lean balance kp", "w0^2", low=0.0)
    lean_kd: float = spec("lean balance kd", "w0", low=0.0)
    plan_max_yaw_acceleration: float = spec("plan_limits.max_yaw_acceleration over g / L",
                                            "g / L", low=0.0)
    plan_max_flight_time: float = spec("plan_limits.max_flight_time over sqrt(L / g)",
                                       "sqrt(L / g)", low=0.0)
    stop_max_height_speed: float = spec("stop.max_height_speed over sqrt(g L)",
                                        "sqrt(g L)", low=0.0)

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"design.{field.name} must be finite and >= 0, got {value}")
        if not self.contact_off_load < self.contact_on_load < 1.0:
            raise ValueError(
                "design: contact_off_load < contact_on_load < 1 (a share of the static wheel "
                f"load) violated: {self.contact_off_load}, {self.contact_on_load}")


#: ControllerConfig fields that are the shared settings' (config/robot.yaml).
GIVEN_FIELDS: tuple[str, ...] = ("gravity", "ground_friction")

#: ``controller.*`` of the params file: ControllerConfig's own fields unchecked (a
#: size-dependent one may be 0 = derived) and the design block.
ControllerParameters = unchecked(ControllerConfig, "ControllerParameters",
                                 (("design", ControllerDesign),), GIVEN_FIELDS)
#: ``plan_limits.*`` and ``stop.*``, unchecked (0 = derived).
PlanLimitsParameters = unchecked(PlanLimits, "PlanLimitsParameters")
StopParameters = unchecked(StopConfig, "StopParameters")


@dataclass(frozen=True)
class DerivedController:
    """What :func:`controller_configs_for` gives: the three configs and what they came from."""

    controller: ControllerConfig
    plan_limits: PlanLimits
    stop: StopConfig
    envelope: RobotEnvelope  # the robot's envelope they were derived within
    units: NaturalUnits
    knee_force_at_stand: float  # vertical leg force the knee limit holds at H0 [N]


def _pd(mass: float, frequency: float, damping: float) -> tuple[float, float]:
    """(kp, kd) of a PD with natural frequency ``frequency`` [rad/s] and damping ratio
    ``damping`` on ``mass`` [kg or kg m^2], rounded (wheelleg_common.params.rounded)."""
    return rounded(mass * frequency ** 2), rounded(2.0 * damping * mass * frequency)


def derived_controller_values(design: ControllerDesign, robot: RobotModel,
                              envelope: RobotEnvelope
                              ) -> tuple[dict[str, float], dict[str, float], dict[str, float],
                                         NaturalUnits, float]:
    """(controller, plan_limits, stop) derived values by dotted key, the robot's natural
    units and the knee-held leg force at H0 [N], for ``robot`` within ``envelope``."""
    d, g = design, envelope.gravity
    s = robot.units(g)
    w0 = s.rate
    ixx, iyy, _ = robot.torso_inertia
    whole_zz, torso_zz = yaw_inertias(robot, envelope.stand_height, 0.0)
    track = robot.track_width
    reach = robot.leg_length_for_torso_height(envelope.stand_height)
    knee_force = robot.effort_limit("knee") / robot.knee_lever(reach)
    height_kp, height_kd = _pd(robot.torso_mass, d.height_frequency * w0, d.height_damping)
    roll_kp, roll_kd = _pd(ixx, d.roll_frequency * w0, d.roll_damping)
    pitch_kp, pitch_kd = _pd(iyy, d.pitch_frequency * w0, d.pitch_damping)
    foot_kp_x, foot_kd_x = _pd(robot.leg_mass, d.foot_frequency_x * w0, d.foot_damping_x)
    foot_kp_z, foot_kd_z = _pd(robot.leg_mass, d.foot_frequency_z * w0, d.foot_damping_z)
    lever = 0.5 * track * track  # axle spring force -> torso yaw moment, per m of scissor
    legs_k, legs_c = _pd(torso_zz / lever, d.legs_frequency * w0, d.legs_damping)
    controller = {
        "estimator.contact_on": rounded(d.contact_on_load * s.static_wheel_load),
        "estimator.contact_off": rounded(d.contact_off_load * s.static_wheel_load),
        "estimator.contact_height": rounded(d.contact_height * s.length),
        "estimator.contact_rise_speed": rounded(d.contact_rise_speed * s.speed),
        "wrench.speed_lambda": rounded(d.speed_lambda * w0),
        "wrench.speed_gain": rounded(d.speed_gain * robot.torso_mass),
        "wrench.switching_gain": rounded(d.switching_gain * s.weight),
        "wrench.switching_gain_max": rounded(d.switching_gain_max * s.weight),
        "wrench.switching_rate": rounded(d.switching_rate * s.total_mass * w0),
        "wrench.height_kp": height_kp, "wrench.height_kd": height_kd,
        "wrench.roll_kp": roll_kp, "wrench.roll_kd": roll_kd,
        "wrench.pitch_kp": pitch_kp, "wrench.pitch_kd": pitch_kd,
        "qp.f_z_max": rounded(d.f_z_max * knee_force),
        "flight.foot_kp_x": foot_kp_x, "flight.foot_kd_x": foot_kd_x,
        "flight.foot_kp_z": foot_kp_z, "flight.foot_kd_z": foot_kd_z,
        "flight.min_flight_time": rounded(d.min_flight_time * s.time),
        "yaw.rate_gain": rounded(d.yaw_bandwidth * w0 * whole_zz),
        "yaw.integral_gain": rounded(d.yaw_integral * w0 * w0 * whole_zz),
        "yaw.moment_max": rounded(d.yaw_moment_max * s.weight * 0.5 * track),
        "yaw.inertia_pose_height": envelope.stand_height,
        "legs.stiffness": legs_k, "legs.damping": legs_c,
        "traction.torque_allowance": rounded(
            d.torque_allowance * robot.wheel_inertia * g / robot.wheel_radius),
        "lean.kp": rounded(d.lean_kp * w0 * w0),
        "lean.kd": rounded(d.lean_kd * w0),
    }
    plan_limits = {
        "max_forward_speed": envelope.max_forward_speed,
        "max_yaw_rate": envelope.max_yaw_rate,
        "max_yaw_acceleration": rounded(d.plan_max_yaw_acceleration * g / s.length),
        "max_flight_time": rounded(d.plan_max_flight_time * s.time),
    }
    stop = {
        "stand_height": envelope.stand_height,
        "max_forward_acceleration": envelope.max_forward_acceleration,
        "max_forward_jerk": envelope.max_forward_jerk,
        "max_yaw_acceleration": envelope.max_yaw_acceleration,
        "max_height_speed": rounded(d.stop_max_height_speed * s.speed),
    }
    return controller, plan_limits, stop, s, knee_force


def controller_configs_for(controller: ControllerParameters, plan_limits: PlanLimitsParameters,
                           stop: StopParameters, robot: RobotModel, envelope: RobotEnvelope,
                           ground_friction: float, source: str = "controller parameters"
                           ) -> DerivedController:
    """The controller's configs for ``robot`` within its ``envelope`` (gravity: the
    envelope's) on ground of friction ``ground_friction``: each 0 of the parameters
    replaced by its derived value. ValueError (ParameterError) with the reason if the
    robot cannot be controlled or a value is inconsistent."""
    values, limits, stops, units, knee_force = derived_controller_values(
        controller.design, robot, envelope)
    given = {"gravity": envelope.gravity, "ground_friction": ground_friction}
    return DerivedController(
        controller=resolve(controller, values, ControllerConfig, skip=("design",),
                           source=source, given=given),
        plan_limits=resolve(plan_limits, limits, PlanLimits, source=source + " plan_limits"),
        stop=resolve(stop, stops, StopConfig, source=source + " stop"),
        envelope=envelope, units=units, knee_force_at_stand=knee_force)


def controller_parameters(params: dict, source: str = "controller parameters"
                          ) -> tuple[ControllerParameters, PlanLimitsParameters,
                                     StopParameters]:
    """``controller.*``, ``plan_limits.*`` and ``stop.*`` of flat parameters, before
    derivation."""
    return (
        dataclass_from_params(ControllerParameters, params, prefix="controller.",
                              source=source),
        dataclass_from_params(PlanLimitsParameters, params, prefix="plan_limits.",
                              source=source),
        dataclass_from_params(StopParameters, params, prefix="stop.", source=source),
    )


def load_derived_controller(robot: RobotModel, settings: SharedSettings | None = None
                            ) -> DerivedController:
    """The project's files (config/robot.yaml, controller.yaml) derived for ``robot``,
    with ``settings`` in place of the shared file's if given."""
    params = read_project_params("controller")
    settings = settings or shared_settings(params, source="config/robot.yaml")
    envelope = robot.envelope(settings.envelope, settings.gravity)
    return controller_configs_for(*controller_parameters(params, "config/controller.yaml"),
                                  robot, envelope, settings.ground_friction,
                                  source="config/controller.yaml")


def load_controller_config(urdf: str | os.PathLike | None = None) -> ControllerConfig:
    """``controller.*`` of the project's files (config/robot.yaml, controller.yaml),
    derived for the robot of the URDF file ``urdf`` (default: the package's
    wheelleg.urdf)."""
    return load_derived_controller(RobotModel.from_file(urdf if urdf is not None
                                                        else urdf_path())).controller


__all__ = ["ControllerDesign", "ControllerParameters", "DerivedController",
           "PlanLimitsParameters", "StopParameters", "controller_configs_for",
           "controller_parameters", "derived_controller_values", "load_controller_config", "load_derived_controller"]
