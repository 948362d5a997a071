"""Checks that decide whether a jump command can be flown; each returns a reason or None.

The torque rule: in the takeoff and in the buffer each leg carries
F = m_torso (g + |z̈|) / 2. With the wheel axle under the hip, a planar two-link leg
(thigh L1, shank L2, knee angle q from straight) has hip-to-axle distance
d = torso_z − hip_drop − R and d² = L1² + L2² + 2 L1 L2 cos q; virtual work F δd = τ δq gives
τ_knee = F L1 L2 sin q / d, which for L1 = L2 = L is F L sin α with cos α = d / (2L).
It is evaluated at the worst point of each phase: takeoff at the torso height H0 with
the constant takeoff acceleration (τ falls as the leg extends), the buffer along its two
cubics, each instant's height with that instant's z̈ (the peak z̈ is at touchdown, at H0;
at the lowest point z̈ is the small end deceleration, so combining the lowest height with
the peak z̈ would ask 359 instead of 318 N·m for 0.45 m).

The grip rule: with the wheels on the ground the ground's vertical force on the robot
is M (g + z̈_com), and z̈_com = (1 − kappa) z̈ (the wheels still, the legs' mass moving
by 1 − kappa of the torso's motion; see wheelleg_planner.whole_body). Keeping at least
the fraction f = min_wheel_load_fraction of the static load M g needs

    z̈ ≥ −(1 − f) g / (1 − kappa)         (f 0.3, kappa 0.142: −8.00 m/s²)

in every ground phase (takeoff, buffer, stance); below it the legs would pull the
wheels towards the torso (below −g / (1 − kappa), off the ground).

The turning rule: driving at v with yaw rate ω asks a lateral acceleration v ω of the
ground. Friction gives at most mu g; with lateral_friction_fraction of it: a ≤ k mu g.
In a steady turn the moment about the outer wheel's contact moves load to it; the
controller leans into the turn (wheelleg_control/roll_balance.py), which moves the CoM
h tan(lean) to the inside and takes g tan(lean) of a off that moment. Leaning at most
max_turn_lean, the inner wheel carries M g (1 − (a − g tan(lean)) h / (g w/2)) / 2 (h:
the whole CoM's height, w: the track); keeping min_wheel_load_fraction f of its static
load needs a ≤ g tan(max_turn_lean) + (1 − f) g (w/2) / h (lean 0, f = 0: the static
tipping limit g (w/2) / h).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.config import PlannerConfig
from wheelleg_planner.jump_plan import JumpPlan
from wheelleg_planner.whole_body import stance_com_height


#: Samples per buffer cubic of the torque rule (the torque is smooth along each cubic:
#: 200 samples of a 0.15 s cubic are 0.75 ms apart; refining to 2000 changes the 0.45 m
#: peak by < 0.01 N·m).
BUFFER_TORQUE_SAMPLES = 200

#: Relative tolerance of the grip rule: a plan built at the limit is at it up to rounding.
GRIP_TOLERANCE = 1e-9


@dataclass(frozen=True)
class LegLoads:
    """Worst-case per-leg force [N] and knee torque [N·m] of a plan's ground phases."""

    takeoff_force: float
    takeoff_knee_torque: float
    buffer_force: float  # at the buffer's worst instant for the knee
    buffer_knee_torque: float
    buffer_lowest_height: float  # lowest torso CoM height of the buffer [m]


def hip_to_axle(torso_z: float, robot: RobotModel) -> float:
    """Hip-to-axle distance d [m] for a torso CoM at torso_z [m] with the wheel on the ground."""
    return torso_z - robot.hip_drop - robot.wheel_radius


def reach_problem(torso_z: float, robot: RobotModel) -> str | None:
    """Why the leg cannot hold the torso at torso_z [m] with the wheel on the ground, if so."""
    L1, L2 = robot.thigh_length, robot.shank_length
    d = hip_to_axle(torso_z, robot)
    if abs(L1 - L2) < d <= L1 + L2:
        return None
    return (
        f"torso height {torso_z:.3f} m puts the axle {d:.3f} m below the hip, outside "
        f"the leg's reach ({abs(L1 - L2):.3f}, {L1 + L2:.3f}] m"
    )


