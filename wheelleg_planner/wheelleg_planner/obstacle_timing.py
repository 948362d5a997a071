"""When to start the takeoff so that the wheels clear an obstacle ahead.

Model (pure kinematics, natural frame): the robot drives at a constant forward speed
v [m/s]; at time 0 (the command) the wheels' ground contact point is at x = 0 and the
obstacle is a box from x = d to x = d + D, top at ``obstacle_top`` [m]. The wheel is a
disc of radius R whose lowest point follows the plan's wheel-bottom height h(τ),
τ = t − delay, with its axle at x = v t, height h + R. Above a given x within R of the
axle the disc's lowest point is h + R − sqrt(R² − (x − v t)²), so the wheel clears the
box at time t when that is ≥ obstacle_top at the box point nearest to the axle.
Only the wheels are checked, not the legs or the torso.

The planner passes obstacle_top = H_pt − obstacle_margin: the commanded H_pt is the
wheel clearance at the apex, and the obstacle is taken to be the margin lower.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .jump_plan import JumpPlan


@dataclass(frozen=True)
class WheelHeightProfile:
    """Wheel-bottom height over the flight of a plan, τ measured from the takeoff start."""

    times: np.ndarray  # τ [s], uniform from liftoff to touchdown, both included
    heights: np.ndarray  # wheel bottom above the ground [m] (0 at both ends)
    apex_time: float  # τ of the apex p2 [s]

    @classmethod
    def from_plan(cls, plan: JumpPlan, step: float) -> WheelHeightProfile:
        """Sample ``plan`` every ≤ ``step`` [s] over its flight."""
        liftoff = plan.liftoff_time - plan.t_start
        touchdown = plan.touchdown_time - plan.t_start
        count = math.ceil((touchdown - liftoff) / step) + 1
        times = np.linspace(liftoff, touchdown, count)
        heights = np.array([plan.sample(plan.t_start + tau).wheel_bottom_height for tau in times])
        return cls(times, heights, plan.apex_time - plan.t_start)


@dataclass(frozen=True)
class TakeoffTiming:
    """Outcome of :func:`time_takeoff`."""

    accepted: bool
    reason: str  # why rejected, or a one-line summary
    delay: float  # takeoff start after the command [s]; nan when rejected
    clearance: float  # smallest wheel clearance above the obstacle top [m]; nan when rejected


def clearances(
    profile: WheelHeightProfile,
    speed: float,
    delays: np.ndarray,
    distance: float,
    depth: float,
    wheel_radius: float,
    obstacle_top: float,
) -> np.ndarray:
    """For each delay [s], the smallest disc clearance above the box top [m] over the flight.

    inf: the flying wheel never overlaps the box; −inf: the axle is past the near edge
    at liftoff or short of the far edge at touchdown, so the wheel meets the box on
    the ground.
    """
    axle_x = speed * (delays[:, None] + profile.times[None, :])
    nearest = np.clip(axle_x, distance, distance + depth)
    dx = np.abs(nearest - axle_x)
    overlap = dx < wheel_radius
    chord = np.sqrt(np.maximum(wheel_radius**2 - dx**2, 0.0))
    lowest = profile.heights[None, :] + wheel_radius - chord
    flying = np.where(overlap, lowest - obstacle_top, np.inf).min(axis=1)
    over = (axle_x[:, 0] < distance) & (axle_x[:, -1] > distance + depth)
    return np.where(over, flying, -np.inf)


def time_takeoff(
    profile: WheelHeightProfile,
    speed: float,
    distance: float,
    depth: float,
    wheel_radius: float,
    obstacle_top: float,
    min_speed: float,
    max_delay: float,
    step: float,
) -> TakeoffTiming:
    """The takeoff delay [s] after the command that flies the wheels over the box.

    The search covers ± the flight time, on a ``step`` grid, around the delay that puts
    the apex over the box's middle; since the wheel rises faster than it falls, the
    best delay is a little earlier, so the delay ≥ 0 with the largest clearance is
    taken. Rejects when the speed is below
    ``min_speed``, no delay clears (the edge alone, or the depth), every clearing delay
    is < 0 (too close), or the delay exceeds ``max_delay``.
    """

    def reject(reason: str) -> TakeoffTiming:
        return TakeoffTiming(False, reason, math.nan, math.nan)

    if not speed >= min_speed:
        return reject(f"speed too low for a timed jump: {speed:.3f} m/s < {min_speed} m/s")
    centred = (distance + depth / 2.0) / speed - profile.apex_time
    span = profile.times[-1] - profile.times[0]
    steps = math.ceil(span / step)
    delays = centred + step * np.arange(-steps, steps + 1)
    margin = clearances(profile, speed, delays, distance, depth, wheel_radius, obstacle_top)
    feasible = margin >= 0.0
    if not feasible.any():
        thin = clearances(profile, speed, delays, distance, 0.0, wheel_radius, obstacle_top)
        if (thin >= 0.0).any():
            return reject(
                f"obstacle too deep to clear at this speed: {depth} m at {speed:.3f} m/s"
            )
        return reject(
            f"speed too low: at {speed:.3f} m/s the wheels are not above {obstacle_top:.3f} m "
            "for long enough to pass even a thin obstacle"
        )
    usable = feasible & (delays >= 0.0)
    if not usable.any():
        return reject(
            f"too close to take off in time: the obstacle {distance} m ahead needs the "
            f"takeoff to start by {delays[feasible].max():.3f} s (< 0)"
        )
    best = int(np.argmax(np.where(usable, margin, -np.inf)))
    delay = float(delays[best])
    if delay > max_delay:
        return reject(
            f"obstacle too far: takeoff would wait {delay:.3f} s > max_takeoff_delay {max_delay} s"
        )
    return TakeoffTiming(
        True,
        f"takeoff in {delay:.3f} s, wheel clearance {margin[best]:.3f} m over the obstacle",
        delay,
        float(margin[best]),
    )
