"""The battery's questions to the planner (wheelleg_eval.battery.planner_queries):
jump requests, the speed ramp's end and travel."""

from __future__ import annotations

import pytest

from wheelleg_eval.battery.planner_queries import axle_travel, jump_request, new_planner, \
    ramp_time
from wheelleg_eval.in_process_loop import LoopConfig


def test_jump_requests_for_a_clearance_or_a_box():
    """A box: timed, its top and depth, H_pt the planner's; a plain jump: its H_pt at once,
    no obstacle."""
    box = jump_request(top=0.3, distance=1.5, depth=0.2)
    plain = jump_request(h_pt=0.35)
    assert box.has_distance and box.distance_to_obstacle == 1.5 and box.obstacle_depth == 0.2
    assert box.obstacle_height == 0.3 and box.wheel_clearance == 0.0
    assert not plain.has_distance
    assert plain.obstacle_height == 0.0 and plain.wheel_clearance == 0.35


def test_ramp_time_is_when_the_reference_settles_and_travel_its_integral():
    """At ramp_time the reference is at the speed with no acceleration (not 1 ms before);
    standing still needs no ramp; the travel of a settled ramp grows by speed x time."""
    config = LoopConfig.from_files()
    assert ramp_time(0.0, config) == 0.0
    end = ramp_time(1.5, config)
    planner = new_planner(config)
    planner.set_velocity_command(1.5, 0.0, 0.0)
    at, before = planner.reference.sample(end), planner.reference.sample(end - 1e-3)
    assert at.forward_speed == pytest.approx(1.5) and at.forward_acceleration == 0.0
    assert before.forward_acceleration != 0.0 or before.forward_speed != pytest.approx(1.5)
    assert 0.0 < axle_travel(1.5, end, config) < 1.5 * end
    assert axle_travel(1.5, end + 1.0, config) - axle_travel(1.5, end, config) == \
        pytest.approx(1.5, abs=2e-3)
