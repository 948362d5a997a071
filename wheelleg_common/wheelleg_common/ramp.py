"""The jerk-limited speed ramp (no rclpy): the time-optimal profile from a speed and an
acceleration to a target speed, with |a| <= a_max and |da/dt| <= j_max.

One profile for the planner's forward-speed reference (wheelleg_planner.speed_ramp) and
the controller's controlled stop (wheelleg_control.stop_plan): piecewise-constant jerk
segments (:func:`ramp_segments`), then the target for ever. As a piecewise cubic
(:func:`ramp_pieces`) each segment is v + a tau + j tau^2 / 2; the constant after the
last segment is the target itself, not the sum of the segments' increments (off by
rounding: 0 -> 2.5 m/s summed to 2.5000000000000004). With a_max = 0.8 m/s^2 and j_max =
1.6 m/s^3 a 0 -> 2 m/s ramp takes 2/0.8 + 0.8/1.6 = 3.0 s (Xin et al. 2023, sec. 4.1).
"""

from __future__ import annotations

import math

from wheelleg_common.plan import PiecewiseCubic

#: A ramp's segments: (duration [s], jerk [m/s^3]), each of positive duration.
Segments = tuple[tuple[float, float], ...]


def ramp_segments(v0: float, a0: float, target: float, max_acceleration: float,
                  max_jerk: float) -> Segments:
    """The constant-jerk segments from speed ``v0`` [m/s] and acceleration ``a0``
    [m/s^2] to ``target`` [m/s] at rest (a = 0), time-optimal within
    ``max_acceleration`` [m/s^2] and ``max_jerk`` [m/s^3]. An |a0| above the bound is
    first brought to it at full jerk."""
    A, J = max_acceleration, max_jerk
    if not (A > 0.0 and J > 0.0):
        raise ValueError(f"a speed ramp needs max_acceleration > 0 and max_jerk > 0, got "
                         f"{A}, {J}")
    segments: list[tuple[float, float]] = []
    v, a = v0, a0
    if abs(a) > A:
        duration = (abs(a) - A) / J
        jerk = -math.copysign(J, a)
        segments.append((duration, jerk))
        v += a * duration + 0.5 * jerk * duration**2
        a = math.copysign(A, a)
    v_stop = v + a * abs(a) / (2.0 * J)  # where v ends if a is brought to 0 at once
    sign = 1.0 if target > v_stop or (target == v_stop and a >= 0.0) else -1.0
    a_s, gap = sign * a, sign * (target - v)  # seen in the ramp's direction
    # equal up to rounding when the gap is exactly a braking one
    peak = max(math.sqrt(max((2.0 * J * gap + a_s * a_s) / 2.0, 0.0)), a_s)
    cruise = 0.0
    if peak > A:
        peak = A
        cruise = (gap - (2.0 * peak**2 - a_s**2) / (2.0 * J)) / peak
    segments += [((peak - a_s) / J, sign * J), (cruise, 0.0), (peak / J, -sign * J)]
    return tuple((d, j) for d, j in segments if d > 0.0)


def ramp_pieces(t0: float, v0: float, a0: float, segments: Segments, target: float
                ) -> PiecewiseCubic:
    """The speed [m/s] from ``t0`` [s] on, starting at (``v0``, ``a0``), as a piecewise
    cubic: one piece per segment, then ``target`` for ever."""
    knots, coefficients = [], []
    t, v, a = t0, v0, a0
    for duration, jerk in segments:
        knots.append(t)
        coefficients += [v, a, 0.5 * jerk, 0.0]
        v += a * duration + 0.5 * jerk * duration**2
        a += jerk * duration
        t += duration
    knots.append(t)
    coefficients += [target, 0.0, 0.0, 0.0]
    return PiecewiseCubic(tuple(knots), tuple(coefficients))


def ramp_sample(t0: float, v0: float, a0: float, segments: Segments, target: float,
                t: float) -> tuple[float, float]:
    """(v [m/s], a [m/s^2]) of the ramp at ``t`` [s] (times before ``t0`` clamp to it)."""
    if t >= t0 + sum(duration for duration, _ in segments):
        return target, 0.0
    v, a = v0, a0
    remaining = max(t - t0, 0.0)
    for duration, jerk in segments:
        step = min(remaining, duration)
        v += a * step + 0.5 * jerk * step**2
        a += jerk * step
        remaining -= step
        if remaining <= 0.0:
            break
    return v, a
