"""The `jump` action's goals, without rclpy: which goal requests are accepted, the accepted
goals measured until their result, and what the result says.

A goal request goes through the jump command path at once (the planner node's goal
callback); :meth:`GoalBook.offer` accepts the goal only if the planner accepted its jump
(a rejected one is refused with the planner's reason on jump_status and in the log). An
accepted goal is followed by a :class:`~wheelleg_planner.jump_action.JumpTracker` until
its result is due (SUCCEEDED), or it is finished early: the clock went back, no /clock
came for ``clock_timeout`` s of wall time, or the robot did not stay upright (ABORTED).
The ROS layer's goal handle and the future its execute callback awaits are carried
opaquely. Times are the planner core's [s].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from wheelleg_planner.jump_action import (JumpActionConfig, JumpTimes, JumpTracker, Outcome,
                                          StatusSample)
from wheelleg_planner.jump_plan import Phase
from wheelleg_planner.planner import JumpDecision

#: Why a cancel request is refused (the planner's log).
CANCEL_REFUSED = ("jump goal: cancel refused: an accepted jump's plan is with the controller "
                  "and the planner cannot take it back (before takeoff or in flight)")


@dataclass
class JumpGoal:
    """An action goal whose jump the planner accepted: measured until its result."""

    handle: Any  # the ROS goal handle
    waiter: Any  # resolved with the result once the goal is finished (the ROS layer's)
    tracker: JumpTracker
    decision: JumpDecision

    @property
    def jump_id(self) -> int:
        return self.tracker.jump_id


@dataclass(frozen=True)
class GoalResult:
    """A finished goal's Jump.Result (times [s, core time], NaN: not seen) and the line
    to log; ``succeeded`` False: ABORTED (the reason says why)."""

    succeeded: bool
    reason: str
    jump_id: int
    planned_clearance: float  # H_pt planned [m]
    takeoff_time: float  # planned takeoff start p0
    planned_touchdown_time: float  # planned touchdown p3
    outcome: Outcome  # what the robot measured
    line: str


class GoalBook:
    """The goals of the `jump` action (see the module docstring)."""

    def __init__(self, config: JumpActionConfig) -> None:
        self.config = config
        self.latest_status: StatusSample | None = None  # the newest wbc/status
        self.goals: dict[int, JumpGoal] = {}  # by jump id, while measured
        self._offer: tuple[object, JumpDecision] | None = None  # the request being accepted
        self._starting: dict[int, JumpGoal] = {}  # by id(handle): not yet executing

    def offer(self, request: object, decision: JumpDecision) -> bool:
        """The planner's decision on the jump of the goal ``request``: True to accept the
        goal (the planner accepted the jump; :meth:`accept` follows), False to reject it."""
        self._offer = (request, decision) if decision.accepted else None
        return decision.accepted

    def accept(self, request: object, handle: Any, waiter: Any) -> JumpGoal | None:
        """The goal of ``request`` was accepted: measure its jump from now on (None if no
        accepted jump was offered for it)."""
        offer, self._offer = self._offer, None
        if offer is None or offer[0] is not request:
            return None
        decision = offer[1]
        tracker = JumpTracker(decision.jump_id, JumpTimes(*decision.plan.boundaries()),
                              self.config)
        if self.latest_status is not None:
            tracker.on_status(self.latest_status)  # the estimate now, for the first feedback
        goal = JumpGoal(handle, waiter, tracker, decision)
        self.goals[decision.jump_id] = goal
        self._starting[id(handle)] = goal
        return goal

    def started(self, handle: Any) -> JumpGoal | None:
        """The goal of ``handle`` when its execution starts (None if none was accepted)."""
        return self._starting.pop(id(handle), None)

    def active(self) -> list[JumpGoal]:
        """The goals measured now, oldest first."""
        return list(self.goals.values())

    def is_active(self, goal: JumpGoal) -> bool:
        """Whether ``goal`` is still measured (not finished)."""
        return self.goals.get(goal.jump_id) is goal

    # -- what the planner and the robot say ---------------------------------------------

    def on_status(self, sample: StatusSample) -> None:
        """A wbc/status: the newest estimate, and a sample of every goal's jump."""
        self.latest_status = sample
        for goal in self.goals.values():
            goal.tracker.on_status(sample)

    def on_next_jump(self, takeoff: float) -> None:
        """Another jump was accepted, taking off at ``takeoff`` [s]: the landing windows
        of the goals measured end there."""
        for goal in self.goals.values():
            goal.tracker.on_next_jump(takeoff)

    def on_phase(self, jump_id: int, phase: Phase) -> JumpGoal | None:
        """The planner published that jump ``jump_id`` entered ``phase``; its goal, if it
        has one (a feedback is due)."""
        goal = self.goals.get(jump_id)
        if goal is not None:
            goal.tracker.on_phase(phase)
        return goal

    # -- results ------------------------------------------------------------------------

    def finish(self, jump_id: int, abort: str | None = None) -> tuple[JumpGoal, GoalResult]:
        """End the goal of ``jump_id`` with what was measured: SUCCEEDED, or ABORTED
        (``abort`` says why, or the robot did not stay upright)."""
        goal = self.goals.pop(jump_id)
        outcome = goal.tracker.outcome()
        if abort is None and outcome.measured and not outcome.upright:
            abort = "the robot did not stay upright"
        summary = outcome.summary()
        reason = f"{goal.decision.reason}; {summary}"
        if abort is not None:
            reason = f"{abort}; {reason}"
            line = f"jump goal {jump_id} aborted: {abort}; {summary}"
        else:
            line = f"jump goal {jump_id} done: {summary}"
        times = goal.tracker.times
        return goal, GoalResult(
            succeeded=abort is None, reason=reason, jump_id=jump_id,
            planned_clearance=goal.decision.plan.keys.obstacle_height,
            takeoff_time=times.takeoff, planned_touchdown_time=times.touchdown,
            outcome=outcome, line=line)

    def clock_silence(self, silent: float, now: float) -> list[tuple[int, str]]:
        """(jump id, why) of the goals to abort when no /clock came for ``silent`` s of
        wall time (more than clock_timeout: the jump's end would never be seen); ``now``:
        the planner's time [s]."""
        if not self.goals or not silent > self.config.clock_timeout:
            return []
        why = f"no /clock for {silent:.1f} s (at {now:.3f} s): the jump's end was not seen"
        return [(jump_id, why) for jump_id in self.goals]

    def clock_back(self, old_ns: int, new_ns: int) -> list[tuple[int, str]]:
        """(jump id, why) of the goals to abort when /clock went back from ``old_ns`` to
        ``new_ns`` [ns] (the plan starts again: their jumps were dropped)."""
        why = (f"/clock went back from {old_ns * 1e-9:.3f} to {new_ns * 1e-9:.3f} s: the jump "
               "was dropped")
        return [(jump_id, why) for jump_id in self.goals]
