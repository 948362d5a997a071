"""The default scenario with a scaled or modified copy of the robot (no rclpy).

:func:`run_robot` makes the robot (``wheelleg_description.scaling.scale_urdf``; :func:`run_urdf`
takes any URDF file instead), plays
config/scenario.yaml in the in-process loop with every size-dependent value derived
from its URDF (nothing else changed) and scores it from ground truth with metrics.py:
fell, speed errors, each jump's clearance (asked / got) or its rejection with the
reason, flight pitch, peak torques against the URDF's limits, peak leg force against
the QP's f_z_max. Used by wheelleg_control/test/test_scaled_robots.py and
scripts/scaled_robots.py.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.scenario import Scenario
from wheelleg_description.scaling import scale_urdf
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig, load_scenario
from wheelleg_eval.metrics import compute_metrics, fall_height, series_from_trace
from wheelleg_description.files import urdf_path


@dataclass
class ScaledResult:
    """Figures of one robot's run (``figures``: JSON-able)."""

    figures: dict[str, Any] = field(default_factory=dict)

    def text(self) -> str:
        f = self.figures
        lines = [
            f"robot: L {f['leg_length']:.3f} m, M {f['mass']:.2f} kg, H0 {f['stand_height']:.3f} m,"
            f" fall below {f['fall_height']:.3f} m",
            f"fell: {'no' if not f['fell'] else 'yes, at %.2f s' % f['fall_time']}",
            f"speed error ramp / cruising / 1 s after landing / flight: "
            f"{f['speed_error_ramp']:.3f} / {f['speed_error_stance']:.3f} / "
            f"{f['speed_error_recovery']:.3f} / {f['speed_error_flight']:.3f} m/s",
            f"height error takeoff / constant H0: {1e3 * f['height_error_takeoff']:.1f} / "
            f"{1e3 * f['height_error_constant']:.1f} mm",
        ]
        for jump in f["jumps"]:
            if jump["accepted"]:
                lines.append(f"jump at {jump['t']:.2f} s: asked {jump['asked']:.3f} m, got "
                             f"{jump['clearance']:.3f} m ({100 * jump['ratio']:.1f} %), pitch "
                             f"({jump['pitch'][0]:.3f}, {jump['pitch'][1]:.3f}) rad")
            else:
                lines.append(f"jump at {jump['t']:.2f} s: asked {jump['asked']:.3f} m, "
                             f"rejected: {jump['reason']}")
        peaks, limits = f["peak_torques"], f["torque_limits"]
        lines.append("peak |torque| hip / knee / wheel: " + " / ".join(
            f"{peaks[j]:.1f}" for j in ("hip", "knee", "wheel")) + " of " + " / ".join(
            f"{limits[j]:.1f}" for j in ("hip", "knee", "wheel")) + " N m")
        lines.append(f"peak leg f_z {f['peak_leg_fz']:.0f} N of f_z_max {f['f_z_max']:.0f} N "
                     f"({f['ticks_at_f_z_max']} ticks at the bound)")
        return "\n".join(lines)


def run_robot(s: float, folder: Path, torso_mass: float = 1.0, thigh: float = 1.0,
              shank: float = 1.0, scenario: Scenario | None = None) -> ScaledResult:
    """The default scenario (or ``scenario``) with the robot scaled by ``s`` (and changed by
    the options of scale_urdf); its URDF written into ``folder``."""
    text = scale_urdf(urdf_path().read_text(), s, torso_mass, thigh, shank)
    path = Path(folder) / f"robot_{s:g}_{torso_mass:g}_{thigh:g}_{shank:g}.urdf"
    path.write_text(text)
    result = run_urdf(path, scenario)
    result.figures.update(scale=s, torso_mass=torso_mass, thigh=thigh, shank=shank)
    return result


def run_urdf(path: Path, scenario: Scenario | None = None) -> ScaledResult:
    """The default scenario (or ``scenario``) with the robot of the URDF file ``path``."""
    config = LoopConfig.from_files(urdf=Path(path))
    scenario = scenario if scenario is not None else load_scenario()
    loop = InProcessLoop(config)
    try:
        trace = loop.run(scenario)
    finally:
        loop.close()
    g = loop.robot
    a = trace.arrays()
    low = fall_height(g)
    jumps = [(t, text_) for t, kind, text_ in trace.events if kind == "jump"]
    asked = [float(text_.split()[1]) for _, text_ in jumps]
    accepted = [("accepted" in text_.split(":")[0]) for _, text_ in jumps]
    m = compute_metrics(series_from_trace(a, g.torso_mass, config.controller.gravity,
                                          g.wheel_radius),
                        [h for h, ok in zip(asked, accepted) if ok],
                        np.asarray(g.effort_limits), low)
    records, flown = [], 0
    for (t, text_), h, ok in zip(jumps, asked, accepted):
        if ok and flown < len(m.jump_clearance):
            got = m.jump_clearance[flown]
            records.append(dict(t=t, asked=h, accepted=True, clearance=got, ratio=got / h,
                                pitch=m.flight_pitch_range[flown], reason=""))
            flown += 1
        else:
            records.append(dict(t=t, asked=h, accepted=ok, clearance=float("nan"),
                                ratio=float("nan"), pitch=[float("nan")] * 2,
                                reason=text_.split(": ", 1)[1] if ": " in text_ else text_))
    fz = a["leg_wrenches"][:, [1, 4]]  # f1z (right), f2z (left)
    fz_max = config.controller.qp.f_z_max
    by_joint = {j: max(m.peak_torques[n] for n in JOINT_NAMES if n.endswith("_" + j))
                for j in ("hip", "knee", "wheel")}
    limits = {j: g.effort_limit(j) for j in ("hip", "knee", "wheel")}
    figures = dict(
        urdf=str(path), leg_length=g.leg_length, mass=g.total_mass, stand_height=config.planner.stand_height,
        fall_height=low, fell=m.fell, fall_time=m.fall_time,
        speed_error_ramp=m.speed_error_ramp, speed_error_stance=m.speed_error_stance,
        speed_error_recovery=m.speed_error_recovery, speed_error_flight=m.speed_error_flight,
        height_error_takeoff=m.height_error_takeoff,
        height_error_constant=m.height_error_constant, jumps=records,
        peak_torques=by_joint, torque_limits=limits, peak_leg_fz=float(np.max(fz)),
        f_z_max=fz_max, ticks_at_f_z_max=int(np.sum(np.any(fz >= 0.999 * fz_max, axis=1))),
        max_jump_height=config.planner.max_jump_height,
        max_jump_speed=config.planner.max_jump_speed,
    )
    return ScaledResult(figures)


@dataclass(frozen=True)
class RobotCase:
    """One robot of a size study, as a task for another process or host: scaled from the
    package's URDF by ``scale`` with the ``options`` of scale_urdf, or the URDF text
    ``urdf_text`` (of the file ``label``) as it is."""

    label: str
    scale: float = 1.0
    options: tuple[tuple[str, float], ...] = ()
    urdf_text: str | None = None


def run_robot_case(case: RobotCase) -> ScaledResult:
    """:func:`run_robot` or :func:`run_urdf` for ``case``, its URDF in a folder of this
    process's own (a worker may be on another host)."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        if case.urdf_text is None:
            return run_robot(case.scale, Path(folder), **dict(case.options))
        path = Path(folder) / Path(case.label).name
        path.write_text(case.urdf_text)
        result = run_urdf(path)
        result.figures["urdf"] = case.label
        return result
