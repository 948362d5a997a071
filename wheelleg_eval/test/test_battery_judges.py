"""The battery's judges (wheelleg_eval.battery.judges) on synthetic ground-truth
traces: what each judges and against which reference."""

from __future__ import annotations

import numpy as np
import pytest

from battery_traces import R, cruising_run, ok_of
from wheelleg_eval.battery import judges
from wheelleg_eval.battery.events import Push
from wheelleg_eval.battery.record import Box, JumpRecord


def test_fall_figures_come_first_and_use_the_robots_fall_height():
    """Every judge starts with the fall; the limit names the robot's fall height."""
    run = cruising_run(500, fall_height=0.5)
    for judge in (judges.Clearance(0, 0.9), judges.LandingSpeed(1.0, 0.2),
                  judges.BoxClearance(0.03)):
        figures = judge(run)
        assert figures[0].name == "fall" and figures[0].ok
        assert "z >= 0.5 m" in figures[0].limit
    run.position[300:, 2] = 0.45
    fall = judges.fall_figures(run)[0]
    assert fall.ok is False and fall.text() == "at 0.60 s"


def test_turning_judge_uses_the_reference_and_wants_a_reason_for_a_clamp():
    """The steady yaw rate is judged against the planner's reference; a reference that
    differs from the command passes only with the planner's reason."""
    n = 1500
    run = cruising_run(n, yaw_rate=np.full(n, 0.46), ref_yaw_rate=np.full(n, 0.5),
                       velocity=[(0.0, 1.0, 0.5, True, "")])
    turning = judges.Turning(speed=1.0, yaw_rate=0.5, steady=1.5, tolerance=0.1,
                             floor=0.02, scissor=0.05)
    figures = turning(run)
    assert ok_of(figures, "steady yaw rate") and ok_of(figures, "max |axle")
    assert not any(f.name.startswith("planner clamp") for f in figures)
    run.yaw_rate[:] = 0.44
    assert not ok_of(turning(run), "steady yaw rate")
    # the planner held the yaw rate at 0.4: judged against 0.4, and it must say why
    run = cruising_run(n, yaw_rate=np.full(n, 0.41), ref_yaw_rate=np.full(n, 0.4),
                       velocity=[(0.0, 1.0, 0.5, True, "")])
    figures = turning(run)
    assert ok_of(figures, "steady yaw rate") and ok_of(figures, "planner clamp") is False
    run.velocity[0] = (0.0, 1.0, 0.5, True, "yaw rate 0.5 clamped to 0.4 rad/s")
    assert ok_of(turning(run), "planner clamp")
    # scissoring legs
    run.wheel_centers[700, 1, 0] += 0.06
    assert not ok_of(turning(run), "max |axle")


def test_jump_attitude_after_the_planned_touchdown():
    """|roll| and |pitch| are judged from the first planned touchdown on only."""
    run = cruising_run(1000, jumps=[JumpRecord(0.2, 0.35, True, "", 0.35, 0.3, 0.5, 1.0,
                                               1.2)])
    run.rpy[400, 0] = 0.5  # in flight: not judged
    judge = judges.JumpAttitude(jumps=1, tilt=0.3)
    assert ok_of(judge(run), "max |roll| after") and ok_of(judge(run), "jumps accepted")
    run.rpy[600, 1] = 0.31
    assert ok_of(judge(run), "max |pitch| after") is False
    assert ok_of(judge(cruising_run(100)), "jumps accepted") is False


def test_push_recovery_against_the_angles_before():
    """Roll back within the tolerance of its value before the push from ``settle`` s
    after its end; a push after a landing counts from the planned touchdown and takes
    its baseline before the takeoff."""
    push = Push(0.6, (0.0, 50.0, 0.0), 0.2)
    run = cruising_run(1000)
    run.rpy[:, 0] = 0.02
    run.rpy[300:400, 0] = 0.2  # during the push and its settling
    judge = judges.PushRecovery(push=push, settle=0.5, tolerance=0.05)
    figures = judge(run)
    assert ok_of(figures, "|roll - before| from 0.5 s after")
    assert next(f.value for f in figures if f.name.startswith("peak |roll")) == \
        pytest.approx(0.18)
    run.rpy[800, 0] = 0.1
    assert ok_of(judge(run), "|roll - before| from 0.5 s after") is False
    anchored = Push(0.05, (0.0, 50.0, 0.0), 0.2, after_touchdown=1)
    landing = judges.PushRecovery(push=anchored, settle=0.5, tolerance=0.05)
    assert ok_of(landing(cruising_run(1000)), "jumps accepted") is False
    jumped = cruising_run(1500, jumps=[JumpRecord(0.5, 0.35, True, "", 0.35, 0.6, 0.8, 1.2,
                                                  1.4)])
    jumped.rpy[:300, 0] = 0.03  # before the takeoff at 0.6 s: the baseline
    jumped.rpy[300:, 0] = 0.03
    jumped.rpy[625:850, 0] = 0.2  # from the push (1.25 s) to 0.5 s after its end
    assert ok_of(landing(jumped), "|roll - before| from 0.5 s after")


