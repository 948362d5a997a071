"""wheelleg_planner.jump_goals: a goal is accepted only for a jump the planner accepted; an
accepted goal is measured until its result (SUCCEEDED, or ABORTED with the reason)."""

from __future__ import annotations

import math

import pytest

from wheelleg_planner.jump_action import JumpActionConfig, StatusSample
from wheelleg_planner.jump_goals import GoalBook
from wheelleg_planner.jump_plan import Phase
from wheelleg_planner.planner import JumpDecision, JumpPlanner, JumpRequest

CONFIG = JumpActionConfig(landing_window=1.0, upright_tilt=0.5, feedback_period=0.1,
                          clock_timeout=5.0)


def accepted(config, robot, t: float = 1.0) -> JumpDecision:
    planner = JumpPlanner(config, robot)
    decision = planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.45), t)
    assert decision.accepted
    return decision


def status(t: float, pitch: float = 0.0, contact: bool = True) -> StatusSample:
    return StatusSample(time=t, torso_height=0.85, roll=0.0, pitch=pitch, left_contact=contact,
                        right_contact=contact, forward_speed=0.0, reference_speed=0.0)


def book(robot) -> GoalBook:
    return GoalBook(CONFIG)


def test_only_an_accepted_jump_makes_an_accepted_goal(config, robot):
    """A rejected jump rejects the goal; an accepted one is accepted and measured (with
    the newest estimate); the goal's handle starts it once; another request's offer is
    not taken for it."""
    goals = book(robot)
    request, handle = object(), object()
    assert not goals.offer(request, JumpDecision(False, "why not", None, 0))
    assert goals.accept(request, handle, None) is None and not goals.active()
    goals.on_status(status(0.5))
    decision = accepted(config, robot)
    assert goals.offer(request, decision)
    assert goals.accept(object(), handle, None) is None, "an offer is for its request only"
    assert goals.offer(request, decision)
    goal = goals.accept(request, handle, "waiter")
    assert goal is not None and goal.jump_id == 1 and goal.waiter == "waiter"
    assert goals.active() == [goal] and goals.is_active(goal)
    assert goal.tracker.feedback(0.6).torso_height == 0.85, "the estimate at acceptance"
    assert goals.started(handle) is goal and goals.started(handle) is None


def test_result_succeeded_or_aborted(config, robot):
    """The result: SUCCEEDED with the plan's summary and what was measured; ABORTED when
    the robot did not stay upright, or with the reason given (the clock went back, no
    /clock for longer than clock_timeout)."""
    goals = book(robot)
    decision = accepted(config, robot)
    request = object()
    goals.offer(request, decision)
    goal = goals.accept(request, object(), None)
    takeoff, _, touchdown, _ = decision.plan.boundaries()
    assert goals.on_phase(1, Phase.TAKEOFF) is goal and goals.on_phase(2, Phase.TAKEOFF) is None
    for t in (takeoff + 0.01, touchdown + 0.01):
        goals.on_status(status(t, pitch=0.7))
    _, result = goals.finish(1)
    assert not result.succeeded and not goals.active() and not goals.is_active(goal)
    assert result.reason.startswith("the robot did not stay upright; jump 1: H_pt 0.450 m")
    assert result.line.startswith("jump goal 1 aborted: the robot did not stay upright; ")
    assert result.planned_clearance == pytest.approx(0.45)
    assert (result.takeoff_time, result.planned_touchdown_time) == (takeoff, touchdown)

    goals.on_status(status(0.0))  # the newest estimate, before the takeoff
    goals.offer(request, decision)
    goals.accept(request, object(), None)
    assert goals.clock_silence(4.0, 3.0) == []
    assert goals.clock_silence(6.0, 3.0) == [
        (1, "no /clock for 6.0 s (at 3.000 s): the jump's end was not seen")]
    assert goals.clock_back(5_000_000_000, 0) == [
        (1, "/clock went back from 5.000 to 0.000 s: the jump was dropped")]
    _, result = goals.finish(1)
    assert result.succeeded and result.line == (
        "jump goal 1 done: nothing measured (no wbc/status during the jump)")
    assert not result.outcome.measured and math.isnan(result.outcome.apex_clearance)
    assert goals.clock_silence(60.0, 3.0) == [] and goals.clock_back(1, 0) == []
