"""The follower's policy: a jump asked at each pass of a mark, only on a straight
approach (the planner's yaw-rate reference surely 0), a stop when a jump is refused or
cannot be asked in time, zero command at the goal."""

import pytest

from wheelleg_navigation.jump_marks import JumpMarks, jump_passes
from wheelleg_navigation.path import PlanarPath, rounded_square
from wheelleg_navigation.path_follower import PathFollower
from test_pure_pursuit import PARAMS

MARKS = JumpMarks(trigger_distance=3.0, last_call_distance=2.2, straight_before=0.3,
                  straight_after=1.0, yaw_acceleration=0.8, settle_margin=0.1,
                  position_margin=0.15, tolerance=0.3, x=(4.5,), y=(0.0,),
                  obstacle_height=(0.2,), obstacle_depth=(0.2,), wheel_clearance=(0.0,))


def drive(follower, path, dt=0.02, speed=1.5, t_end=60.0, start=0.0):
    """Put the robot exactly on the path at the arc length it is told to reach."""
    steps, s, t = [], start, 0.0
    while t < t_end and not follower.done and follower.stopped is None:
        p = path.at(s)
        step = follower.step(t, p.x, p.y, p.heading, speed)
        steps.append((t, s, step))
        s += step.forward_speed * dt
        t += dt
    return steps


def test_a_mark_on_a_two_lap_square_is_two_jumps_one_lap_apart():
    path = rounded_square(10.0, 2.0, 2)
    passes = jump_passes(path, MARKS)
    assert [p.s for p in passes] == pytest.approx([4.5, path.length / 2 + 4.5], abs=0.05)


def test_each_jump_is_asked_once_with_the_distance_and_the_margins():
    """On a straight path: asked at the trigger point, the distance less the margin, the
    depth plus both margins; the yaw rate is 0 from straight_before before to
    straight_after beyond."""
    path = PlanarPath([(0.0, 0.0), (20.0, 0.0)])
    follower = PathFollower(path, PARAMS, MARKS)
    steps = drive(follower, path)
    asked = [(s, step) for _, s, step in steps if step.jump is not None]
    assert len(asked) == 1
    s, step = asked[0]
    assert s == pytest.approx(4.5 - 3.0, abs=0.05)
    assert step.distance_to_obstacle == pytest.approx(4.5 - s - 0.15, abs=1e-9)
    assert step.obstacle_depth == pytest.approx(0.2 + 0.3)
    assert follower.done


def test_after_a_turn_the_jump_waits_until_the_planners_yaw_rate_has_ramped_to_zero():
    """Turning at 0.3 rad/s until just before the trigger point: the jump is asked once
    0.3 / 0.8 s + settle_margin have passed with yaw rate 0 asked, not before."""
    path = PlanarPath([(0.0, 0.0), (20.0, 0.0)])
    follower = PathFollower(path, PARAMS, MARKS)
    t = 0.0
    for _ in range(10):  # a turn asked
        follower._track_yaw(t, 0.3)
        t += 0.02
    turned_until = t - 0.02
    asked_at = None
    s = 1.2
    while asked_at is None and s < 4.5:
        step = follower.step(t, s, 0.0, 0.0, 1.5)
        if step.jump is not None:
            asked_at = t
        s += 1.5 * 0.02
        t += 0.02
    assert asked_at is not None
    assert turned_until + 0.3 / 0.8 + 0.1 - 1e-9 <= asked_at <= turned_until + 0.3 / 0.8 + 0.2


def test_still_turning_at_the_last_call_stops_the_robot():
    marks = JumpMarks(**{**MARKS.__dict__, "straight_before": 0.0, "settle_margin": 5.0})
    path = PlanarPath([(0.0, 0.0), (20.0, 0.0)])
    follower = PathFollower(path, PARAMS, marks)
    steps = drive(follower, path)
    assert follower.stopped and "still turning" in follower.stopped
    assert steps[-1][2].forward_speed == 0.0 and steps[-1][1] >= 4.5 - 3.0
    assert all(step.jump is None for _, _, step in steps)


def test_a_refused_jump_stops_the_robot_short_of_the_goal():
    path = PlanarPath([(0.0, 0.0), (20.0, 0.0)])
    follower = PathFollower(path, PARAMS, MARKS)
    follower.step(0.0, 2.0, 0.0, 0.0, 1.5)
    follower.jump_refused("no takeoff time clears the obstacle")
    step = follower.step(0.02, 2.03, 0.0, 0.0, 1.5)
    assert (step.forward_speed, step.yaw_rate) == (0.0, 0.0) and not step.done
    assert step.stopped == "no takeoff time clears the obstacle"


@pytest.mark.parametrize("change, match", [({"x": (1.0, 2.0)}, "equal lengths"),
                                           ({"obstacle_height": (0.0,)}, "mark 0"),
                                           ({"last_call_distance": 4.0}, "last_call")])
def test_inconsistent_marks_are_refused(change, match):
    with pytest.raises(ValueError, match=match):
        JumpMarks(**{**MARKS.__dict__, **change})
