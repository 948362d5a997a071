"""Synthetic ground-truth records for the battery's tests (no simulator)."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from wheelleg_common.reference import Phase
from wheelleg_eval.battery.record import Run
from wheelleg_eval.battery.results import Figure

R = 0.15  # wheel radius [m]
DT = 0.002  # control period [s]


def cruising_run(n: int = 1000, **changes: Any) -> Run:
    """A robot cruising along x at 1 m/s for n ticks, upright at 0.85 m, the reference
    alike; ``changes`` replace fields."""
    t = np.arange(n) * DT
    position = np.column_stack([t, np.zeros(n), np.full(n, 0.85)])
    centers = np.zeros((n, 2, 3))
    centers[:, 0] = np.column_stack([t, np.full(n, 0.15), np.full(n, R)])
    centers[:, 1] = np.column_stack([t, np.full(n, -0.15), np.full(n, R)])
    values: dict[str, Any] = dict(
        t=t, position=position, rpy=np.zeros((n, 3)),
        quaternion=np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), yaw_rate=np.zeros(n),
        speed=np.ones(n), wheel_centers=centers, box_contacts_wheel=np.zeros(n, int),
        box_contacts_other=np.zeros(n, int), ref_speed=np.ones(n), ref_yaw_rate=np.zeros(n),
        ref_height=np.full(n, 0.85), ref_phase=np.full(n, int(Phase.STANCE)),
        velocity=[(0.0, 1.0, 0.0, True, "")], jumps=[], boxes=(), wheel_radius=R,
        duration=n * DT, world_friction=1.0, controller_friction=1.0)
    values.update(changes)
    return Run(**values)


def ok_of(figures: Sequence[Figure], name: str) -> bool | None:
    """The ``ok`` of the first figure whose name starts with ``name``."""
    return next(f.ok for f in figures if f.name.startswith(name))
