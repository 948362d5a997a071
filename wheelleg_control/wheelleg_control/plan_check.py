"""Whether a received reference plan is one this robot can track (no rclpy).

The structure of a plan (sizes, finite and increasing times, constant last segments,
known phases) is checked where it is decoded (wheelleg_ros.plan_message); this
module checks what it asks of the robot, over every segment (a cubic's extremes are at
its ends or where its derivative vanishes), as strictly as the planner checks a jump:
every reference field is bounded by physics (speed, accelerations, tilt, torso height
and wheel position within the legs' reach) and the phases make jumps (a FLIGHT only
after a TAKEOFF of the same jump, a BUFFER only after its FLIGHT, the plan ends in
STANCE). :func:`phase_problem` checks a plan against the phase the controller tracks
now (a FLIGHT under way while nothing took off).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.params import spec
from wheelleg_description.robot_model import RobotModel
from wheelleg_common.plan import PiecewiseCubic, ReferencePlan, cubic_extremes
from wheelleg_common.reference import Phase

#: Largest |time| [s] of a knot or phase start (from the plan's origin): 116 days; keeps
#: segment durations and cubic values finite.
MAX_TIME = 1e7

#: The phase that follows each phase in a jump (STANCE -> TAKEOFF -> ... -> STANCE).
NEXT_PHASE = {Phase.STANCE: Phase.TAKEOFF, Phase.TAKEOFF: Phase.FLIGHT,
              Phase.FLIGHT: Phase.BUFFER, Phase.BUFFER: Phase.STANCE}
#: The phase a jump phase must follow in a plan.
PREVIOUS_PHASE = {Phase.FLIGHT: Phase.TAKEOFF, Phase.BUFFER: Phase.FLIGHT}


@dataclass(frozen=True)
class PlanLimits:
    """What a plan may ask (``plan_limits.*`` of config/controller.yaml).

    max_forward_speed [m/s], max_yaw_rate [rad/s], max_tilt: |roll|, |pitch| references
    [rad]; max_vertical_acceleration: |torso z''| [m/s^2]; max_forward_acceleration:
    |forward speed'| [m/s^2]; max_yaw_acceleration: |yaw rate'| [rad/s^2];
    max_flight_time: longest FLIGHT phase [s]."""

    max_forward_speed: float = spec("largest forward speed a plan may ask; 0 = derived: the "
                                    "envelope's", "m/s", low=0.0)
    max_yaw_rate: float = spec("largest yaw rate a plan may ask; 0 = derived: the envelope's",
                               "rad/s", low=0.0)
    max_tilt: float = spec("largest |roll|, |pitch| reference", "rad", low=0.0)
    max_vertical_acceleration: float = spec("largest |torso z''|", "m/s^2", low=0.0)
    max_forward_acceleration: float = spec("largest |forward speed'|", "m/s^2", low=0.0)
    max_yaw_acceleration: float = spec(
        "largest |yaw rate'|; 0 = derived from the URDF (design.plan_max_yaw_acceleration)",
        "rad/s^2", low=0.0)
    max_flight_time: float = spec(
        "longest FLIGHT phase; 0 = derived from the URDF (design.plan_max_flight_time)", "s",
        low=0.0)

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not value > 0.0:
                raise ValueError(f"plan_limits.{name} must be > 0, got {value}")


def reach(robot: RobotModel) -> tuple[float, float]:
    """(lowest, highest) torso CoM height [m] the legs can hold on the ground: from a
    deep crouch (hip to axle 20 % of the leg length) to straight legs."""
    legs = robot.thigh_length + robot.shank_length
    base = robot.wheel_radius + robot.torso_size[2] / 2
    return base + 0.2 * legs, base + legs


def _value_problem(name: str, channel: PiecewiseCubic, limit: float, unit: str) -> str | None:
    for start, end, c in channel.segments():
        low, high, _ = cubic_extremes(c, end - start)
        if not max(-low, high) <= limit:  # also catches an overflow to nan
            return (f"{name} reaches {max(-low, high):.3g} {unit} at t = {start:.3f} s "
                    f"(limit {limit:g})")
    return None


def _rate_problem(name: str, channel: PiecewiseCubic, limit: float, unit: str) -> str | None:
    """|d/dt| of ``channel`` beyond ``limit``: the derivative of each cubic is a
    quadratic, checked as a cubic with a zero cubic term."""
    for start, end, (_, c1, c2, c3) in channel.segments():
        low, high, _ = cubic_extremes((c1, 2.0 * c2, 3.0 * c3, 0.0), end - start)
        if not max(-low, high) <= limit:
            return (f"{name} rate reaches {max(-low, high):.3g} {unit} at t = {start:.3f} s "
                    f"(limit {limit:g})")
    return None


def _time_problem(plan: ReferencePlan) -> str | None:
    times = list(plan.phase_starts)
    for name in ReferencePlan.CHANNELS:
        times += getattr(plan, name).knots
    worst = max(abs(t) for t in times)
    if not worst <= MAX_TIME:
        return f"a time {worst:.3g} s from the plan's origin is beyond {MAX_TIME:g} s"
    return None


def jump_problem(plan: ReferencePlan, limits: PlanLimits) -> str | None:
    """Why the phases of ``plan`` are not jumps the robot can make, if so: a FLIGHT that
    does not follow a TAKEOFF of the same jump (nothing took off), a BUFFER that does
    not follow its FLIGHT, a TAKEOFF not followed by a FLIGHT, a FLIGHT not followed by
    a BUFFER, a jump phase outside a
    jump (id 0), a FLIGHT longer than ``max_flight_time``, a plan that does not end in
    STANCE. The first phase may be a FLIGHT or BUFFER (the plan's history begins inside
    a jump): whether it is under way is :func:`phase_problem`'s question."""
    phases, ids, starts = plan.phases, plan.jump_ids, plan.phase_starts
    if phases[-1] != Phase.STANCE:
        return f"the plan ends in {phases[-1].name}, not STANCE (a jump phase for ever)"
    for i, phase in enumerate(phases):
        if phase == Phase.STANCE:
            continue
        where = f"{phase.name} at t = {starts[i]:.3f} s"
        if ids[i] == 0:
            return f"{where} has jump id 0 (outside any jump)"
        if i > 0 and phase in PREVIOUS_PHASE and (phases[i - 1] != PREVIOUS_PHASE[phase]
                                                  or ids[i - 1] != ids[i]):
            before = phases[i - 1].name
            return (f"{where} follows {before}, not a {PREVIOUS_PHASE[phase].name} of the "
                    f"same jump" + (": nothing took off" if phase == Phase.FLIGHT else ""))
        if phase == Phase.TAKEOFF and (phases[i + 1] != Phase.FLIGHT or ids[i + 1] != ids[i]):
            return f"{where} is not followed by a FLIGHT of the same jump"
        if phase == Phase.FLIGHT:
            if phases[i + 1] != Phase.BUFFER or ids[i + 1] != ids[i]:
                return f"{where} is not followed by a BUFFER of the same jump (no landing)"
            duration = starts[i + 1] - starts[i]
            if not duration <= limits.max_flight_time:
                return (f"{where} lasts {duration:.3f} s (limit "
                        f"{limits.max_flight_time:g} s)")
    return None


