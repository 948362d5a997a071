"""One cubic segment of the trajectory generator (Xin et al. 2023, Eq. 9)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.plan import PiecewiseCubic, cubic_extremes


def piecewise_values(channel: PiecewiseCubic, times) -> np.ndarray:
    """``channel``'s values at ``times`` [s] (an array): PiecewiseCubic.sample's value,
    vectorized (before the first knot: the first knot's value)."""
    times = np.asarray(times, dtype=float)
    knots = np.asarray(channel.knots)
    c = np.asarray(channel.coefficients).reshape(-1, 4)
    i = np.searchsorted(knots, times, side="right") - 1
    tau = np.where(i < 0, 0.0, times - knots[np.maximum(i, 0)])
    i = np.maximum(i, 0)
    return ((c[i, 3] * tau + c[i, 2]) * tau + c[i, 1]) * tau + c[i, 0]


@dataclass(frozen=True)
class CubicSegment:
    """y(t) = a t³ + b t² + c t + d on t ∈ [0, T], from (y_init, v_init) to (y_end, v_end).

    Coefficients as in Eq. 9: c = v_init, d = y_init,
    a = (v_end T − 2 y_end + v_init T + 2 y_init) / T³, b = (v_end − 3 a T² − c) / (2 T).
    The paper's b is written with T; it meets both end conditions:
    y'(T) = 3aT² + 2bT + c = v_end by the definition of b, and substituting b gives
    y(T) = −aT³/2 + (v_init + v_end) T/2 + y_init, which equals y_end exactly for the
    a above. Units follow y (m for heights, s for t).
    """

    y_init: float
    v_init: float
    y_end: float
    v_end: float
    duration: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ValueError(f"cubic segment duration must be > 0, got {self.duration}")

    @property
    def coefficients(self) -> tuple[float, float, float, float]:
        """(a, b, c, d) of Eq. 9."""
        T = self.duration
        c = self.v_init
        d = self.y_init
        a = (self.v_end * T - 2.0 * self.y_end + self.v_init * T + 2.0 * self.y_init) / T**3
        b = (self.v_end - 3.0 * a * T**2 - c) / (2.0 * T)
        return a, b, c, d

    def sample(self, t: float) -> tuple[float, float, float]:
        """(y, dy/dt, d²y/dt²) at t, with t clamped to [0, T]."""
        a, b, c, d = self.coefficients
        t = min(max(t, 0.0), self.duration)
        return (
            ((a * t + b) * t + c) * t + d,
            (3.0 * a * t + 2.0 * b) * t + c,
            6.0 * a * t + 2.0 * b,
        )

    def value_range(self) -> tuple[float, float]:
        """(min y, max y) over [0, T], from the ends and the roots of y'(t) = 0."""
        a, b, c, d = self.coefficients
        low, high, _ = cubic_extremes((d, c, b, a), self.duration)
        return low, high

    def sample_many(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`sample` at an array of times t [s] (clamped to [0, T])."""
        a, b, c, d = self.coefficients
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        return (((a * t + b) * t + c) * t + d, (3.0 * a * t + 2.0 * b) * t + c,
                6.0 * a * t + 2.0 * b)

    def peak_acceleration(self) -> float:
        """max |y''| over [0, T]; y'' is linear in t, so one of the ends."""
        return max(abs(self.sample(0.0)[2]), abs(self.sample(self.duration)[2]))
