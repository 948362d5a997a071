"""A received reference plan as plain values, and its structural checks (no rclpy).

:class:`PlanReading` is what a ``body_plan`` (wheelleg_msgs/BodyPlan) carries: its stamp
(the plan's time origin), revision, ``changed_from`` [s from the origin], phases and the
seven channels' knots [s from the origin] and cubic coefficients.
:func:`decode_plan` makes its ReferencePlan, or says what is wrong with it as a
:class:`PlanFault` with a ``kind``: 'non_finite' (a non-finite time or coefficient) or
'structure' (anything else). ``wheelleg_ros.plan_message`` converts the message.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

from wheelleg_common.plan import ORDER, PiecewiseCubic, ReferencePlan
from wheelleg_common.reference import Phase

#: Most segments per channel (and phases) a received plan may have: bounds the work of
#: checking and sampling it.
MAX_SEGMENTS = 256


class PlanFault(ValueError):
    """A plan that cannot be decoded: ``kind`` 'non_finite' or 'structure', the reason."""

    def __init__(self, kind: str, reason: str) -> None:
        super().__init__(reason)
        self.kind = kind


@dataclass(frozen=True)
class PlanReading:
    """A received body_plan: header stamp (sec, nanosec), revision, changed_from [s],
    phase_starts [s], phases (Phase values), jump_ids, channels (ReferencePlan.CHANNELS
    name -> (knots [s], coefficients)); ``gid`` the publisher's GID where known."""

    sec: int
    nanosec: int
    revision: int
    changed_from: float
    phase_starts: Sequence[float]
    phases: Sequence[int]
    jump_ids: Sequence[int]
    channels: Mapping[str, tuple[Sequence[float], Sequence[float]]]
    gid: bytes | None = None

    @property
    def origin_ns(self) -> int:
        """The plan's time origin [ns] (its header stamp)."""
        return self.sec * 1_000_000_000 + self.nanosec


def decode_plan(reading: PlanReading) -> ReferencePlan:
    """The ReferencePlan of ``reading``; PlanFault says what makes it unusable: sizes,
    non-finite or non-increasing times, non-finite coefficients, an unknown phase, a last
    segment that is not constant, too many segments."""
    starts = tuple(reading.phase_starts)
    phases = tuple(reading.phases)
    ids = tuple(reading.jump_ids)
    if (not 1 <= len(starts) <= MAX_SEGMENTS or len(phases) != len(starts)
            or len(ids) != len(starts)):
        raise PlanFault("structure", (
            f"phases: {len(starts)} starts, {len(phases)} phases, {len(ids)} jump ids (need "
            f"equal counts, 1 to {MAX_SEGMENTS})"))
    _check_times("phase_starts", starts)
    known = {int(p) for p in Phase}
    bad = sorted({p for p in phases if p not in known})
    if bad:
        raise PlanFault("structure", f"unknown phase value(s) {bad}")
    channels = {}
    for name in ReferencePlan.CHANNELS:
        knots, coefficients = (tuple(values) for values in reading.channels[name])
        if not 1 <= len(knots) <= MAX_SEGMENTS or len(coefficients) != ORDER * len(knots):
            raise PlanFault("structure", (
                f"{name}: {len(knots)} knots and {len(coefficients)} coefficients (need 1 to "
                f"{MAX_SEGMENTS} knots, {ORDER} coefficients each)"))
        _check_times(f"{name} knots", knots)
        if not all(math.isfinite(c) for c in coefficients):
            raise PlanFault("non_finite", f"{name}: non-finite coefficient")
        if any(c != 0.0 for c in coefficients[-ORDER + 1:]):
            raise PlanFault("structure", f"{name}: the last segment is not constant (the "
                                         "reference would grow without bound)")
        channels[name] = PiecewiseCubic(knots, coefficients)
    return ReferencePlan(starts, tuple(Phase(p) for p in phases), ids, **channels)


def _check_times(what: str, times: tuple[float, ...]) -> None:
    if not all(math.isfinite(t) for t in times):
        raise PlanFault("non_finite", f"{what}: non-finite time")
    if any(b <= a for a, b in zip(times, times[1:])):
        raise PlanFault("structure", f"{what}: times do not strictly increase")
