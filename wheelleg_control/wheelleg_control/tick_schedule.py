"""Which control ticks get a periodic output (no rclpy): the first tick at or after each
multiple of a period of sim time (the ticks' state stamps), as wbc/status at status_rate
and /tf at tf_rate."""

from __future__ import annotations


class TickSchedule:
    """Due on the first tick at or after each multiple of 1 / ``rate`` [Hz of sim time];
    ``rate`` 0: every tick."""

    def __init__(self, rate: float) -> None:
        if not rate >= 0.0:
            raise ValueError(f"rate must be >= 0 Hz, got {rate}")
        self.period_ns = round(1e9 / rate) if rate > 0 else 0
        self.last_ns = -1  # stamp of the last tick that was due [ns]

    def due(self, stamp_ns: int) -> bool:
        """Whether the tick stamped ``stamp_ns`` [ns] gets the output (then it counts as
        the last one)."""
        period = self.period_ns
        if period == 0 or self.last_ns < 0 or stamp_ns // period != self.last_ns // period:
            self.last_ns = stamp_ns
            return True
        return False

    def reset(self) -> None:
        """A new timeline: the next tick is due."""
        self.last_ns = -1