def knee_torque(leg_force: float, torso_z: float, robot: RobotModel) -> float:
    """Knee torque [N·m] holding a vertical leg force [N] at torso height torso_z [m].

    ValueError when the leg cannot reach (see :func:`reach_problem`).
    """
    problem = reach_problem(torso_z, robot)
    if problem is not None:
        raise ValueError(problem)
    L1, L2 = robot.thigh_length, robot.shank_length
    d = hip_to_axle(torso_z, robot)
    cos_q = (d * d - L1 * L1 - L2 * L2) / (2.0 * L1 * L2)
    sin_q = math.sqrt(max(1.0 - cos_q * cos_q, 0.0))
    return leg_force * L1 * L2 * sin_q / d


def knee_torques(leg_force: np.ndarray, torso_z: np.ndarray, robot: RobotModel
                 ) -> np.ndarray:
    """:func:`knee_torque` for arrays (ValueError when the leg cannot reach one)."""
    for z in (float(np.min(torso_z)), float(np.max(torso_z))):
        problem = reach_problem(z, robot)
        if problem is not None:
            raise ValueError(problem)
    L1, L2 = robot.thigh_length, robot.shank_length
    d = torso_z - robot.hip_drop - robot.wheel_radius
    cos_q = (d * d - L1 * L1 - L2 * L2) / (2.0 * L1 * L2)
    return leg_force * L1 * L2 * np.sqrt(np.maximum(1.0 - cos_q * cos_q, 0.0)) / d


def leg_loads(plan: JumpPlan, robot: RobotModel) -> LegLoads:
    """Worst-case loads of the takeoff and the buffer of ``plan``."""
    keys = plan.keys
    weight = robot.torso_mass * keys.gravity
    takeoff_force = (weight + robot.torso_mass * keys.takeoff_acceleration) / 2.0
    buffer_force, buffer_torque = 0.0, -math.inf
    for segment in (plan.compression, plan.extension):
        z, _, ddz = segment.sample_many(np.linspace(0.0, segment.duration,
                                                    BUFFER_TORQUE_SAMPLES + 1))
        force = (weight + robot.torso_mass * np.abs(ddz)) / 2.0
        torque = knee_torques(force, z, robot)
        i = int(np.argmax(torque))
        if torque[i] > buffer_torque:
            buffer_force, buffer_torque = float(force[i]), float(torque[i])
    return LegLoads(
        takeoff_force=takeoff_force,
        takeoff_knee_torque=knee_torque(takeoff_force, keys.stand_height, robot),
        buffer_force=buffer_force,
        buffer_knee_torque=buffer_torque,
        buffer_lowest_height=min(plan.compression.value_range()[0],
                                 plan.extension.value_range()[0]),
    )


def grip_acceleration_limit(config: PlannerConfig, robot: RobotModel) -> float:
    """(1 − f) g / (1 − kappa) [m/s², > 0]: the largest downward torso acceleration a
    ground phase may ask (see the module docstring)."""
    return ((1.0 - config.min_wheel_load_fraction) * config.gravity
            / (1.0 - robot.leg_momentum_factor))


def wheel_load(torso_acceleration: float, config: PlannerConfig, robot: RobotModel
               ) -> float:
    """Vertical load [N] on each wheel on the ground for a torso z̈ [m/s²]:
    M (g + (1 − kappa) z̈) / 2."""
    return robot.torso_and_legs_mass * (config.gravity + (1.0 - robot.leg_momentum_factor)
                               * torso_acceleration) / 2.0


