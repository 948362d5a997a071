"""Robustness battery: the in-process loop under turns, pushes, payloads, sensor noise,
low friction, latency, boxes and repeated jumps, judged from ground truth.

Each :class:`Case` is a SimConfig / ControllerConfig change (``dataclasses.replace``),
a script of timed events (:class:`Velocity`, :class:`Jump`, :class:`BoxJump`,
:class:`Push`, :class:`Payload`), a duration and a judge. :func:`run_case` plays it in
an :class:`~wheelleg_eval.in_process_loop.InProcessLoop` (deterministic, no DDS; the
loop is used as it is: the events go in through its ``on_tick`` callback, the latency
through a proxy around ``loop.controller``) and records the SIMULATOR's state each tick:
torso pose and velocity, wheel axles, contacts with the boxes. Nothing is judged from the
controller's estimate. :func:`run_battery` runs cases in parallel processes (each loop
has its own PyBullet client); :func:`format_table` prints the figures.

Common to every case, a fall (:func:`fall_time`): |roll| or |pitch| above
``metrics.FALL_PITCH`` (0.8 rad) or the torso CoM below ``metrics.fall_height`` of the robot
(0.45 m on the default robot: hips 0.2 L above the axles),
the definition of the run metrics (metrics.py) with roll added. A run stops 0.5 s after a
fall.

No rclpy: a core module, like in_process_loop.py and metrics.py.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import functools
import math
import time
import traceback
from collections import deque
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any, Callable, Sequence, Union

import numpy as np

from wheelleg_description.robot_model import RobotModel
from wheelleg_common.reference import Phase
from wheelleg_common.rotations import quat_to_matrix, quat_to_rpy
from wheelleg_common.scenario import Scenario
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig, load_scenario
from wheelleg_eval.metrics import FALL_HEIGHT, FALL_PITCH, fall_height
from wheelleg_control.whole_body_controller import WholeBodyController
from wheelleg_planner.planner import JumpPlanner, JumpRequest
from wheelleg_description.files import urdf_path

#: A tilt (|roll| or |pitch|) above this is a fall [rad] (metrics.FALL_PITCH).
FALL_TILT = FALL_PITCH
#: A run goes on this long after a fall, then stops [s].
AFTER_FALL = 0.5
#: Time between the settled speed and a scripted disturbance or jump [s].
SETTLE = 0.5

# -- the script ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Velocity:
    """cmd_vel at t [s]: forward speed [m/s], yaw rate [rad/s]."""

    t: float
    speed: float
    yaw_rate: float = 0.0


@dataclass(frozen=True)
class Jump:
    """A jump at once at t [s], wheel clearance H_pt = ``height`` [m]."""

    t: float
    height: float


@dataclass(frozen=True)
class BoxJump:
    """At t [s], a jump timed by the planner (has_distance) over box ``box`` of the world
    (SimConfig.obstacle_*): its top and depth as they are, the distance from the wheels'
    contact points (below the axles, ground truth at t) to its near edge."""

    t: float
    box: int = 0


@dataclass(frozen=True)
class Push:
    """A force [N] (world frame) on the torso CoM from t [s] for ``duration`` [s]. With
    ``after_touchdown`` = j > 0, t counts from the planned touchdown of the run's j-th
    accepted jump."""

    t: float
    force: tuple[float, float, float]
    duration: float
    after_touchdown: int = 0


@dataclass(frozen=True)
class Payload:
    """From t [s] on, a payload of ``mass`` [kg] at ``offset`` [m] (torso frame, from the
    torso CoM) that the controller is not told of (SimWorld.set_payload)."""

    t: float
    mass: float
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


Event = Union[Velocity, Jump, BoxJump, Push, Payload]


# -- results ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Figure:
    """One measured figure: ``value`` in ``unit``; ``limit`` says what passes ('' for a
    figure that is only reported); ``ok`` None when not judged."""

    name: str
    value: Any  # float, or a short text (e.g. "no" for the fall)
    unit: str = ""
    limit: str = ""
    ok: bool | None = None

    def text(self) -> str:
        value = self.value
        if isinstance(value, float):
            value = f"{value:.3g}" if 0.0 < abs(value) < 1e-3 else f"{value:.3f}"
        return f"{value} {self.unit}".strip()


#: Case outcomes. REJECTED: the planner declined a box jump (its reason in the notes):
#: nothing to judge, not a failure. ERROR: the case raised (counts as a failure).
PASS, FAIL, REJECTED, ERROR = "pass", "FAIL", "rejected", "ERROR"


@dataclass(frozen=True)
class CaseResult:
    name: str
    status: str  # PASS, FAIL, REJECTED or ERROR
    figures: tuple[Figure, ...]
    notes: tuple[str, ...]  # the planner's answers, the setup actually used, errors
    sim_time: float  # [s] simulated
    wall_time: float  # [s]

    @property
    def failed(self) -> bool:
        return self.status in (FAIL, ERROR)


# -- the record of a run ---------------------------------------------------------------------


@dataclass(frozen=True)
class JumpRecord:
    """A jump command and the planner's answer; plan times [s] (NaN when rejected)."""

    t: float
    asked: float  # the H_pt asked [m]; for a box: the box's top [m]
    accepted: bool
    reason: str
    h_pt: float = math.nan  # the planned wheel clearance [m]
    takeoff: float = math.nan
    liftoff: float = math.nan
    touchdown: float = math.nan
    end: float = math.nan
    distance: float = math.nan  # to the box's near edge at t [m] (BoxJump)
    label: str = "jump"  # what was asked, for the notes


@dataclass(frozen=True)
class Box:
    """A box of the world: near edge x0 [m], depth (x), width (y, centred on 0), height."""

    x0: float
    depth: float
    width: float
    height: float


@dataclass
class Run:
    """Ground truth of one played case, one row per control tick (the state the
    controller was given at t), and what the planner answered."""

    t: np.ndarray
    position: np.ndarray  # torso CoM, world [m] (N x 3)
    rpy: np.ndarray  # roll, pitch, yaw [rad] (N x 3)
    quaternion: np.ndarray  # torso orientation (x, y, z, w), world <- torso (N x 4)
    yaw_rate: np.ndarray  # torso angular velocity about world z [rad/s]
    speed: np.ndarray  # torso CoM velocity along the heading [m/s]
    wheel_centers: np.ndarray  # axles (left, right) in the world [m] (N x 2 x 3)
    box_contacts_wheel: np.ndarray  # touching points wheel-box in the step after t [-]
    box_contacts_other: np.ndarray  # ... any other robot link with a box
    ref_speed: np.ndarray  # planner reference [m/s]
    ref_yaw_rate: np.ndarray  # [rad/s]
    ref_height: np.ndarray  # [m]
    ref_phase: np.ndarray  # Phase
    velocity: list[tuple[float, float, float, bool, str]]  # (t, speed, yaw rate, ok, reason)
    jumps: list[JumpRecord]
    boxes: tuple[Box, ...]
    wheel_radius: float  # [m]
    duration: float  # scripted [s]
    world_friction: float
    controller_friction: float | None
    stopped: str = ""  # why the run ended before ``duration`` ('' if it did not)
    setup: tuple[str, ...] = ()  # how the loop was set up beyond the case's configs
    fall_height: float = FALL_HEIGHT  # the robot's (metrics.fall_height) [m]

    @property
    def z(self) -> np.ndarray:
        return self.position[:, 2]

    @property
    def roll(self) -> np.ndarray:
        return self.rpy[:, 0]

    @property
    def pitch(self) -> np.ndarray:
        return self.rpy[:, 1]

    @property
    def wheel_bottom(self) -> np.ndarray:
        """The lowest wheel point above the ground: lower axle z - R [m] (flat ground)."""
        return np.min(self.wheel_centers[:, :, 2], axis=1) - self.wheel_radius

    def accepted_jumps(self) -> list[JumpRecord]:
        return [j for j in self.jumps if j.accepted]


