"""Check a wheeled-biped URDF: what the planner and the controller derive from it.

``python -m wheelleg_eval.robot_check [FILE]`` (``scripts/robot_check``) prints the
robot as read (masses, lengths, limits), its natural scales, the derived heights, speed
limits, the jump range the knee torque rule allows, the start pose and the controller's
gains, or refuses the URDF with the reason (joint names, axes, missing wheels,
asymmetric legs, heights out of the legs' reach or joint limits): exit 0 or 2.

Uses the planner's and the controller's derivations (wheelleg_planner.config,
wheelleg_control.controller_parameters) with config/planner.yaml, controller.yaml and
sim.yaml's gravity: the same values the nodes and the in-process loop use.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class JumpRange:
    """H_pt [m] the planner accepts and can fly: [low, high], or none (``reason``)."""

    low: float
    high: float  # highest H_pt whose plan passes the reach, grip and knee torque rules
    accepted_high: float  # the config's max_jump_height (derived: lowered to ``high``)
    reason: str  # why ``high``: the rule that binds just above it ('' if none binds)
    takeoff_knee_torque: float  # at ``high`` [N m]
    buffer_knee_torque: float  # at ``high`` [N m]
    knee_torque_allowed: float  # limit x torque_safety_factor [N m]


def jump_range(planner_config, robot) -> JumpRange:
    """The jump range of the planner core for ``robot`` (a RobotModel)."""
    from wheelleg_planner.flyable import build_jump, highest_flyable_jump
    from wheelleg_planner.validation import leg_loads

    low = planner_config.min_jump_height
    allowed = robot.knee_torque_limit * planner_config.torque_safety_factor
    first = build_jump(planner_config, robot, low, 0.0)
    if isinstance(first, str):
        return JumpRange(low, math.nan, planner_config.max_jump_height,
                         f"no jump: the lowest, H_pt {low:g} m: {first}", math.nan, math.nan,
                         allowed)
    # up to the design's H_pt (the config's max may already be the torque rule's)
    high = highest_flyable_jump(planner_config, robot)
    above = build_jump(planner_config, robot, high + 0.002, 0.0)
    reason = above if isinstance(above, str) else ""
    loads = leg_loads(build_jump(planner_config, robot, high, 0.0), robot)
    return JumpRange(low, high, planner_config.max_jump_height, reason,
                     loads.takeoff_knee_torque, loads.buffer_knee_torque, allowed)


def describe(urdf_xml: str, name: str = "URDF") -> str:
    """The derived values of the robot ``urdf_xml`` as text; ValueError with the reason if
    the planner or the controller cannot work with it."""
    from wheelleg_common.params import read_project_params
    from wheelleg_common.settings import shared_settings
    from wheelleg_control.controller_parameters import load_derived_controller
    from wheelleg_description.robot_model import RobotModel
    from wheelleg_planner.parameters import planner_config_for, planner_parameters

    robot = RobotModel.from_urdf(urdf_xml)
    params = read_project_params("planner")
    settings = shared_settings(params, source="config/robot.yaml")
    gravity = settings.gravity
    envelope = robot.envelope(settings.envelope, gravity)
    planner = planner_config_for(planner_parameters(params, "config/planner.yaml"), robot,
                                 envelope, settings.ground_friction)
    derived = load_derived_controller(robot, settings)
    s = derived.units
    g = robot
    wheel_x = robot.balanced_wheel_x(planner.stand_height)
    jumps = jump_range(planner, robot)
    c, lim, stop = derived.controller, derived.plan_limits, derived.stop
    lines = [
        f"robot {name}: accepted",
        f"  masses: torso {g.torso_mass:.4g} kg, per leg thigh {g.thigh_mass:.4g} + shank "
        f"{g.shank_mass:.4g} + wheel {g.wheel_mass:.4g} kg, whole {g.total_mass:.4g} kg",
        f"  legs: L1 {g.thigh_length:.4g} m, L2 {g.shank_length:.4g} m, wheel radius "
        f"{g.wheel_radius:.4g} m, hips {g.hip_drop:.4g} m below the torso CoM, track "
        f"{g.track_width:.4g} m",
        f"  limits: hip / knee / wheel {g.effort_limit('hip'):.4g} / "
        f"{g.effort_limit('knee'):.4g} / {g.effort_limit('wheel'):.4g} N m",
        f"  scales: L {s.length:.4g} m, sqrt(g L) {s.speed:.4g} m/s, sqrt(g/L) "
        f"{s.rate:.4g} rad/s, static wheel load {s.static_wheel_load:.4g} N, g {gravity:g}",
        "heights (torso CoM):",
        f"  stand H0 {planner.stand_height:.4g} m, liftoff H1 {planner.liftoff_height:.4g} m, "
        f"retracted H_s {planner.retracted_height:.4g} m, buffer lowest "
        f"{planner.min_buffer_torso_height:.4g} m (dip {planner.buffer_dip:.4g} m)",
        f"  start pose: torso at {planner.stand_height:.4g} m, axles {wheel_x:.4g} m ahead "
        "of the hips (whole CoM over the axles)",
        "jumps (H_pt, wheel clearance):",
    ]
    if math.isnan(jumps.high):
        lines.append(f"  {jumps.reason}")
    else:
        lines.append(
            f"  accepted {jumps.low:.4g}-{jumps.accepted_high:.4g} m; the torque rule allows "
            f"up to {jumps.high:.4g} m (knee takeoff {jumps.takeoff_knee_torque:.0f} / buffer "
            f"{jumps.buffer_knee_torque:.0f} of {jumps.knee_torque_allowed:.0f} N m)")
        if jumps.reason:
            lines.append(f"  above it: {jumps.reason}")
    lines += [
        f"  forward speed <= {planner.max_forward_speed:.4g} m/s, jumps <= "
        f"{planner.max_jump_speed:.4g} m/s, ramp {planner.max_forward_acceleration:.4g} m/s^2 "
        f"/ {planner.max_forward_jerk:.4g} m/s^3, yaw rate <= {planner.max_yaw_rate:.4g} rad/s",
        "controller:",
        f"  contact on / off {c.estimator.contact_on:.4g} / {c.estimator.contact_off:.4g} N, "
        f"f_z_max {c.qp.f_z_max:.4g} N per leg (knee holds {derived.knee_force_at_stand:.4g} N "
        "at H0)",
        f"  height kp {c.wrench.height_kp:.4g} N/m kd {c.wrench.height_kd:.4g} N s/m; roll "
        f"{c.wrench.roll_kp:.4g} / {c.wrench.roll_kd:.4g}; pitch {c.wrench.pitch_kp:.4g} / "
        f"{c.wrench.pitch_kd:.4g} N m/rad, N m s/rad",
        f"  speed lambda {c.wrench.speed_lambda:.4g} 1/s, k_s {c.wrench.speed_gain:.4g} kg, "
        f"c {c.wrench.switching_gain:.4g}-{c.wrench.switching_gain_max:.4g} N, gamma "
        f"{c.wrench.switching_rate:.4g} N s/m",
        f"  flight foot x {c.flight.foot_kp_x:.4g} / {c.flight.foot_kd_x:.4g}, z "
        f"{c.flight.foot_kp_z:.4g} / {c.flight.foot_kd_z:.4g} N/m, N s/m; min flight "
        f"{c.flight.min_flight_time:.4g} s",
        f"  yaw k_w {c.yaw.rate_gain:.4g} N m s/rad, k_i {c.yaw.integral_gain:.4g} N m/rad, "
        f"|N_z| <= {c.yaw.moment_max:.4g} N m; legs {c.legs.stiffness:.4g} N/m / "
        f"{c.legs.damping:.4g} N s/m; lean {c.lean.kp:.4g} 1/s^2 / {c.lean.kd:.4g} 1/s; "
        f"traction allowance {c.traction.torque_allowance:.4g} N m",
        f"  plan limits: speed {lim.max_forward_speed:.4g} m/s, yaw rate "
        f"{lim.max_yaw_rate:.4g} rad/s, yaw accel {lim.max_yaw_acceleration:.4g} rad/s^2, "
        f"flight {lim.max_flight_time:.4g} s; stop to H0 {stop.stand_height:.4g} m at "
        f"<= {stop.max_height_speed:.4g} m/s",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Print what is derived from FILE (default: the package URDF); exit 2 if refused."""
    parser = argparse.ArgumentParser(
        prog="robot_check", description=__doc__.split("\n\n")[0],
        epilog="Exit 0: the robot can be planned for and controlled; 2: refused (the "
               "reason is printed).")
    parser.add_argument("urdf", nargs="?", type=Path, help="URDF file (default: wheelleg.urdf)")
    args = parser.parse_args(argv)
    if args.urdf is None:
        from wheelleg_description.files import urdf_path

        args.urdf = urdf_path()
    try:
        text = args.urdf.read_text()
    except OSError as exc:
        print(f"robot_check: cannot read {args.urdf}: {exc}", file=sys.stderr)
        return 2
    try:
        print(describe(text, str(args.urdf)))
    except (ValueError, KeyError, RuntimeError) as exc:  # ParameterError is a ValueError
        print(f"robot_check: {args.urdf} refused: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
