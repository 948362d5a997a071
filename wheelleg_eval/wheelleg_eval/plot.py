"""Plots of a wheelleg run from its bag, as PNG files (matplotlib, Agg backend): the
equivalents of Figs. 4 and 6-12 of Xin et al. 2023. A figure whose topics are not in
the bag is skipped, with the reason.

fig04_heights        torso height (ground_truth/odom z) and wheel heights [+ reference]
fig06_attitude       roll, pitch, yaw (ground_truth/odom)
fig07_speed          forward speed vs body_reference.forward_speed
fig08_virtual_wrench virtual torso wrench of Eq. 12 (wbc/status)
fig09_leg_wrenches   leg wrenches W1, W2 of Eqs. 11/14 (wbc/status)
fig10_qp             force-distribution QP status, iterations, solve time (wbc/status)
fig11_joint_torques  applied joint torques (joint_states effort)
fig12_flight_pitch   torso pitch with the flight phases shaded (phase from body_reference
                     or wbc/status)

The figures are one robot's: ``ns`` names its namespace (:mod:`wheelleg_bag.robots`);
without it, the bag's only robot. A bag of several robots without ``ns`` is refused
(NamespaceError: "the bag holds robots /robot1, /robot2: choose one with --ns").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from wheelleg_eval import series  # noqa: E402
from wheelleg_bag.reader import Bag  # noqa: E402
from wheelleg_description.robot_model import RobotModel  # noqa: E402
from wheelleg_common.joints import LEG_JOINTS, LEG_SIDES  # noqa: E402

FLIGHT = 2  # BodyReference.PHASE_FLIGHT


@dataclass
class PlotReport:
    """Files written and figures skipped (name: reason)."""

    written: list[Path] = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)


@dataclass
class _Data:
    odom: series.Series | None
    joints: series.Series | None
    reference: series.Series | None
    wbc: series.Series | None
    wheels: series.Series | None
    wheel_note: str


def plot_bag(path: Path, out_dir: Path, ns: str | None = None,
             progress: Callable[[int, int, str], None] | None = None) -> PlotReport:
    """Write the figures of the robot in namespace ``ns`` (None: the bag's only robot)
    of the bag at ``path`` into ``out_dir`` (created); ``progress(done, total, what)``
    before reading the bag (done 0) and after each figure."""
    if progress is not None:
        progress(0, 8, "reading the bag")
    with Bag(path) as bag:
        data = _load(bag, series.namespace(bag, ns))
    out_dir.mkdir(parents=True, exist_ok=True)
    report = PlotReport()
    figures: dict[str, Callable[[_Data], plt.Figure | str]] = {
        "fig04_heights": _heights,
        "fig06_attitude": _attitude,
        "fig07_speed": _speed,
        "fig08_virtual_wrench": _virtual_wrench,
        "fig09_leg_wrenches": _leg_wrenches,
        "fig10_qp": _qp,
        "fig11_joint_torques": _joint_torques,
        "fig12_flight_pitch": _flight_pitch,
    }
    for k, (name, make) in enumerate(figures.items()):
        if progress is not None:
            progress(k, len(figures), name)
        result = make(data)
        if isinstance(result, str):
            report.skipped[name] = result
            continue
        target = out_dir / f"{name}.png"
        result.savefig(target, dpi=110)
        plt.close(result)
        report.written.append(target)
    return report


def _load(bag: Bag, ns: str) -> _Data:
    odom, joints = series.odometry(bag, ns), series.joint_states(bag, ns)
    wheels, note = None, ""
    if odom is not None and joints is not None:
        urdf = series.robot_description(bag, ns)
        if urdf is None:
            note = "no robot_description in the bag: wheel heights not drawn"
        else:
            wheels = series.wheel_heights(odom, joints, RobotModel.from_urdf(urdf))
    return _Data(odom, joints, series.body_reference(bag, ns), series.wbc_status(bag, ns),
                 wheels, note)


def _missing(*topics: str) -> str:
    return f"not in the bag: {', '.join(topics)}"


def _figure(rows: int, title: str) -> tuple[plt.Figure, np.ndarray]:
    fig, axes = plt.subplots(rows, 1, sharex=True, figsize=(8, 2.2 * rows + 0.8), squeeze=False)
    fig.suptitle(title)
    axes[-1, 0].set_xlabel("sim time [s]")
    return fig, axes[:, 0]


def _finish(fig: plt.Figure, axes: np.ndarray) -> plt.Figure:
    for ax in axes:
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def _heights(d: _Data) -> plt.Figure | str:
    if d.odom is None:
        return _missing(series.ODOM)
    fig, (ax,) = _figure(1, "Torso and wheel heights (cf. Fig. 4)")
    ax.plot(d.odom.t, d.odom["z"], label="torso CoM z (ground truth)")
    if d.reference is not None:
        ax.plot(d.reference.t, d.reference["torso_height"], "--", label="torso reference")
    if d.wheels is not None:
        for side in LEG_SIDES:
            ax.plot(d.wheels.t, d.wheels[side], label=f"{side} wheel bottom")
    elif d.wheel_note:
        ax.set_title(d.wheel_note, fontsize=8)
    ax.set_ylabel("height [m]")
    return _finish(fig, np.array([ax]))


def _attitude(d: _Data) -> plt.Figure | str:
    if d.odom is None:
        return _missing(series.ODOM)
    fig, axes = _figure(3, "Torso attitude (cf. Fig. 6)")
    for ax, name in zip(axes, ("roll", "pitch", "yaw")):
        ax.plot(d.odom.t, np.degrees(d.odom[name]), label=name)
        ax.set_ylabel(f"{name} [deg]")
    return _finish(fig, axes)


def _speed(d: _Data) -> plt.Figure | str:
    if d.odom is None:
        return _missing(series.ODOM)
    fig, (ax,) = _figure(1, "Forward speed (cf. Fig. 7)")
    ax.plot(d.odom.t, d.odom["forward_speed"], label="forward speed (ground truth)")
    if d.reference is not None:
        ax.plot(d.reference.t, d.reference["forward_speed"], "--", label="reference")
    else:
        ax.set_title(f"no reference: {_missing(series.REFERENCE)}", fontsize=8)
    ax.set_ylabel("speed [m/s]")
    return _finish(fig, np.array([ax]))


def _virtual_wrench(d: _Data) -> plt.Figure | str:
    if d.wbc is None:
        return _missing(series.WBC)
    fig, axes = _figure(2, "Virtual torso wrench, Eq. 12 + gravity support (cf. Fig. 8)")
    for name in ("Fx", "Fz"):
        axes[0].plot(d.wbc.t, d.wbc[name], label=name)
    for name in ("Nx", "Ny", "Nz"):
        axes[1].plot(d.wbc.t, d.wbc[name], label=name)
    axes[0].set_ylabel("force [N]")
    axes[1].set_ylabel("moment [N m]")
    return _finish(fig, axes)


def _leg_wrenches(d: _Data) -> plt.Figure | str:
    if d.wbc is None:
        return _missing(series.WBC)
    fig, axes = _figure(3, "Leg wrenches W1 (right), W2 (left), Eqs. 11/14 (cf. Fig. 9)")
    for ax, key, unit in zip(axes, ("fx", "fz", "ny"), ("N", "N", "N m")):
        for side in ("right", "left"):
            ax.plot(d.wbc.t, d.wbc[f"{side}_{key}"], label=f"{side} {key}")
        ax.set_ylabel(f"{key} [{unit}]")
    return _finish(fig, axes)


def _qp(d: _Data) -> plt.Figure | str:
    if d.wbc is None:
        return _missing(series.WBC)
    fig, axes = _figure(3, "Force-distribution QP (cf. Fig. 10)")
    axes[0].step(d.wbc.t, d.wbc["qp_status"], where="post", label="status (0 = solved)")
    axes[1].plot(d.wbc.t, d.wbc["qp_iterations"], label="iterations")
    axes[2].plot(d.wbc.t, d.wbc["qp_solve_time"] * 1e6, label="solve time")
    for ax, label in zip(axes, ("status", "iterations", "time [us]")):
        ax.set_ylabel(label)
    return _finish(fig, axes)


def _joint_torques(d: _Data) -> plt.Figure | str:
    if d.joints is None:
        return _missing(series.JOINTS)
    fig, axes = _figure(3, "Joint torques (cf. Fig. 11)")
    for ax, joint in zip(axes, LEG_JOINTS):
        for side in LEG_SIDES:
            key = f"{side}_{joint}.effort"
            if key in d.joints.columns:
                ax.plot(d.joints.t, d.joints[key], label=f"{side} {joint}")
        ax.set_ylabel(f"{joint} [N m]")
    return _finish(fig, axes)


def _flight_pitch(d: _Data) -> plt.Figure | str:
    if d.odom is None:
        return _missing(series.ODOM)
    phases = d.reference if d.reference is not None else d.wbc
    if phases is None:
        return _missing(series.REFERENCE, series.WBC) + " (no phase to find the flights)"
    fig, (ax,) = _figure(1, "Torso pitch in flight (cf. Fig. 12)")
    ax.plot(d.odom.t, np.degrees(d.odom["pitch"]), label="pitch (ground truth)")
    flying = phases["phase"] == FLIGHT
    edges = np.flatnonzero(np.diff(np.concatenate(([0], flying.astype(int), [0]))))
    for start, stop in zip(edges[::2], edges[1::2]):
        ax.axvspan(phases.t[start], phases.t[stop - 1], color="tab:orange", alpha=0.2,
                   label="flight" if start == edges[0] else None)
    if not flying.any():
        ax.set_title("no flight phase in this run", fontsize=8)
    ax.set_ylabel("pitch [deg]")
    return _finish(fig, np.array([ax]))
