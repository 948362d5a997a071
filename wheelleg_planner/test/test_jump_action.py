"""wheelleg_planner.jump_action, the `jump` action's core: the goal is JumpCommand's
fields, the wheels' lowest point from the estimate and the joint angles agrees with
PyBullet's kinematics of the URDF, and a tracker fed a synthetic jump (wbc/status, which
carries the controller's wheel clearance) reports its phases, liftoff, touchdown, apex
clearance, landing speed error and tilt."""

from __future__ import annotations

import math

import pybullet
import pytest

from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.jump_action import (
    GOAL_FIELDS, STATUS_GRACE, JumpActionConfig, JumpTimes, JumpTracker, StatusSample,
    command_fields)
from wheelleg_planner.jump_plan import Phase
from wheelleg_description.files import urdf_path

CONFIG = JumpActionConfig(landing_window=1.0, upright_tilt=0.5, feedback_period=0.1,
                          clock_timeout=5.0)
TIMES = JumpTimes(takeoff=1.0, liftoff=1.3, touchdown=1.9, end=2.4)


def legs() -> RobotModel:
    return RobotModel.from_urdf(urdf_path().read_text())


def test_goal_is_jump_command_without_header() -> None:
    """Jump.Goal has exactly JumpCommand's fields but the header, with the same types,
    and command_fields builds an equal JumpCommand from a goal."""
    from wheelleg_msgs.action import Jump
    from wheelleg_msgs.msg import JumpCommand

    command = JumpCommand.get_fields_and_field_types()
    command.pop("header")
    assert Jump.Goal.get_fields_and_field_types() == command
    assert set(GOAL_FIELDS) == set(command)
    goal = Jump.Goal(obstacle_height=0.3, wheel_clearance=0.4, has_distance=True,
                     distance_to_obstacle=1.5, obstacle_depth=0.2)
    cmd = JumpCommand(**command_fields(goal))
    assert (cmd.obstacle_height, cmd.wheel_clearance, cmd.has_distance,
            cmd.distance_to_obstacle, cmd.obstacle_depth) == (0.3, 0.4, True, 1.5, 0.2)
    assert cmd.header.stamp.sec == 0 and cmd.header.stamp.nanosec == 0  # = now


@pytest.mark.parametrize("roll, pitch, hip, knee", [
    (0.0, 0.0, 0.0, 0.0), (0.0, 0.1, 0.6, -1.2), (0.05, -0.2, -0.4, 1.1), (-0.1, 0.3, 1.0, -2.0)])
def test_wheel_bottom_matches_pybullet(roll, pitch, hip, knee) -> None:
    """The lowest point of each wheel, from the torso CoM height, roll, pitch and the hip
    and knee angles, is PyBullet's wheel link position minus R (the URDF, base at a
    given height and attitude) within 1e-6 m (PyBullet computes in float32)."""
    robot_model = legs()
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(urdf_path()), physicsClientId=client)
        height = 0.9
        pybullet.resetBasePositionAndOrientation(
            body, (0.3, -0.2, height), pybullet.getQuaternionFromEuler((roll, pitch, 0.7)),
            physicsClientId=client)
        joints = {pybullet.getJointInfo(body, j, physicsClientId=client)[1].decode(): j
                  for j in range(pybullet.getNumJoints(body, physicsClientId=client))}
        for side in ("left", "right"):
            pybullet.resetJointState(body, joints[f"{side}_hip"], hip, physicsClientId=client)
            pybullet.resetJointState(body, joints[f"{side}_knee"], knee, physicsClientId=client)
        for index, side in enumerate(("left", "right")):
            axle = pybullet.getLinkState(body, joints[f"{side}_wheel"],
                                         computeForwardKinematics=True,
                                         physicsClientId=client)[4]
            # the base's frame is its CoM (inertial origin 0): height is the torso CoM's
            want = axle[2] - robot_model.wheel_radius
            got = robot_model.wheel_bottom_height(height, roll, pitch, hip, knee, index)
            assert got == pytest.approx(want, abs=1e-6), side  # PyBullet: float32
    finally:
        pybullet.disconnect(client)


