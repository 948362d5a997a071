"""Run metrics beside the paper's numbers (Xin et al. 2023, §4.1, Figs. 7-12).

Computed from time series only (ground truth, joint efforts, planner reference and
controller status), so the same code scores an in-process run and a recorded bag.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.reference import Phase

#: After a touchdown, stance tracking is "recovery" for this long [s].
RECOVERY_WINDOW = 1.0
#: A fall is |pitch| above FALL_PITCH [rad] or the torso CoM below the height at which its
#: hips would be only FALL_LEG_EXTENSION x L (L = L1 + L2) above the axles with the wheels
#: on the ground (:func:`fall_height`): a crouch deeper than any the controller plans
#: (plan_check.reach's lowest; the buffer's lowest is 0.4 L). Relative to the robot, so
#: that a small robot standing is no fall and a large one sitting is.
FALL_LEG_EXTENSION = 0.2
#: ... which is 0.45 m on the default robot (wheelleg.urdf: 0.1 + 0.2 + 0.15 m).
FALL_HEIGHT = 0.45
FALL_PITCH = 0.8


def fall_height(robot) -> float:
    """The torso CoM height [m] below which ``robot`` (a
    wheelleg_description.robot_model.RobotModel) has fallen (see FALL_LEG_EXTENSION)."""
    from wheelleg_common.params import rounded

    return rounded(robot.height_at_extension(FALL_LEG_EXTENSION))


@dataclass(frozen=True)
class RunSeries:
    """Per-tick samples on one time base t [s] (rows = ticks).

    z [m], speed (forward, along the heading) [m/s], pitch [rad]: ground truth.
    ref_phase, ref_height [m], ref_speed [m/s]: planner reference. mode: controller phase.
    wheel_bottom: lowest wheel point above the ground [m]. efforts: applied joint
    torques [N m] (JOINT_NAMES columns). fz: virtual F_z including m_b g [N].
    qp_time [s], qp_ok: per stance tick (NaN/True elsewhere)."""

    t: np.ndarray
    z: np.ndarray
    speed: np.ndarray
    pitch: np.ndarray
    ref_phase: np.ndarray
    ref_height: np.ndarray
    ref_speed: np.ndarray
    mode: np.ndarray
    wheel_bottom: np.ndarray
    efforts: np.ndarray
    fz: np.ndarray
    qp_time: np.ndarray
    qp_ok: np.ndarray


@dataclass(frozen=True)
class Metrics:
    """What the closing note and the paper compare."""

    duration: float
    fell: bool
    fall_time: float | None  # first sample of the fall [s]; the rest scores up to it
    speed_error_ramp: float  # max |v - v_ref| in stance during the speed ramp [m/s]
    speed_error_stance: float  # ... in stance away from jumps (no recovery window) [m/s]
    speed_error_recovery: float  # ... in stance within RECOVERY_WINDOW after touchdown
    # in flight, against the speed held at liftoff (the paper's Fig. 9: the torso's speed
    # against the desired 2 m/s) [m/s]
    speed_error_flight: float
    # in flight, against the planner's whole-body reference (the ballistic whole CoM
    # with the legs' swing, wheelleg_planner/whole_body.py) [m/s]
    speed_error_flight_model: float
    height_error_takeoff: float  # max |z - z_ref| in takeoff [m]
    height_error_constant: float  # ... in stance at constant H0 away from jumps [m]
    jump_clearance: list[float]  # highest wheel bottom of each flight [m]
    jump_heights_asked: list[float]  # H_pt of each jump [m] (given by the caller)
    flight_pitch_range: list[list[float]]  # [min, max] pitch of each flight [rad]
    fz_stance_range: list[float]  # [min, max] F_z (with m_b g) in steady stance [N]
    peak_torques: dict[str, float]  # max |applied torque| per joint [N m]
    torque_limits: dict[str, float]  # [N m]
    qp_time_median: float  # [s]
    qp_time_p99: float  # [s]
    qp_failures: int
    # The simulator's deadline totals (diagnostics), when known: periods, fresh, late,
    # safe, fresh_ratio, command_age_median, command_age_max [periods], overruns, ...
    deadline: dict[str, float] | None = None
    # Jumps the planner refused (jump_status EVENT_REJECTED): [sim time [s], reason].
    jumps_rejected: list = field(default_factory=list)

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2)


def _segments(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) index ranges where mask is True."""
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))