# -- judging: pure functions of time series ---------------------------------------------------


def fall_time(t: np.ndarray, z: np.ndarray, roll: np.ndarray, pitch: np.ndarray,
              height: float = FALL_HEIGHT) -> float | None:
    """First time [s] with |roll| or |pitch| > FALL_TILT or z < ``height`` (the robot's
    metrics.fall_height; default the default robot's FALL_HEIGHT); None if none."""
    fallen = np.flatnonzero((np.abs(roll) > FALL_TILT) | (np.abs(pitch) > FALL_TILT)
                            | (z < height))
    return float(t[fallen[0]]) if fallen.size else None


def axle_split(wheel_centers: np.ndarray, quaternion: np.ndarray) -> np.ndarray:
    """x of the right axle minus x of the left axle in the torso frame [m], per row
    (legs scissoring: one wheel ahead of the other). ``wheel_centers`` N x 2 x 3
    (left, right), ``quaternion`` N x 4 (x, y, z, w), world <- torso."""
    out = np.empty(len(quaternion))
    for i, (centers, q) in enumerate(zip(wheel_centers, quaternion)):
        out[i] = (quat_to_matrix(q).T @ (centers[1] - centers[0]))[0]
    return out


def window(t: np.ndarray, start: float, end: float = math.inf) -> np.ndarray:
    """Mask of start <= t < end."""
    return (t >= start) & (t < end)


def window_mean(t: np.ndarray, values: np.ndarray, start: float, end: float = math.inf) -> float:
    """Mean of ``values`` over start <= t < end (NaN if empty)."""
    chosen = values[window(t, start, end)]
    return float(np.mean(chosen)) if chosen.size else math.nan


def max_abs(values: np.ndarray) -> float:
    """max |values| (NaN if empty)."""
    return float(np.max(np.abs(values))) if values.size else math.nan


def box_gaps(wheel_centers: np.ndarray, radius: float, box: Box) -> np.ndarray:
    """Vertical gap [m] between each wheel (a disc of ``radius`` in the x-z plane) and
    the box's top, N x 2 (left, right); NaN where the disc is not above the box.

    Over the box (axle x within [x0, x0 + depth], y within the width) the gap is
    axle z - R - top; with the axle within R outside an edge, the disc's lowest point
    over the box is at the edge: axle z - sqrt(R^2 - dx^2) - top (dx the axle's distance
    from the edge). A negative gap is an overlap: the wheel is in the box."""
    x, y, z = wheel_centers[..., 0], wheel_centers[..., 1], wheel_centers[..., 2]
    dx = np.maximum.reduce([box.x0 - x, np.zeros_like(x), x - (box.x0 + box.depth)])
    near = (dx < radius) & (np.abs(y) <= box.width / 2.0)
    lowest = z - np.sqrt(np.clip(radius ** 2 - dx ** 2, 0.0, None))
    return np.where(near, lowest - box.height, np.nan)


def tilt_recovery(t: np.ndarray, angle: np.ndarray, baseline: tuple[float, float],
                  disturbed: tuple[float, float], settle: float
                  ) -> tuple[float, float, float]:
    """(baseline [rad], peak |angle - baseline| over the disturbance and the ``settle``
    s after it, max |angle - baseline| from then on) for an angle series. The baseline
    is the median over the ``baseline`` window (start, end) [s]; ``disturbed`` the
    (start, end) of the disturbance [s]."""
    before = angle[window(t, *baseline)]
    base = float(np.median(before)) if before.size else math.nan
    start, end = disturbed
    peak = max_abs(angle[window(t, start, end + settle)] - base)
    after = max_abs(angle[window(t, end + settle)] - base)
    return base, peak, after


