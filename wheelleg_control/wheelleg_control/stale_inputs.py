"""Stale inputs (no rclpy): no joint state for ``timeout`` s of wall time, once states have
come and one was answered, makes the controller send the safe command until states come
again. Times [s] of a monotonic wall clock (sim time stops when the simulator does)."""

from __future__ import annotations


class StaleInputs:
    """The joint states' wall-clock watch; ``stale`` while they are."""

    def __init__(self, timeout: float, wall: float) -> None:
        self.timeout = timeout
        self.last_wall = wall  # the last joint state accepted (the start before any)
        self.seen = False
        self.stale = False

    def heard(self, wall: float) -> bool:
        """A joint state accepted at ``wall``; True if it ends a stale spell."""
        self.last_wall, self.seen = wall, True
        back, self.stale = self.stale, False
        return back

    def lapsed(self, wall: float, answered: bool) -> bool:
        """True once when the states have been quiet for longer than the timeout at
        ``wall`` (``answered``: a state was answered on this timeline)."""
        if self.seen and answered and not self.stale and wall - self.last_wall > self.timeout:
            self.stale = True
            return True
        return False