def flight(tracker: JumpTracker, tilt: float = 0.02, dt: float = 0.01) -> None:
    """A synthetic jump at 100 Hz from 0.9 to 3.6 s: in the air from 1.31 to 1.90 s
    (wheel lowest point up to 0.45 m at 1.6 s, legs straight), speed 2.0 vs reference
    2.0 + 0.05 after touchdown, pitch `tilt` at 1.5 s."""
    g = legs()
    stand = g.torso_height_for_leg_length(g.leg_length)  # torso height, wheels on the ground
    for k in range(90, 361):
        t = k * dt
        airborne = 1.305 < t < 1.895
        wheel = 0.45 * (1 - ((t - 1.6) / 0.3) ** 2) if airborne else 0.0
        ref = 2.0 + (0.05 if t >= 1.9 else 0.0)
        pitch = tilt if abs(t - 1.5) < 1e-9 else 0.0
        tracker.on_status(StatusSample(t, stand + max(wheel, 0.0), 0.0, pitch, not airborne,
                                       not airborne, 2.0, ref, max(wheel, 0.0)))


def test_tracker_measures_a_jump() -> None:
    """Liftoff and touchdown are the first status without and then with contact; the
    apex clearance is the highest lower-wheel point in the air; the landing speed error
    is the RMS over the window after touchdown; the tilt is the largest |pitch|."""
    tracker = JumpTracker(3, TIMES, CONFIG)
    flight(tracker)
    out = tracker.outcome()
    assert out.measured
    assert out.liftoff_time == pytest.approx(1.31)
    assert out.touchdown_time == pytest.approx(1.90)
    assert out.touchdown_delay == pytest.approx(0.0, abs=1e-9)
    assert out.apex_clearance == pytest.approx(0.45, abs=1e-9)
    assert out.landing_speed_error == pytest.approx(0.05, abs=1e-9)
    assert out.max_tilt == pytest.approx(0.02)
    assert out.upright
    assert "landed at 1.900 s" in out.summary() and "apex clearance 0.450 m" in out.summary()


def test_tracker_not_upright_beyond_the_tilt() -> None:
    """A pitch of 0.6 rad (above action_upright_tilt 0.5) in flight: not upright."""
    tracker = JumpTracker(1, TIMES, CONFIG)
    flight(tracker, tilt=0.6)
    assert not tracker.outcome().upright
    assert "NOT upright" in tracker.outcome().summary()


def test_tracker_due_and_feedback() -> None:
    """The result is due once the planner published the return to stance and a status
    of touchdown + landing_window came in; feedback comes on every phase change and then
    every feedback_period, with the phase's name."""
    tracker = JumpTracker(2, TIMES, CONFIG)
    assert tracker.feedback(0.95).phase_name == "waiting"
    assert tracker.feedback(0.99) is None  # within the period, same phase
    tracker.on_phase(Phase.TAKEOFF)
    fb = tracker.feedback(1.0)
    assert (fb.phase, fb.phase_name, fb.jump_id, fb.time_since_takeoff) == (
        int(Phase.TAKEOFF), "takeoff", 2, 0.0)
    assert math.isnan(fb.torso_height) and math.isnan(fb.wheel_clearance)  # no status yet
    assert tracker.feedback(1.11).phase_name == "takeoff"  # the period passed
    flight(tracker)
    tracker.on_phase(Phase.FLIGHT)
    tracker.on_phase(Phase.BUFFER)
    assert not tracker.due(3.5)  # not landed yet (the planner's stance event)
    tracker.on_phase(Phase.STANCE)
    fb = tracker.feedback(2.4)
    assert (fb.phase, fb.phase_name) == (int(Phase.STANCE), "landed")
    assert fb.wheel_clearance == pytest.approx(0.0, abs=1e-9)
    assert tracker.window_end() == pytest.approx(2.9)
    assert tracker.due(2.9)  # the status of 2.9 s is in (samples run to 3.6 s but are cut)


