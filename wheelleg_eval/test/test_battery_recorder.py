"""The per-tick ground truth of a battery run (wheelleg_eval.battery.recorder)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from wheelleg_common.reference import Phase
from wheelleg_common.rotations import rpy_to_quat
from wheelleg_eval.battery.recorder import TickRecorder


def test_rows_are_the_runs_series():
    """Heading from the yaw: speed is the velocity along it, yaw rate about world z."""
    recorder = TickRecorder()
    reference = SimpleNamespace(forward_speed=1.0, yaw_rate=0.5, torso_height=0.8,
                                phase=Phase.STANCE)
    for k in range(3):
        state = SimpleNamespace(
            base_position=np.array([0.0, 0.1 * k, 0.85]),
            base_orientation=rpy_to_quat(0.0, 0.0, math.pi / 2),
            base_angular_velocity=np.array([0.0, 0.0, 0.5]),
            base_linear_velocity=np.array([0.0, 1.2, 0.0]),
            wheel_centers=np.zeros((2, 3)))
        recorder.add(0.002 * k, state, reference, (k, 0))
    a = recorder.arrays()
    assert a["t"].shape == (3,) and a["position"].shape == (3, 3)
    assert a["rpy"][:, 2] == pytest.approx(np.full(3, math.pi / 2))
    assert a["speed"] == pytest.approx(np.full(3, 1.2))
    assert a["yaw_rate"] == pytest.approx(np.full(3, 0.5))
    assert a["box_contacts_wheel"].tolist() == [0, 1, 2]
    assert a["wheel_centers"].shape == (3, 2, 3)
    assert a["ref_phase"].tolist() == [int(Phase.STANCE)] * 3
