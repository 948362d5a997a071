"""The planner's sampled reference as the controller takes it, as plain values (no rclpy).

:class:`ReferenceReading` is a ``body_reference`` (the planner's sampled reference, the
planner's sign of life). The plan itself is wheelleg_common.plan_reading's PlanReading.
"""

from __future__ import annotations

from dataclasses import dataclass

from wheelleg_common.reference import BodyReferenceSample, Phase


@dataclass(frozen=True)
class ReferenceReading:
    """A received body_reference: header stamp (sec, nanosec), the phase's value and the
    sample's other fields in BodyReferenceSample's order (phase_elapsed ... wheel_vz)."""

    sec: int
    nanosec: int
    phase: int
    values: tuple[float, ...]

    def sample(self) -> BodyReferenceSample:
        """The BodyReferenceSample (ValueError: an unknown phase)."""
        return BodyReferenceSample(Phase(self.phase), *self.values)