def _max_abs(values: np.ndarray) -> float:
    return float(np.max(np.abs(values))) if values.size else float("nan")


def fall_index(s: RunSeries, height: float = FALL_HEIGHT) -> int | None:
    """Index of the first sample with the torso below ``height`` [m] (the robot's
    :func:`fall_height`; default the default robot's) or |pitch| above FALL_PITCH, None if
    the robot never fell."""
    fallen = np.flatnonzero((s.z < height) | (np.abs(s.pitch) > FALL_PITCH))
    return int(fallen[0]) if fallen.size else None


def truncate(s: RunSeries, end: int) -> RunSeries:
    """The first ``end`` samples of ``s`` (at least one)."""
    end = max(end, 1)
    return RunSeries(**{f.name: getattr(s, f.name)[:end] for f in fields(RunSeries)})


def _flight_speed_error(s: RunSeries, flights: list[tuple[int, int]]) -> float:
    """max |v - v_liftoff| over the flights, v_liftoff the reference speed of the tick
    before each flight (the speed the planner held for the jump) [m/s]."""
    errors = [s.speed[a:b] - s.ref_speed[max(a - 1, 0)] for a, b in flights]
    return _max_abs(np.concatenate(errors)) if errors else float("nan")


def compute_metrics(s: RunSeries, jump_heights: list[float], torque_limits: np.ndarray,
                    fall_below: float = FALL_HEIGHT) -> Metrics:
    """Metrics of one run. The speed ramp ends when the reference first reaches its
    largest value. A fallen run is scored only up to the fall (what follows, a robot
    tumbling on the ground, says nothing about the controller); ``fall_below``: the
    robot's :func:`fall_height` [m]."""
    fall = fall_index(s, fall_below)
    fall_time = None if fall is None else float(s.t[fall])
    full_duration = float(s.t[-1] - s.t[0])
    if fall is not None:
        s = truncate(s, fall)
    ramp_end = float(s.t[np.argmax(s.ref_speed >= np.max(s.ref_speed) - 1e-9)])
    flight = s.mode == Phase.FLIGHT
    stance = (s.mode == Phase.STANCE) & (s.ref_phase == Phase.STANCE)
    recovering = np.zeros_like(stance)
    for _, end in _segments(flight):
        recovering |= (s.t >= s.t[min(end, len(s.t) - 1)]) & (
            s.t < s.t[min(end, len(s.t) - 1)] + RECOVERY_WINDOW)
    recovering |= np.isin(s.ref_phase, [Phase.BUFFER])
    steady = stance & ~recovering
    ramp = steady & (s.t <= ramp_end)
    cruise = steady & (s.t > ramp_end)
    speed_error = s.speed - s.ref_speed
    height_error = s.z - s.ref_height
    takeoff = s.ref_phase == Phase.TAKEOFF
    settled = steady & (s.t > 0.5)  # after the first half second of settling
    constant_height = settled & (np.abs(np.gradient(s.ref_height, s.t)) < 1e-9
                                 if len(s.t) > 1 else False)
    flights = _segments(flight)
    qp_any = bool(np.any(np.isfinite(s.qp_time)))
    return Metrics(
        duration=full_duration,
        fell=fall is not None,
        fall_time=fall_time,
        speed_error_ramp=_max_abs(speed_error[ramp]),
        speed_error_stance=_max_abs(speed_error[cruise]),
        speed_error_recovery=_max_abs(speed_error[stance & recovering]),
        speed_error_flight=_flight_speed_error(s, flights),
        speed_error_flight_model=_max_abs(speed_error[flight]),
        height_error_takeoff=_max_abs(height_error[takeoff]),
        height_error_constant=_max_abs(height_error[constant_height]),
        jump_clearance=[float(np.max(s.wheel_bottom[a:b])) for a, b in flights],
        jump_heights_asked=list(jump_heights),
        flight_pitch_range=[[float(np.min(s.pitch[a:b])), float(np.max(s.pitch[a:b]))]
                            for a, b in flights],
        fz_stance_range=[float(np.min(s.fz[settled])), float(np.max(s.fz[settled]))]
        if settled.any() else [float("nan")] * 2,
        peak_torques={n: float(np.max(np.abs(s.efforts[:, i]))) for i, n in enumerate(JOINT_NAMES)},
        torque_limits={n: float(v) for n, v in zip(JOINT_NAMES, torque_limits)},
        qp_time_median=float(np.nanmedian(s.qp_time)) if qp_any else float("nan"),
        qp_time_p99=float(np.nanpercentile(s.qp_time, 99)) if qp_any else float("nan"),
        qp_failures=int(np.sum(~s.qp_ok.astype(bool))),
    )


