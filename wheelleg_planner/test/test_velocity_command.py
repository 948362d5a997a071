"""wheelleg_planner.velocity_command and the planner core's typed velocity decision: a
cmd_vel refused as bad input, and whether an applied one was clamped (a flag, not the
reason's wording)."""

from __future__ import annotations

import math

from wheelleg_planner.planner import JumpPlanner, JumpRequest, VelocityDecision
from wheelleg_planner.refusal import Refusal
from wheelleg_planner.velocity_command import (VelocityAnswer, VelocityCommand,
                                               VelocityOutcome, velocity_problem)


def test_bad_cmd_vel_is_refused_with_its_kind():
    """A malformed TwistStamped stamp is a STAMP refusal, a non-finite value a VALUE one
    (the last command holds); a finite Twist passes."""
    assert velocity_problem(VelocityCommand(1.0, 0.0, (-1, 0))) == (
        Refusal.STAMP, "cmd_vel refused: negative stamp (sec -1)")
    assert velocity_problem(VelocityCommand(math.nan, 0.0)) == (
        Refusal.VALUE, "cmd_vel (linear.x, angular.z) is not finite (nan); the last cmd_vel "
        "holds")
    assert velocity_problem(VelocityCommand(1.0, math.inf, (3, 0)))[0] is Refusal.VALUE
    assert velocity_problem(VelocityCommand(1e308, 0.0)) is None


def test_clamped_is_a_flag_of_the_decision(config, robot):
    """The forward speed and yaw rate limits and the turning rule set ``clamped``; a
    command within the limits, and one deferred during a jump, do not."""
    planner = JumpPlanner(config, robot)
    assert planner.set_velocity_command(5.0, 0.0, 0.0).clamped
    assert planner.set_velocity_command(0.0, -4.0, 0.0).clamped
    lateral = planner.set_velocity_command(3.0, 1.4, 0.0)  # within max_yaw_rate, too fast
    assert lateral.clamped and "clamped to 1.067 rad/s" in lateral.reason
    assert not planner.set_velocity_command(1.0, 0.0, 10.0).clamped
    assert planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.45),
                                20.0).accepted
    deferred = planner.set_velocity_command(0.5, 0.0, 20.1)
    assert deferred.accepted and "deferred" in deferred.reason and not deferred.clamped


def test_answer_of_a_decision():
    """Rejected: the reason to log as a warning; applied: the notes to log (none without
    notes) and the clamped flag."""
    rejected = VelocityAnswer.of(VelocityDecision(False, "v x yaw rate would reach ..."))
    assert rejected.outcome is VelocityOutcome.REJECTED
    assert rejected.line == "cmd_vel rejected: v x yaw rate would reach ..."
    clamped = VelocityAnswer.of(VelocityDecision(True, "forward speed 5 clamped to 3 m/s", True))
    assert clamped.outcome is VelocityOutcome.APPLIED and clamped.clamped
    assert clamped.line == "cmd_vel: forward speed 5 clamped to 3 m/s"
    plain = VelocityAnswer.of(VelocityDecision(True, ""))
    assert plain.line == "" and not plain.clamped
