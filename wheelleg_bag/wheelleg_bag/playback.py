"""Timing and topic selection of bag replay (no rclpy).

Replay keeps the recorded spacing of the messages' receive (log) times, divided by the
rate. Re-simulation instead sends each command at the *sim* time at which it was
recorded: the last ``/clock`` value received before it (commands such as
geometry_msgs/Twist carry no stamp of their own).
"""

from __future__ import annotations

import bisect
from typing import Iterable, Sequence

RESIM_TOPICS = ("cmd_vel", "jump_command")  # what a user sends to the graph


def topic_matches(topic: str, wanted: str) -> bool:
    """``wanted`` names ``topic``: equal, or a relative name ``topic`` ends with
    (``cmd_vel`` matches ``/cmd_vel`` and ``/robot1/cmd_vel``)."""
    if wanted.startswith("/"):
        return topic == wanted
    return topic == "/" + wanted or topic.endswith("/" + wanted)


def select_topics(topics: Iterable[str], wanted: Sequence[str] | None) -> list[str]:
    """The bag topics to replay: all if ``wanted`` is None or empty (sorted)."""
    topics = sorted(topics)
    if not wanted:
        return topics
    return [t for t in topics if any(topic_matches(t, w) for w in wanted)]


def wall_offset(log_time_ns: int, first_log_time_ns: int, rate: float) -> float:
    """Seconds after the start of playback at which a message is due."""
    if not rate > 0:
        raise ValueError(f"rate must be > 0, got {rate}")
    return (log_time_ns - first_log_time_ns) * 1e-9 / rate


class SimTimeline:
    """Maps receive times in a bag to the sim time then current (from its /clock)."""

    def __init__(self, clock_samples: Sequence[tuple[int, int]]) -> None:
        """clock_samples: (log time [ns], /clock value [ns]) in log-time order."""
        if not clock_samples:
            raise ValueError("the bag has no /clock messages: it cannot be re-simulated")
        self._log_times = [s[0] for s in clock_samples]
        self._sim_times = [s[1] for s in clock_samples]

    def sim_time_at(self, log_time_ns: int) -> int:
        """Sim time [ns] of the last /clock received at or before ``log_time_ns``
        (the first one if the message came before any)."""
        i = bisect.bisect_right(self._log_times, log_time_ns) - 1
        return self._sim_times[max(i, 0)]