def test_feedback_before_takeoff_carries_the_newest_estimate() -> None:
    """While a goal waits for its takeoff (1.0 s) the feedback already gives the robot's
    newest estimate: torso height, speed and the wheels' clearance (the status's); the
    result still counts only the statuses from takeoff on."""
    tracker = JumpTracker(4, TIMES, CONFIG)
    g = legs()
    stand = g.torso_height_for_leg_length(g.leg_length)
    tracker.on_status(StatusSample(0.5, stand, 0.0, 0.0, True, True, 1.2, 1.2, 0.0))
    fb = tracker.feedback(0.52)
    assert fb.phase_name == "waiting"
    assert (fb.torso_height, fb.forward_speed) == (stand, 1.2)
    assert fb.wheel_clearance == pytest.approx(0.0, abs=1e-9)
    assert tracker.samples == []  # before takeoff: not part of the jump's measurement
    tracker.on_status(StatusSample(0.6, math.nan, 0.0, 0.0, True, True, 1.3, 1.3))
    assert tracker.feedback(0.7).forward_speed == 1.2  # a NaN status is not an estimate


def test_tracker_without_status() -> None:
    """No wbc/status at all (no controller): nothing measured (NaN), due STATUS_GRACE
    after the planned touchdown + window once landed."""
    tracker = JumpTracker(1, TIMES, CONFIG)
    tracker.on_phase(Phase.STANCE)
    assert not tracker.due(2.9 + STATUS_GRACE - 0.01)
    assert tracker.due(2.9 + STATUS_GRACE)
    out = tracker.outcome()
    assert not out.measured and not out.upright and math.isnan(out.apex_clearance)
    assert "nothing measured" in out.summary()


def test_tracker_drops_bad_and_stale_input() -> None:
    """NaN statuses and a status repeating an earlier stamp are ignored; a status
    without a clearance (NaN) is a sample, but no apex."""
    tracker = JumpTracker(1, TIMES, CONFIG)
    tracker.on_status(StatusSample(1.5, math.nan, 0, 0, False, False, 2.0, 2.0))
    tracker.on_status(StatusSample(1.5, 0.9, 0, 0, False, False, 2.0, 2.0))
    tracker.on_status(StatusSample(1.4, 0.9, 0, 0, False, False, 2.0, 2.0))
    assert len(tracker.samples) == 1 and math.isnan(tracker.samples[0].wheel_clearance)
    assert math.isnan(tracker.outcome().apex_clearance)


@pytest.mark.parametrize("name", ["landing_window", "upright_tilt", "feedback_period",
                                  "clock_timeout"])
def test_config_refuses_non_positive(name) -> None:
    """Each action parameter must be finite and > 0 (the message names action_<name>)."""
    values = dict(landing_window=1.0, upright_tilt=0.5, feedback_period=0.1, clock_timeout=5.0)
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match=f"action_{name}"):
            JumpActionConfig(**{**values, name: bad})


def test_next_jump_cuts_the_landing_window() -> None:
    """A second jump taking off at 2.5 s (its flight in the samples from 3.0 s): the
    window ends at 2.5 s, the apex and the speed error are this jump's (no second
    flight counted), the summary says where it was cut."""
    tracker = JumpTracker(1, TIMES, CONFIG)
    flight(tracker)
    tracker.on_next_jump(2.5)
    g = legs()
    stand = g.torso_height_for_leg_length(g.leg_length)
    for k in range(300, 330):  # the other jump: higher, in the air, with a speed error
        tracker.on_status(StatusSample(k * 0.01, stand + 0.6, 0.0, 0.3, False, False, 1.0, 2.0))
    out = tracker.outcome()
    assert tracker.window_end() == 2.5
    assert out.apex_clearance == pytest.approx(0.45, abs=1e-9)
    assert out.landing_speed_error == pytest.approx(0.05, abs=1e-9)
    assert out.max_tilt == pytest.approx(0.02)
    assert "cut at 2.500 s" in out.summary()
