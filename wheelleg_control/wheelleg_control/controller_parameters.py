"""The controller's size-dependent parameters, derived from the URDF (no rclpy).

config/controller.yaml holds :class:`ControllerDesign` (``controller.design.*``): every
gain as a natural frequency (in units of the robot's pendulum rate sqrt(g / L), L = L1 +
L2) and a damping ratio applied to the mass or inertia the loop moves, thresholds as
fractions of the static wheel load, speeds as Froude numbers, forces as fractions of the
weight or of what the knee can hold. The gains' keys themselves (``controller.wrench.
height_kp``, ...) are 0 = derived; another value overrides the derivation.
:func:`controller_configs_for` turns the file's parameters and a URDF into the
ControllerConfig, PlanLimits and StopConfig the cores take.

The masses and inertias (URDF, Pinocchio; ``wheelleg_description.robot_parameters``):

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

The planner's values the controller needs (H0, its ramps and limits: stop.*, plan_limits'
speeds, the yaw inertia's pose) come from the planner's own derivation for the same URDF
(config/planner.yaml): one source.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from wheelleg_description.robot_model import RobotGeometry
from wheelleg_common.params import config_dir, dataclass_from_params, read_params_file
from wheelleg_description.robot_parameters import (RobotScales, knee_lever, resolve, rounded,
                                              unchecked, world_gravity)
from wheelleg_control.plan_check import PlanLimits
from wheelleg_control.stop_plan import StopConfig
from wheelleg_control.whole_body_controller import ControllerConfig
from wheelleg_control.yaw_control import yaw_inertias
from wheelleg_planner.config import PlannerConfig, load_planner_parameters, planner_config_for


@dataclass(frozen=True)
class ControllerDesign:
    """Size-independent design of the controller (``controller.design.*``); units in
    brackets: [w0] = sqrt(g / L), [L], [g], [M g], ..., see the module docstring."""

    contact_on_load: float  # contact_on / (M g / 2) [-]
    contact_off_load: float  # contact_off / (M g / 2) [-]
    contact_height: float  # [L]
    contact_rise_speed: float  # [sqrt(g L)]
    speed_lambda: float  # lambda of the sliding surface [w0]
    speed_gain: float  # k_s / m_b [-]
    switching_gain: float  # c at the start [M g]
    switching_gain_max: float  # bound of c [M g]
    switching_rate: float  # gamma [M w0]
    height_frequency: float  # [w0], on m_b
    height_damping: float  # damping ratio [-]
    roll_frequency: float  # [w0], on the torso's I_xx
    roll_damping: float  # [-]
    pitch_frequency: float  # [w0], on the torso's I_yy
    pitch_damping: float  # [-]
    f_z_max: float  # per-leg f_z bound / the leg force the knee limit holds at H0 [-]
    foot_frequency_x: float  # [w0], on one leg's mass
    foot_damping_x: float  # [-]
    foot_frequency_z: float  # [w0]
    foot_damping_z: float  # [-]
    min_flight_time: float  # [sqrt(L / g)]
    yaw_bandwidth: float  # k_w / I_zz [w0]
    yaw_integral: float  # k_i / I_zz [w0^2]
    yaw_moment_max: float  # [M g track / 2]
    legs_frequency: float  # [w0], torso I_zz through the track^2 / 2 lever
    legs_damping: float  # [-]
    torque_allowance: float  # [I_wheel g / R]
    lean_kp: float  # [w0^2]
    lean_kd: float  # [w0]
    plan_max_yaw_acceleration: float  # plan_limits.max_yaw_acceleration [g / L]
    plan_max_flight_time: float  # plan_limits.max_flight_time [sqrt(L / g)]
    stop_max_height_speed: float  # stop.max_height_speed [sqrt(g L)]

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"design.{field.name} must be finite and >= 0, got {value}")
        if not self.contact_off_load < self.contact_on_load < 1.0:
            raise ValueError(
                "design: contact_off_load < contact_on_load < 1 (a share of the static wheel "
                f"load) violated: {self.contact_off_load}, {self.contact_on_load}")


#: ``controller.*`` of the params file: ControllerConfig's fields unchecked (a
#: size-dependent one may be 0 = derived) and the design block.
ControllerParameters = unchecked(ControllerConfig, "ControllerParameters",
                                 (("design", ControllerDesign),))
#: ``plan_limits.*`` and ``stop.*``, unchecked (0 = derived).
PlanLimitsParameters = unchecked(PlanLimits, "PlanLimitsParameters")
StopParameters = unchecked(StopConfig, "StopParameters")


@dataclass(frozen=True)
class DerivedController:
    """What :func:`controller_configs_for` gives: the three configs and what they came from."""

    controller: ControllerConfig
    plan_limits: PlanLimits
    stop: StopConfig
    planner: PlannerConfig  # the planner's derivation for the same robot
    scales: RobotScales
    knee_force_at_stand: float  # vertical leg force the knee limit holds at H0 [N]


def _pd(mass: float, frequency: float, damping: float) -> tuple[float, float]:
    """(kp, kd) of a PD with natural frequency ``frequency`` [rad/s] and damping ratio
    ``damping`` on ``mass`` [kg or kg m^2], rounded (robot_parameters.rounded)."""
    return rounded(mass * frequency ** 2), rounded(2.0 * damping * mass * frequency)


def derived_controller_values(design: ControllerDesign, geometry: RobotGeometry,
                              urdf_xml: str, planner: PlannerConfig
                              ) -> tuple[dict[str, float], dict[str, float], dict[str, float],
                                         RobotScales, float]:
    """(controller, plan_limits, stop) derived values by dotted key, the robot's scales and
    the knee-held leg force at H0 [N], for the robot of ``urdf_xml`` and the planner's
    derivation ``planner`` of it."""
    d, g = design, planner.gravity
    s = RobotScales.of(geometry, urdf_xml, g)
    w0 = s.rate
    ixx, iyy, _ = s.torso_inertia
    whole_zz, torso_zz = yaw_inertias(urdf_xml, geometry, planner.stand_height, 0.0)
    track = geometry.track_width
    reach = geometry.leg_length_for_torso_height(planner.stand_height)
    knee_force = geometry.effort_limit("knee") / knee_lever(geometry, reach)
    height_kp, height_kd = _pd(s.torso_mass, d.height_frequency * w0, d.height_damping)
    roll_kp, roll_kd = _pd(ixx, d.roll_frequency * w0, d.roll_damping)
    pitch_kp, pitch_kd = _pd(iyy, d.pitch_frequency * w0, d.pitch_damping)
    foot_kp_x, foot_kd_x = _pd(s.leg_mass, d.foot_frequency_x * w0, d.foot_damping_x)
    foot_kp_z, foot_kd_z = _pd(s.leg_mass, d.foot_frequency_z * w0, d.foot_damping_z)
    lever = 0.5 * track * track  # axle spring force -> torso yaw moment, per m of scissor
    legs_k, legs_c = _pd(torso_zz / lever, d.legs_frequency * w0, d.legs_damping)
    controller = {
        "gravity": g,
        "estimator.contact_on": rounded(d.contact_on_load * s.static_wheel_load),
        "estimator.contact_off": rounded(d.contact_off_load * s.static_wheel_load),
        "estimator.contact_height": rounded(d.contact_height * s.length),
        "estimator.contact_rise_speed": rounded(d.contact_rise_speed * s.speed),
        "wrench.speed_lambda": rounded(d.speed_lambda * w0),
        "wrench.speed_gain": rounded(d.speed_gain * s.torso_mass),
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
        "yaw.inertia_pose_height": planner.stand_height,
        "legs.stiffness": legs_k, "legs.damping": legs_c,
        "traction.torque_allowance": rounded(
            d.torque_allowance * s.wheel_inertia * g / geometry.wheel_radius),
        "lean.kp": rounded(d.lean_kp * w0 * w0),
        "lean.kd": rounded(d.lean_kd * w0),
    }
    plan_limits = {
        "max_forward_speed": planner.max_forward_speed,
        "max_yaw_rate": planner.max_yaw_rate,
        "max_yaw_acceleration": rounded(d.plan_max_yaw_acceleration * g / s.length),
        "max_flight_time": rounded(d.plan_max_flight_time * s.time),
    }
    stop = {
        "stand_height": planner.stand_height,
        "max_forward_acceleration": planner.max_forward_acceleration,
        "max_forward_jerk": planner.max_forward_jerk,
        "max_yaw_acceleration": planner.max_yaw_acceleration,
        "max_height_speed": rounded(d.stop_max_height_speed * s.speed),
    }
    return controller, plan_limits, stop, s, knee_force


def controller_configs_for(controller: ControllerParameters, plan_limits: PlanLimitsParameters,
                           stop: StopParameters, urdf_xml: str,
                           planner: PlannerConfig | None = None,
                           source: str = "controller parameters") -> DerivedController:
    """The controller's configs for the robot ``urdf_xml``: each 0 of the parameters
    replaced by its derived value. ``planner``: the planner's config for this robot
    (default: config/planner.yaml derived for it); the controller's gravity 0 is the
    planner's (config/sim.yaml world.gravity). ValueError (ParameterError) with the reason
    if the URDF cannot be controlled or a value is inconsistent."""
    geometry = RobotGeometry.from_urdf(urdf_xml)
    if planner is None:
        gravity = controller.gravity if controller.gravity != 0.0 else None
        planner = planner_config_for(load_planner_parameters(), geometry, gravity)
    if controller.gravity not in (0.0, planner.gravity):
        planner = dataclasses.replace(planner, gravity=controller.gravity)
    values, limits, stops, scales, knee_force = derived_controller_values(
        controller.design, geometry, urdf_xml, planner)
    return DerivedController(
        controller=resolve(controller, values, ControllerConfig, skip=("design",),
                           source=source),
        plan_limits=resolve(plan_limits, limits, PlanLimits, source=source + " plan_limits"),
        stop=resolve(stop, stops, StopConfig, source=source + " stop"),
        planner=planner, scales=scales, knee_force_at_stand=knee_force)


def load_controller_parameters(path: Path | None = None
                               ) -> tuple[ControllerParameters, PlanLimitsParameters,
                                          StopParameters]:
    """``controller.*``, ``plan_limits.*`` and ``stop.*`` of config/controller.yaml (or
    ``path``), before derivation."""
    path = path or config_dir() / "controller.yaml"
    params = read_params_file(path, "controller")
    return (
        dataclass_from_params(ControllerParameters, params, prefix="controller.",
                              source=str(path)),
        dataclass_from_params(PlanLimitsParameters, params, prefix="plan_limits.",
                              source=str(path)),
        dataclass_from_params(StopParameters, params, prefix="stop.", source=str(path)),
    )


def load_derived_controller(urdf_xml: str, path: Path | None = None,
                            planner: PlannerConfig | None = None) -> DerivedController:
    """config/controller.yaml (or ``path``) derived for the robot ``urdf_xml``."""
    return controller_configs_for(*load_controller_parameters(path), urdf_xml, planner,
                                  source=str(path or config_dir() / "controller.yaml"))


__all__ = ["ControllerDesign", "ControllerParameters", "DerivedController",
           "PlanLimitsParameters", "StopParameters", "controller_configs_for",
           "derived_controller_values", "load_controller_parameters",
           "load_derived_controller", "world_gravity"]
