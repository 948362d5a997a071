"""Jerk-limited forward-speed reference toward a commanded speed.

The reference (v [m/s], a [m/s^2]) follows the time-optimal profile with |a| <= a_max
and |da/dt| <= j_max (wheelleg_common.ramp) from the state it is in when a new
target arrives, so v and a stay continuous across re-targets. With a_max = 0.8 m/s^2
and j_max = 1.6 m/s^3 a 0 -> 2 m/s ramp takes 2/0.8 + 0.8/1.6 = 3.0 s, as in Xin et al.
2023, sec. 4.1.
"""

from __future__ import annotations

from wheelleg_common.plan import PiecewiseCubic
from wheelleg_common.ramp import Segments, ramp_pieces, ramp_sample, ramp_segments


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
        self._start: tuple[float, float, float] = (t0, v0, 0.0)  # t0 [s], v0 [m/s], a0
        self._segments: Segments = ()

    @property
    def target(self) -> float:
        """The speed the ramp goes to [m/s]."""
        return self._target

    def settled_at(self, t: float) -> bool:
        """True when at t the reference has reached the target (v constant, a = 0)."""
        return t >= self._start[0] + sum(duration for duration, _ in self._segments)

    def sample(self, t: float) -> tuple[float, float]:
        """(v [m/s], a [m/s^2]) at t [s]; times before the last re-target clamp to it."""
        return ramp_sample(*self._start, self._segments, self._target, t)

    def pieces(self) -> PiecewiseCubic:
        """The speed reference from the last re-target on, as a piecewise cubic (one
        piece per constant-jerk segment, then the target for ever)."""
        return ramp_pieces(*self._start, self._segments, self._target)

    def set_target(self, target: float, t: float, state: tuple[float, float] | None = None
                   ) -> None:
        """Ramp to ``target`` [m/s] from the reference's state at t [s] (or from
        ``state`` = (v [m/s], a [m/s^2]) when given)."""
        v, a = self.sample(t) if state is None else state
        self._segments = ramp_segments(v, a, target, self._a_max, self._j_max)
        self._start = (t, v, a)
        self._target = target
