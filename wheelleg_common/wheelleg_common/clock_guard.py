"""The sim-time guard, pure (no rclpy): which stamps of a clock are accepted.

:class:`ClockGate` judges each stamp of a timeline (/clock, or a sensor's stamps):
malformed stamps (negative seconds, nanoseconds outside [0, 1e9)), forward steps larger
than ``max_jump`` and backward steps are refused; a simulator never jumps, so the first
stamp is accepted at once if it is within ``max_jump`` of 0, and a timeline of its own
(a restarted simulator, a looping bag) is followed once ``resync_count`` consecutive
refused stamps form one (each later than the one before, by at most ``max_jump``; at the
start of sim time a repeated stamp counts too). One stray message, or a stranger
repeating one stamp, never moves the clock. ``wheelleg_ros.sim_clock.SimClock`` applies
it to a node's /clock.
"""

from __future__ import annotations

from dataclasses import dataclass
from wheelleg_common.input_faults import NANOSECONDS, stamp_problem


@dataclass(frozen=True)
class SimClockConfig:
    """Parameters of the /clock check; a node's parameters ``max_clock_jump`` and
    ``clock_resync_count`` (the names the refusal reasons give).

    max_jump: largest forward step of /clock from the last accepted one [s of sim time];
        a larger one is refused (a simulator publishes every 10 ms of sim time and never
        catches up: a 1e9 s step is a stranger's or a bug).
    resync_count: this many consecutive refused ticks that form a timeline of their own
        (each later than the previous by at most max_jump) are followed [-]: a restarted
        simulator, a looping bag, a wrong first clock.
    """

    max_jump: float
    resync_count: int

    def __post_init__(self) -> None:
        if not self.max_jump > 0:
            raise ValueError(f"max_clock_jump must be > 0 s, got {self.max_jump}")
        if not self.resync_count >= 1:
            raise ValueError(f"clock_resync_count must be >= 1, got {self.resync_count}")


@dataclass(frozen=True)
class ClockVerdict:
    """What :meth:`ClockGate.check` made of one /clock.

    t_ns: the accepted time [ns], None if refused.
    new: accepted and later than the previous accepted time (or the first, or a resync);
        False for a repeat of the same time (a lockstep simulator republishes its start).
    kind: refusal kind for InputFaults ('stamp', 'jump', 'backward'), '' if accepted.
    reason: why it was refused, or, accepted after resync_count refused ticks, what that
        did; '' otherwise.
    resynced: accepted as a new timeline after resync_count refused ticks, away from an
        accepted clock (not for a first clock followed that way).
    """

    t_ns: int | None
    new: bool = False
    kind: str = ""
    reason: str = ""
    resynced: bool = False

    @property
    def accepted(self) -> bool:
        return self.t_ns is not None


class ClockGate:
    """The /clock check, without rclpy (see the module doc)."""

    def __init__(self, config: SimClockConfig) -> None:
        self.config = config
        self.max_jump_ns = round(config.max_jump * NANOSECONDS)
        self.last_ns: int | None = None  # the last accepted time
        self._candidate_ns: int | None = None  # the latest refused tick
        self._candidate_count = 0  # refused ticks in a row that form one timeline

    def check(self, sec: int, nanosec: int) -> ClockVerdict:
        """Judge a builtin_interfaces/Time (sec, nanosec) of /clock; never raises."""
        problem = stamp_problem(sec, nanosec)
        if problem is not None:
            return ClockVerdict(None, kind="stamp", reason=problem)
        t_ns = sec * NANOSECONDS + nanosec
        # Before the first clock the reference is the start of sim time, 0.
        last = 0 if self.last_ns is None else self.last_ns
        step = t_ns - last
        if 0 <= step <= self.max_jump_ns:
            return self._accept(t_ns, new=self.last_ns is None or step > 0)
        self._follow_candidate(t_ns)
        max_jump, count = self.config.max_jump, self.config.resync_count
        if self._candidate_count >= count:
            old = self.last_ns
            self._accept(t_ns, new=True)
            if old is None:
                return ClockVerdict(t_ns, True, reason=(
                    f"first clock {t_ns * 1e-9:.3f} s, followed after {count} consecutive "
                    "ticks on its timeline (a graph already running, or a replay)"))
            return ClockVerdict(t_ns, True, resynced=True, reason=(
                f"clock moved from {old * 1e-9:.3f} s to {t_ns * 1e-9:.3f} s after "
                f"{count} consecutive ticks on that timeline (a restarted simulator or a "
                "replay)"))
        seconds = t_ns * 1e-9
        follow = f"a timeline of its own is followed after clock_resync_count {count} ticks"
        if self.last_ns is None:
            return ClockVerdict(None, kind="jump", reason=(
                f"first /clock {seconds:.3f} s is not the start of sim time (more than "
                f"max_clock_jump {max_jump:g} s after 0; {follow})"))
        if step > 0:
            return ClockVerdict(None, kind="jump", reason=(
                f"/clock {seconds:.3f} s jumps {step * 1e-9:.3f} s ahead of the last "
                f"accepted {last * 1e-9:.3f} s (more than max_clock_jump {max_jump:g} s)"))
        return ClockVerdict(None, kind="backward", reason=(
            f"/clock {seconds:.3f} s is {-step * 1e-9:.3f} s before the last accepted "
            f"{last * 1e-9:.3f} s ({follow})"))

    def _accept(self, t_ns: int, new: bool) -> ClockVerdict:
        self.last_ns = t_ns
        self._candidate_ns, self._candidate_count = None, 0
        return ClockVerdict(t_ns, new)

    def _follow_candidate(self, t_ns: int) -> None:
        """Count a refused tick towards a timeline of its own: it counts if later than
        the previous refused one by at most max_jump. The same time again counts only
        at the start of sim time (t <= max_jump: a restarted lockstep simulator
        republishes its start state until a controller answers); elsewhere it leaves
        the count (a stranger repeating one stamp). Anything else starts a new
        candidate timeline."""
        previous = self._candidate_ns
        if previous is not None and t_ns == previous:
            if t_ns <= self.max_jump_ns:
                self._candidate_count += 1
            return
        if previous is not None and 0 < t_ns - previous <= self.max_jump_ns:
            self._candidate_count += 1
        else:
            self._candidate_count = 1
        self._candidate_ns = t_ns


