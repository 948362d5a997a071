"""Regulated pure pursuit (Macenski et al. 2023, Nav2's RegulatedPurePursuitController):
steer along the arc through a lookahead point of the path, and slow down where the path
curves, where turning would exceed the robot's limits and towards the goal.

Frames: the pose is in odom (x, y [m], heading [rad]); the command is a forward speed [m/s]
and a yaw rate [rad/s] of ``base_link``, what ``cmd_vel`` carries.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.params import spec
from wheelleg_navigation.path import PlanarPath, Projection


@dataclass(frozen=True)
class PursuitParams:
    """The follower's gains and limits (``config/path_follower.yaml``, ``pursuit.*``)."""

    desired_speed: float = spec("forward speed on a straight path", "m/s", low=0.0)
    lookahead_time: float = spec(
        "lookahead distance = this x the measured forward speed, clamped to the two below",
        "s", low=0.0)
    min_lookahead: float = spec("shortest lookahead distance", "m", low=0.01)
    max_lookahead: float = spec("longest lookahead distance", "m", low=0.01)
    min_radius: float = spec(
        "curvature regulation: on arcs tighter than this the speed scales with radius / "
        "this", "m", low=0.0)
    max_yaw_rate: float = spec("the yaw rate asked for stays within this", "rad/s", low=0.0)
    max_lateral_acceleration: float = spec(
        "speed x yaw rate stays within this (the speed is lowered)", "m/s^2", low=0.0)
    approach_deceleration: float = spec(
        "towards the goal the speed stays within sqrt(2 x this x the distance left)",
        "m/s^2", low=0.0)
    goal_tolerance: float = spec("the goal is reached this close along the path", "m",
                                 low=0.0)
    search_window: float = spec(
        "the nearest path point is looked for this far ahead of the last one (and 1/4 of "
        "it behind)", "m", low=0.1)

    def __post_init__(self) -> None:
        if self.min_lookahead > self.max_lookahead:
            raise ValueError(f"pursuit.min_lookahead ({self.min_lookahead} m) is above "
                             f"pursuit.max_lookahead ({self.max_lookahead} m)")


@dataclass(frozen=True)
class PursuitCommand:
    """One step of the pursuit."""

    forward_speed: float  # [m/s]
    yaw_rate: float  # [rad/s]
    curvature: float  # of the arc to the lookahead point [1/m], > 0 turning left
    lookahead: float  # the lookahead distance used [m]
    projection: Projection  # where the robot is on the path
    goal_reached: bool


class RegulatedPurePursuit:
    """Follows one :class:`PlanarPath` from its start; :meth:`step` is called with each
    new pose, in time order."""

    def __init__(self, path: PlanarPath, params: PursuitParams) -> None:
        self.path = path
        self.params = params
        self.progress = 0.0  # arc length reached [m]

    def step(self, x: float, y: float, heading: float, speed: float) -> PursuitCommand:
        """The command for the robot at (x, y) [m] heading ``heading`` [rad], moving at
        ``speed`` [m/s] (measured, forward)."""
        p = self.params
        window = p.search_window
        foot = self.path.closest(x, y, self.progress - window / 4, self.progress + window)
        self.progress = max(self.progress, foot.s)
        remaining = self.path.length - self.progress
        lookahead = min(max(p.lookahead_time * abs(speed), p.min_lookahead), p.max_lookahead)
        if remaining <= p.goal_tolerance:
            return PursuitCommand(0.0, 0.0, 0.0, lookahead, foot, True)
        target = self.path.at(self.progress + lookahead)
        dx, dy = target.x - x, target.y - y
        c, s = math.cos(heading), math.sin(heading)
        ahead, left = c * dx + s * dy, -s * dx + c * dy
        curvature = 2.0 * left / max(ahead * ahead + left * left, 1e-9)
        v = p.desired_speed
        bend = abs(curvature)
        if p.min_radius > 0.0 and bend * p.min_radius > 1.0:
            v /= bend * p.min_radius  # Nav2's curvature regulation: v x radius / min_radius
        if bend > 0.0:
            v = min(v, p.max_yaw_rate / bend, math.sqrt(p.max_lateral_acceleration / bend))
        v = min(v, math.sqrt(2.0 * p.approach_deceleration * remaining))
        if ahead < 0.0:
            # the lookahead point is behind: turn on the spot towards it
            return PursuitCommand(0.0, math.copysign(p.max_yaw_rate, left), curvature,
                                  lookahead, foot, False)
        return PursuitCommand(v, v * curvature, curvature, lookahead, foot, False)
