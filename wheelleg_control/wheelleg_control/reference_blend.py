"""Blend from the reference the controller tracks to a new one without a step (no rclpy).

When the controller must go over to a reference that does not agree with the one it
tracks (the planner back after a controlled stop, a restarted planner), it does not
jump: :class:`ReferenceBlend` starts from the tracked sample and moves toward the new
plan's sample tick by tick with the stop's bounds (stop_plan.StopConfig):

- forward speed: |acceleration| <= max_forward_acceleration, |jerk| <= max_forward_jerk;
- torso height: |z'| <= max_height_speed, |z''| <= max_height_acceleration (the wheels
  stay below the torso: wheel_z follows the height's difference);
- yaw rate: |yaw acceleration| <= max_yaw_acceleration (the planner's yaw ramps have no
  jerk bound either).

Each second-order channel follows the time-optimal braking curve toward the target
(rate error -sign(e) sqrt(J |e|)) and, near it, a linear approach with time constant
``APPROACH_TIME``; the blend is done when every channel is within ``TOLERANCE`` of the
target: the controller then tracks the new plan itself (a step of at most that
tolerance). Roll, pitch and wheel_x are the target's. The blend is in STANCE: a jump of
the target that comes while it runs is not flown (the target is held at its last stance
values until the jump is over).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from wheelleg_common.reference import BodyReferenceSample, Phase
from wheelleg_control.stop_plan import StopConfig

#: Time constant of the final, linear approach of each channel [s] (10 control periods).
APPROACH_TIME = 0.02
#: Done when |value error| and |rate error| are below these, per channel:
#: (speed [m/s], acceleration [m/s^2]), (height [m], vertical speed [m/s]), (yaw rate).
TOLERANCE = {"speed": (1e-5, 5e-4), "height": (1e-6, 5e-5), "yaw": (1e-5, math.inf)}


def _clip(x: float, bound: float) -> float:
    return max(-bound, min(bound, x))


@dataclass
class _Channel:
    """value, rate (and the rate's rate, ``accel``) of one blended channel."""

    value: float
    rate: float
    rate_max: float
    accel_max: float | None  # None: first order (the rate is set directly)
    accel: float = 0.0

    def step(self, target: float, target_rate: float, dt: float) -> None:
        error = self.value - target
        if self.accel_max is None:
            rate = _clip(target_rate - error / APPROACH_TIME, self.rate_max)
            if dt > 0.0 and abs(rate - target_rate) * dt > abs(error):
                rate = target_rate - error / dt  # land on the target, no overshoot
            self.value += rate * dt
            self.rate = rate
            return
        J = self.accel_max
        closing = min(math.sqrt(J * abs(error)), abs(error) / APPROACH_TIME)
        wanted = _clip(target_rate - math.copysign(closing, error), self.rate_max)
        accel = _clip((wanted - self.rate) / dt, J) if dt > 0.0 else 0.0
        rate = self.rate + accel * dt
        self.value += 0.5 * (self.rate + rate) * dt
        self.rate, self.accel = rate, accel

    def within(self, target: float, target_rate: float, tolerance: tuple[float, float]) -> bool:
        return (abs(self.value - target) <= tolerance[0]
                and abs(self.rate - target_rate) <= tolerance[1])


@dataclass
class ReferenceBlend:
    """From ``start`` (the sample tracked at ``t0_ns``) toward each tick's target."""

    start: BodyReferenceSample
    t0_ns: int
    config: StopConfig
    done: bool = False
    skipped_jump: bool = False  # the target had a jump while the blend ran
    _last_ns: int = field(init=False)
    _held: BodyReferenceSample | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        s, c = self.start, self.config
        self._last_ns = self.t0_ns
        self.speed = _Channel(s.forward_speed, s.forward_acceleration,
                              c.max_forward_acceleration, c.max_forward_jerk)
        self.height = _Channel(s.torso_height, s.torso_vertical_velocity, c.max_height_speed,
                               c.max_height_acceleration, s.torso_vertical_acceleration)
        self.yaw = _Channel(s.yaw_rate, s.yaw_acceleration, c.max_yaw_acceleration, None)

    def step(self, t_ns: int, target: BodyReferenceSample) -> BodyReferenceSample:
        """The blended reference at ``t_ns`` toward ``target`` (the new plan's sample
        there); sets ``done`` once it agrees with the target (then ``target`` is the
        reference: the caller tracks the plan itself from then on)."""
        if target.phase != Phase.STANCE:  # a jump of the target: not flown
            self.skipped_jump = True
            if self._held is None:
                self._held = self._now()
            target = self._held
        else:
            self._held = None
        dt = (t_ns - self._last_ns) * 1e-9
        self._last_ns = t_ns
        if dt > 0.0:
            self.speed.step(target.forward_speed, target.forward_acceleration, dt)
            self.height.step(target.torso_height, target.torso_vertical_velocity, dt)
            self.yaw.step(target.yaw_rate, target.yaw_acceleration, dt)
        if (target is not self._held
                and self.speed.within(target.forward_speed, target.forward_acceleration,
                                      TOLERANCE["speed"])
                and self.height.within(target.torso_height, target.torso_vertical_velocity,
                                       TOLERANCE["height"])
                and self.yaw.within(target.yaw_rate, target.yaw_acceleration,
                                    TOLERANCE["yaw"])):
            self.done = True
            return target
        h, dh = self.height.value, self.height.rate
        return BodyReferenceSample(
            phase=Phase.STANCE, phase_elapsed=(t_ns - self.t0_ns) * 1e-9,
            torso_height=h, torso_vertical_velocity=dh,
            torso_vertical_acceleration=self.height.accel,
            forward_speed=self.speed.value, forward_acceleration=self.speed.rate,
            roll=target.roll, pitch=target.pitch, yaw_rate=self.yaw.value,
            wheel_x=target.wheel_x, wheel_z=target.wheel_z - (h - target.torso_height),
            wheel_vx=target.wheel_vx,
            wheel_vz=target.wheel_vz - (dh - target.torso_vertical_velocity),
            yaw_acceleration=self.yaw.rate)

    def _now(self) -> BodyReferenceSample:
        """The blend's own state as a target at rest (held over a jump of the target)."""
        h = self.height.value
        return BodyReferenceSample(
            Phase.STANCE, 0.0, h, 0.0, 0.0, self.speed.value, 0.0, self.start.roll,
            self.start.pitch, self.yaw.value, self.start.wheel_x,
            self.start.wheel_z - (h - self.start.torso_height), 0.0, 0.0, 0.0)
