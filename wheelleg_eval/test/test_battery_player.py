"""Playing a battery case in the in-process loop (wheelleg_eval.battery.player): the
record of a short run with a command, a push and a payload; latency proxies in place."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_eval.battery.case import Case
from wheelleg_eval.battery.events import Jump, Payload, Push, Velocity
from wheelleg_eval.battery.judges import Clearance
from wheelleg_eval.battery.latency import Lateness
from wheelleg_eval.battery.player import play
from wheelleg_eval.in_process_loop import LoopConfig

SHORT = Case("short", "test", "Pass: no fall.", 0.3,
             (Velocity(0.0, 1.0), Push(0.1, (0.0, 20.0, 0.0), 0.05), Payload(0.0, 1.0),
              Jump(0.2, 5.0)),
             Clearance(jumps=0, ratio=0.0))


def test_a_short_run_is_recorded_each_tick():
    """One row per control tick from 0, the command's answer, the rejected jump, the
    world's and the controller's friction, the box-free world."""
    base = LoopConfig.from_files()
    run = play(SHORT, base)
    period = 1.0 / base.control_rate
    assert run.t.size == round(0.3 / period) and run.t[0] == 0.0
    assert run.t[1] == pytest.approx(period)
    assert run.velocity[0][:4] == (0.0, 1.0, 0.0, True)
    (jump,) = run.jumps
    assert not jump.accepted and jump.t == pytest.approx(0.2) and jump.asked == 5.0
    assert run.world_friction == base.sim.ground_friction
    assert run.controller_friction == base.controller.ground_friction
    assert run.boxes == () and not np.any(run.box_contacts_wheel)
    assert run.stopped == "" and run.setup == ()
    assert np.all(np.isfinite(run.position)) and run.ref_speed[-1] > 0.0


def test_latency_proxies_wrap_the_controller():
    """A latency case plays with its proxy, the controller's friction read through it."""
    base = LoopConfig.from_files()
    for case in (dataclasses.replace(SHORT, latency_ticks=1, duration=0.05),
                 dataclasses.replace(SHORT, late_commands=Lateness(1.4e-3, 0.6e-3, 1),
                                     duration=0.05)):
        run = play(case, base)
        assert run.t.size == round(0.05 * base.control_rate)
        assert run.controller_friction == base.controller.ground_friction