def plan_problem(plan: ReferencePlan, robot: RobotModel, limits: PlanLimits) -> str | None:
    """Why ``plan`` cannot be tracked, if so: a time too far from the origin, phases that
    do not make jumps (:func:`jump_problem`), a torso height out of the legs' reach on the
    ground, a wheel out of the legs' reach, a vertical or forward acceleration, yaw
    acceleration, speed, yaw rate or tilt beyond the limits."""
    problem = _time_problem(plan) or jump_problem(plan, limits)
    if problem is not None:
        return problem
    low, high = reach(robot)
    for start, end, c in plan.torso_height.segments():
        lo, hi, accel = cubic_extremes(c, end - start)
        if not accel <= limits.max_vertical_acceleration:
            return (f"torso vertical acceleration {accel:.3g} m/s^2 at t = {start:.3f} s "
                    f"(limit {limits.max_vertical_acceleration:g})")
        middle = start + 0.5 * (end - start) if math.isfinite(end) else start
        if not (math.isfinite(lo) and math.isfinite(hi)):
            return f"torso_height overflows at t = {start:.3f} s"
        if plan.phase_at(middle)[0] != Phase.FLIGHT and (lo < low - 1e-9 or hi > high + 1e-9):
            return (f"torso_height {lo:.3f}-{hi:.3f} m at t = {start:.3f} s on the ground "
                    f"is outside the legs' reach [{low:.2f}, {high:.2f}] m")
    for start, end, c in plan.wheel_z.segments():
        lo, hi, _ = cubic_extremes(c, end - start)
        if not (-hi >= low - 1e-9 and -lo <= high + 1e-9):
            return (f"wheel_z {lo:.3f} to {hi:.3f} m at t = {start:.3f} s: the wheel "
                    f"{-hi:.3f}-{-lo:.3f} m below the torso CoM is outside the legs' reach "
                    f"[{low:.2f}, {high:.2f}] m")
    legs = robot.thigh_length + robot.shank_length
    problem = _value_problem("wheel_x", plan.wheel_x, legs, "m")
    if problem is not None:
        return problem
    for name, limit, unit in (("forward_speed", limits.max_forward_speed, "m/s"),
                              ("yaw_rate", limits.max_yaw_rate, "rad/s"),
                              ("roll", limits.max_tilt, "rad"),
                              ("pitch", limits.max_tilt, "rad")):
        problem = _value_problem(name, getattr(plan, name), limit, unit)
        if problem is not None:
            return problem
    for name, limit, unit in (("forward_speed", limits.max_forward_acceleration, "m/s^2"),
                              ("yaw_rate", limits.max_yaw_acceleration, "rad/s^2")):
        problem = _rate_problem(name, getattr(plan, name), limit, unit)
        if problem is not None:
            return problem
    return None


def phase_problem(plan: ReferencePlan, t: float, tracked: Phase, stance_ok: bool = False
                  ) -> str | None:
    """Why ``plan``'s phase at t [s] (the controller's time) contradicts ``tracked``, the
    phase the controller tracked at its last tick, if so: a plan may go on with that
    phase or move to the next one of a jump (a plan late by a tick), never skip into
    one (a FLIGHT while nothing took off, a BUFFER without a flight). ``stance_ok``:
    STANCE is accepted too (a plan that starts after the jump under way ends)."""
    phase = plan.phase_at(t)[0]
    if phase == tracked or phase == NEXT_PHASE[tracked] or (stance_ok and phase == Phase.STANCE):
        return None
    what = {Phase.FLIGHT: "nothing took off", Phase.BUFFER: "the robot is not flying",
            Phase.TAKEOFF: "the robot is not standing",
            Phase.STANCE: "the jump under way is not over"}[phase]
    return (f"{phase.name} at t = {t:.3f} s while the robot tracks {tracked.name}: {what}")
