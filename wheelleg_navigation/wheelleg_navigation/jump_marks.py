"""Jumps at marked points of a path: where an obstacle stands across it, and what to ask
the planner for (a ``jump_command``: the obstacle's top and depth, or a wheel clearance).

A mark is a position in odom; the path may pass it more than once (laps): each pass is a
jump. The follower asks ``trigger_distance`` before the obstacle's near edge, with the
distance left along the path, so that the planner times the takeoff; it commands no yaw
rate on a stretch around each jump (the planner times a jump on a straight approach only,
and the robot cannot turn in flight).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wheelleg_common.params import spec
from wheelleg_navigation.path import PlanarPath


@dataclass(frozen=True)
class JumpMarks:
    """Where to jump and how the follower asks (``config/path_follower.yaml``, ``jumps.*``):
    parallel lists, one entry per mark (none: leave them out)."""

    trigger_distance: float = spec(
        "the jump is asked for this far (along the path) before the near edge", "m",
        low=0.0)
    last_call_distance: float = spec(
        "not asked yet this close to the edge (still turning): the robot stops instead; "
        "more than a stop from the path's speed takes", "m", low=0.0)
    straight_before: float = spec(
        "yaw rate 0 from this far before the trigger point (the planner times a jump on a "
        "straight approach only)", "m", low=0.0)
    straight_after: float = spec(
        "and until this far beyond the obstacle's far edge (the landing)", "m", low=0.0)
    yaw_acceleration: float = spec(
        "the planner's max_yaw_acceleration (its limits.*): its yaw-rate reference ramps "
        "to 0 no slower once 0 is asked", "rad/s^2", low=1e-3)
    settle_margin: float = spec(
        "the jump is asked this long after that ramp's end: the last turn command's way "
        "to the planner (<= the lockstep's peer_lag, 0.05 s)", "s", low=0.0)
    position_margin: float = spec(
        "the box is asked for this much longer at both ends: the odometry's error along "
        "the path where the robot reaches it", "m", low=0.0)
    tolerance: float = spec("a pass of the path this close to a mark is a jump", "m",
                            low=0.0)
    x: tuple[float, ...] = spec("obstacle near edge, x in odom", "m", default=())
    y: tuple[float, ...] = spec("obstacle near edge, y in odom", "m", default=())
    obstacle_height: tuple[float, ...] = spec(
        "the obstacle's top (JumpCommand.obstacle_height); 0 = none", "m", default=())
    obstacle_depth: tuple[float, ...] = spec(
        "the obstacle's length along the path (JumpCommand.obstacle_depth)", "m", default=())
    wheel_clearance: tuple[float, ...] = spec(
        "H_pt asked for (JumpCommand.wheel_clearance); 0 = the planner chooses", "m",
        default=())

    def __post_init__(self) -> None:
        lists = {"x": self.x, "y": self.y, "obstacle_height": self.obstacle_height,
                 "obstacle_depth": self.obstacle_depth, "wheel_clearance": self.wheel_clearance}
        if len({len(v) for v in lists.values()}) != 1:
            raise ValueError("jumps.* lists must have equal lengths (" + ", ".join(
                f"{k}: {len(v)}" for k, v in lists.items()) + ")")
        if self.last_call_distance > self.trigger_distance:
            raise ValueError(f"jumps.last_call_distance ({self.last_call_distance} m) is "
                             f"beyond jumps.trigger_distance ({self.trigger_distance} m)")
        for i, (h, c) in enumerate(zip(self.obstacle_height, self.wheel_clearance)):
            if not (h > 0.0 or c > 0.0):
                raise ValueError(f"jump mark {i}: give obstacle_height or wheel_clearance > 0")


@dataclass(frozen=True)
class JumpPass:
    """One jump along the path."""

    s: float  # arc length of the obstacle's near edge [m]
    mark: int  # index into JumpMarks
    obstacle_height: float  # [m]
    obstacle_depth: float  # [m]
    wheel_clearance: float  # [m]


def jump_passes(path: PlanarPath, marks: JumpMarks) -> list[JumpPass]:
    """Every pass of ``path`` within ``marks.tolerance`` of a mark, in arc-length order
    (the nearest point of each pass)."""
    passes = []
    step = max(marks.tolerance / 2, 0.01)  # the path sampled finer than the tolerance
    s_grid = np.append(np.arange(0.0, path.length, step), path.length)
    grid = np.array([(p.x, p.y) for p in map(path.at, s_grid)])
    for i, (mx, my) in enumerate(zip(marks.x, marks.y)):
        distance = np.hypot(grid[:, 0] - mx, grid[:, 1] - my)
        near = distance <= marks.tolerance
        # each run of consecutive near samples is one pass
        edges = np.flatnonzero(np.diff(np.concatenate([[0], near.astype(int), [0]])))
        for start, stop in zip(edges[::2], edges[1::2]):
            k = start + int(np.argmin(distance[start:stop]))
            s = path.closest(mx, my, s_grid[k] - step, s_grid[k] + step).s
            passes.append(JumpPass(s, i, marks.obstacle_height[i], marks.obstacle_depth[i],
                                   marks.wheel_clearance[i]))
    return sorted(passes, key=lambda p: p.s)


def due(passes: list[JumpPass], asked: int, progress: float, marks: JumpMarks
        ) -> JumpPass | None:
    """The first pass not yet asked for (``passes[asked:]``) once ``progress`` [m] has
    reached its trigger point, or None."""
    if asked < len(passes) and progress >= passes[asked].s - marks.trigger_distance:
        return passes[asked]
    return None


def in_straight(passes: list[JumpPass], progress: float, marks: JumpMarks) -> bool:
    """Whether ``progress`` [m] is on a jump's straight stretch: from ``straight_before``
    before its trigger point to ``straight_after`` beyond its far edge."""
    before = marks.trigger_distance + marks.straight_before
    return any(p.s - before <= progress <= p.s + p.obstacle_depth + marks.straight_after
               for p in passes)


def describe(p: JumpPass) -> str:
    """One line for a log."""
    what = (f"box top {p.obstacle_height:g} m, depth {p.obstacle_depth:g} m"
            if p.obstacle_height > 0 else f"H_pt {p.wheel_clearance:g} m")
    return f"jump over {what} at s = {p.s:.2f} m"
