"""Tests of the Fig. 4 plot."""

from __future__ import annotations

import numpy as np

from wheelleg_planner.jump_plan import JumpPlan
from wheelleg_eval.jump_plot import plot_jump_profiles


def test_writes_a_png(tmp_path):
    """Three jumps' torso and wheel-bottom arrays give a non-trivial PNG file."""
    profiles = {}
    for H_pt in (0.25, 0.35, 0.45):
        plan = JumpPlan.create(0.85, 1.00, 0.80, H_pt, 9.81, 0.17, 6.867, 0.2, 0.0)
        t = np.arange(0.0, 1.8, 0.002)
        samples = [plan.sample(x) for x in t]
        profiles[H_pt] = (
            t,
            [s.torso_height for s in samples],
            [s.wheel_bottom_height for s in samples],
            [int(s.phase) for s in samples],
        )
    path = plot_jump_profiles(profiles, tmp_path / "fig4.png")
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) > 20_000
