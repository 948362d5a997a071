"""Closed loop (in-process: planner, controller, PyBullet): a timed jump over a box keeps
the clearance the planner promises, measured from ground truth (~2 s)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _jump_boxes():
    spec = importlib.util.spec_from_file_location("jump_boxes", REPO / "scripts" / "jump_boxes.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("speed, top, depth", [(2.0, 0.30, 0.2)])
def test_box_jump_keeps_the_clearance(speed, top, depth):
    """At 2 m/s over a box of top 0.30 m, 0.2 m deep, 3.5 m ahead: the planner picks H_pt
    above top + 0.043 m (0.433 m: the depth needs more), the robot does not touch the box,
    the wheel discs stay >= 3 cm from it (measured 3.6 cm; the plan keeps 3 cm with the
    wheels 1.3 cm low) and it does not fall."""
    result = _jump_boxes().fly(speed, top, depth, 3.5)
    decision = result["decision"]
    assert decision is not None and decision.accepted, decision and decision.reason
    print(f"H_pt {result['H_pt']:.3f} m, measured clearance {result['clearance']:.3f} m "
          f"({result['at']:.3f} s after liftoff), {len(result['touches'])} contacts")
    assert result["H_pt"] > top + 0.043
    assert not result["touches"] and not result["fell"]
    assert result["clearance"] >= 0.03 - 1e-3  # 500 Hz ground truth: ~1 mm of sampling
