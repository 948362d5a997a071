"""When the recorder's loop discovers topics, flushes the bag and reports gaps, and how
it takes what is left after a stop signal (monotonic wall-clock seconds; no rclpy).

The loop takes every subscription's messages each round and sleeps :data:`POLL_PERIOD`
between rounds; after the taking, a round runs what is due, in this order: discovery
(every ``discovery_period``, the first round included), a flush (every
``flush_period``), the gap news (at most one line every :data:`REPORT_PERIOD`). Each
task is next due one period after the round that ran it.

Why one loop that takes in batches, with no executor and no per-message callback
(scripts/bench_recorder.py; 2 cores, Python holds the GIL): with the EventsExecutor's
per-message dispatch the recorder cost 17-33 us of CPU per message; taking in batches
about half (Fast DDS's receive thread ~4 us, taking ~2 us, the mcap library ~5 us).
Between rounds DDS keeps receiving into each subscription's keep-last history of
``subscription_depth`` and acknowledges, so publishers' histories never wait on the
recorder. Compressing a chunk takes a few ms, covered by that depth: no writer thread.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

POLL_PERIOD = 0.005  # [s] sleep between two rounds of taking; 25 messages of a 5 kHz topic
REPORT_PERIOD = 1.0  # [s] at most one log line of new gaps and losses per period
MAX_DRAIN = 1.0  # [s] taking already delivered messages after a stop signal
SETTLE = 0.05  # [s] after a round that took nothing, wait this long and try once more


@dataclass(frozen=True)
class Due:
    """What one round of the loop runs after taking."""

    discover: bool
    flush: bool
    report: bool


class RecorderSchedule:
    """The periodic tasks of the recorder's loop (see the module docstring)."""

    def __init__(self, now: float, discovery_period: float, flush_period: float,
                 report_period: float = REPORT_PERIOD) -> None:
        """now: the loop's start [s]; the periods [s]."""
        self._periods = (discovery_period, flush_period, report_period)
        self._next = [0.0, now + flush_period, now + report_period]

    def due(self, now: float) -> Due:
        """The tasks due at ``now`` [s]; each is then next due a period later."""
        due = [now >= when for when in self._next]
        for i, period in enumerate(self._periods):
            if due[i]:
                self._next[i] = now + period
        return Due(*due)


def drain_after_stop(take: Callable[[], int], clock: Callable[[], float] = time.monotonic,
                     sleep: Callable[[float], None] = time.sleep,
                     limit: float = MAX_DRAIN, settle: float = SETTLE) -> None:
    """Take (``take()``: one round, how many messages) what DDS has delivered already,
    for at most ``limit`` [s]: until a round takes nothing twice ``settle`` [s] apart."""
    deadline = clock() + limit
    while clock() < deadline:
        if take() == 0:
            sleep(settle)
            if take() == 0:
                break
