"""The controlled stop when the planner falls silent (no rclpy).

:func:`stop_plan` replaces what is left of a reference plan by a stop: from the end of
the jump under way (never cut), or from now outside a jump, the forward speed ramps to
0 with the planner's acceleration and jerk bounds (the planner's own time-optimal
profile, :func:`speed_ramp`), the yaw rate ramps to 0 at the planner's yaw
acceleration, the torso height goes back to the stand height H0 (a cubic within
``max_height_speed`` and ``max_height_acceleration``, the wheels following it), and
roll, pitch and wheel_x hold their values; one STANCE phase for ever. Every channel is
continuous in value where the stop begins, the speed in its rate too. Built with
wheelleg_common.plan, as the planner builds its plans.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.params import spec
from wheelleg_common.plan import PiecewiseCubic, ReferencePlan, cubic_extremes, cubic_from_ends
from wheelleg_common.reference import BodyReferenceSample, Phase
from wheelleg_common.ramp import ramp_pieces, ramp_segments


@dataclass(frozen=True)
class StopConfig:
    """How the controller stops the robot (``stop.*`` of config/controller.yaml; the
    first four are the robot's motion envelope's, as the planner's: 0 = derived).

    stand_height: H0 [m] (planner.stand_height).
    max_forward_acceleration: [m/s^2] (planner.max_forward_acceleration).
    max_forward_jerk: [m/s^3] (planner.max_forward_jerk).
    max_yaw_acceleration: [rad/s^2] (planner.max_yaw_acceleration).
    max_height_speed: |torso z'| while the height goes back to H0 [m/s].
    max_height_acceleration: |torso z''| while it does [m/s^2].
    """

    stand_height: float = spec("H0, the torso height the stop goes back to; 0 = derived: the "
                               "envelope's stand height", "m", low=0.0)
    max_forward_acceleration: float = spec("bound of the speed ramp to 0; 0 = derived: the "
                                           "envelope's", "m/s^2", low=0.0)
    max_forward_jerk: float = spec("bound of that ramp's jerk; 0 = derived: the envelope's",
                                   "m/s^3", low=0.0)
    max_yaw_acceleration: float = spec("the yaw rate ramps to 0 at this; 0 = derived: the "
                                       "envelope's", "rad/s^2", low=0.0)
    max_height_speed: float = spec(
        "|torso z'| while the height goes back to H0; 0 = derived from the URDF "
        "(design.stop_max_height_speed)", "m/s", low=0.0)
    max_height_acceleration: float = spec("|torso z''| while it does", "m/s^2", low=0.0)

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not value > 0.0:
                raise ValueError(f"stop.{name} must be > 0, got {value}")


def speed_ramp(t0: float, v0: float, a0: float, target: float, max_acceleration: float,
               max_jerk: float) -> PiecewiseCubic:
    """The forward speed [m/s] from t0 [s] on: the time-optimal profile from (v0, a0) to
    ``target`` with |a| <= max_acceleration and |da/dt| <= max_jerk, then ``target`` for
    ever: the planner's speed ramp (wheelleg_common.ramp). An |a0| above the bound
    is first brought to it at full jerk."""
    segments = ramp_segments(v0, a0, target, max_acceleration, max_jerk)
    return ramp_pieces(t0, v0, a0, segments, target)


def rate_ramp(t0: float, y0: float, target: float, rate: float) -> PiecewiseCubic:
    """From ``y0`` at t0 [s] to ``target`` at the constant ``rate`` (linear), then
    ``target``: the planner's yaw-rate ramp."""
    if y0 == target:
        return PiecewiseCubic.constant(t0, target)
    duration = abs(target - y0) / rate
    return PiecewiseCubic((t0, t0 + duration),
                          (y0, math.copysign(rate, target - y0), 0.0, 0.0,
                           target, 0.0, 0.0, 0.0))


def height_move(t0: float, h0: float, dh0: float, target: float, max_speed: float,
                max_acceleration: float) -> PiecewiseCubic:
    """The torso height [m] from (h0, dh0) at t0 [s] to ``target`` at rest: one Eq. 9
    cubic, the shortest (on a 25 % grid) within |z'| <= max_speed and |z''| <=
    max_acceleration, then ``target``."""
    gap = abs(target - h0)
    if gap == 0.0 and dh0 == 0.0:
        return PiecewiseCubic.constant(t0, target)
    duration = max(1.5 * gap / max_speed, math.sqrt(6.0 * gap / max_acceleration),
                   2.0 * abs(dh0) / max_acceleration, 1e-3)
    speed_bound = max(max_speed, abs(dh0))  # a faster start can only slow down
    for _ in range(200):
        c = cubic_from_ends(t0, duration, h0, dh0, target, 0.0)
        low, high, _ = cubic_extremes((c[1], 2.0 * c[2], 3.0 * c[3], 0.0), duration)
        accel = max(abs(2.0 * c[2]), abs(6.0 * c[3] * duration + 2.0 * c[2]))
        if (max(-low, high) <= speed_bound * (1 + 1e-9)
                and accel <= max_acceleration * (1 + 1e-9)):
            break
        duration *= 1.25
    return PiecewiseCubic((t0, t0 + duration), tuple(c) + (target, 0.0, 0.0, 0.0))


def jump_end(plan: ReferencePlan, t: float) -> float:
    """When the jump under way at t [s] ends (its STANCE begins); t outside a jump."""
    if plan.phase_at(t)[0] == Phase.STANCE:
        return t
    for start, phase in zip(plan.phase_starts, plan.phases):
        if start > t and phase == Phase.STANCE:
            return start
    return t  # unreachable for a checked plan (it ends in STANCE)


def stop_tail(sample: BodyReferenceSample, t: float, config: StopConfig) -> ReferencePlan:
    """The stop from the reference ``sample`` at t [s] on (see the module doc)."""
    height = height_move(t, sample.torso_height, sample.torso_vertical_velocity,
                         config.stand_height, config.max_height_speed,
                         config.max_height_acceleration)
    # wheels below the torso as before: wheel_z follows the torso height's change
    offset = sample.wheel_z + sample.torso_height
    wheel_z = PiecewiseCubic(height.knots, tuple(
        (offset - c if i % 4 == 0 else -c) for i, c in enumerate(height.coefficients)))
    const = PiecewiseCubic.constant
    return ReferencePlan(
        (t,), (Phase.STANCE,), (0,), height,
        speed_ramp(t, sample.forward_speed, sample.forward_acceleration, 0.0,
                   config.max_forward_acceleration, config.max_forward_jerk),
        const(t, sample.roll), const(t, sample.pitch),
        rate_ramp(t, sample.yaw_rate, 0.0, config.max_yaw_acceleration),
        const(t, sample.wheel_x), wheel_z)


def stop_plan(plan: ReferencePlan, t: float, config: StopConfig) -> tuple[ReferencePlan, float]:
    """(``plan`` until the stop, then the stop; when the stop begins [s]): the stop
    begins at t [s], or where the jump under way at t ends."""
    start = jump_end(plan, t)
    tail = stop_tail(plan.sample(start), start, config)
    out = plan.with_phases(start, tail.phase_starts, tail.phases, tail.jump_ids)
    for name in ReferencePlan.CHANNELS:
        out = out.with_channel(name, start, getattr(tail, name))
    return out, start
