"""The battery's judges: each a typed, frozen class whose parameters are the case's
thresholds, called on a :class:`~.record.Run` for the case's figures (ground truth
only). Every judge starts with the fall figures (:func:`fall_figures`), common to every
case."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.reference import Phase
from wheelleg_eval.battery.events import SETTLE, Push
from wheelleg_eval.battery.measures import (FALL_TILT, axle_split, box_gaps, fall_time,
                                            flight_clearance, lateral_drift, max_abs,
                                            not_growing, tilt_recovery, window, window_mean)
from wheelleg_eval.battery.record import Run
from wheelleg_eval.battery.results import Figure


def fall_figures(run: Run) -> list[Figure]:
    """Judged: no fall (measures.fall_time); reported: max |roll| and |pitch| [rad]."""
    fell = fall_time(run.t, run.z, run.roll, run.pitch, run.fall_height)
    return [
        Figure("fall", "no" if fell is None else f"at {fell:.2f}", "" if fell is None else "s",
               f"|roll|, |pitch| <= {FALL_TILT} rad, z >= {run.fall_height:g} m",
               fell is None),
        Figure("max |roll| / |pitch|", f"{max_abs(run.roll):.3f} / {max_abs(run.pitch):.3f}",
               "rad"),
    ]


def jumps_figure(run: Run, expected: int) -> Figure:
    """Judged: the planner accepted ``expected`` jumps."""
    accepted = len(run.accepted_jumps())
    return Figure("jumps accepted", f"{accepted} of {expected}", "", f"{expected}",
                  accepted == expected)


@dataclass(frozen=True)
class Turning:
    """Steady yaw rate (ground truth, world z), mean over the last ``steady`` [s], within
    ``tolerance`` x |reference| (at least ``floor`` [rad/s]) of the planner's reference
    there; when the planner clamped the command (``speed`` [m/s], ``yaw_rate`` [rad/s];
    reference != command), it must have said so. |axle split| < ``scissor`` [m] over the
    whole run."""

    speed: float
    yaw_rate: float
    steady: float
    tolerance: float
    floor: float
    scissor: float

    def __call__(self, run: Run) -> list[Figure]:
        figures = fall_figures(run)
        start = run.duration - self.steady
        ref_w = window_mean(run.t, run.ref_yaw_rate, start)
        ref_v = window_mean(run.t, run.ref_speed, start)
        clamped = abs(ref_w - self.yaw_rate) > 1e-6 or abs(ref_v - self.speed) > 1e-6
        if clamped:  # the reason itself is in the case's notes
            reason = any(r for *_, r in run.velocity)
            figures.append(Figure("planner clamp (reason in the notes)",
                                  f"to {ref_v:.3f} m/s, {ref_w:.3f} rad/s", "",
                                  "a reason given", reason))
        band = max(self.tolerance * abs(ref_w), self.floor)
        measured = window_mean(run.t, run.yaw_rate, start)
        figures.append(Figure("steady yaw rate", measured, "rad/s",
                              f"{ref_w:.3f} +- {band:.3f} rad/s", abs(measured - ref_w) <= band))
        figures.append(Figure("steady speed", window_mean(run.t, run.speed, start), "m/s",
                              f"(ref {ref_v:.3f}, not judged)"))
        split = max_abs(axle_split(run.wheel_centers, run.quaternion))
        figures.append(Figure("max |axle x split|", split * 1e3, "mm",
                              f"< {self.scissor * 1e3:.0f} mm", split < self.scissor))
        return figures


@dataclass(frozen=True)
class JumpAttitude:
    """``jumps`` jumps accepted; from the first planned touchdown on |roll|, |pitch| <
    ``tilt`` [rad]."""

    jumps: int
    tilt: float

    def __call__(self, run: Run) -> list[Figure]:
        figures = fall_figures(run) + [jumps_figure(run, self.jumps)]
        accepted = run.accepted_jumps()
        if accepted:
            after = window(run.t, accepted[0].touchdown)
            roll, pitch = max_abs(run.roll[after]), max_abs(run.pitch[after])
            figures.append(Figure("max |roll| after landing", roll, "rad",
                                  f"< {self.tilt} rad", roll < self.tilt))
            figures.append(Figure("max |pitch| after landing", pitch, "rad",
                                  f"< {self.tilt} rad", pitch < self.tilt))
            figures.append(Figure("wheel clearance", flight_clearance(run, accepted[0]), "m",
                                  f"(asked {accepted[0].h_pt:.2f}, not judged)"))
        return figures


@dataclass(frozen=True)
class PushRecovery:
    """Roll and pitch back within ``tolerance`` [rad] of their values before ``push``
    (median of the SETTLE s before it, or before the takeoff when the push follows a
    landing) from ``settle`` [s] after the push's end to the end of the run."""

    push: Push
    settle: float
    tolerance: float

    def __call__(self, run: Run) -> list[Figure]:
        push, settle = self.push, self.settle
        figures = fall_figures(run)
        start = push.t
        baseline_end = push.t
        if push.after_touchdown:
            accepted = run.accepted_jumps()
            figures.append(jumps_figure(run, push.after_touchdown))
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
                                  f"<= {self.tolerance} rad", after <= self.tolerance))
        error = max_abs((run.speed - run.ref_speed)[window(run.t, disturbed[1] + settle)])
        figures.append(Figure(f"|speed error| from {settle:g} s after", error, "m/s",
                              "(not judged)"))
        return figures


