"""Fig. 4 of Xin et al. 2023: torso and wheel-bottom heights over a jump, per H_pt."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from wheelleg_planner.jump_plan import Phase

#: (time [s], torso CoM height [m], wheel-bottom height [m], phase) arrays of one jump.
JumpProfile = tuple[Sequence[float], Sequence[float], Sequence[float], Sequence[int]]


def plot_jump_profiles(
    samples_by_height: Mapping[float, JumpProfile], path: str | os.PathLike
) -> Path:
    """Write a PNG with one colour per H_pt [m]: torso height solid, wheel bottom dashed.

    The flight phase of each jump is shaded. Heights are above the ground; the arrays
    come from a recorded body_reference stream (or the in-process planner).
    """
    figure = Figure(figsize=(8.0, 4.5), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    for index, (height, (t, torso, wheel, phase)) in enumerate(sorted(samples_by_height.items())):
        t = np.asarray(t, dtype=float)
        colour = f"C{index}"
        label = f"H_pt={height:.2f} m"
        axes.plot(t, np.asarray(torso, dtype=float), color=colour, label=f"torso $z_b$, {label}")
        axes.plot(
            t,
            np.asarray(wheel, dtype=float),
            color=colour,
            linestyle="--",
            label=f"wheel bottom $z_p$, {label}",
        )
        axes.fill_between(
            t,
            0.0,
            1.0,
            where=np.asarray(phase) == int(Phase.FLIGHT),
            color=colour,
            alpha=0.08,
            linewidth=0.0,
            transform=axes.get_xaxis_transform(),
        )
    axes.set_xlabel("time [s]")
    axes.set_ylabel("height above ground [m]")
    axes.set_title("Torso and wheel-bottom heights (flight shaded)")
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize="small", ncols=2, loc="upper right")
    path = Path(path)
    figure.savefig(path, dpi=120)
    return path
