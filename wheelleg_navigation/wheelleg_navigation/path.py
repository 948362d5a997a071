"""A path in the plane of the odometry frame (REP-105 ``odom``: x, y [m], heading [rad]
from x towards y), sampled densely, with its arc length.

The robot follows it by arc length: :meth:`PlanarPath.closest` searches only a window of
arc length around the last progress, so that a path that passes the same place twice (two
laps) is followed lap after lap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class PathPoint:
    """Where the path is at one arc length."""

    s: float  # arc length from the path's start [m]
    x: float  # [m], odom frame
    y: float  # [m]
    heading: float  # tangent direction [rad], from x towards y


@dataclass(frozen=True)
class Projection:
    """A position's foot on the path."""

    s: float  # arc length of the nearest point [m]
    distance: float  # distance to it [m]
    cross_track: float  # signed: > 0 when the position is left of the path [m]


class PlanarPath:
    """A polyline through ``points`` (x, y) [m]; consecutive duplicates are dropped."""

    def __init__(self, points: Sequence[tuple[float, float]] | np.ndarray) -> None:
        xy = np.asarray(points, dtype=float).reshape(-1, 2)
        if not np.all(np.isfinite(xy)):
            raise ValueError("path points must be finite")
        keep = np.ones(len(xy), dtype=bool)
        keep[1:] = np.hypot(*np.diff(xy, axis=0).T) > 1e-9
        xy = xy[keep]
        if len(xy) < 2:
            raise ValueError("a path needs at least two distinct points")
        self.xy = xy
        steps = np.diff(xy, axis=0)
        self._segment_length = np.hypot(*steps.T)
        self._segment_heading = np.arctan2(steps[:, 1], steps[:, 0])
        self.s = np.concatenate([[0.0], np.cumsum(self._segment_length)])

    @property
    def length(self) -> float:
        """Arc length of the whole path [m]."""
        return float(self.s[-1])

    def at(self, s: float) -> PathPoint:
        """The point at arc length ``s`` [m]; beyond either end the path goes on straight
        along its end segment (as a lookahead past the goal needs)."""
        i = int(np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, len(self.s) - 2))
        heading = float(self._segment_heading[i])
        ds = s - self.s[i]
        x0, y0 = self.xy[i]
        return PathPoint(float(s), float(x0 + ds * math.cos(heading)),
                         float(y0 + ds * math.sin(heading)), heading)

    def closest(self, x: float, y: float, s_from: float = 0.0,
                s_to: float = math.inf) -> Projection:
        """The foot of (x, y) [m] on the part of the path between arc lengths ``s_from``
        and ``s_to`` [m]."""
        lo = int(np.clip(np.searchsorted(self.s, s_from, side="right") - 1, 0, len(self.s) - 2))
        hi = int(np.clip(np.searchsorted(self.s, s_to, side="left"), lo + 1, len(self.s) - 1))
        a, b = self.xy[lo:hi], self.xy[lo + 1:hi + 1]
        ab = b - a
        length = self._segment_length[lo:hi]
        u = np.clip(((x - a[:, 0]) * ab[:, 0] + (y - a[:, 1]) * ab[:, 1]) / length ** 2,
                    0.0, 1.0)
        foot = a + u[:, None] * ab
        distance = np.hypot(x - foot[:, 0], y - foot[:, 1])
        k = int(np.argmin(distance))
        cross = (ab[k, 0] * (y - a[k, 1]) - ab[k, 1] * (x - a[k, 0])) / length[k]
        return Projection(float(self.s[lo + k] + u[k] * length[k]), float(distance[k]),
                          float(cross))


def rounded_square(side: float, corner_radius: float, laps: int,
                   spacing: float = 0.05) -> PlanarPath:
    """``laps`` times around a square of ``side`` [m] (its bounding box) with corners
    rounded to ``corner_radius`` [m], counter-clockwise (left turns), starting and ending at
    the odom origin heading along +x: the first side runs along +x from (0, 0).
    Sampled every ``spacing`` [m] or finer."""
    if not (side > 0.0 and 0.0 <= corner_radius <= side / 2 and laps >= 1 and spacing > 0):
        raise ValueError(f"a rounded square needs side > 0, 0 <= corner_radius <= side/2, "
                         f"laps >= 1 and spacing > 0 (got {side}, {corner_radius}, {laps}, "
                         f"{spacing})")
    straight = side - 2.0 * corner_radius
    points: list[tuple[float, float]] = []
    x, y, heading = 0.0, 0.0, 0.0
    for _ in range(4 * laps):
        n = max(1, math.ceil(straight / spacing))
        for i in range(n):
            d = straight * i / n
            points.append((x + d * math.cos(heading), y + d * math.sin(heading)))
        x += straight * math.cos(heading)
        y += straight * math.sin(heading)
        # the corner: a quarter circle about the point to the left
        cx, cy = x - corner_radius * math.sin(heading), y + corner_radius * math.cos(heading)
        m = max(1, math.ceil(corner_radius * math.pi / 2 / spacing))
        for j in range(m):
            a = heading - math.pi / 2 + (math.pi / 2) * j / m
            points.append((cx + corner_radius * math.cos(a), cy + corner_radius * math.sin(a)))
        heading += math.pi / 2
        x, y = cx + corner_radius * math.sin(heading), cy - corner_radius * math.cos(heading)
    points.append((x, y))
    return PlanarPath(points)
