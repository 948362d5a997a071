"""A played case's verdict (wheelleg_eval.battery.verdict): its status from the
judge's figures and the box jump's answer, and its notes."""

from __future__ import annotations

import dataclasses

from battery_traces import R, cruising_run, ok_of
from wheelleg_eval.battery.catalogue import all_cases
from wheelleg_eval.battery.judges import BoxClearance
from wheelleg_eval.battery.record import Box, JumpRecord
from wheelleg_eval.battery.results import FAIL, PASS, REJECTED
from wheelleg_eval.battery.verdict import verdict


def test_box_judge_and_status():
    """Clearance >= 3 cm and no contact pass; a touch fails; a rejected jump is
    'rejected', not a failure."""
    box = Box(1.0, 0.2, 1.0, 0.3)
    run = cruising_run(1000, boxes=(box,), jumps=[JumpRecord(0.2, 0.3, True, "", 0.35, 0.5,
                                                             0.6, 1.1, 1.5, 0.8)])
    over = (run.wheel_centers[:, :, 0] > 0.8) & (run.wheel_centers[:, :, 0] < 1.4)
    run.wheel_centers[:, :, 2][over] = 0.3 + R + 0.04
    case = dataclasses.replace(all_cases()[0], judge=BoxClearance(margin=0.03))
    status, figures, _ = verdict(case, run)
    assert status == PASS, figures
    run.box_contacts_wheel[600] = 1
    assert verdict(case, run)[0] == FAIL
    rejected = cruising_run(100, boxes=(box,), jumps=[JumpRecord(0.2, 0.3, False, "too deep")])
    status, _, notes = verdict(case, rejected)
    assert status == REJECTED and any("too deep" in n for n in notes)


def test_a_fall_fails_every_case():
    run = cruising_run(500)
    run.position[300:, 2] = 0.3
    status, figures, _ = verdict(all_cases()[0], run)
    assert status == FAIL and ok_of(figures, "fall") is False


def test_notes_tell_what_the_planner_said_the_setup_and_the_stop():
    """Velocity commands with a reason or refused, rejected jumps, the setup, why the run
    stopped; an accepted command without a reason says nothing."""
    run = cruising_run(100, velocity=[(0.0, 1.0, 0.0, True, ""),
                                      (0.1, 3.0, 0.0, True, "clamped to 2.5 m/s")],
                       jumps=[JumpRecord(0.05, 0.9, False, "too high",
                                         label="jump of H_pt 0.90 m")],
                       setup=("made again",), stopped="fell at 0.15 s")
    notes = verdict(all_cases()[0], run).notes
    assert notes == ("t = 0.10 s: cmd_vel 3 m/s, 0 rad/s: clamped to 2.5 m/s",
                     "t = 0.05 s: jump of H_pt 0.90 m rejected: too high",
                     "made again", "stopped: fell at 0.15 s")
