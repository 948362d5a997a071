"""Why the planner node refused a command before planning it (no rclpy)."""

from __future__ import annotations

from enum import Enum


class Refusal(Enum):
    """A command refused before the planner core saw it. The value of a bad input is
    its kind label for InputFaults (counted, logged throttled, on diagnostics as
    ``refused <topic> <kind>``)."""

    STAMP = "stamp"  # a malformed header stamp (negative, nanosec >= 1e9)
    VALUE = "value"  # malformed fields (NaN, negative heights, ...)
    FUTURE = "future"  # a jump due more than max_schedule_ahead after the clock
    STALE = "stale"  # a jump stamped more than max_command_age before the clock
    NOT_READY = "not ready"  # not bad input: no robot_description or /clock yet

    @property
    def bad_input(self) -> bool:
        """Whether the refusal counts as bad input (every kind but NOT_READY)."""
        return self is not Refusal.NOT_READY