def grip_problem(plan: JumpPlan, config: PlannerConfig, robot: RobotModel) -> str | None:
    """A ground phase of ``plan`` whose torso z̈ falls below −grip_acceleration_limit
    (z̈ is linear in each cubic: its ends are its extremes)."""
    limit = grip_acceleration_limit(config, robot)
    for name, start, segment in plan.ground_segments():
        for tau in (0.0, segment.duration):
            ddz = segment.sample(tau)[2]
            if ddz < -limit * (1.0 + GRIP_TOLERANCE):
                static = wheel_load(0.0, config, robot)
                return (
                    f"{name} asks z'' = {ddz:.2f} m/s^2 at t = {start + tau:.3f} s, below "
                    f"-{limit:.2f} m/s^2 = -(1 - min_wheel_load_fraction "
                    f"{config.min_wheel_load_fraction:g}) g / (1 - kappa {robot.leg_momentum_factor:.3f}): "
                    f"each wheel's load would fall to {wheel_load(ddz, config, robot):.0f} N "
                    f"of {static:.0f} N static"
                )
    return None


@dataclass(frozen=True)
class LateralLimits:
    """What turning may ask of the ground (module docstring): [m/s²], [m]."""

    friction: float  # lateral_friction_fraction mu g
    tipping: float  # g tan(max_turn_lean) + (1 − f) g (w/2) / h
    max_lean: float  # max_turn_lean [rad]
    com_height: float  # h, the whole CoM above the ground in stance at H0
    track_width: float  # w
    wheel_load_fraction: float  # f
    friction_fraction: float
    mu: float

    @property
    def acceleration(self) -> float:
        """The lateral acceleration allowed, the lower of the two [m/s²]."""
        return min(self.friction, self.tipping)

    def describe(self) -> str:
        """Both limits with their numbers, the binding one first."""
        tipping = (f"tipping: g tan(max_turn_lean {self.max_lean:g} rad) + "
                   f"(1 - min_wheel_load_fraction {self.wheel_load_fraction:g}) g "
                   f"(track {self.track_width:.3f} m / 2) / CoM height {self.com_height:.3f} m "
                   f"= {self.tipping:.3f} m/s^2")
        friction = (f"friction: {self.friction_fraction:g} x mu {self.mu:g} x g = "
                    f"{self.friction:.3f} m/s^2")
        return "; ".join((tipping, friction) if self.tipping <= self.friction
                         else (friction, tipping))


def lateral_limits(config: PlannerConfig, robot: RobotModel) -> LateralLimits:
    """The turning rule's limits for this robot standing at H0 (module docstring)."""
    h = stance_com_height(robot, config.stand_height, config.wheel_x)
    g, f = config.gravity, config.min_wheel_load_fraction
    return LateralLimits(
        friction=config.lateral_friction_fraction * config.ground_friction * g,
        tipping=(g * math.tan(config.max_turn_lean)
                 + (1.0 - f) * g * (robot.track_width / 2.0) / h),
        max_lean=config.max_turn_lean,
        com_height=h, track_width=robot.track_width, wheel_load_fraction=f,
        friction_fraction=config.lateral_friction_fraction, mu=config.ground_friction,
    )


def command_problem(
    obstacle_height: float,
    wheel_clearance: float,
    has_distance: bool,
    distance: float,
    depth: float,
    config: PlannerConfig,
) -> str | None:
    """Malformed or out-of-range jump command fields (wheelleg_msgs/JumpCommand): every
    field finite, heights and depth >= 0, at least one height > 0, an explicit
    wheel_clearance within [min_jump_height, max_jump_height], a distance >= 0 when given."""
    fields = {
        "obstacle_height": obstacle_height,
        "wheel_clearance": wheel_clearance,
        "distance_to_obstacle": distance,
        "obstacle_depth": depth,
    }
    for name, value in fields.items():
        if not math.isfinite(value):
            return f"{name} is not a finite number ({value})"
    for name in ("obstacle_height", "wheel_clearance"):
        if fields[name] < 0.0:
            return f"{name} must be >= 0, got {fields[name]} m"
    if obstacle_height == 0.0 and wheel_clearance == 0.0:
        return ("give obstacle_height (the obstacle's top) or wheel_clearance (H_pt) > 0: "
                "both are 0")
    if wheel_clearance > 0.0 and not (
            config.min_jump_height <= wheel_clearance <= config.max_jump_height):
        return (
            f"wheel_clearance {wheel_clearance} m is outside the accepted range "
            f"[{config.min_jump_height}, {config.max_jump_height}] m"
            + (" (max_jump_height: derived from the robot's leg length and knee torque "
               "limit, planner.yaml design.max_jump_height)"
               if wheel_clearance > config.max_jump_height else "")
        )
    if has_distance and distance < 0.0:
        return f"distance_to_obstacle must be >= 0, got {distance} m"
    if depth < 0.0:
        return f"obstacle_depth must be >= 0, got {depth} m"
    return None


