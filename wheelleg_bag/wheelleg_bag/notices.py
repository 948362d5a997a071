"""Warnings said once: a topic the recorder cannot record, a batch it could not write,
a failing graph query are named the first time, not every round (no rclpy)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Notice:
    """A warning line (``text``), given once per ``key``."""

    key: str
    text: str


class OncePerKey:
    """Which notices are new: :meth:`first` is True for a key once."""

    def __init__(self) -> None:
        self._seen: set[str] = set()

    def first(self, key: str) -> bool:
        """True the first time ``key`` is asked for, False after."""
        if key in self._seen:
            return False
        self._seen.add(key)
        return True
