"""A received plan as plain values (plan_reading.py): decoded to itself with its time
origin, and each structural fault refused with its kind and reason."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest

from wheelleg_common.plan import PiecewiseCubic, ReferencePlan
from wheelleg_common.plan_reading import PlanFault, PlanReading, decode_plan


def _reading(plan: ReferencePlan, **change) -> PlanReading:
    channels = {name: (getattr(plan, name).knots, getattr(plan, name).coefficients)
                for name in ReferencePlan.CHANNELS}
    values = dict(sec=1, nanosec=500, revision=3, changed_from=0.0,
                  phase_starts=plan.phase_starts, phases=[int(p) for p in plan.phases],
                  jump_ids=plan.jump_ids, channels=channels)
    values.update(change)
    return PlanReading(**values)


STANDING = ReferencePlan.standing(0.0, 0.85, 0.0, 0.0)


def _channels(**change) -> dict:
    channels = {name: (getattr(STANDING, name).knots, getattr(STANDING, name).coefficients)
                for name in ReferencePlan.CHANNELS}
    channels.update(change)
    return channels


BAD = [  # (reading changes, kind, reason)
    (dict(phase_starts=()), "structure", "phases: 0 starts"),
    (dict(phase_starts=(math.nan,)), "non_finite", "phase_starts: non-finite time"),
    (dict(phase_starts=(0.0, 0.0), phases=[0, 0], jump_ids=[0, 0]), "structure",
     "phase_starts: times do not strictly increase"),
    (dict(phases=[9]), "structure", "unknown phase value(s) [9]"),
    (dict(channels=_channels(roll=((0.0,), (0.0,)))), "structure",
     "roll: 1 knots and 1 coefficients"),
    (dict(channels=_channels(pitch=((math.inf,), (0.0,) * 4))), "non_finite",
     "pitch knots: non-finite time"),
    (dict(channels=_channels(yaw_rate=((0.0,), (math.nan, 0.0, 0.0, 0.0)))), "non_finite",
     "yaw_rate: non-finite coefficient"),
    (dict(channels=_channels(forward_speed=((0.0,), (0.0, 1.0, 0.0, 0.0)))), "structure",
     "forward_speed: the last segment is not constant"),
]


def test_a_plan_decodes_to_itself_with_its_origin():
    plan = dataclasses.replace(STANDING, forward_speed=PiecewiseCubic(
        (0.0, 1.0), (0.0, 0.5, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0)))
    reading = _reading(plan)
    assert decode_plan(reading) == plan
    assert reading.origin_ns == 1_000_000_500


@pytest.mark.parametrize("change, kind, reason", BAD)
def test_each_fault_has_its_kind(change, kind, reason):
    with pytest.raises(PlanFault, match=re.escape(reason)) as caught:
        decode_plan(_reading(STANDING, **change))
    assert caught.value.kind == kind