def clearance_range(obstacle_height: float, wheel_clearance: float, has_distance: bool,
                    config: PlannerConfig) -> tuple[float, float] | str:
    """(lowest, highest) H_pt [m] the planner may fly for a valid command, or why none:
    an explicit wheel_clearance is flown as given (rejected below obstacle_height + the
    vertical margin); an obstacle top alone gives H_pt from top + margin (at least
    min_jump_height) up to max_jump_height with a distance (the timing picks the
    smallest that clears the depth), exactly top + margin without one."""
    margin = config.wheel_height_tracking_error + config.required_obstacle_clearance
    needed = obstacle_height + margin
    detail = (f"margin {margin:.3f} m = wheel_height_tracking_error "
              f"{config.wheel_height_tracking_error:g} + required_obstacle_clearance "
              f"{config.required_obstacle_clearance:g}")
    if obstacle_height > 0.0:
        if wheel_clearance > 0.0 and wheel_clearance < needed * (1.0 - 1e-12):
            return (f"wheel_clearance {wheel_clearance:g} m is below obstacle_height "
                    f"{obstacle_height:g} m + {detail}: at least {needed:.3f} m")
        if wheel_clearance == 0.0 and needed > config.max_jump_height * (1.0 + 1e-12):
            return (f"obstacle top {obstacle_height:g} m needs H_pt {needed:.3f} m > "
                    f"max_jump_height {config.max_jump_height:g} m ({detail}); max obstacle at "
                    f"this margin {config.max_jump_height - margin:.3f} m")
    if wheel_clearance > 0.0:
        return wheel_clearance, wheel_clearance
    low = max(needed, config.min_jump_height)
    return low, config.max_jump_height if has_distance else low


#: Relative tolerance of the speed comparison: a reference that sits on max_jump_speed up
#: to rounding (a few 1e-16 m/s) is at it, not above it.
SPEED_TOLERANCE = 1e-9


def speed_problem(speed: float, target: float, config: PlannerConfig) -> str | None:
    """Forward speed (now and the ramp's target) [m/s] above what jumps are planned for
    (by more than SPEED_TOLERANCE x max_jump_speed: exactly max_jump_speed is allowed)."""
    fastest = max(abs(speed), abs(target))
    if fastest > config.max_jump_speed * (1.0 + SPEED_TOLERANCE):
        return (
            f"forward speed {fastest:.3f} m/s (current or ramp target) is above "
            f"max_jump_speed {config.max_jump_speed} m/s"
        )
    return None


def load_problem(plan: JumpPlan, config: PlannerConfig, robot: RobotModel) -> str | None:
    """A buffer dipping below the leg's range, a ground phase below the grip limit, or knee
    torques above limit × safety factor."""
    lowest = min(plan.compression.value_range()[0], plan.extension.value_range()[0])
    if lowest < config.min_buffer_torso_height:
        return (
            f"buffer dips the torso to {lowest:.3f} m, below "
            f"min_buffer_torso_height {config.min_buffer_torso_height} m"
        )
    problem = grip_problem(plan, config, robot)
    if problem is not None:
        return problem
    loads = leg_loads(plan, robot)
    allowed = robot.knee_torque_limit * config.torque_safety_factor
    for phase, torque in (
        ("takeoff", loads.takeoff_knee_torque),
        ("buffer", loads.buffer_knee_torque),
    ):
        if torque > allowed:
            return (
                f"{phase} needs {torque:.1f} N·m at the knee, above what the torque limits "
                f"allow ({robot.knee_torque_limit:g} N·m x {config.torque_safety_factor} = "
                f"{allowed:.1f} N·m)"
            )
    return None
