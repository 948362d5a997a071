"""A jump command before the planner core plans it (no rclpy): its checks, the time it is
planned for and the distance to the obstacle then.

:func:`admit_jump` checks a :class:`StampedJumpRequest` (a wheelleg_msgs/JumpCommand as
plain data) in order: a malformed stamp, malformed fields (validation.command_problem), a
planner that is not ready, then the stamp's window (:class:`StampWindow`); an admitted
command is planned for its stamp if that is ahead of the clock (at once: the plan
reaches the controller ahead of time), else at the clock's effective time
(PlanClock.effective_time). Stamp 0 means now. :func:`compensated_distance` moves an
obstacle distance measured at the stamp to the time the jump is planned at.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from wheelleg_common.input_faults import stamp_problem
from wheelleg_planner.config import PlannerConfig
from wheelleg_planner.plan_clock import PlanClock
from wheelleg_planner.planner import JumpRequest
from wheelleg_planner.refusal import Refusal
from wheelleg_planner.validation import command_problem

#: A jump stamp within this of the wall clock, on a sim-time graph, is called wall time in
#: the rejection's reason (only the wording depends on it) [s].
WALL_STAMP_WINDOW = 86400.0

#: What a rejection of its stamp tells the sender to do.
STAMP_FIX = "send stamp 0 (= now) or the /clock time"


@dataclass(frozen=True)
class StampedJumpRequest:
    """A wheelleg_msgs/JumpCommand (or a Jump goal, stamped 0): the header stamp [s, ns]
    and the fields of :class:`~wheelleg_planner.planner.JumpRequest` [m] (the distance
    along the heading, measured at the stamp)."""

    stamp_sec: int
    stamp_nanosec: int
    obstacle_height: float
    wheel_clearance: float
    has_distance: bool
    distance_to_obstacle: float
    obstacle_depth: float

    @property
    def stamp_ns(self) -> int:
        """The stamp [ns] (negative seconds allowed: never raises)."""
        return self.stamp_sec * 1_000_000_000 + self.stamp_nanosec

    @property
    def asked_clearance(self) -> float:
        """The H_pt the command asks for [m], as jump_status echoes it for a rejection:
        its wheel_clearance unless that is 0, else its obstacle_height (as sent, NaN
        too)."""
        return self.wheel_clearance if self.wheel_clearance != 0.0 else self.obstacle_height

    def describe(self) -> str:
        """'(obstacle top 0.35 m, H_pt 0.45 m, 2 m ahead, 0.3 m deep)' for the log."""
        parts = []
        if self.obstacle_height != 0.0:
            parts.append(f"obstacle top {self.obstacle_height:g} m")
        if self.wheel_clearance != 0.0:
            parts.append(f"H_pt {self.wheel_clearance:g} m")
        if self.has_distance:
            parts.append(f"{self.distance_to_obstacle:g} m ahead, "
                         f"{self.obstacle_depth:g} m deep")
        return "(" + ", ".join(parts or ["no height"]) + ")"

    def request(self, distance: float) -> JumpRequest:
        """The planner core's request, with the obstacle ``distance`` [m] at the time
        the jump is planned at (:func:`compensated_distance`)."""
        return JumpRequest(obstacle_height=self.obstacle_height,
                           has_distance=self.has_distance, distance_to_obstacle=distance,
                           obstacle_depth=self.obstacle_depth,
                           wheel_clearance=self.wheel_clearance)


@dataclass(frozen=True)
class StampWindow:
    """How far from the clock a jump's stamp may be: at most ``max_schedule_ahead`` s
    ahead and ``max_command_age`` s behind. ``sim_time``: a stamp far ahead that is
    near the wall clock is called wall-clock time in the reason."""

    max_schedule_ahead: float  # [s]
    max_command_age: float  # [s]
    sim_time: bool

    def judge(self, stamp_ns: int, now_ns: int, now: float, wall_time: float
              ) -> tuple[Refusal, str] | None:
        """(FUTURE or STALE, why) if a jump stamped ``stamp_ns`` [ns] may not be planned
        at the clock ``now_ns`` [ns] (``now``: the same in core time [s]; ``wall_time``:
        the wall clock [s since the epoch]); None if it may (stamp 0: now)."""
        if stamp_ns == 0:
            return None
        ahead = (stamp_ns - now_ns) * 1e-9 if stamp_ns > 0 else 0.0
        stamp = stamp_ns * 1e-9
        if ahead > self.max_schedule_ahead:
            why = (f"stamped {stamp:.3f} s, {ahead:.3f} s ahead of the clock ({now:.3f} s; "
                   f"more than max_schedule_ahead {self.max_schedule_ahead:g} s)")
            if self.sim_time and abs(stamp - wall_time) < WALL_STAMP_WINDOW:
                why += (": that is wall-clock time (header: auto or now on a sim-time graph); "
                        + STAMP_FIX)
            else:
                why += f"; for a jump now {STAMP_FIX}"
            return Refusal.FUTURE, why
        if -ahead > self.max_command_age:
            return Refusal.STALE, (
                f"stamped {stamp:.3f} s, {-ahead:.3f} s before the clock ({now:.3f} s; more "
                f"than max_command_age {self.max_command_age:g} s): a stale command "
                f"does not fire now; for a jump now {STAMP_FIX}")
        return None


@dataclass(frozen=True)
class JumpAdmission:
    """What :func:`admit_jump` says: refused (``refusal``, ``reason``) or admitted, to be
    planned at ``due`` [s, core time]."""

    refusal: Refusal | None
    reason: str = ""
    due: float = math.nan

    @property
    def admitted(self) -> bool:
        return self.refusal is None


def admit_jump(command: StampedJumpRequest, config: PlannerConfig | None,
               not_ready: str | None, clock: PlanClock, window: StampWindow,
               wall_time: float) -> JumpAdmission:
    """Whether ``command`` goes to the planner core, and when it is planned for (see
    the module docstring). ``config``: the planner's (None before robot_description: its
    fields are then not checked); ``not_ready``: why the planner cannot plan yet, if so;
    ``wall_time``: the wall clock [s since the epoch] (the wording of a wall stamp)."""
    problem = stamp_problem(command.stamp_sec, command.stamp_nanosec)
    if problem is not None:
        return JumpAdmission(Refusal.STAMP, problem)
    if config is not None:
        problem = command_problem(command.obstacle_height, command.wheel_clearance,
                                  command.has_distance, command.distance_to_obstacle,
                                  command.obstacle_depth, config)
        if problem is not None:
            return JumpAdmission(Refusal.VALUE, problem)
    if not_ready is not None:
        return JumpAdmission(Refusal.NOT_READY, not_ready)
    stamp_ns, now_ns = command.stamp_ns, clock.now_ns()
    outside = window.judge(stamp_ns, now_ns, clock.plan_time(now_ns), wall_time)
    if outside is not None:
        return JumpAdmission(*outside)
    if stamp_ns > 0 and stamp_ns > now_ns:
        return JumpAdmission(None, due=clock.plan_time(stamp_ns))
    return JumpAdmission(None, due=clock.effective_time())


def compensated_distance(command: StampedJumpRequest, stamp: float, t: float,
                         forward_speed: Callable[[float], float]) -> float:
    """The obstacle's distance [m] at ``t`` [s, core time] of a command whose distance
    was measured at its stamp ``stamp`` [s, core time]: the robot drives on at the
    reference's ``forward_speed(t)`` [m/s] from the stamp to t (a stamp 0, a stamp not
    before t, no distance or a non-finite one: as sent)."""
    distance = command.distance_to_obstacle
    if command.has_distance and command.stamp_ns > 0 and stamp < t and math.isfinite(distance):
        distance -= forward_speed(t) * (t - stamp)
    return distance
