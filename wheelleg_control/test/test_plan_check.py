"""plan_check.py: every reference field bounded by physics, jump phases that make jumps,
and a plan's phase now consistent with the phase the controller tracks."""

from __future__ import annotations

import dataclasses

import pytest

from wheelleg_common.params import config_dir, dataclass_from_params, read_params_file
from wheelleg_common.plan import PiecewiseCubic, ReferencePlan
from wheelleg_common.reference import Phase
from wheelleg_control.plan_check import PlanLimits, jump_problem, phase_problem, plan_problem
from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.parameters import load_planner_config
from wheelleg_planner.planner import JumpPlanner, JumpRequest


@pytest.fixture(scope="module")
def limits() -> PlanLimits:
    """config/controller.yaml plan_limits derived for the package URDF."""
    from wheelleg_control.controller_parameters import load_derived_controller
    from wheelleg_description.files import urdf_path

    return load_derived_controller(RobotModel.from_file(urdf_path())).plan_limits


def _jump_plan(robot_model, speed: float, height: float) -> ReferencePlan:
    planner = JumpPlanner(load_planner_config(), robot_model)
    planner.set_velocity_command(speed, 0.0, 0.0)
    decision = planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=height),
                                    4.0)
    assert decision.accepted, decision.reason
    return planner.reference


@pytest.mark.parametrize("speed, height", [(0.0, 0.25), (2.0, 0.45), (2.5, 0.515)])
def test_the_planners_jumps_pass(robot_model, limits, speed, height):
    """The planner's own plans (the extremes of its jumps and speeds) are trackable."""
    assert plan_problem(_jump_plan(robot_model, speed, height), robot_model, limits) is None


def test_turning_plans_pass(robot_model, limits):
    planner = JumpPlanner(load_planner_config(), robot_model)
    assert planner.set_velocity_command(1.0, 1.0, 0.0).accepted
    assert plan_problem(planner.reference, robot_model, limits) is None


def _standing() -> ReferencePlan:
    return ReferencePlan.standing(0.0, 0.85, 0.0, 0.0)


def _with_phases(plan: ReferencePlan, starts, phases, ids) -> ReferencePlan:
    return dataclasses.replace(plan, phase_starts=tuple(starts), phases=tuple(phases),
                               jump_ids=tuple(ids))


S, T, F, B = Phase.STANCE, Phase.TAKEOFF, Phase.FLIGHT, Phase.BUFFER


@pytest.mark.parametrize("change, reason", [
    (dict(forward_speed=PiecewiseCubic.constant(0.0, 1e6)), "forward_speed reaches 1e+06"),
    # z'' = 1e6 m/s^2 for 1 ms, back to 0.85 m: stays within reach, only the acceleration
    (dict(torso_height=PiecewiseCubic((1.0, 1.001), (0.85, 0.0, 5e5, -1e6 / 0.003,
                                                     0.85, 0.0, 0.0, 0.0))),
     "torso vertical acceleration 1e+06"),
    (dict(forward_speed=PiecewiseCubic((1.0, 1.1), (0.0, 20.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0))),
     "forward_speed rate reaches 20"),
    (dict(yaw_rate=PiecewiseCubic((1.0, 1.01), (0.0, 100.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0))),
     "yaw_rate rate reaches 100"),
    (dict(wheel_z=PiecewiseCubic.constant(0.0, -3.0)), "outside the legs' reach"),
    (dict(wheel_x=PiecewiseCubic.constant(0.0, 2.0)), "wheel_x reaches 2"),
    (dict(roll=PiecewiseCubic.constant(0.0, 1.0)), "roll reaches 1"),
    (dict(torso_height=PiecewiseCubic((0.0, 10.0), (0.85, 1e308, 0.0, 0.0,
                                                    0.85, 0.0, 0.0, 0.0))), "overflows"),
    (dict(forward_speed=PiecewiseCubic((0.0, 10.0), (0.0, 0.0, 1e308, -1e308,
                                                     0.0, 0.0, 0.0, 0.0))), "forward_speed"),
    (dict(forward_speed=PiecewiseCubic((1e12,), (0.0, 0.0, 0.0, 0.0))), "beyond"),
])
def test_absurd_fields_are_refused(robot_model, limits, change, reason):
    problem = plan_problem(dataclasses.replace(_standing(), **change), robot_model, limits)
    assert problem is not None and reason in problem, problem


@pytest.mark.parametrize("starts, phases, ids, reason", [
    ((0.0, 1.0, 1.4), (S, F, S), (0, 1, 0), "FLIGHT at t = 1.000 s follows STANCE, not a "
                                             "TAKEOFF of the same jump: nothing took off"),
    ((0.0, 1.0, 1.2, 1.5, 2.0), (S, T, F, B, S), (0, 1, 2, 2, 0), "not followed by a FLIGHT"),
    ((0.0, 1.0, 1.2, 1.5), (S, T, F, B), (0, 1, 1, 1), "ends in BUFFER"),
    ((0.0,), (F,), (1,), "ends in FLIGHT"),
    ((0.0, 1.0, 1.2, 4.0, 4.5), (S, T, F, B, S), (0, 1, 1, 1, 0), "lasts 2.800 s"),
    ((0.0, 1.0, 1.2, 1.5), (S, T, F, S), (0, 1, 1, 0), "not followed by a BUFFER"),
    ((0.0, 1.0, 1.5), (S, B, S), (0, 1, 0), "BUFFER at t = 1.000 s follows STANCE"),
    ((0.0, 1.0, 1.2, 1.5, 2.0), (S, T, F, B, S), (0, 0, 0, 0, 0), "jump id 0"),
])
def test_phases_that_are_no_jump_are_refused(limits, starts, phases, ids, reason):
    problem = jump_problem(_with_phases(_standing(), starts, phases, ids), limits)
    assert problem is not None and reason in problem, problem


def test_a_plan_whose_history_begins_in_flight_passes(limits):
    """A planner prunes its plan to 1 s of history: a plan may begin inside a jump."""
    plan = _with_phases(_standing(), (0.0, 0.3, 0.8), (F, B, S), (1, 1, 0))
    assert jump_problem(plan, limits) is None


def test_phase_now_must_follow_the_tracked_phase():
    """A FLIGHT under way while the robot tracks STANCE: nothing took off. Going on with
    the tracked phase or moving to the next one of a jump is fine; STANCE during a jump
    only where asked (a plan that starts after the jump)."""
    jump = _with_phases(_standing(), (0.0, 1.0, 1.2, 1.5, 2.0), (S, T, F, B, S),
                        (0, 1, 1, 1, 0))
    problem = phase_problem(jump, 1.3, Phase.STANCE)
    assert problem is not None and "nothing took off" in problem
    assert phase_problem(jump, 1.1, Phase.STANCE) is None  # a takeoff a tick late
    assert phase_problem(jump, 1.3, Phase.TAKEOFF) is None
    assert phase_problem(jump, 1.3, Phase.FLIGHT) is None
    assert phase_problem(_standing(), 1.3, Phase.FLIGHT) is not None
    assert phase_problem(_standing(), 1.3, Phase.FLIGHT, stance_ok=True) is None
