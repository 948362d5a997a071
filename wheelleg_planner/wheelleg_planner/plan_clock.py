"""The planner node's time, without rclpy: ROS times [ns] and the planner core's [s].

Core times are seconds from ``origin_ns``: 0 on sim time (so core time is sim time),
the node's start on the wall clock. With sim time the clock is the latest ``/clock``;
a command takes effect ``command_lead`` s after it, except while sim time has not
started (the clock has not moved from its first tick), when it takes effect at once:
what makes a lockstep run repeatable. :class:`ReferenceSchedule` says which ticks get a
``body_reference``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass
class PlanClock:
    """The planner's clock: ``sim_time`` (the latest /clock) or the wall clock
    (``wall_ns``: the ROS clock's now [ns])."""

    sim_time: bool
    origin_ns: int  # [ns] ROS time of core time 0
    command_lead: float  # [s] a command takes effect this long after the clock
    wall_ns: Callable[[], int]  # [ns] the ROS clock without sim time
    clock_ns: int | None = None  # [ns] the latest /clock (sim time)
    first_clock_ns: int | None = None  # [ns] the first /clock of this timeline

    def now_ns(self) -> int:
        """Current time [ns]: the latest /clock with sim time (0 before the first)."""
        if self.sim_time:
            return self.clock_ns if self.clock_ns is not None else 0
        return self.wall_ns()

    def plan_time(self, t_ns: int) -> float:
        """Planner-core time [s] of the ROS time ``t_ns`` [ns]."""
        return (t_ns - self.origin_ns) * 1e-9

    def now(self) -> float:
        """Current planner-core time [s]."""
        return self.plan_time(self.now_ns())

    def ros_ns(self, t: float) -> int:
        """ROS time [ns] of the planner-core time ``t`` [s]."""
        return self.origin_ns + round(t * 1e9)

    def on_clock(self, t_ns: int) -> bool:
        """An accepted /clock at ``t_ns`` [ns]: True if it is a new tick (a repeated or
        older one has nothing new to say)."""
        if self.clock_ns is not None and t_ns <= self.clock_ns:
            return False
        self.clock_ns = t_ns
        if self.first_clock_ns is None:
            self.first_clock_ns = t_ns
        return True

    def restart(self) -> None:
        """Sim time starts again (a restarted simulator): no /clock yet."""
        self.clock_ns = self.first_clock_ns = None

    def effective_time(self) -> float:
        """When a command received now takes effect [s, core time]: the clock plus
        command_lead, or the clock itself while sim time has not started."""
        now = self.now()
        if self.sim_time and self.clock_ns == self.first_clock_ns:
            return now
        return now + self.command_lead

    def not_ready(self) -> str | None:
        """Why there is no time to plan at yet, if so."""
        if self.sim_time and self.clock_ns is None:
            return "no /clock yet (use_sim_time is true)"
        return None


@dataclass
class ReferenceSchedule:
    """Which ticks publish a body_reference: on the wall clock every timer tick; with sim
    time one per /clock that crosses a multiple of ``period_ns`` [ns]."""

    period_ns: int
    every_tick: bool  # the wall clock: the node's timer runs at the rate itself
    next_ns: int = 0  # [ns] the next multiple of the period due

    def due(self, t_ns: int) -> bool:
        """Whether the tick at ``t_ns`` [ns] publishes a reference (then the next one is
        due at the next multiple of the period)."""
        if not (self.every_tick or t_ns >= self.next_ns):
            return False
        self.next_ns = (t_ns // self.period_ns + 1) * self.period_ns
        return True

    def restart(self) -> None:
        """Sim time starts again: the first tick publishes."""
        self.next_ns = 0
