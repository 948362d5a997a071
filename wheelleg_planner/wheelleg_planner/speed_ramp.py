"""Jerk-limited forward-speed reference toward a commanded speed.

The reference (v [m/s], a [m/s²]) follows the time-optimal profile with |a| ≤ a_max
and |da/dt| ≤ j_max from the state it is in when a new target arrives, so v and a
stay continuous across re-targets. With a_max = 0.8 m/s² and j_max = 1.6 m/s³ a
0 → 2 m/s ramp takes 2/0.8 + 0.8/1.6 = 3.0 s, as in Xin et al. 2023, §4.1.

The ramp ends exactly on its target: the constant after the last segment is the target
itself, not the sum of the segments' increments (that sum is off by rounding, e.g.
0 → 2.5 m/s summed to 2.5000000000000004, which a ``speed > max_jump_speed`` test then
refused).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.plan import PiecewiseCubic


@dataclass(frozen=True)
class _Profile:
    """Piecewise-constant jerk from (t0, v0, a0): segments of (duration [s], jerk [m/s³]),
    then ``target`` [m/s] for ever (the segments' end value up to rounding)."""

    t0: float
    v0: float
    a0: float
    segments: tuple[tuple[float, float], ...]
    target: float

    @property
    def end_time(self) -> float:
        return self.t0 + sum(duration for duration, _ in self.segments)

    def pieces(self) -> PiecewiseCubic:
        """The speed [m/s] from t0 on as a piecewise cubic: v + a tau + j tau^2 / 2 per
        constant-jerk segment, then the final speed for ever."""
        knots, coefficients = [], []
        t, v, a = self.t0, self.v0, self.a0
        for duration, jerk in self.segments:
            knots.append(t)
            coefficients += [v, a, 0.5 * jerk, 0.0]
            v += a * duration + 0.5 * jerk * duration**2
            a += jerk * duration
            t += duration
        knots.append(t)
        coefficients += [self.target, 0.0, 0.0, 0.0]
        return PiecewiseCubic(tuple(knots), tuple(coefficients))

    def sample(self, t: float) -> tuple[float, float]:
        if t >= self.end_time:
            return self.target, 0.0
        v, a = self.v0, self.a0
        remaining = max(t - self.t0, 0.0)
        for duration, jerk in self.segments:
            step = min(remaining, duration)
            v += a * step + 0.5 * jerk * step**2
            a += jerk * step
            remaining -= step
            if remaining <= 0.0:
                break
        return v, a


class SpeedRamp:
    """Forward-speed reference; re-target at any time with :meth:`set_target`."""

    def __init__(self, max_acceleration: float, max_jerk: float, t0: float, v0: float) -> None:
        if not (max_acceleration > 0.0 and max_jerk > 0.0):
            raise ValueError(
                f"speed ramp needs max_acceleration > 0 and max_jerk > 0, got "
                f"{max_acceleration}, {max_jerk}"
            )
        self._a_max = max_acceleration
        self._j_max = max_jerk
        self._target = v0
        self._profile = _Profile(t0, v0, 0.0, (), v0)

    @property
    def target(self) -> float:
        """The speed the ramp goes to [m/s]."""
        return self._target

    def settled_at(self, t: float) -> bool:
        """True when at t the reference has reached the target (v constant, a = 0)."""
        return t >= self._profile.end_time

    def sample(self, t: float) -> tuple[float, float]:
        """(v [m/s], a [m/s²]) at t [s]; times before the last re-target clamp to it."""
        return self._profile.sample(t)

    def pieces(self) -> PiecewiseCubic:
        """The speed reference from the last re-target on (see _Profile.pieces)."""
        return self._profile.pieces()

    def set_target(self, target: float, t: float, state: tuple[float, float] | None = None
                   ) -> None:
        """Ramp to ``target`` [m/s] from the reference's state at t [s] (or from
        ``state`` = (v [m/s], a [m/s^2]) when given)."""
        v, a = self.sample(t) if state is None else state
        J = self._j_max
        # Direction: where the speed would end if a were brought to 0 at once.
        v_stop = v + a * abs(a) / (2.0 * J)
        sign = 1.0 if target > v_stop or (target == v_stop and a >= 0.0) else -1.0
        a_s = sign * a  # acceleration and speed gap seen in the ramp's direction
        gap = sign * (target - v)
        peak = math.sqrt(max((2.0 * J * gap + a_s * a_s) / 2.0, 0.0))
        peak = max(peak, a_s)  # equal up to rounding when the gap is exactly a braking one
        cruise = 0.0
        if peak > self._a_max:
            peak = self._a_max
            cruise = (gap - (2.0 * peak**2 - a_s**2) / (2.0 * J)) / peak
        segments = (
            ((peak - a_s) / J, sign * J),
            (cruise, 0.0),
            (peak / J, -sign * J),
        )
        self._target = target
        self._profile = _Profile(t, v, a, tuple((d, j) for d, j in segments if d > 0.0),
                                 target)
