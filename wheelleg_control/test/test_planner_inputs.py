"""The planner's sampled reference as the controller takes it (planner_inputs.py)."""

from __future__ import annotations

import pytest

from wheelleg_common.reference import BodyReferenceSample, Phase
from wheelleg_control.planner_inputs import ReferenceReading


def test_a_reference_reading_and_an_unknown_phase():
    values = (0.1, 0.85, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.2, 0.0, -0.85, 0.0, 0.0)
    sample = ReferenceReading(2, 0, int(Phase.TAKEOFF), values).sample()
    assert sample == BodyReferenceSample(Phase.TAKEOFF, *values)
    with pytest.raises(ValueError):
        ReferenceReading(2, 0, 7, values).sample()
