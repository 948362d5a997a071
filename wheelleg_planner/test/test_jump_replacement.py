"""A timed jump command replaces a timed jump that waits for its takeoff
(JumpPlanner.request_jump): the result is the plan a planner would have made had it
only ever been given the new command; a replacement that cannot be flown leaves the
waiting jump as it was and says so; a jump under way, or an untimed command, replaces
nothing; a cmd_vel deferred to the withdrawn jump's end waits for the new jump's."""

from __future__ import annotations

import numpy as np
import pytest

from wheelleg_planner.jump_plan import Phase
from wheelleg_planner.planner import JumpPlanner, JumpRequest


def box(top: float, distance: float, depth: float = 0.1) -> JumpRequest:
    """A timed jump over a box of top ``top`` [m], ``distance`` [m] ahead."""
    return JumpRequest(top, True, distance, depth)


def cruising(config, robot, speed: float = 2.0) -> JumpPlanner:
    planner = JumpPlanner(config, robot, start_time=0.0)
    assert planner.set_velocity_command(speed, 0.0, 0.0).accepted
    return planner


def samples(planner: JumpPlanner, t0: float, t1: float) -> np.ndarray:
    """Torso height, wheel z, forward speed and phase every 2 ms over [t0, t1)."""
    rows = []
    for t in np.arange(t0, t1, 0.002):
        s = planner.reference.sample(t)
        rows.append((s.torso_height, s.wheel_z, s.forward_speed, int(s.phase)))
    return np.array(rows)


def test_a_refined_timed_command_replaces_the_waiting_jump(config, robot):
    planner = cruising(config, robot)
    first = planner.request_jump(box(0.30, 3.0), 4.0)
    assert first.accepted and first.plan.t_start > 4.2
    # 0.1 s later the box is seen 0.15 m nearer than the first estimate said
    second = planner.request_jump(box(0.32, 3.0 - 0.2 - 0.15, depth=0.15), 4.1)
    assert second.accepted, second.reason
    assert (second.jump_id, second.replaced) == (2, 1)
    assert f"replaces jump 1 (its takeoff was at {first.plan.t_start:.3f} s)" in second.reason
    assert planner.plan is second.plan and planner.changed_from <= first.plan.t_start
    # as if the planner had only ever been told the second command
    alone = cruising(config, robot)
    only = alone.request_jump(box(0.32, 2.65, depth=0.15), 4.1)
    assert only.plan.t_start == pytest.approx(second.plan.t_start, abs=1e-12)
    end = second.plan.end_time + 1.0
    np.testing.assert_allclose(samples(planner, 4.1, end), samples(alone, 4.1, end),
                               rtol=0, atol=1e-12)


def test_a_replacement_that_cannot_fly_leaves_the_waiting_jump(config, robot):
    planner = cruising(config, robot)
    first = planner.request_jump(box(0.30, 3.0), 4.0)
    before = samples(planner, 4.0, first.plan.end_time + 1.0)
    refused = planner.request_jump(box(0.70, 2.8), 4.1)  # too high for any jump
    assert not refused.accepted and refused.jump_id == 0
    assert f"jump 1 stays planned (takeoff at {first.plan.t_start:.3f} s)" in refused.reason
    assert planner.plan is first.plan
    np.testing.assert_array_equal(samples(planner, 4.0, first.plan.end_time + 1.0), before)
    # and the waiting jump can still be replaced afterwards
    assert planner.request_jump(box(0.30, 2.7), 4.15).replaced == 1


def test_a_jump_under_way_and_an_untimed_command_replace_nothing(config, robot):
    planner = cruising(config, robot)
    first = planner.request_jump(box(0.30, 3.0), 4.0)
    untimed = planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.3), 4.1)
    assert not untimed.accepted
    assert "a timed jump command (has_distance) would replace it" in untimed.reason
    t = first.plan.t_start + 0.01
    planner.sample(t)
    assert planner.phase is Phase.TAKEOFF
    late = planner.request_jump(box(0.30, 0.5), t)
    assert not late.accepted and "already planned or under way (phase TAKEOFF)" in late.reason
    assert "would replace" not in late.reason and planner.plan is first.plan


def test_an_untimed_waiting_jump_is_not_replaced(config, robot):
    """A jump at once that waits (its takeoff delayed for the yaw rate to come down) is
    the user's explicit jump, not an estimate to refine."""
    planner = JumpPlanner(config, robot, start_time=0.0)
    assert planner.set_velocity_command(1.0, 0.5, 0.0).accepted
    at_once = planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.3), 3.0)
    assert at_once.accepted and at_once.plan.t_start > 3.0
    timed = planner.request_jump(box(0.30, 3.0), 3.01)
    assert not timed.accepted and "already planned or under way" in timed.reason


def test_a_deferred_cmd_vel_waits_for_the_new_jump(config, robot):
    planner = cruising(config, robot)
    first = planner.request_jump(box(0.30, 3.0), 4.0)
    slower = planner.set_velocity_command(1.0, 0.0, 4.05)
    assert slower.accepted and "deferred until jump 1 ends" in slower.reason
    second = planner.request_jump(box(0.30, 2.7), 4.1)
    assert second.replaced == 1
    end = second.plan.end_time
    # the ramp to 1 m/s starts at the new jump's end, and gets there
    settle = end + 1.0 / config.max_forward_acceleration + 2.0
    assert planner.reference.sample(settle).forward_speed == pytest.approx(1.0, abs=1e-9)
    assert planner.reference.sample(end - 0.05).phase is Phase.BUFFER
