"""stop_plan.py: the controlled stop (planner silent) and reference_blend.py: the way back
to a plan without a step."""

from __future__ import annotations

import numpy as np
import pytest

from wheelleg_common.plan import ReferencePlan
from wheelleg_common.reference import Phase
from wheelleg_control.plan_check import PlanLimits, plan_problem
from wheelleg_control.reference_blend import ReferenceBlend
from wheelleg_control.stop_plan import StopConfig, height_move, speed_ramp, stop_plan
from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.parameters import load_planner_config
from wheelleg_planner.planner import JumpPlanner, JumpRequest

DT = 0.002  # control period [s]


def _derived():
    from wheelleg_control.controller_parameters import load_derived_controller
    from wheelleg_description.files import urdf_path

    return load_derived_controller(RobotModel.from_file(urdf_path()))


@pytest.fixture(scope="module")
def stop() -> StopConfig:
    return _derived().stop


@pytest.fixture(scope="module")
def limits() -> PlanLimits:
    return _derived().plan_limits


def test_stop_bounds_are_the_planners(stop):
    """controller.yaml stop.* derive from planner.yaml for the same URDF: one source of
    truth (and the default robot's values are those of before the derivation)."""
    assert (stop.stand_height, stop.max_height_speed) == (0.85, 0.1)
    planner = load_planner_config()
    assert stop.stand_height == planner.stand_height
    assert stop.max_forward_acceleration == planner.max_forward_acceleration
    assert stop.max_forward_jerk == planner.max_forward_jerk
    assert stop.max_yaw_acceleration == planner.max_yaw_acceleration


def _values(channel, t):
    return np.array([channel.sample(x) for x in t])  # (value, rate, rate of rate)


@pytest.mark.parametrize("v0, a0, target", [(2.0, 0.0, 0.0), (1.0, 0.5, 0.0), (0.3, -0.8, 0.0),
                                            (1.0, 3.0, 0.0), (0.0, 0.0, 2.0), (2.0, 0.7, 0.0)])
def test_speed_ramp_is_time_optimal_within_the_bounds(stop, v0, a0, target):
    A, J = stop.max_forward_acceleration, stop.max_forward_jerk
    ramp = speed_ramp(1.0, v0, a0, target, A, J)
    t = np.arange(1.0, ramp.knots[-1] + 1.0, 1e-3)
    v = _values(ramp, t)
    assert v[0, 0] == v0 and v[0, 1] == a0, "continuous with where it starts"
    assert v[-1, 0] == target and v[-1, 1] == 0.0
    assert np.all(np.abs(v[t > 1.0 + max(abs(a0) - A, 0) / J + 1e-9, 1]) <= A + 1e-9)
    jerk = np.diff(v[:, 1]) / 1e-3
    assert np.max(np.abs(jerk)) <= J + 1e-6
    assert np.max(np.abs(np.diff(v[:, 0]))) <= max(A, abs(a0)) * 1e-3 + 1e-9, "no step"


def test_from_2_m_s_the_stop_takes_3_s(stop):
    ramp = speed_ramp(0.0, 2.0, 0.0, 0.0, stop.max_forward_acceleration, stop.max_forward_jerk)
    assert ramp.knots[-1] == pytest.approx(2.0 / 0.8 + 0.8 / 1.6)


def test_height_move_within_its_bounds(stop):
    for h0, dh0 in ((0.75, 0.0), (0.95, 0.0), (0.85, 0.3), (0.70, -0.2)):
        move = height_move(0.0, h0, dh0, 0.85, stop.max_height_speed, stop.max_height_acceleration)
        t = np.linspace(0.0, move.knots[-1] + 0.5, 2000)
        z = _values(move, t)
        assert z[0, 0] == h0 and z[0, 1] == dh0 and z[-1, 0] == 0.85
        assert np.max(np.abs(z[:, 1])) <= max(stop.max_height_speed, abs(dh0)) + 1e-9
        assert np.max(np.abs(z[:, 2])) <= stop.max_height_acceleration + 1e-9


def _planner(robot_model):
    return JumpPlanner(load_planner_config(), robot_model)