def not_growing(values: Sequence[float], ratio: float, floor: float
                ) -> tuple[float, float, bool]:
    """(mean of the first third, mean of the last third, ok) of a per-jump sequence:
    ok when the last third's mean <= ratio x the first third's + floor (a sequence that
    does not grow from jump to jump beyond noise of size ``floor``). At least 3 values."""
    values = np.asarray(values, dtype=float)
    if values.size < 3 or not np.all(np.isfinite(values)):
        return math.nan, math.nan, False
    third = max(values.size // 3, 1)
    first, last = float(np.mean(values[:third])), float(np.mean(values[-third:]))
    return first, last, last <= ratio * first + floor


def flight_clearance(run: Run, jump: JumpRecord) -> float:
    """Highest lowest-wheel point above the ground [m] from the planned liftoff to the
    planned touchdown of ``jump`` (ground truth, flat ground)."""
    chosen = window(run.t, jump.liftoff, jump.touchdown)
    return float(np.max(run.wheel_bottom[chosen])) if chosen.any() else math.nan


def lateral_drift(run: Run, start: float, end: float) -> float:
    """Torso displacement [m] sideways (left +) of the heading at ``start``, from start to
    end (ground truth)."""
    i = int(np.searchsorted(run.t, start))
    j = min(int(np.searchsorted(run.t, end)), len(run.t) - 1)
    if i >= len(run.t) or j <= i:
        return math.nan
    yaw = run.rpy[i, 2]
    d = run.position[j, :2] - run.position[i, :2]
    return float(-math.sin(yaw) * d[0] + math.cos(yaw) * d[1])


# -- judges: a Run -> figures -----------------------------------------------------------------


def _fall_figures(run: Run) -> list[Figure]:
    fell = fall_time(run.t, run.z, run.roll, run.pitch, run.fall_height)
    return [
        Figure("fall", "no" if fell is None else f"at {fell:.2f}", "" if fell is None else "s",
               f"|roll|, |pitch| <= {FALL_TILT} rad, z >= {run.fall_height:g} m",
               fell is None),
        Figure("max |roll| / |pitch|", f"{max_abs(run.roll):.3f} / {max_abs(run.pitch):.3f}",
               "rad"),
    ]


def _jumps_figure(run: Run, expected: int) -> Figure:
    accepted = len(run.accepted_jumps())
    return Figure("jumps accepted", f"{accepted} of {expected}", "", f"{expected}",
                  accepted == expected)


def _rejections(run: Run) -> list[str]:
    return [f"t = {j.t:.2f} s: {j.label} rejected: {j.reason}"
            for j in run.jumps if not j.accepted]


def judge_turning(run: Run, speed: float, yaw_rate: float, steady: float,
                  tolerance: float, floor: float, scissor: float) -> list[Figure]:
    """Steady yaw rate (ground truth, world z), mean over the last ``steady`` s, within
    ``tolerance`` x |reference| (at least ``floor``) of the planner's reference there;
    when the planner clamped the command (reference != command), it must have said so.
    |axle split| < ``scissor`` over the whole run."""
    figures = _fall_figures(run)
    start = run.duration - steady
    ref_w = window_mean(run.t, run.ref_yaw_rate, start)
    ref_v = window_mean(run.t, run.ref_speed, start)
    clamped = abs(ref_w - yaw_rate) > 1e-6 or abs(ref_v - speed) > 1e-6
    if clamped:  # the reason itself is in the case's notes
        reason = any(r for *_, r in run.velocity)
        figures.append(Figure("planner clamp (reason in the notes)",
                              f"to {ref_v:.3f} m/s, {ref_w:.3f} rad/s", "",
                              "a reason given", reason))
    band = max(tolerance * abs(ref_w), floor)
    measured = window_mean(run.t, run.yaw_rate, start)
    figures.append(Figure("steady yaw rate", measured, "rad/s",
                          f"{ref_w:.3f} +- {band:.3f} rad/s", abs(measured - ref_w) <= band))
    figures.append(Figure("steady speed", window_mean(run.t, run.speed, start), "m/s",
                          f"(ref {ref_v:.3f}, not judged)"))
    split = max_abs(axle_split(run.wheel_centers, run.quaternion))
    figures.append(Figure("max |axle x split|", split * 1e3, "mm", f"< {scissor * 1e3:.0f} mm",
                          split < scissor))
    return figures


def judge_jump_attitude(run: Run, jumps: int, tilt: float) -> list[Figure]:
    """The jumps accepted; from the first planned touchdown on |roll|, |pitch| < tilt."""
    figures = _fall_figures(run) + [_jumps_figure(run, jumps)]
    accepted = run.accepted_jumps()
    if accepted:
        after = window(run.t, accepted[0].touchdown)
        roll, pitch = max_abs(run.roll[after]), max_abs(run.pitch[after])
        figures.append(Figure("max |roll| after landing", roll, "rad", f"< {tilt} rad",
                              roll < tilt))
        figures.append(Figure("max |pitch| after landing", pitch, "rad", f"< {tilt} rad",
                              pitch < tilt))
        figures.append(Figure("wheel clearance", flight_clearance(run, accepted[0]), "m",
                              f"(asked {accepted[0].h_pt:.2f}, not judged)"))
    return figures


def judge_push(run: Run, push: Push, settle: float, tolerance: float) -> list[Figure]:
    """Roll and pitch back within ``tolerance`` of their values before the push (median of
    the SETTLE s before it, or before the takeoff when the push follows a landing) from
    ``settle`` s after the push's end to the end of the run."""
    figures = _fall_figures(run)
    start = push.t
    baseline_end = push.t
    if push.after_touchdown:
        accepted = run.accepted_jumps()
        figures.append(_jumps_figure(run, push.after_touchdown))
        if len(accepted) < push.after_touchdown:
            return figures
        jump = accepted[push.after_touchdown - 1]
        start = jump.touchdown + push.t
        baseline_end = jump.takeoff
    disturbed = (start, start + push.duration)
    baseline = (baseline_end - SETTLE, baseline_end)
    for name, angle in (("roll", run.roll), ("pitch", run.pitch)):
        base, peak, after = tilt_recovery(run.t, angle, baseline, disturbed, settle)
        figures.append(Figure(f"peak |{name} - before|", peak, "rad",
                              f"(before {base:.3f} rad, not judged)"))
        figures.append(Figure(f"|{name} - before| from {settle:g} s after", after, "rad",
                              f"<= {tolerance} rad", after <= tolerance))
    error = max_abs((run.speed - run.ref_speed)[window(run.t, disturbed[1] + settle)])
    figures.append(Figure(f"|speed error| from {settle:g} s after", error, "m/s",
                          "(not judged)"))
    return figures


def judge_clearance(run: Run, jumps: int, ratio: float) -> list[Figure]:
    """Every jump accepted and its wheel clearance (ground truth) >= ratio x H_pt."""
    figures = _fall_figures(run)
    if jumps:
        figures.append(_jumps_figure(run, jumps))
    for i, jump in enumerate(run.accepted_jumps()):
        got = flight_clearance(run, jump)
        figures.append(Figure(f"wheel clearance, jump {i + 1}", got, "m",
                              f">= {ratio} x {jump.h_pt:.2f} m" if ratio else
                              f"(asked {jump.h_pt:.2f} m, not judged)",
                              got >= ratio * jump.h_pt if ratio else None))
    stance = window(run.t, run.duration - 1.0) & (run.ref_phase == int(Phase.STANCE))
    if stance.any():
        figures.append(Figure("torso z - ref, last 1 s", float(np.mean(
            (run.z - run.ref_height)[stance])) * 1e3, "mm", "(not judged)"))
    return figures


def judge_friction(run: Run, jumps: int) -> list[Figure]:
    """No fall (judge_clearance, not judged), and the friction the controller used."""
    figures = judge_clearance(run, jumps, 0.0)
    used = "not a ControllerConfig field" if run.controller_friction is None \
        else f"{run.controller_friction:g}"
    figures.append(Figure("friction world / controller", f"{run.world_friction:g} / {used}",
                          "", "(setup)"))
    return figures


def judge_box(run: Run, margin: float) -> list[Figure]:
    """Clearance of both wheels over the box (box_gaps, ground truth) >= ``margin``, no
    contact point between the robot and the box."""
    figures = _fall_figures(run)
    jump = run.jumps[0] if run.jumps else None
    if jump is None or not jump.accepted:
        return figures
    box = run.boxes[0]
    gaps = box_gaps(run.wheel_centers, run.wheel_radius, box)
    gap = float(np.nanmin(gaps)) if np.any(np.isfinite(gaps)) else math.nan
    figures.append(Figure("min wheel gap over the box", gap * 1e3, "mm",
                          f">= {margin * 1e3:.0f} mm", gap >= margin))
    wheel, other = int(np.sum(run.box_contacts_wheel)), int(np.sum(run.box_contacts_other))
    figures.append(Figure("box contact ticks, wheels / other links", f"{wheel} / {other}", "",
                          "0 / 0", wheel == 0 and other == 0))
    speed = run.velocity[0][1] if run.velocity else math.nan
    figures.append(Figure("speed; planned H_pt, distance, delay",
                          f"{speed:g} m/s; {jump.h_pt:.3f} m, {jump.distance:.3f} m, "
                          f"{jump.takeoff - jump.t:.3f} s", "", "(planner)"))
    figures.append(Figure("wheel clearance (flat-ground apex)", flight_clearance(run, jump), "m",
                          "(not judged)"))
    return figures


def judge_repeated(run: Run, jumps: int, spacing: float, ratio: float, roll_floor: float,
                   drift_floor: float) -> list[Figure]:
    """All jumps accepted; per jump (takeoff to takeoff + spacing) the peak |roll| and the
    |lateral drift| do not grow: last third's mean <= ratio x first third's + floor."""
    figures = _fall_figures(run) + [_jumps_figure(run, jumps)]
    accepted = run.accepted_jumps()
    if len(accepted) < 3:
        return figures
    peaks, drifts = [], []
    for jump in accepted:
        chosen = window(run.t, jump.takeoff, jump.takeoff + spacing)
        peaks.append(max_abs(run.roll[chosen]))
        drifts.append(abs(lateral_drift(run, jump.takeoff, jump.takeoff + spacing)))
    for name, values, unit, scale, floor in (
            ("peak |roll| per jump", peaks, "mrad", 1e3, roll_floor),
            ("|lateral drift| per jump", drifts, "mm", 1e3, drift_floor)):
        first, last, ok = not_growing(values, ratio, floor)
        figures.append(Figure(f"{name}, first / last 3", f"{first * scale:.3g} / "
                              f"{last * scale:.3g}", unit,
                              f"last <= {ratio:g} x first + {floor * scale:g}", ok))
    figures.append(Figure("yaw at the end", float(run.rpy[-1, 2]), "rad", "(not judged)"))
    figures.append(Figure("y at the end", float(run.position[-1, 1]) * 1e3, "mm",
                          "(not judged)"))
    return figures


def judge_landing_speed(run: Run, after: float, tolerance: float) -> list[Figure]:
    """The jump accepted; from ``after`` s after the planned touchdown to the end,
    |speed - reference| <= tolerance (ground-truth speed along the heading)."""
    figures = _fall_figures(run) + [_jumps_figure(run, 1)]
    accepted = run.accepted_jumps()
    if accepted:
        chosen = window(run.t, accepted[0].touchdown + after)
        error = max_abs((run.speed - run.ref_speed)[chosen])
        figures.append(Figure(f"|speed - ref| from {after:g} s after touchdown", error, "m/s",
                              f"<= {tolerance} m/s", error <= tolerance))
        figures.append(Figure("wheel clearance", flight_clearance(run, accepted[0]), "m",
                              f"(asked {accepted[0].h_pt:.2f}, not judged)"))
    return figures


# -- cases ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """One robustness case. ``sim`` / ``controller``: (field, value) pairs given to
    dataclasses.replace on the loop's SimConfig / ControllerConfig; ``latency_ticks``: the
    torques of tick k act at tick k + latency_ticks (:class:`DelayedController`);
    ``late_commands``: (compute base [s], exponential tail mean [s], seed) of
    :class:`LateCommands`, a controller slower than the period in a free-running graph."""

    name: str
    group: str
    description: str  # what is done and what passes, with where the thresholds come from
    duration: float  # [s]
    script: tuple[Event, ...]
    judge: Callable[[Run], list[Figure]]
    sim: tuple[tuple[str, Any], ...] = ()
    controller: tuple[tuple[str, Any], ...] = ()
    latency_ticks: int = 0
    late_commands: tuple[float, float, int] = ()
    fast: bool = False  # in the fast subset (the test suite)
    notes: tuple[str, ...] = ()  # set up by ``prepare``: what it chose and why
    # Makes the case to play from the loop's config (called by run_case), e.g. a box
    # case's speed and box position; None: the case is played as it is.
    prepare: Callable[[Case, LoopConfig], Case] | None = None


def _planner(config: LoopConfig) -> JumpPlanner:
    """A planner as the in-process loop makes it, for asking it things beforehand."""
    return JumpPlanner(config.planner, RobotModel.from_file(config.urdf))


def _ramp_time(speed: float, config: LoopConfig) -> float:
    """When the planner's reference reaches ``speed`` [s] after 0 -> speed at t = 0
    (sampled every 1 ms, to 20 s)."""
    planner = _planner(config)
    planner.set_velocity_command(speed, 0.0, 0.0)
    for t in np.arange(0.0, 20.0, 1e-3):
        sample = planner.reference.sample(float(t))
        if abs(sample.forward_speed - speed) < 1e-9 and sample.forward_acceleration == 0.0:
            return float(t)
    raise ValueError(f"the planner's speed reference does not reach {speed} m/s in 20 s")


def _paper_script() -> tuple[tuple[Event, ...], float]:
    """config/scenario.yaml (the paper's §4.1: 0 -> 2 m/s, 0.45 m jumps at 3.35, 5.85 s)."""
    s: Scenario = load_scenario()
    clearances = getattr(s, "jump_clearances", None)  # H_pt [m] (before: jump_heights)
    clearances = s.jump_heights if clearances is None else clearances
    script = [Velocity(t, v) for t, v in zip(s.speed_command_times, s.speed_commands)]
    script += [Jump(t, h) for t, h in zip(s.jump_times, clearances)]
    return tuple(script), s.duration


def _axle_travel(speed: float, t: float, config: LoopConfig) -> float:
    """Distance the reference speed covers from 0 to t [s] after a 0 -> speed command."""
    planner = _planner(config)
    planner.set_velocity_command(speed, 0.0, 0.0)
    times = np.arange(0.0, t, 1e-3)
    return float(np.sum([planner.reference.sample(x).forward_speed for x in times]) * 1e-3)


#: Box cases: the speeds tried, slowest first [m/s] (planner max_jump_speed: 2.5).
BOX_SPEEDS = (0.5, 1.0, 1.5, 2.0, 2.5)
#: Box cases: the box's near edge ahead of the wheels when the jump is commanded [m].
BOX_LEAD = 1.5


def _prepare_box(case: Case, config: LoopConfig, height: float, depth: float) -> Case:
    """The box case at the slowest of BOX_SPEEDS whose timed jump a planner of its own
    accepts (the fastest if none does): the box placed BOX_LEAD ahead of where the
    reference's travel puts the wheels at the command."""
    notes: list[str] = []
    rejected: list[tuple[list[float], str]] = []  # (speeds, reason), same reasons merged
    for speed in BOX_SPEEDS:
        t_cmd = _ramp_time(speed, config) + SETTLE
        planner = _planner(config)
        planner.set_velocity_command(speed, 0.0, 0.0)
        decision = planner.request_jump(jump_request(config.planner, top=height,
                                                     distance=BOX_LEAD, depth=depth), t_cmd)
        if decision.accepted:
            notes.append(f"run at {speed:g} m/s: the slowest the planner accepts")
            break
        if speed == BOX_SPEEDS[-1]:
            break  # the last one's answer is the run's own
        if rejected and rejected[-1][1] == decision.reason:
            rejected[-1][0].append(speed)
        else:
            rejected.append(([speed], decision.reason))
    notes[:0] = [f"at {', '.join(f'{v:g}' for v in speeds)} m/s the planner rejects: {reason}"
                 for speeds, reason in rejected]
    x0 = config.sim.initial_wheel_x + _axle_travel(speed, t_cmd, config) + BOX_LEAD
    return dataclasses.replace(
        case, duration=t_cmd + BOX_LEAD / speed + 2.5,
        script=(Velocity(0.0, speed), BoxJump(t_cmd, 0)),
        sim=(("obstacle_x", (x0,)), ("obstacle_depth", (depth,)), ("obstacle_width", (1.0,)),
             ("obstacle_height", (height,))),
        notes=tuple(notes), prepare=None)


@functools.lru_cache(maxsize=1)
def all_cases() -> tuple[Case, ...]:
    """The battery, in table order (built from the project's config files and URDF)."""
    config = LoopConfig.from_files()
    geometry = RobotModel.from_urdf(urdf_path().read_text())
    paper, paper_duration = _paper_script()
    cases: list[Case] = []

    # turning ------------------------------------------------------------------------------
    for speed in (0.0, 1.0, 2.0):
        for yaw_rate in (0.0, 0.5, 1.0):
            duration = max(_ramp_time(speed, config), 1.0) + 2.0 + SETTLE
            cases.append(Case(
                f"turn_v{speed:g}_w{yaw_rate:g}", "turning",
                f"cmd_vel {speed:g} m/s, {yaw_rate:g} rad/s at t = 0 for {duration:.1f} s. "
                "Pass: no fall; steady yaw rate (ground truth about world z, mean of the "
                "last 1.5 s) within 10 % of the planner's reference (the command, or what "
                "the planner clamped it to, e.g. for lateral acceleration, and then with "
                "the clamp's reason given), at least +-0.02 rad/s for 0 rad/s; the legs do "
                "not scissor: |x_right_axle - x_left_axle| in the torso frame < 5 cm "
                "(issue 8).",
                duration, (Velocity(0.0, speed, yaw_rate),),
                functools.partial(judge_turning, speed=speed, yaw_rate=yaw_rate, steady=1.5,
                                  tolerance=0.10, floor=0.02, scissor=0.05),
                fast=(speed, yaw_rate) == (1.0, 0.5)))

    # jump while turning -------------------------------------------------------------------
    t_jump = _ramp_time(1.5, config) + 1.0
    cases.append(Case(
        "jump_turning", "jump while turning",
        f"1.5 m/s, 0.5 rad/s from t = 0; a 0.35 m jump at {t_jump:.2f} s (1 s after the "
        "speed ramp). Pass: accepted, no fall, |roll| and |pitch| < 0.3 rad from the "
        "planned touchdown to the end (ground truth; the turn's lean, atan(v w / g) = "
        "0.076 rad, included).",
        t_jump + 2.5, (Velocity(0.0, 1.5, 0.5), Jump(t_jump, 0.35)),
        functools.partial(judge_jump_attitude, jumps=1, tilt=0.3)))

    # pushes -------------------------------------------------------------------------------
    t_push = _ramp_time(1.5, config) + 1.5
    push_text = ("Pass: no fall; roll AND pitch (ground truth) back within 0.05 rad of their "
                 "values before the push (median of the 0.5 s before) from 1 s after the "
                 "push's end to the end of the run (issue 8).")
    for label, force in (("lateral_+y", (0.0, 50.0, 0.0)), ("lateral_-y", (0.0, -50.0, 0.0)),
                         ("longitudinal_+x", (50.0, 0.0, 0.0)),
                         ("longitudinal_-x", (-50.0, 0.0, 0.0))):
        push = Push(t_push, force, 0.2)
        cases.append(Case(
            f"push_{label}", "pushes",
            f"Cruising at 1.5 m/s, a {force} N push (world frame, at the torso CoM) for "
            f"0.2 s from t = {t_push:.2f} s (10 N s, 0.2 m/s on the 51 kg robot). "
            + push_text,
            t_push + 0.2 + 1.0 + 1.0, (Velocity(0.0, 1.5), push),
            functools.partial(judge_push, push=push, settle=1.0, tolerance=0.05),
            fast=label == "lateral_+y"))
    t_jump = _ramp_time(1.5, config) + 1.0
    push = Push(0.05, (0.0, 50.0, 0.0), 0.2, after_touchdown=1)
    cases.append(Case(
        "push_after_landing", "pushes",
        f"Cruising at 1.5 m/s, a 0.35 m jump at {t_jump:.2f} s; a (0, 50, 0) N push for "
        "0.2 s from 0.05 s after its planned touchdown (in the buffer). Pass: accepted, "
        "no fall; roll and pitch back within 0.05 rad of their values before the jump "
        "(median of the 0.5 s before the takeoff) from 1 s after the push's end.",
        t_jump + 3.0, (Velocity(0.0, 1.5), Jump(t_jump, 0.35), push),
        functools.partial(judge_push, push=push, settle=1.0, tolerance=0.05)))

    # payload ------------------------------------------------------------------------------
    extra = round(0.2 * geometry.torso_mass, 3)
    for mass in (extra, -extra):
        tag = f"{mass:+g}kg"
        payload = Payload(0.0, mass)
        common = (f"A payload of {mass:+g} kg (20 % of the {geometry.torso_mass:g} kg torso, "
                  "at its CoM: SimWorld.set_payload; the controller keeps the URDF's "
                  "mass) from t = 0; ")
        cases.append(Case(
            f"payload_{tag}_stand", "payload", common + "standing 4 s. Pass: no fall.",
            4.0, (payload,), functools.partial(judge_clearance, jumps=0, ratio=0.9)))
        cruise = _ramp_time(2.0, config) + 3.0
        cases.append(Case(
            f"payload_{tag}_cruise", "payload",
            common + f"0 -> 2 m/s, {cruise:.1f} s. Pass: no fall.",
            cruise, (payload, Velocity(0.0, 2.0)),
            functools.partial(judge_clearance, jumps=0, ratio=0.9)))
        cases.append(Case(
            f"payload_{tag}_jump", "payload",
            common + "the paper scenario (config/scenario.yaml: 0 -> 2 m/s, 0.45 m H_pt "
            "jumps at 3.35 and 5.85 s). Pass: both accepted, no fall, wheel clearance "
            "(ground truth: highest lowest-wheel point between the planned liftoff and "
            "touchdown) >= 0.9 x the asked 0.45 m (issue 8).",
            paper_duration, (payload,) + paper,
            functools.partial(judge_clearance, jumps=2, ratio=0.9)))

    # IMU noise ----------------------------------------------------------------------------
    for seed in range(5):
        cases.append(Case(
            f"imu_bmi088_seed{seed}", "IMU noise",
            f"The realistic IMU preset (config/sim.yaml imu_noise_model 'bmi088': Bosch "
            f"BMI088 data sheet noise, turn-on biases, bias walk, a 1 s AHRS), noise_seed "
            f"{seed}, on the paper scenario. Pass: no fall (clearances reported).",
            paper_duration, paper,
            functools.partial(judge_clearance, jumps=2, ratio=0.0),
            sim=(("imu_noise_model", "bmi088"), ("noise_seed", seed)),
            fast=seed == 0))

    # low friction -------------------------------------------------------------------------
    cases.append(Case(
        "friction_0.5", "low friction",
        "ground_friction 0.5 in the world AND in the controller (ControllerConfig."
        "ground_friction: its QP's friction cone), the paper scenario. Pass: no fall.",
        paper_duration, paper, functools.partial(judge_friction, jumps=2),
        sim=(("ground_friction", 0.5),), controller=(("ground_friction", 0.5),), fast=True))
    cases.append(Case(
        "friction_0.5_world_only", "low friction",
        "ground_friction 0.5 in the world only (the controller not told: its default, the "
        "world's usual 1.0), the paper scenario. Reported. Pass: no fall.",
        paper_duration, paper, functools.partial(judge_friction, jumps=2),
        sim=(("ground_friction", 0.5),)))

    # latency ------------------------------------------------------------------------------
    cases.append(Case(
        "latency_1tick", "latency",
        "The torques computed at tick k are applied at tick k + 1 (2 ms later: a proxy "
        "around loop.controller), the paper scenario. Pass: no fall (clearances "
        "reported).",
        paper_duration, paper, functools.partial(judge_clearance, jumps=2, ratio=0.0),
        latency_ticks=1, fast=True))
    cases.append(Case(
        "late_commands", "latency",
        "A free-running graph on a machine too slow for the 2 ms period (LateCommands "
        "around loop.controller): each state costs the controller 1.4 ms + an exponential "
        "0.6 ms (seed 1), it skips the states it has no time for, and each period the "
        "newest command that has arrived applies: 45 % of the periods fresh, commands up "
        "to 5 periods old (measured over DDS with start.sh --free-running on a busy 2-core "
        "machine: 52-80 % fresh, up to 6), the paper scenario. Pass: no fall (clearances "
        "reported).",
        paper_duration, paper, functools.partial(judge_clearance, jumps=2, ratio=0.0),
        late_commands=(1.4e-3, 0.6e-3, 1), fast=True))

    # boxes --------------------------------------------------------------------------------
    for height in (0.25, 0.30, 0.35, 0.40, 0.45):
        for depth in (0.1, 0.2, 0.3):
            cases.append(Case(
                f"box_h{height:.2f}_d{depth:.1f}", "boxes",
                f"A box {height:.2f} m high, {depth:.1f} m deep, 1 m wide, its near edge "
                f"{BOX_LEAD:g} m ahead of the wheels when the jump is commanded, "
                f"{SETTLE:g} s after the speed ramp; a jump timed by the planner "
                "(has_distance, the distance from ground truth) at the slowest of "
                f"{', '.join(f'{v:g}' for v in BOX_SPEEDS)} m/s the planner accepts (asked "
                "beforehand on a planner of its own; the slower speeds' rejections noted; "
                "none: 'rejected'). Pass: no fall, the lowest wheel point over the box "
                "(ground truth, the disc's geometry within R of the edges) >= 3 cm above "
                "its top, no contact (normal force > 0 or penetration) between the robot "
                "and the box (issue 8).",
                0.0, (), functools.partial(judge_box, margin=0.03),
                prepare=functools.partial(_prepare_box, height=height, depth=depth),
                fast=(height, depth) == (0.30, 0.1)))

    # repeated jumps -----------------------------------------------------------------------
    first = _ramp_time(1.5, config) + SETTLE
    jumps = tuple(Jump(first + 1.5 * i, 0.35) for i in range(10))
    cases.append(Case(
        "jumps_10x0.35", "repeated jumps",
        f"Cruising at 1.5 m/s, ten 0.35 m jumps 1.5 s apart from t = {first:.2f} s. Pass: "
        "all accepted, no fall; left/right asymmetry not growing: per jump (takeoff + "
        "1.5 s) the peak |roll| and the |lateral drift| (ground truth), mean of the last 3 "
        "<= 1.5 x mean of the first 3 + 10 mrad / + 10 mm.",
        jumps[-1].t + 2.0, (Velocity(0.0, 1.5),) + jumps,
        functools.partial(judge_repeated, jumps=10, spacing=1.5, ratio=1.5,
                          roll_floor=0.01, drift_floor=0.01)))

    cases.append(Case(
        "jumps_10x0.35_asymmetric", "repeated jumps",
        f"As jumps_10x0.35 with a left/right asymmetry the controller is not told of: 1 kg "
        f"0.1 m left of the torso CoM (SimWorld.set_payload; the world is otherwise exactly "
        f"symmetric, so round-off alone seeds nothing measurable). On main before issue 8 a "
        f"round-off asymmetry grew ~3.8x per jump. Pass: as jumps_10x0.35.",
        jumps[-1].t + 2.0, (Payload(0.0, 1.0, (0.0, 0.1, 0.0)), Velocity(0.0, 1.5)) + jumps,
        functools.partial(judge_repeated, jumps=10, spacing=1.5, ratio=1.5,
                          roll_floor=0.01, drift_floor=0.01)))

    # jump from standstill, jump in the ramp -----------------------------------------------
    landing = ("Pass: accepted, no fall, |speed - reference| <= 0.2 m/s (ground-truth "
               "speed along the heading) from 1 s after the planned touchdown to the end.")
    for height in (0.25, 0.35):
        cases.append(Case(
            f"jump_standstill_{height:.2f}", "jump from standstill",
            f"Standing (0 m/s), a {height:.2f} m jump at t = 1 s. " + landing,
            4.0, (Jump(1.0, height),),
            functools.partial(judge_landing_speed, after=1.0, tolerance=0.2)))
    cases.append(Case(
        "jump_in_ramp_0.35", "jump from standstill",
        "0 -> 2 m/s from t = 0, a 0.35 m jump at t = 1.5 s (in the ramp; the planner holds "
        "the ramp while a jump is planned or under way). " + landing,
        6.0, (Velocity(0.0, 2.0), Jump(1.5, 0.35)),
        functools.partial(judge_landing_speed, after=1.0, tolerance=0.2)))

    names = [c.name for c in cases]
    assert len(names) == len(set(names)), "case names must be unique"
    return tuple(cases)


def fast_cases() -> tuple[Case, ...]:
    """The subset of the test suite: a turn, a push, IMU noise (seed 0), low friction,
    latency, a box."""
    return tuple(c for c in all_cases() if c.fast)


def select(patterns: Sequence[str] = (), fast: bool = False) -> list[Case]:
    """Cases whose name matches any of ``patterns`` (fnmatch: 'box_*'), all if none; only
    the fast subset with ``fast``. ValueError for a pattern that matches nothing."""
    pool = fast_cases() if fast else all_cases()
    if not patterns:
        return list(pool)
    chosen = []
    for pattern in patterns:
        matched = [c for c in pool if fnmatch.fnmatchcase(c.name, pattern)]
        if not matched:
            raise ValueError(f"no case matches {pattern!r}"
                             + (" in the fast subset" if fast else ""))
        chosen += [c for c in matched if c not in chosen]
    return [c for c in pool if c in chosen]


# -- running ----------------------------------------------------------------------------------


class DelayedController:
    """Stands in for loop.controller: each update runs the real controller on this tick's
    inputs, and returns its output with the torques of ``ticks`` ticks earlier (the first
    ticks, with nothing older, repeat the first torques). Everything else is the
    controller's."""

    def __init__(self, controller: Any, ticks: int = 1) -> None:
        if ticks < 1:
            raise ValueError(f"ticks must be >= 1, got {ticks}")
        self._controller = controller
        self._ticks = ticks
        self._queue: deque[np.ndarray] = deque()

    def update(self, measurements: Any, reference: Any) -> Any:
        out = self._controller.update(measurements, reference)
        self._queue.append(np.array(out.torques, dtype=float))
        torques = self._queue.popleft() if len(self._queue) > self._ticks else self._queue[0]
        return dataclasses.replace(out, torques=torques.copy())

    def __getattr__(self, name: str) -> Any:
        return getattr(self._controller, name)


class LateCommands:
    """Stands in for loop.controller as a free-running graph whose controller is slower
    than the control ``period`` [s]: the controller works on a state only when it is free
    (it skips the others, as the node does) and takes ``base`` + an exponential of mean
    ``tail`` [s] (``seed``) to answer it; each period the simulator applies the newest
    command that has arrived before it steps (the held command otherwise). ``fresh`` and
    ``late`` count the periods, ``oldest`` the largest age of an applied command
    [periods]. The simulator's switch to the safe command after ``gate.hold_time`` (10
    periods) is not modelled."""

    def __init__(self, controller: Any, period: float, base: float, tail: float,
                 seed: int) -> None:
        self._controller = controller
        self._period, self._base, self._tail = period, base, tail
        self._rng = np.random.default_rng(seed)
        self._tick = 0
        self._free_at = 0.0  # [s] of sim time
        self._sent: list[tuple[float, int, np.ndarray]] = []  # (arrival [s], state tick, torques)
        self._applied: tuple[float, int, np.ndarray] | None = None
        self._last_out: Any = None
        self.fresh = self.late = self.oldest = 0

    def update(self, measurements: Any, reference: Any) -> Any:
        now = self._tick * self._period
        if self._free_at <= now + 1e-12:
            self._last_out = self._controller.update(measurements, reference)
            self._free_at = now + self._base + self._rng.exponential(self._tail)
            self._sent.append((self._free_at, self._tick,
                               np.array(self._last_out.torques, dtype=float)))
        arrived = [c for c in self._sent if c[0] <= now + self._period]
        if arrived:
            self._applied = max(arrived, key=lambda c: c[1])
            self._sent = [c for c in self._sent if c[1] > self._applied[1]]
        age = self._tick - self._applied[1] if self._applied is not None else 0
        self.oldest = max(self.oldest, age)
        self.fresh, self.late = self.fresh + (age == 0), self.late + (age > 0)
        self._tick += 1
        torques = self._applied[2] if self._applied is not None else np.zeros_like(
            np.asarray(self._last_out.torques, dtype=float))
        return dataclasses.replace(self._last_out, torques=torques.copy())

    def __getattr__(self, name: str) -> Any:
        return getattr(self._controller, name)


def jump_request(planner_config: Any, *, h_pt: float | None = None,
                 top: float | None = None, distance: float = 0.0,
                 depth: float = 0.0) -> JumpRequest:
    """A JumpRequest for an explicit wheel clearance ``h_pt`` (a jump at once, no
    obstacle) or for an obstacle ``top`` [m] high, ``distance`` ahead and ``depth`` deep
    (timed; the planner chooses H_pt).

    With JumpRequest.wheel_clearance (issue 8's JumpCommand: obstacle_height = the
    obstacle's top, 0 = none; wheel_clearance = H_pt, 0 = the planner's choice):
    (0, h_pt) or (top, 0). Before it (obstacle_height = H_pt): h_pt, or for a box
    top + planner.obstacle_margin, as that JumpCommand said."""
    names = {f.name for f in dataclasses.fields(JumpRequest)}
    timed = top is not None
    values: dict[str, Any] = {"has_distance": timed, "distance_to_obstacle": distance,
                              "obstacle_depth": depth}
    if "wheel_clearance" in names:
        values.update(obstacle_height=top if timed else 0.0,
                      wheel_clearance=0.0 if timed else h_pt)
    else:
        margin = float(getattr(planner_config, "obstacle_margin", 0.0))
        values["obstacle_height"] = top + margin if timed else h_pt
    return JumpRequest(**values)


def configure(case: Case, base: LoopConfig) -> LoopConfig:
    """The loop's config with the case's SimConfig / ControllerConfig changes."""
    sim, controller = base.sim, base.controller
    sim_fields = {f.name for f in dataclasses.fields(sim)}
    ctl_fields = {f.name for f in dataclasses.fields(controller)}
    for name, _ in case.sim:
        if name not in sim_fields:
            raise ValueError(f"SimConfig has no field {name!r} (announced API, not there yet)")
    for name, _ in case.controller:
        if name not in ctl_fields:
            raise ValueError(f"ControllerConfig has no field {name!r} (announced API, not "
                             "there yet)")
    if case.sim:
        sim = dataclasses.replace(sim, **dict(case.sim))
    if case.controller:
        controller = dataclasses.replace(controller, **dict(case.controller))
    return dataclasses.replace(base, sim=sim, controller=controller)


class _Stop(Exception):
    """Ends a run early (a fall, or a box jump the planner rejected)."""


class _Player:
    """Plays a case's script into an InProcessLoop through its on_tick callback and
    records the ground truth."""

    def __init__(self, loop: InProcessLoop, case: Case) -> None:
        import pybullet as pb  # the world's own module; only for contacts with the boxes

        self.pb = pb
        self.loop = loop
        self.case = case
        self.world = loop.world
        cfg = loop.config.sim
        self.boxes = tuple(Box(*b) for b in zip(cfg.obstacle_x, cfg.obstacle_depth,
                                                cfg.obstacle_width, cfg.obstacle_height))
        client, robot = self.world.client_id, self.world.robot_id
        names = {pb.getJointInfo(robot, j, physicsClientId=client)[1].decode(): j
                 for j in range(pb.getNumJoints(robot, physicsClientId=client))}
        self.wheel_links = {j for name, j in names.items() if "wheel" in name}
        self.pending: list[Event] = sorted(
            (e for e in case.script if not (isinstance(e, Push) and e.after_touchdown)),
            key=lambda e: e.t)
        self.anchored = [e for e in case.script if isinstance(e, Push) and e.after_touchdown]
        self.push_end = math.inf
        self.rows: dict[str, list] = {}
        self.velocity: list[tuple[float, float, float, bool, str]] = []
        self.jumps: list[JumpRecord] = []
        self.k = 0
        self.fall_at: float | None = None
        self.fall_height = fall_height(loop.robot)
        self.stopped = ""

    def time(self, k: int) -> float:
        return k * self.loop.period_ns * 1e-9  # as InProcessLoop.run

    def play(self) -> Run:
        self._apply_due(0.0)
        try:
            self.loop.run(Scenario(self.case.duration, (), ()), self._on_tick)
        except _Stop as stop:
            self.stopped = str(stop)
        return self._run()

    # -- events --------------------------------------------------------------------------

    def _apply_due(self, t: float) -> None:
        if t >= self.push_end - 1e-12:
            self.world.clear_external_force()
            self.push_end = math.inf
        while self.pending and self.pending[0].t <= t + 1e-12:
            self._apply(self.pending.pop(0), t)

    def _apply(self, event: Event, t: float) -> None:
        planner, world = self.loop.planner, self.world
        if isinstance(event, Velocity):
            d = planner.set_velocity_command(event.speed, event.yaw_rate, t)
            self.velocity.append((t, event.speed, event.yaw_rate, d.accepted, d.reason))
        elif isinstance(event, Jump):
            request = jump_request(self.loop.config.planner, h_pt=event.height)
            self._jumped(t, event.height, planner.request_jump(request, t))
        elif isinstance(event, BoxJump):
            box = self.boxes[event.box]
            state = world.state()  # the state at t (the step just done)
            yaw = quat_to_rpy(state.base_orientation)[2]
            heading = np.array([math.cos(yaw), math.sin(yaw)])
            contact_x = float(np.mean(state.wheel_centers[:, :2] @ heading))
            distance = box.x0 - contact_x
            request = jump_request(self.loop.config.planner, top=box.height,
                                   distance=distance, depth=box.depth)
            self._jumped(t, box.height, planner.request_jump(request, t), distance,
                         f"timed jump over the box (top {box.height:.2f} m, {distance:.3f} m "
                         "ahead)")
            if not self.jumps[-1].accepted:
                raise _Stop(f"box jump rejected at {t:.2f} s")
        elif isinstance(event, Push):
            world.apply_external_force(np.array(event.force, dtype=float))
            self.push_end = t + event.duration
        elif isinstance(event, Payload):
            world.set_payload(event.mass, np.array(event.offset, dtype=float))
        else:  # pragma: no cover
            raise TypeError(f"unknown event {event!r}")

    def _jumped(self, t: float, asked: float, decision: Any, distance: float = math.nan,
                label: str = "") -> None:
        plan = decision.plan
        label = label or f"jump of H_pt {asked:.2f} m"
        if plan is None:
            self.jumps.append(JumpRecord(t, asked, False, decision.reason, distance=distance,
                                         label=label))
            return
        self.jumps.append(JumpRecord(
            t, asked, True, decision.reason, plan.keys.obstacle_height, plan.t_start,
            plan.liftoff_time, plan.touchdown_time, plan.end_time, distance, label))
        accepted = len([j for j in self.jumps if j.accepted])
        for push in [p for p in self.anchored if p.after_touchdown == accepted]:
            self.anchored.remove(push)
            self.pending.append(dataclasses.replace(push, t=plan.touchdown_time + push.t,
                                                    after_touchdown=0))
        self.pending.sort(key=lambda e: e.t)

    # -- per tick ------------------------------------------------------------------------

    def _on_tick(self, state: Any, reference: Any, out: Any) -> None:
        t = self.time(self.k)
        roll, pitch, yaw = quat_to_rpy(state.base_orientation)
        heading = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        wheel, other = self._box_contacts()
        self._add(t=t, position=np.array(state.base_position),
                  rpy=(roll, pitch, yaw), quaternion=np.array(state.base_orientation),
                  yaw_rate=float(state.base_angular_velocity[2]),
                  speed=float(heading @ state.base_linear_velocity),
                  wheel_centers=np.array(state.wheel_centers),
                  box_contacts_wheel=wheel, box_contacts_other=other,
                  ref_speed=reference.forward_speed, ref_yaw_rate=reference.yaw_rate,
                  ref_height=reference.torso_height, ref_phase=int(reference.phase))
        if self.fall_at is None and fall_time(np.array([t]), np.array([state.base_position[2]]),
                                              np.array([roll]), np.array([pitch]),
                                              self.fall_height) is not None:
            self.fall_at = t
        if self.fall_at is not None and t >= self.fall_at + AFTER_FALL:
            raise _Stop(f"fell at {self.fall_at:.2f} s")
        self.k += 1
        self._apply_due(self.time(self.k))

    def _add(self, **values: Any) -> None:
        for key, value in values.items():
            self.rows.setdefault(key, []).append(value)

    def _box_contacts(self) -> tuple[int, int]:
        """Contact points of the robot with the boxes in the step just done: (wheel links,
        other links)."""
        if not self.boxes:
            return 0, 0
        pb, client, robot = self.pb, self.world.client_id, self.world.robot_id
        wheel = other = 0
        for box in self.world.obstacle_ids:
            for point in pb.getContactPoints(bodyA=robot, bodyB=box, physicsClientId=client):
                if point[8] > 0.0 and point[9] <= 0.0:
                    continue  # within Bullet's contact threshold, not touching
                if point[3] in self.wheel_links:
                    wheel += 1
                else:
                    other += 1
        return wheel, other

    def _run(self) -> Run:
        a = {key: np.asarray(values) for key, values in self.rows.items()}
        controller = self.loop.controller
        friction = getattr(getattr(controller, "config", None), "ground_friction", None)
        return Run(
            t=a["t"], position=a["position"], rpy=a["rpy"], quaternion=a["quaternion"],
            yaw_rate=a["yaw_rate"], speed=a["speed"], wheel_centers=a["wheel_centers"],
            box_contacts_wheel=a["box_contacts_wheel"],
            box_contacts_other=a["box_contacts_other"], ref_speed=a["ref_speed"],
            ref_yaw_rate=a["ref_yaw_rate"], ref_height=a["ref_height"],
            ref_phase=a["ref_phase"], velocity=self.velocity, jumps=self.jumps,
            boxes=self.boxes, wheel_radius=self.loop.robot.wheel_radius,
            duration=self.case.duration, world_friction=self.loop.config.sim.ground_friction,
            controller_friction=friction, stopped=self.stopped, fall_height=self.fall_height)


def play(case: Case, base: LoopConfig | None = None) -> Run:
    """Play ``case`` in a fresh in-process loop; its ground-truth record. Should the loop
    give its controller another config than the case's (e.g. the world's friction, where
    the case keeps the controller untold), the controller is made again with the case's."""
    config = configure(case, base or LoopConfig.from_files())
    loop = InProcessLoop(config)
    setup = []
    try:
        used = getattr(loop.controller, "config", config.controller)
        if used != config.controller:
            loop.controller = WholeBodyController(config.controller, loop.robot)
            setup.append("the loop configured its controller otherwise: made again with "
                         "the case's ControllerConfig")
        if case.latency_ticks:
            loop.controller = DelayedController(loop.controller, case.latency_ticks)
        if case.late_commands:
            loop.controller = LateCommands(loop.controller, loop.period_ns * 1e-9,
                                           *case.late_commands)
        run = _Player(loop, case).play()
        run.setup = tuple(setup)
        return run
    finally:
        loop.close()


def judge(case: Case, run: Run) -> tuple[str, tuple[Figure, ...], tuple[str, ...]]:
    """(status, figures, notes) of a played case."""
    figures = tuple(case.judge(run))
    notes = [f"t = {t:.2f} s: cmd_vel {v:g} m/s, {w:g} rad/s: {reason}"
             for t, v, w, ok, reason in run.velocity if reason or not ok]
    notes += _rejections(run)
    notes += run.setup
    if run.stopped:
        notes.append(f"stopped: {run.stopped}")
    box_rejected = bool(run.boxes) and bool(run.jumps) and not run.jumps[0].accepted
    if any(f.ok is False for f in figures):
        status = FAIL
    elif box_rejected:
        status = REJECTED
    else:
        status = PASS
    return status, figures, tuple(notes)


def run_case(case: Case | str, base: LoopConfig | None = None) -> CaseResult:
    """Play and judge one case (or the case of that name); exceptions become ERROR."""
    if isinstance(case, str):
        case = {c.name: c for c in all_cases()}[case]
    start = time.perf_counter()
    try:
        base = base or LoopConfig.from_files()
        if case.prepare is not None:
            case = case.prepare(case, base)
        run = play(case, base)
        status, figures, notes = judge(case, run)
        notes = case.notes + notes
        sim_time = float(run.t[-1]) if run.t.size else 0.0
    except Exception as error:  # a case that cannot run is a result, not a crash
        status, figures, sim_time = ERROR, (), 0.0
        where = traceback.extract_tb(error.__traceback__)[-1]
        notes = (" ".join(traceback.format_exception_only(type(error), error)).strip(),
                 f"raised in {where.filename}:{where.lineno} ({where.name})")
    return CaseResult(case.name, status, figures, notes, sim_time,
                      time.perf_counter() - start)


def run_battery(cases: Sequence[Case], jobs: int = 2,
                progress: Callable[[CaseResult], None] | None = None) -> list[CaseResult]:
    """Run ``cases`` in ``jobs`` processes (1: in this process); results in case order.
    ``progress`` is called with each result as it comes."""
    names = [c.name for c in cases]
    if jobs <= 1 or len(names) <= 1:
        results = []
        for name in names:
            results.append(run_case(name))
            if progress:
                progress(results[-1])
        return results
    done: dict[str, CaseResult] = {}
    with ProcessPoolExecutor(max_workers=min(jobs, len(names)),
                             mp_context=get_context("spawn")) as pool:
        # longest first: the slowest case does not start last
        by_length = sorted(cases, key=lambda c: -c.duration)
        futures = {pool.submit(run_case, c.name): c.name for c in by_length}
        for future in as_completed(futures):
            result = future.result()
            done[result.name] = result
            if progress:
                progress(result)
    return [done[name] for name in names]


# -- reporting --------------------------------------------------------------------------------


def format_result(result: CaseResult, width: int = 28) -> list[str]:
    """The lines of one case in the table."""
    lines = []
    first = True
    figures = result.figures or (Figure("error", result.notes[0] if result.notes else "?"),)
    for f in figures:
        mark = "" if f.ok is not False else "   <-- FAIL"
        head = (f"{result.name:<{width}} {result.status:<8}" if first else " " * (width + 9))
        limit = f"  [{f.limit}]" if f.limit else ""
        lines.append(f"{head} {f.name:<42} {f.text():<22}{limit}{mark}")
        first = False
    for note in result.notes if result.figures else result.notes[1:2]:
        lines.append(" " * (width + 9) + f" note: {note}")
    return lines


def format_table(results: Sequence[CaseResult]) -> str:
    """The pass/fail table of a battery run, then a summary line."""
    width = max([len(r.name) for r in results] + [4])
    header = f"{'case':<{width}} {'result':<8} {'figure':<42} {'value':<22}  [pass if]"
    lines = [header, "-" * (len(header) + 20)]
    for r in results:
        lines += format_result(r, width)
    counts = {s: sum(r.status == s for r in results) for s in (PASS, FAIL, REJECTED, ERROR)}
    sim = sum(r.sim_time for r in results)
    wall = sum(r.wall_time for r in results)
    lines.append("-" * (len(header) + 20))
    lines.append(f"{len(results)} cases: {counts[PASS]} pass, {counts[FAIL]} fail, "
                 f"{counts[ERROR]} error, {counts[REJECTED]} rejected by the planner; "
                 f"{sim:.0f} s simulated, {wall:.0f} s of wall time summed over the cases")
    failed = [r.name for r in results if r.failed]
    if failed:
        lines.append("failed: " + ", ".join(failed))
    return "\n".join(lines)


def results_json(results: Sequence[CaseResult]) -> list[dict[str, Any]]:
    """JSON-ready dicts of the results (with each case's description)."""
    described = {c.name: c.description for c in all_cases()}
    return [{**dataclasses.asdict(r), "description": described.get(r.name, ""),
             "failed": r.failed} for r in results]