@dataclass(frozen=True)
class Clearance:
    """Every jump accepted (``jumps`` of them; 0: not judged) and its wheel clearance
    (ground truth) >= ``ratio`` x H_pt (0: reported, not judged); the torso's height
    error [mm] in stance over the last 1 s reported."""

    jumps: int
    ratio: float

    def __call__(self, run: Run) -> list[Figure]:
        ratio = self.ratio
        figures = fall_figures(run)
        if self.jumps:
            figures.append(jumps_figure(run, self.jumps))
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


@dataclass(frozen=True)
class Friction:
    """No fall (:class:`Clearance` of ``jumps`` jumps, clearances not judged), and the
    friction [-] the world and the controller used."""

    jumps: int

    def __call__(self, run: Run) -> list[Figure]:
        figures = Clearance(self.jumps, 0.0)(run)
        figures.append(Figure("friction world / controller",
                              f"{run.world_friction:g} / {run.controller_friction:g}",
                              "", "(setup)"))
        return figures


@dataclass(frozen=True)
class BoxClearance:
    """Clearance of both wheels over the box (measures.box_gaps, ground truth) >=
    ``margin`` [m], no contact point between the robot and the box."""

    margin: float

    def __call__(self, run: Run) -> list[Figure]:
        figures = fall_figures(run)
        jump = run.jumps[0] if run.jumps else None
        if jump is None or not jump.accepted:
            return figures
        gaps = box_gaps(run.wheel_centers, run.wheel_radius, run.boxes[0])
        gap = float(np.nanmin(gaps)) if np.any(np.isfinite(gaps)) else math.nan
        figures.append(Figure("min wheel gap over the box", gap * 1e3, "mm",
                              f">= {self.margin * 1e3:.0f} mm", gap >= self.margin))
        wheel, other = int(np.sum(run.box_contacts_wheel)), int(np.sum(run.box_contacts_other))
        figures.append(Figure("box contact ticks, wheels / other links", f"{wheel} / {other}",
                              "", "0 / 0", wheel == 0 and other == 0))
        speed = run.velocity[0][1] if run.velocity else math.nan
        figures.append(Figure("speed; planned H_pt, distance, delay",
                              f"{speed:g} m/s; {jump.h_pt:.3f} m, {jump.distance:.3f} m, "
                              f"{jump.takeoff - jump.t:.3f} s", "", "(planner)"))
        figures.append(Figure("wheel clearance (flat-ground apex)",
                              flight_clearance(run, jump), "m", "(not judged)"))
        return figures


@dataclass(frozen=True)
class RepeatedJumps:
    """All ``jumps`` accepted; per jump (takeoff to takeoff + ``spacing`` [s]) the peak
    |roll| and the |lateral drift| do not grow: last third's mean <= ``ratio`` x first
    third's + floor (``roll_floor`` [rad], ``drift_floor`` [m])."""

    jumps: int
    spacing: float
    ratio: float
    roll_floor: float
    drift_floor: float

    def __call__(self, run: Run) -> list[Figure]:
        figures = fall_figures(run) + [jumps_figure(run, self.jumps)]
        accepted = run.accepted_jumps()
        if len(accepted) < 3:
            return figures
        peaks, drifts = [], []
        for jump in accepted:
            chosen = window(run.t, jump.takeoff, jump.takeoff + self.spacing)
            peaks.append(max_abs(run.roll[chosen]))
            drifts.append(abs(lateral_drift(run, jump.takeoff, jump.takeoff + self.spacing)))
        for name, values, unit, scale, floor in (
                ("peak |roll| per jump", peaks, "mrad", 1e3, self.roll_floor),
                ("|lateral drift| per jump", drifts, "mm", 1e3, self.drift_floor)):
            first, last, ok = not_growing(values, self.ratio, floor)
            figures.append(Figure(f"{name}, first / last 3", f"{first * scale:.3g} / "
                                  f"{last * scale:.3g}", unit,
                                  f"last <= {self.ratio:g} x first + {floor * scale:g}", ok))
        figures.append(Figure("yaw at the end", float(run.rpy[-1, 2]), "rad", "(not judged)"))
        figures.append(Figure("y at the end", float(run.position[-1, 1]) * 1e3, "mm",
                              "(not judged)"))
        return figures


@dataclass(frozen=True)
class LandingSpeed:
    """The jump accepted; from ``after`` [s] after the planned touchdown to the end,
    |speed - reference| <= ``tolerance`` [m/s] (ground-truth speed along the heading)."""

    after: float
    tolerance: float

    def __call__(self, run: Run) -> list[Figure]:
        figures = fall_figures(run) + [jumps_figure(run, 1)]
        accepted = run.accepted_jumps()
        if accepted:
            chosen = window(run.t, accepted[0].touchdown + self.after)
            error = max_abs((run.speed - run.ref_speed)[chosen])
            figures.append(Figure(f"|speed - ref| from {self.after:g} s after touchdown", error,
                                  "m/s", f"<= {self.tolerance} m/s", error <= self.tolerance))
            figures.append(Figure("wheel clearance", flight_clearance(run, accepted[0]), "m",
                                  f"(asked {accepted[0].h_pt:.2f}, not judged)"))
        return figures