def format_table(m: Metrics) -> str:
    """A plain-text table of the metrics beside the paper's values."""
    def mm(v: float) -> str:
        return f"{v * 1e3:.1f} mm"

    fell = "no" if not m.fell else (
        "yes" if m.fall_time is None else f"yes, at t = {m.fall_time:.2f} s")
    rows = [
        ("fell", fell, "no"),
        ("speed error, stance, ramp 0-3 s", f"{m.speed_error_ramp:.3f} m/s", "0.06 m/s"),
        ("speed error, stance, cruising", f"{m.speed_error_stance:.3f} m/s", "< 0.04 m/s"),
        ("speed error, stance, 1 s after landing", f"{m.speed_error_recovery:.3f} m/s", "-"),
        ("speed error, flight", f"{m.speed_error_flight:.3f} m/s", "0.08 m/s"),
        ("speed error, flight, vs whole-body ref.", f"{m.speed_error_flight_model:.3f} m/s", "-"),
        ("torso height error, takeoff", mm(m.height_error_takeoff), "48 mm"),
        ("torso height error, constant H0", mm(m.height_error_constant), "0.2 mm"),
    ]
    for i, (got, asked) in enumerate(zip(m.jump_clearance, m.jump_heights_asked)):
        rows.append((f"wheel clearance, jump {i + 1}", f"{got:.3f} m (asked {asked:.2f})",
                     f"{asked:.2f} m"))
    for t, reason in m.jumps_rejected:
        rows.append((f"jump rejected at t = {t:.2f} s", reason, "-"))
    for i, (lo, hi) in enumerate(m.flight_pitch_range):
        rows.append((f"pitch range in flight, jump {i + 1}", f"({lo:.3f}, {hi:.3f}) rad",
                     "(-0.015, 0.02) rad"))
    rows.append(("F_z in steady stance", f"{m.fz_stance_range[0]:.0f}-{m.fz_stance_range[1]:.0f} N",
                 "388-398 N"))
    for name in JOINT_NAMES:
        rows.append((f"peak |torque| {name}",
                     f"{m.peak_torques[name]:.0f} / {m.torque_limits[name]:.0f} N m", "-"))
    rows.append(("QP solve time median / p99",
                 f"{m.qp_time_median * 1e6:.0f} / {m.qp_time_p99 * 1e6:.0f} us", "-"))
    rows.append(("QP failures", str(m.qp_failures), "-"))
    width = max(len(r[0]) for r in rows)
    lines = [f"{'metric':<{width}}  {'this run':<28}  paper", "-" * (width + 44)]
    lines += [f"{a:<{width}}  {b:<28}  {c}" for a, b, c in rows]
    if m.fell and m.fall_time is not None:
        lines.append(f"(scored up to the fall at t = {m.fall_time:.2f} s)")
    if m.deadline:
        lines.append(format_deadline(m.deadline))
    return "\n".join(lines)


def format_deadline(d: dict[str, float]) -> str:
    """One line of the simulator's deadline totals."""
    ratio = d.get("fresh_ratio", float("nan"))
    pct = "-" if ratio != ratio else f"{100 * ratio:.1f} %"
    return (f"deadline: fresh {pct} of {int(d.get('periods', 0))} periods, "
            f"late {int(d.get('late', 0))}, safe {int(d.get('safe', 0))}, "
            f"command age max {int(d.get('command_age_max', 0))} periods")


def series_from_trace(arrays: dict[str, np.ndarray], torso_mass: float, gravity: float,
                      wheel_radius: float) -> RunSeries:
    """RunSeries of an in-process Trace (:meth:`Trace.arrays`)."""
    return RunSeries(
        t=arrays["t"], z=arrays["z"], speed=arrays["speed"], pitch=arrays["pitch"],
        ref_phase=arrays["ref_phase"], ref_height=arrays["ref_height"],
        ref_speed=arrays["ref_speed"], mode=arrays["mode"],
        wheel_bottom=arrays["axle_z_min"] - wheel_radius, efforts=arrays["applied"],
        fz=arrays["virtual_wrench"][:, 2] + torso_mass * gravity,
        qp_time=arrays["qp_time"], qp_ok=arrays["qp_ok"],
    )