def test_clearance_per_jump_and_ratio():
    """Each accepted jump's clearance >= ratio x its planned H_pt; ratio 0 reports only."""
    run = cruising_run(1000, jumps=[JumpRecord(0.2, 0.3, True, "", 0.3, 0.3, 0.4, 0.8, 1.0)])
    flight = (run.t >= 0.4) & (run.t < 0.8)
    run.wheel_centers[flight, :, 2] += 0.28
    assert ok_of(judges.Clearance(1, 0.9)(run), "wheel clearance, jump 1")
    assert ok_of(judges.Clearance(1, 0.95)(run), "wheel clearance, jump 1") is False
    assert ok_of(judges.Clearance(1, 0.0)(run), "wheel clearance, jump 1") is None
    assert ok_of(judges.Clearance(2, 0.9)(run), "jumps accepted") is False


def test_friction_reports_the_world_and_the_controller():
    """Friction: the clearance judge unjudged, plus the frictions used."""
    run = cruising_run(500, world_friction=0.5, controller_friction=1.0)
    figures = judges.Friction(jumps=0)(run)
    assert next(f for f in figures if f.name.startswith("friction")).text() == "0.5 / 1"


def test_box_clearance_judges_the_gap_and_the_contacts():
    """The lowest wheel point over the box >= margin; any contact point fails; nothing
    beyond the fall for a rejected jump."""
    box = Box(1.0, 0.2, 1.0, 0.3)
    run = cruising_run(1000, boxes=(box,), jumps=[JumpRecord(0.2, 0.3, True, "", 0.35, 0.5,
                                                             0.6, 1.1, 1.5, 0.8)])
    over = (run.wheel_centers[:, :, 0] > 0.8) & (run.wheel_centers[:, :, 0] < 1.4)
    run.wheel_centers[:, :, 2][over] = 0.3 + R + 0.04
    judge = judges.BoxClearance(margin=0.03)
    assert ok_of(judge(run), "min wheel gap") and ok_of(judge(run), "box contact")
    assert ok_of(judges.BoxClearance(margin=0.05)(run), "min wheel gap") is False
    run.box_contacts_other[600] = 2
    assert ok_of(judge(run), "box contact") is False
    rejected = cruising_run(100, boxes=(box,), jumps=[JumpRecord(0.2, 0.3, False, "no")])
    assert [f.name for f in judge(rejected)] == ["fall", "max |roll| / |pitch|"]


def test_repeated_jumps_judge_growth_from_jump_to_jump():
    """A roll peak per jump that grows fails; one that stays passes."""
    jumps = [JumpRecord(0.1 + 0.5 * i, 0.35, True, "", 0.35, 0.2 + 0.5 * i, 0.3 + 0.5 * i,
                        0.5 + 0.5 * i, 0.6 + 0.5 * i) for i in range(6)]
    run = cruising_run(1700, jumps=jumps)
    judge = judges.RepeatedJumps(jumps=6, spacing=0.5, ratio=1.5, roll_floor=0.01,
                                 drift_floor=0.01)
    for jump in jumps:
        run.rpy[int(round((jump.takeoff + 0.1) / 0.002)), 0] = 0.02
    assert ok_of(judge(run), "peak |roll| per jump")
    for i, jump in enumerate(jumps):
        run.rpy[int(round((jump.takeoff + 0.1) / 0.002)), 0] = 0.02 * (i + 1)
    assert ok_of(judge(run), "peak |roll| per jump") is False
    assert ok_of(judge(run), "|lateral drift| per jump")


def test_landing_speed_from_after_the_touchdown():
    """|speed - reference| judged from ``after`` s after the planned touchdown."""
    run = cruising_run(1000, jumps=[JumpRecord(0.2, 0.35, True, "", 0.35, 0.3, 0.4, 0.8,
                                               1.0)])
    run.speed[:800] = 0.5  # before touchdown + 0.8 s: not judged
    judge = judges.LandingSpeed(after=0.8, tolerance=0.2)
    assert ok_of(judge(run), "|speed - ref|")
    run.speed[900] = 1.3
    assert ok_of(judge(run), "|speed - ref|") is False
