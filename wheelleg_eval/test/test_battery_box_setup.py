"""A box case's setup (wheelleg_eval.battery.box_setup): the speed the planner accepts
the timed jump at, the box BOX_LEAD ahead of the wheels at the command."""

from __future__ import annotations

from wheelleg_eval.battery.box_setup import BOX_LEAD, BOX_SPEEDS, PlaceBox
from wheelleg_eval.battery.catalogue import case_named
from wheelleg_eval.battery.events import BoxJump, Velocity
from wheelleg_eval.in_process_loop import LoopConfig


def test_box_case_is_placed_at_a_speed_the_planner_accepts():
    config = LoopConfig.from_files()
    case = case_named("box_h0.30_d0.1")
    assert case.prepare == PlaceBox(height=0.30, depth=0.1)
    prepared = case.prepare(case, config)
    velocity, jump = prepared.script
    assert isinstance(velocity, Velocity) and isinstance(jump, BoxJump)
    assert velocity.speed in BOX_SPEEDS and velocity.t == 0.0
    sim = dict(prepared.sim)
    assert sim["obstacle_height"] == (0.30,) and sim["obstacle_depth"] == (0.1,)
    assert sim["obstacle_x"][0] > config.sim.initial_wheel_x + BOX_LEAD
    assert prepared.duration > jump.t + BOX_LEAD / velocity.speed
    assert prepared.prepare is None
    assert any("the slowest the planner accepts" in n for n in prepared.notes)
    assert all("rejects" in n for n in prepared.notes[:-1])
