"""Late torques: proxies that stand in for an in-process loop's controller and apply
its torques later than the lockstep graph does. Everything but ``update`` is the
wrapped controller's."""

from __future__ import annotations

import dataclasses
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Lateness:
    """A controller slower than the control period (:class:`LateCommands`): each state
    costs it ``base`` [s] + an exponential of mean ``tail`` [s], drawn with ``seed``."""

    base: float
    tail: float
    seed: int


class DelayedController:
    """Stands in for loop.controller: each update runs the real controller on this tick's
    inputs, and returns its output with the torques of ``ticks`` ticks earlier (the first
    ticks, with nothing older, repeat the first torques). Everything else is the
    controller's."""

    def __init__(self, controller: Any, ticks: int = 1) -> None:
        if ticks < 1:
            raise ValueError(f"ticks must be >= 1, got {ticks}")
        self._controller = controller
        self._ticks = ticks
        self._queue: deque[np.ndarray] = deque()

    def update(self, measurements: Any, reference: Any) -> Any:
        """The controller's output of this tick with the torques [N m] of ``ticks``
        ticks earlier."""
        out = self._controller.update(measurements, reference)
        self._queue.append(np.array(out.torques, dtype=float))
        torques = self._queue.popleft() if len(self._queue) > self._ticks else self._queue[0]
        return dataclasses.replace(out, torques=torques.copy())

    def __getattr__(self, name: str) -> Any:
        return getattr(self._controller, name)


class LateCommands:
    """Stands in for loop.controller as a free-running graph whose controller is slower
    than the control ``period`` [s]: the controller works on a state only when it is free
    (it skips the others, as the node does) and takes ``lateness.base`` + an exponential
    of mean ``lateness.tail`` [s] to answer it; each period the simulator applies the
    newest command that has arrived before it steps (the held command otherwise).
    ``fresh`` and ``late`` count the periods, ``oldest`` the largest age of an applied
    command [periods]. The simulator's switch to the safe command after
    ``gate.hold_time`` (10 periods) is not modelled."""

    def __init__(self, controller: Any, period: float, lateness: Lateness) -> None:
        self._controller = controller
        self._period, self._base, self._tail = period, lateness.base, lateness.tail
        self._rng = np.random.default_rng(lateness.seed)
        self._tick = 0
        self._free_at = 0.0  # [s] of sim time
        self._sent: list[tuple[float, int, np.ndarray]] = []  # (arrival [s], state tick, torques)
        self._applied: tuple[float, int, np.ndarray] | None = None
        self._last_out: Any = None
        self.fresh = self.late = self.oldest = 0

    def update(self, measurements: Any, reference: Any) -> Any:
        """The newest output [N m] that has arrived by the end of this period (the
        controller computes one when it is free)."""
        now = self._tick * self._period
        if self._free_at <= now + 1e-12:
            self._last_out = self._controller.update(measurements, reference)
            self._free_at = now + self._base + self._rng.exponential(self._tail)
            self._sent.append((self._free_at, self._tick,
                               np.array(self._last_out.torques, dtype=float)))
        arrived = [c for c in self._sent if c[0] <= now + self._period]
        if arrived:
            self._applied = max(arrived, key=lambda c: c[1])
            self._sent = [c for c in self._sent if c[1] > self._applied[1]]
        age = self._tick - self._applied[1] if self._applied is not None else 0
        self.oldest = max(self.oldest, age)
        self.fresh, self.late = self.fresh + (age == 0), self.late + (age > 0)
        self._tick += 1
        torques = self._applied[2] if self._applied is not None else np.zeros_like(
            np.asarray(self._last_out.torques, dtype=float))
        return dataclasses.replace(self._last_out, torques=torques.copy())

    def __getattr__(self, name: str) -> Any:
        return getattr(self._controller, name)
