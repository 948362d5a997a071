"""When to start the takeoff so that the wheels clear a box ahead, and with which H_pt.

Model (natural frame, x along the heading, time from the command):

- On the ground the wheels' contact point moves with the forward-speed reference:
  x(u) = integral of v over [t, t + u] (:class:`GroundMotion`; a ramp under way included).
- In flight the whole CoM keeps its liftoff speed and the legs' swing moves the wheels
  relative to it (wheelleg_planner.whole_body.FlightHorizontal): wheel x = x_lo + v_lo τ
  + shift(τ), τ from liftoff. Its height is the plan's wheel-bottom height h(τ).
- The wheel is a disc of radius R on an axle at (x, h + R). The box spans
  [d, d + D] x [0, top]: d = distance_to_obstacle, D = obstacle_depth (0: thin).

Margins (:class:`ClearanceMargins`, config/planner.yaml): the wheel may fly up to
``height_error`` below its plan and ``x_error`` off its modelled x, and must stay
``clearance`` away from the box. So the disc with its bottom at h − height_error is
checked against the box widened by x_error at both sides: the distance from the axle to
that box minus R, over the whole flight, must be >= clearance. Before liftoff the wheel
is on the ground short of the box, after touchdown beyond it (and rolling away): the
flight's first and last samples check both. Only the wheels are checked, not the legs
or the torso.

The vertical part alone gives the smallest H_pt over a box: at the apex the wheel
bottom must be clearance above the top after losing height_error, H_pt >= top +
height_error + clearance (:func:`minimum_clearance`). A deep box needs more: the wheel
must stay that high while it passes over the whole depth, and the wheels come down from
their apex quickly (the legs extend as the torso falls), so the planner searches the
smallest H_pt whose flight clears the box at the speed (:func:`choose_clearance`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from wheelleg_common.plan import PiecewiseCubic

from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.cubic import piecewise_values
from wheelleg_planner.jump_plan import JumpPlan
from wheelleg_planner.whole_body import flight_horizontal

#: Resolution [m] of the H_pt search (bisection between the vertical minimum and
#: max_jump_height): the chosen H_pt is at most this above the smallest that clears.
CLEARANCE_RESOLUTION = 0.002

#: Resolution [m/s] of the search (bisection) for the speed at which a rejected box would
#: clear.
SPEED_RESOLUTION = 0.01


@dataclass(frozen=True)
class ClearanceMargins:
    """What the timing keeps from a box [m] (module docstring)."""

    height_error: float  # the wheel may fly this much below its plan
    x_error: float  # ... and this much before or behind its modelled x
    clearance: float  # the disc keeps this distance from the box

    @property
    def vertical(self) -> float:
        """height_error + clearance: the smallest H_pt is the box top plus this [m]."""
        return self.height_error + self.clearance


@dataclass(frozen=True)
class Box:
    """The obstacle: near edge ``distance`` ahead of the wheels' contact point at the
    command, ``depth`` along the heading, top ``top`` above the ground [m]."""

    distance: float
    depth: float
    top: float


@dataclass(frozen=True)
class FlightProfile:
    """The wheel over a plan's flight: τ from liftoff [s], bottom height [m], x shift [m]
    (wheel x = x_lo + v_lo τ + shift, see whole_body.FlightHorizontal)."""

    times: np.ndarray
    heights: np.ndarray
    shift: np.ndarray
    takeoff_duration: float  # t01 [s]: takeoff start to liftoff

    @classmethod
    def from_plan(cls, plan: JumpPlan, robot: RobotModel | None, step: float
                  ) -> FlightProfile:
        """Sample ``plan``'s flight every <= ``step`` [s]; ``robot`` None: massless legs."""
        flight = plan.keys.flight_duration
        times = np.linspace(0.0, flight, math.ceil(flight / step) + 1)
        heights = plan.flight_wheel_bottom(times)
        heights[[0, -1]] = 0.0  # on the ground at liftoff and touchdown (rounding)
        shift = flight_horizontal(plan, robot, times).shift
        return cls(times, heights, shift, plan.keys.takeoff_duration)