def test_the_stop_never_cuts_a_jump(robot_model, stop, limits):
    """Silent mid-flight: the jump is flown to its end as planned, then speed and yaw rate
    ramp to 0 and the torso stays at H0; the result is a plan the controller accepts."""
    planner = _planner(robot_model)
    planner.set_velocity_command(2.0, 0.3, 0.0)
    assert planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.45),
                                4.0).accepted
    plan = planner.reference
    liftoff = next(s for s, p in zip(plan.phase_starts, plan.phases) if p == Phase.FLIGHT)
    t = liftoff + 0.1  # in flight
    stopped, start = stop_plan(plan, t, stop)
    end = [s for s, p in zip(plan.phase_starts, plan.phases) if p == Phase.STANCE][-1]
    assert start == end, "the stop begins where the jump ends"
    for x in np.arange(t, end, 0.01):  # the jump as planned
        a, b = plan.sample(x), stopped.sample(x)
        assert a == b
    assert stopped.phases[-1] == Phase.STANCE and stopped.phase_starts[-1] == end
    assert plan_problem(stopped, robot_model, limits) is None
    later = np.arange(end, end + 5.0, DT)
    v = np.array([stopped.sample(x).forward_speed for x in later])
    assert v[0] == pytest.approx(plan.sample(end).forward_speed)
    a0 = plan.sample(end).forward_acceleration  # the landing's ramp may still accelerate:
    assert v[-1] == 0.0 and np.max(v) <= v[0] + a0**2 / (2 * stop.max_forward_jerk) + 1e-12
    assert np.all(np.diff(v[np.argmax(v):]) <= 1e-12), "then down to 0, never up again"
    assert np.max(np.abs(np.diff(v))) <= stop.max_forward_acceleration * DT + 1e-9
    assert stopped.sample(end + 5.0).yaw_rate == 0.0
    assert stopped.sample(end + 5.0).torso_height == stop.stand_height
    assert stopped.sample(end + 5.0).wheel_z == -stop.stand_height


def test_the_stop_outside_a_jump_begins_now(robot_model, stop):
    planner = _planner(robot_model)
    planner.set_velocity_command(1.0, 0.0, 0.0)
    planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.3), 4.0)
    stopped, start = stop_plan(planner.reference, 2.0, stop)  # the jump is still to come
    assert start == 2.0 and stopped.phases[-1] == Phase.STANCE
    assert all(p == Phase.STANCE for s, p in zip(stopped.phase_starts, stopped.phases)
               if s >= 2.0), "the jump that had not begun is not flown"


def _blend_run(stop, start_plan: ReferencePlan, target: ReferencePlan, t0: float, seconds: float):
    blend = ReferenceBlend(start_plan.sample(t0), round(t0 * 1e9), stop)
    out = [start_plan.sample(t0)]
    k = 0
    while not blend.done and k < seconds / DT:
        k += 1
        t = t0 + k * DT
        out.append(blend.step(round(t * 1e9), target.sample(t)))
    return blend, out, k


def test_blend_reaches_a_driving_plan_without_a_step(robot_model, stop):
    """From standing still to a plan at 1.5 m/s turning at 0.5 rad/s: the blend ramps
    speed and yaw rate within the stop's bounds, then tracks the plan itself (the last
    step within the blend's tolerance)."""
    standing = ReferencePlan.standing(0.0, 0.85, 0.0, 0.0)
    planner = _planner(robot_model)
    planner.set_velocity_command(1.5, 0.5, 0.0)
    target = planner.reference
    blend, out, k = _blend_run(stop, standing, target, 5.0, 20.0)
    assert blend.done, "the blend converges"
    after = [target.sample(5.0 + (k + j) * DT) for j in range(1, 5)]
    v = np.array([s.forward_speed for s in out + after])
    w = np.array([s.yaw_rate for s in out + after])
    h = np.array([s.torso_height for s in out + after])
    assert np.max(np.abs(np.diff(v))) <= stop.max_forward_acceleration * DT * 1.001
    blended = v[:len(out) - 1]  # the last is the target's own sample: within TOLERANCE
    assert np.max(np.abs(np.diff(blended, 2))) <= stop.max_forward_jerk * DT**2 * 1.001
    assert abs(out[-1].forward_speed - out[-2].forward_speed) <= 0.8 * DT + 1e-5
    assert np.max(np.abs(np.diff(w))) <= stop.max_yaw_acceleration * DT * 1.001
    assert np.max(np.abs(h - 0.85)) < 1e-9
    assert v[-1] == pytest.approx(1.5) and w[-1] == pytest.approx(0.5)


def test_blend_from_another_height_and_a_jump_of_the_target_is_not_flown(robot_model, stop):
    """Balancing at 0.80 m, then a plan at H0 that jumps 0.3 s later: the height blends
    within its bounds (the wheels stay below the torso) and the blend stays in stance
    through the target's jump, then reaches it."""
    hold = ReferencePlan.standing(0.0, 0.80, 0.0, 0.0)
    planner = _planner(robot_model)
    planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.3), 0.3)
    target = planner.reference
    blend, out, _ = _blend_run(stop, hold, target, 0.0, 10.0)
    assert blend.done and blend.skipped_jump
    assert all(s.phase == Phase.STANCE for s in out)
    h = np.array([s.torso_height for s in out])
    assert np.max(np.abs(np.diff(h))) <= stop.max_height_speed * DT * 1.001
    assert np.max(np.abs(np.diff(h, 2))) <= stop.max_height_acceleration * DT**2 * 1.01
    assert all(abs(s.wheel_z + s.torso_height) < 1e-9 for s in out)
