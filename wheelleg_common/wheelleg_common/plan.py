"""The planner's references as piecewise cubic polynomials of time (wheelleg_msgs/BodyPlan).

The planner makes a :class:`ReferencePlan` whenever a command changes it; the controller
samples it once per control period (:meth:`ReferencePlan.sample`), so the per-tick loop
needs no message from the planner. Times are seconds on the planner's clock (sim time in
the node graph, measured from the plan's time origin); frames and units as in
:class:`wheelleg_common.reference.BodyReferenceSample`. No rclpy here.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from dataclasses import dataclass, replace

from wheelleg_common.reference import BodyReferenceSample, Phase

#: Coefficients per segment: cubic, lowest order first.
ORDER = 4


@dataclass(frozen=True)
class PiecewiseCubic:
    """y(t) = c0 + c1 tau + c2 tau^2 + c3 tau^3 with tau = t - knots[i] on
    [knots[i], knots[i+1]); the last segment extends to +inf, and before knots[0] the
    value at knots[0] is held with zero rates. ``coefficients`` holds 4 per knot."""

    knots: tuple[float, ...]
    coefficients: tuple[float, ...]

    @classmethod
    def constant(cls, t: float, value: float) -> PiecewiseCubic:
        """``value`` from ``t`` [s] on."""
        return cls((t,), (value, 0.0, 0.0, 0.0))

    def sample(self, t: float) -> tuple[float, float, float]:
        """(y, dy/dt, d2y/dt2) at t [s]."""
        i = bisect_right(self.knots, t) - 1
        if i < 0:
            return self.coefficients[0], 0.0, 0.0
        tau = t - self.knots[i]
        c0, c1, c2, c3 = self.coefficients[ORDER * i:ORDER * i + ORDER]
        return (((c3 * tau + c2) * tau + c1) * tau + c0,
                (3.0 * c3 * tau + 2.0 * c2) * tau + c1,
                6.0 * c3 * tau + 2.0 * c2)

    def spliced(self, t: float, tail: PiecewiseCubic) -> PiecewiseCubic:
        """This polynomial before ``t`` [s], ``tail`` from ``t`` on (tail.knots[0] <= t:
        a tail that starts earlier, this polynomial's own pruned, replaces it from its first
        knot, so that no knot repeats)."""
        keep = bisect_left(self.knots, min(t, tail.knots[0]))  # segments that start before
        return PiecewiseCubic(self.knots[:keep] + tail.knots,
                              self.coefficients[:ORDER * keep] + tail.coefficients)

    def pruned(self, t: float) -> PiecewiseCubic:
        """The same values from ``t`` [s] on, without the segments that end before it."""
        first = max(bisect_right(self.knots, t) - 1, 0)
        return PiecewiseCubic(self.knots[first:], self.coefficients[ORDER * first:])

    def segments(self) -> list[tuple[float, float, tuple[float, float, float, float]]]:
        """(start, end, (c0, c1, c2, c3)) of every segment; the last ends at +inf."""
        ends = self.knots[1:] + (math.inf,)
        return [(a, b, tuple(self.coefficients[ORDER * i:ORDER * i + ORDER]))
                for i, (a, b) in enumerate(zip(self.knots, ends))]


def cubic_from_ends(t0: float, duration: float, y0: float, v0: float, y1: float,
                    v1: float) -> tuple[float, float, float, float]:
    """(c0..c3) of the cubic from (y0, v0) at t0 to (y1, v1) at t0 + duration: Eq. 9 of
    Xin et al. 2023 (see wheelleg_planner.cubic.CubicSegment), lowest order first."""
    T = duration
    a = (v1 * T - 2.0 * y1 + v0 * T + 2.0 * y0) / T**3
    b = (v1 - 3.0 * a * T**2 - v0) / (2.0 * T)
    return y0, v0, b, a


def cubic_extremes(c: tuple[float, float, float, float], duration: float
                   ) -> tuple[float, float, float]:
    """(min y, max y, max |y''|) of y = c0 + c1 t + c2 t^2 + c3 t^3 on [0, duration]:
    the ends and the roots of y' = 0 inside; y'' is linear, so its ends. duration may
    be inf only for a constant (a plan's last segment)."""
    c0, c1, c2, c3 = c
    if math.isinf(duration):
        return c0, c0, 0.0
    times = [0.0, duration]
    if c3 != 0.0:
        disc = c2 * c2 - 3.0 * c3 * c1
        if disc >= 0.0:
            root = math.sqrt(disc)
            times += [(-c2 + root) / (3.0 * c3), (-c2 - root) / (3.0 * c3)]
    elif c2 != 0.0:
        times.append(-c1 / (2.0 * c2))
    values = [((c3 * t + c2) * t + c1) * t + c0 for t in times if 0.0 <= t <= duration]
    accel = max(abs(2.0 * c2), abs(6.0 * c3 * duration + 2.0 * c2))
    return min(values), max(values), accel


@dataclass(frozen=True)
class ReferencePlan:
    """The whole body reference over time: phases and seven piecewise cubic channels.

    phase_starts [s] strictly increase; phases[i] (with jump_ids[i], 0 outside a jump)
    holds from phase_starts[i] until the next start. Channels: torso_height [m],
    forward_speed [m/s], roll, pitch [rad], yaw_rate [rad/s], wheel_x, wheel_z [m]
    (wheel bottom relative to the torso CoM, natural frame)."""

    phase_starts: tuple[float, ...]
    phases: tuple[Phase, ...]
    jump_ids: tuple[int, ...]
    torso_height: PiecewiseCubic
    forward_speed: PiecewiseCubic
    roll: PiecewiseCubic
    pitch: PiecewiseCubic
    yaw_rate: PiecewiseCubic
    wheel_x: PiecewiseCubic
    wheel_z: PiecewiseCubic

    CHANNELS = ("torso_height", "forward_speed", "roll", "pitch", "yaw_rate", "wheel_x",
                "wheel_z")

    @classmethod
    def standing(cls, t: float, height: float, wheel_x: float, pitch: float) -> ReferencePlan:
        """Stance from t [s]: torso at ``height`` [m], speed and yaw rate 0, wheels below."""
        const = PiecewiseCubic.constant
        return cls((t,), (Phase.STANCE,), (0,), const(t, height), const(t, 0.0),
                   const(t, 0.0), const(t, pitch), const(t, 0.0), const(t, wheel_x),
                   const(t, -height))

    def phase_at(self, t: float) -> tuple[Phase, float, int]:
        """(phase, time since it began [s], jump id) at t [s]."""
        i = max(bisect_right(self.phase_starts, t) - 1, 0)
        return self.phases[i], max(t - self.phase_starts[i], 0.0), self.jump_ids[i]

    def sample(self, t: float) -> BodyReferenceSample:
        """The body reference at t [s]."""
        phase, elapsed, _ = self.phase_at(t)
        z, dz, ddz = self.torso_height.sample(t)
        v, dv, _ = self.forward_speed.sample(t)
        wx, wvx, _ = self.wheel_x.sample(t)
        wz, wvz, _ = self.wheel_z.sample(t)
        yaw_rate, yaw_acceleration, _ = self.yaw_rate.sample(t)
        return BodyReferenceSample(
            phase=phase, phase_elapsed=elapsed, torso_height=z, torso_vertical_velocity=dz,
            torso_vertical_acceleration=ddz, forward_speed=v, forward_acceleration=dv,
            roll=self.roll.sample(t)[0], pitch=self.pitch.sample(t)[0],
            yaw_rate=yaw_rate, wheel_x=wx, wheel_z=wz, wheel_vx=wvx, wheel_vz=wvz,
            yaw_acceleration=yaw_acceleration,
        )

    def with_channel(self, name: str, t: float, tail: PiecewiseCubic) -> ReferencePlan:
        """This plan with channel ``name`` replaced from t [s] on by ``tail``."""
        return replace(self, **{name: getattr(self, name).spliced(t, tail)})

    def with_phases(self, t: float, starts: tuple[float, ...], phases: tuple[Phase, ...],
                    jump_ids: tuple[int, ...]) -> ReferencePlan:
        """This plan's phases before t [s], then the given ones (starts[0] == t)."""
        keep = bisect_left(self.phase_starts, t)
        return replace(self, phase_starts=self.phase_starts[:keep] + starts,
                       phases=self.phases[:keep] + phases,
                       jump_ids=self.jump_ids[:keep] + jump_ids)

    def pruned(self, t: float) -> ReferencePlan:
        """The same references from t [s] on, without what ends before it."""
        first = max(bisect_right(self.phase_starts, t) - 1, 0)
        channels = {name: getattr(self, name).pruned(t) for name in self.CHANNELS}
        return replace(self, phase_starts=self.phase_starts[first:],
                       phases=self.phases[first:], jump_ids=self.jump_ids[first:], **channels)

    def start(self) -> float:
        """The earliest time [s] the plan describes (its first knot or phase start)."""
        return min([self.phase_starts[0]]
                   + [getattr(self, name).knots[0] for name in self.CHANNELS])