@dataclass(frozen=True)
class GroundMotion:
    """The wheels' contact point on the ground from the command on: x(u) [m] and v(u)
    [m/s], u [s] after the command; before the command (u < 0) extrapolated at the
    command's speed (only to tell how late a takeoff would be)."""

    times: np.ndarray  # u >= 0, uniform
    positions: np.ndarray
    speeds: np.ndarray

    @classmethod
    def from_reference(cls, speed: PiecewiseCubic, t: float, horizon: float, step: float
                       ) -> GroundMotion:
        """From the forward-speed reference ``speed`` [m/s] at t [s] over ``horizon`` [s]
        (trapezoid rule on a ``step`` grid: exact to ~step^2 |a'| / 12, ~1e-7 m)."""
        times = np.linspace(0.0, horizon, math.ceil(horizon / step) + 1)
        speeds = piecewise_values(speed, t + times)
        positions = np.concatenate(
            [[0.0], np.cumsum(0.5 * (speeds[1:] + speeds[:-1]) * np.diff(times))])
        return cls(times, positions, speeds)

    @classmethod
    def constant(cls, speed: float, horizon: float) -> GroundMotion:
        """Driving at ``speed`` [m/s] throughout."""
        times = np.array([0.0, horizon])
        return cls(times, speed * times, np.full(2, speed))

    def at(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x [m], v [m/s]) at u [s] after the command."""
        u = np.asarray(u, dtype=float)
        x = np.interp(u, self.times, self.positions)
        v = np.interp(u, self.times, self.speeds)
        before = u < 0.0
        return np.where(before, self.speeds[0] * u, x), np.where(before, self.speeds[0], v)


@dataclass(frozen=True)
class TakeoffTiming:
    """Outcome of :func:`time_takeoff`."""

    accepted: bool
    reason: str  # why rejected, or a one-line summary
    delay: float  # takeoff start after the command [s]; nan when rejected, except "close":
    #   the latest delay that would have cleared (< 0)
    clearance: float  # smallest disc-to-box distance over the flight [m]; nan when rejected
    kind: str = ""  # rejections: "speed", "depth", "close" or "far"


def clearances(profile: FlightProfile, x_lo: np.ndarray, v_lo: np.ndarray, box: Box,
               wheel_radius: float, margins: ClearanceMargins) -> np.ndarray:
    """For each liftoff (wheels' contact point x_lo [m], speed v_lo [m/s]), the smallest
    distance [m] from the wheel disc to the box over the flight, with the margins' errors
    (module docstring); −inf when the wheels lift off at or past the near edge or land
    short of the far one (they would meet the box on the ground)."""
    x = x_lo[:, None] + v_lo[:, None] * profile.times[None, :] + profile.shift[None, :]
    axle_z = profile.heights[None, :] - margins.height_error + wheel_radius
    near, far = box.distance - margins.x_error, box.distance + box.depth + margins.x_error
    dx = np.maximum(np.maximum(near - x, x - far), 0.0)
    dz = np.maximum(axle_z - box.top, 0.0)
    distance = (np.hypot(dx, dz) - wheel_radius).min(axis=1)
    over = (x[:, 0] < box.distance) & (x[:, -1] > box.distance + box.depth)
    return np.where(over, distance, -np.inf)


def time_takeoff(profile: FlightProfile, ground: GroundMotion, box: Box, wheel_radius: float,
                 margins: ClearanceMargins, min_speed: float, max_delay: float, step: float
                 ) -> TakeoffTiming:
    """The takeoff delay [s] after the command that flies the wheels over the box.

    Delays on a ``step`` grid, from those whose flight could reach the box (liftoff no
    further than the flight's reach before the near edge) to the last liftoff short of
    it; of the delays >= 0 whose clearance is at least ``margins.clearance`` the one with
    the largest clearance is taken. Rejects (``kind``) when the speed at liftoff is below
    ``min_speed`` ("speed"), no delay clears ("depth": the flight does not carry the
    wheels over the box high enough), every clearing delay is < 0 ("close") or
    > ``max_delay`` ("far")."""

    def reject(kind: str, reason: str) -> TakeoffTiming:
        return TakeoffTiming(False, reason, math.nan, math.nan, kind)

    horizon = ground.times[-1]
    t01 = profile.takeoff_duration
    if not float(np.max(ground.speeds)) >= min_speed:
        return reject("speed", f"speed too low for a timed jump: {float(np.max(ground.speeds)):.3f}"
                      f" m/s < {min_speed} m/s")
    # The wheels lift off at least R + clearance short of the widened box and land at
    # least that far beyond it; a flight carries them at most its own length (fastest
    # speed, largest forward shift): the liftoffs between can clear.
    fastest = max(float(np.max(np.abs(ground.speeds))), 1e-9)
    reach = fastest * profile.times[-1] + float(np.max(profile.shift))
    keep = wheel_radius + margins.x_error + margins.clearance
    first_x = box.distance + box.depth + keep - reach
    last_x = box.distance - keep
    if first_x > last_x:
        return reject("depth", f"the flight carries the wheels {reach:.3f} m at up to "
                      f"{fastest:.3f} m/s: too short for the {box.depth:g} m deep obstacle "
                      f"(depth + 2 x (R + x error + clearance) = {box.depth + 2 * keep:.3f} m)")
    u_grid = np.arange(-(t01 + reach / fastest + 1.0), horizon - t01, step)
    x_grid, _ = ground.at(u_grid + t01)
    window = (x_grid >= first_x - 1e-9) & (x_grid <= last_x + 1e-9)
    if not window.any():
        return reject("far", f"obstacle too far: {box.distance:.3f} m ahead is beyond the "
                      f"{horizon - t01:.3f} s the timing looks ahead")
    delays = u_grid[window]
    x_lo, v_lo = ground.at(delays + t01)
    margin = clearances(profile, x_lo, v_lo, box, wheel_radius, margins)
    feasible = margin >= margins.clearance
    usable = feasible & (delays >= 0.0)
    if usable.any():
        slowest = float(np.min(v_lo[usable]))
        if not slowest >= min_speed:
            return reject("speed", f"speed too low for a timed jump: {slowest:.3f} m/s < "
                          f"{min_speed} m/s at liftoff")
    if not feasible.any():
        return reject("depth", f"no takeoff time clears the {box.depth:g} m deep, "
                      f"{box.top:g} m high obstacle at {float(np.mean(v_lo)):.3f} m/s")
    if not usable.any():
        latest = float(delays[feasible].max())
        return TakeoffTiming(
            False, f"too close to take off in time: the obstacle {box.distance:g} m ahead needs "
            f"the takeoff to start by {latest:.3f} s (< 0)", latest, math.nan, "close")
    best = int(np.argmax(np.where(usable, margin, -np.inf)))
    delay = float(delays[best])
    if delay > max_delay:
        return reject("far", f"obstacle too far: takeoff would wait {delay:.3f} s > "
                      f"max_takeoff_delay {max_delay} s")
    return TakeoffTiming(
        True,
        f"takeoff in {delay:.3f} s, wheel {margin[best]:.3f} m from the obstacle (asked "
        f"{margins.clearance:g} m with {margins.height_error:g} m height and "
        f"{margins.x_error:g} m x error)",
        delay,
        float(margin[best]),
    )


def minimum_clearance(top: float, margins: ClearanceMargins) -> float:
    """The smallest H_pt [m] over an obstacle top [m]: top + height_error + clearance."""
    return top + margins.vertical


def choose_clearance(low: float, high: float,
                     attempt: Callable[[float], tuple[object, TakeoffTiming] | str]
                     ) -> tuple[float, object, TakeoffTiming] | tuple[None, str, TakeoffTiming | None]:
    """The smallest H_pt in [low, high] [m] (to CLEARANCE_RESOLUTION) for which
    ``attempt(H_pt)`` -> (plan, timing) is accepted: high first (if that fails, its answer
    is the reason), then bisection (a higher jump flies longer and higher, so clears at
    least as well). Returns (H_pt, plan, timing) or (None, reason, timing or None)."""

    def run(h: float):
        outcome = attempt(h)
        if isinstance(outcome, str):
            return None, outcome, None
        plan, timing = outcome
        return (plan, timing.reason, timing) if timing.accepted else (None, timing.reason, timing)

    plan, reason, timing = run(high)
    if plan is None:
        return None, reason, timing
    best = (high, plan, timing)
    if low >= high:
        return best
    plan, _, timing = run(low)
    if plan is not None:
        return low, plan, timing
    lo, hi = low, high
    while hi - lo > CLEARANCE_RESOLUTION:
        middle = 0.5 * (lo + hi)
        plan, _, timing = run(middle)
        if plan is not None:
            hi, best = middle, (middle, plan, timing)
        else:
            lo = middle
    return best
