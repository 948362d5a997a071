"""wheelleg_planner.session: the planner node's rules without ROS: jump commands answered
(jump_status as data, counts), the obstacle distance of a stamped command, cmd_vel held,
applied and counted, phase changes with their heights, plan updates, a restarted clock."""

from __future__ import annotations

import math

import pytest

from wheelleg_planner.cmd_vel_timeout import CmdVelTimeout
from wheelleg_planner.jump_command import StampedJumpRequest, StampWindow
from wheelleg_planner.limits import stopping_distance
from wheelleg_planner.jump_plan import Phase
from wheelleg_planner.jump_status import StatusEvent
from wheelleg_planner.plan_clock import PlanClock, ReferenceSchedule
from wheelleg_planner.refusal import Refusal
from wheelleg_planner.session import PlannerSession
from wheelleg_planner.velocity_command import VelocityCommand, VelocityOutcome

S = 1_000_000_000
TICK = 10_000_000  # /clock period [ns]


def session(lead: float = 0.0, timeout: float = 0.0) -> PlannerSession:
    clock = PlanClock(sim_time=True, origin_ns=0, command_lead=lead, wall_ns=lambda: 0)
    return PlannerSession(clock, StampWindow(10.0, 1.0, True), plan_history=1.0,
                          references=ReferenceSchedule(TICK, every_tick=False),
                          cmd_vel_timeout=CmdVelTimeout(timeout))


def started(config, robot, lead: float = 0.0, timeout: float = 0.0) -> PlannerSession:
    s = session(lead, timeout)
    s.start(config, robot)
    for t_ns in (0, TICK):
        s.clock.on_clock(t_ns)
    return s


def jump(H_pt: float = 0.45, stamp_ns: int = 0, **fields) -> StampedJumpRequest:
    values = dict(obstacle_height=0.0, wheel_clearance=H_pt, has_distance=False,
                  distance_to_obstacle=0.0, obstacle_depth=0.0)
    values.update(fields)
    return StampedJumpRequest(stamp_ns // S, stamp_ns % S, **values)


def run_to(s: PlannerSession, t_ns: int) -> list:
    """Tick the clock to t_ns; the phase changes passed (change, status)."""
    changes = []
    while s.clock.now_ns() < t_ns:
        s.clock.on_clock(s.clock.now_ns() + TICK)
        changes += s.advance(s.clock.now())[1]
    return changes


def test_not_ready_until_description_and_clock(config, robot):
    """Before robot_description and before /clock, jumps are refused as not ready (no bad
    input, but a rejected jump: counted, answered REJECTED with the asked H_pt)."""
    s = session()
    answer = s.jump(jump(0.35), 0.0)
    assert answer.refusal is Refusal.NOT_READY and answer.line == (
        "jump (H_pt 0.35 m) rejected: no robot_description yet")
    status = answer.status
    assert (status.event, status.accepted, status.jump_id, status.phase,
            status.obstacle_height, status.takeoff_time_ns) == (
                StatusEvent.REJECTED, False, 0, 0, 0.35, 0)
    s.start(config, robot)
    assert s.jump(jump(), 0.0).decision.reason == "no /clock yet (use_sim_time is true)"
    assert s.counts.values() == {"jumps_accepted": 0, "jumps_rejected": 2,
                                 "cmd_vel_clamped": 0, "cmd_vel_timeouts": 0}


def test_accepted_jump_status_phases_and_heights(config, robot):
    """An accepted jump: ACCEPTED with its plan's times, counted; its phase changes come
    once the clock passes them, stamped with the boundary, with the planned H_pt (also
    after the planner dropped its plan on the return to stance)."""
    s = started(config, robot)
    answer = s.jump(jump(obstacle_height=0.30, H_pt=0.0), 0.0)
    decision, status = answer.decision, answer.status
    assert decision.accepted and answer.refusal is None
    assert answer.line.startswith("jump (obstacle top 0.3 m) accepted: jump 1: H_pt 0.343 m")
    plan = decision.plan
    assert status.event is StatusEvent.ACCEPTED and status.stamp_ns == TICK
    assert status.obstacle_height == pytest.approx(0.343)
    assert status.takeoff_time_ns == round(plan.t_start * 1e9)
    assert status.takeoff_duration == plan.keys.takeoff_duration
    assert status.buffer_duration == plan.buffer_duration
    assert status.apex_height == plan.keys.apex_height
    changes = run_to(s, 3 * S)
    assert [c.phase for c, _ in changes] == [Phase.TAKEOFF, Phase.FLIGHT, Phase.BUFFER,
                                             Phase.STANCE]
    for change, status in changes:
        assert status.event is StatusEvent.PHASE_CHANGE and status.accepted
        assert status.stamp_ns == round(change.time * 1e9) and status.phase == int(change.phase)
        assert status.obstacle_height == pytest.approx(0.343)
        assert status.reason == f"jump 1: phase {change.phase.name.lower()} at {change.time:.3f} s"
    assert s.counts.jumps_accepted == 1
    values = s.diagnostics_values()
    assert {k: values[k] for k in list(values)[:7]} == {
        "sim_time": "3.000", "plan_revision": 0, "phase": "stance", "jumps_accepted": 1,
        "jumps_rejected": 0, "cmd_vel_clamped": 0, "cmd_vel_timeouts": 0}
    assert values["cmd_vel_timeout"] == "off" and values["cmd_vel_age"] == "-"
    assert values["limit max_forward_speed [m/s]"] == f"{config.max_forward_speed:g}"


def test_bad_jumps_are_refused_with_their_kind(config, robot):
    """A malformed field is a VALUE refusal (bad input), a far stamp FUTURE; both answered
    REJECTED and counted; the planner's own rejection has no refusal."""
    s = started(config, robot)
    nan = s.jump(jump(math.nan), 0.0)
    assert nan.refusal is Refusal.VALUE and math.isnan(nan.status.obstacle_height)
    assert s.jump(jump(stamp_ns=20 * S), 0.0).refusal is Refusal.FUTURE
    assert s.jump(jump(0.7), 0.0).refusal is Refusal.VALUE  # outside the accepted range
    assert s.jump(jump(), 0.0).decision.accepted
    during = s.jump(jump(), 0.0)
    assert during.refusal is None and not during.decision.accepted
    assert "jump 1 is already planned or under way" in during.line
    assert s.counts.jumps_rejected == 4 and s.counts.jumps_accepted == 1


def test_a_stamped_distance_is_moved_to_the_planned_time(config, urdf_robot):
    """A timed jump whose distance was measured at a stamp 0.5 s ago is planned now with
    the distance the robot has driven since taken off (the reference speed x 0.5 s): as
    the same box sent now, 1 m closer."""
    def cruising():
        s = started(config, urdf_robot)
        s.apply_velocity(VelocityCommand(2.0, 0.0))
        run_to(s, 5 * S)
        return s

    stamped, now = cruising(), cruising()
    box = dict(H_pt=0.0, obstacle_height=0.25, has_distance=True, obstacle_depth=0.1)
    late = stamped.jump(jump(stamp_ns=4_500_000_000, distance_to_obstacle=4.0, **box), 0.0)
    fresh = now.jump(jump(distance_to_obstacle=3.0, **box), 0.0)
    assert late.decision.accepted and fresh.decision.accepted, late.line
    assert late.decision.plan.t_start == pytest.approx(fresh.decision.plan.t_start, abs=1e-9)


def test_cmd_vel_held_applied_clamped_and_replayed_after_a_restart(config, robot):
    """A cmd_vel before the planner can plan is held (given once, for the first tick); an
    applied one may be clamped (counted); a refused one is bad input; after /clock went
    back the plan starts again in stance, with the last applied command held."""
    s = session()
    held = s.velocity(VelocityCommand(1.0, 0.0))
    assert held.outcome is VelocityOutcome.HELD
    assert held.line == "cmd_vel held until the first tick: no robot_description yet"
    s.start(config, robot)
    s.clock.on_clock(0)
    assert s.take_held_velocity() == VelocityCommand(1.0, 0.0)
    assert s.take_held_velocity() is None
    refused = s.velocity(VelocityCommand(math.nan, 0.0))
    assert refused.outcome is VelocityOutcome.REFUSED and refused.refusal is Refusal.VALUE
    clamped = s.velocity(VelocityCommand(9.0, 0.0))
    assert clamped.outcome is VelocityOutcome.APPLIED and clamped.clamped
    assert s.counts.cmd_vel_clamped == 1
    update = s.plan_update()
    assert update is not None and update.revision == s.planner.revision
    assert s.plan_update() is None and s.published_revision == update.revision
    run_to(s, 2 * S)
    assert s.restart(S // 2)
    assert s.published_revision == 0 and s.clock.clock_ns is None
    assert s.planner.reference.sample(0.5).forward_speed == 0.0
    assert s.take_held_velocity() == VelocityCommand(9.0, 0.0)
    assert not session().restart(0), "no planner: nothing to restart"


def test_plan_update_prunes_to_the_history(config, robot):
    """A published plan keeps plan_history (1 s) of the past, or from the change if that
    is earlier."""
    s = started(config, robot)
    plan = s.jump(jump(), 0.0).decision.plan
    assert s.plan_update().reference.torso_height.knots[0] == 0.0  # all of it
    run_to(s, 3 * S)
    s.apply_velocity(VelocityCommand(1.0, 0.0))
    update = s.plan_update()
    assert update.changed_from == pytest.approx(3.0)
    assert plan.end_time < 2.0  # the jump's segments end before 3 s - 1 s: dropped
    assert update.reference.torso_height.knots == (pytest.approx(plan.end_time),)


def _drive(s: PlannerSession, t_ns: int, command: VelocityCommand | None,
           every: int = 10) -> list[str]:
    """Tick to t_ns, sending ``command`` every ``every`` ticks (None: none); the
    time-out lines."""
    lines = []
    k = 0
    while s.clock.now_ns() < t_ns:
        s.clock.on_clock(s.clock.now_ns() + TICK)
        if command is not None and k % every == 0:
            s.velocity(command)
        k += 1
        line = s.check_cmd_vel(s.clock.now())
        s.advance(s.clock.now())
        if line is not None:
            lines.append(line)
    return lines


def test_repeated_cmd_vel_keeps_it_alive_without_replanning(config, robot):
    """The same cmd_vel every 0.1 s: REPEATED (no new plan revision) and no time-out,
    with the time-out on; a different one is applied."""
    s = started(config, robot, timeout=0.5)
    assert s.velocity(VelocityCommand(2.0, 0.0)).outcome is VelocityOutcome.APPLIED
    revision = s.planner.revision
    assert _drive(s, 4 * S, VelocityCommand(2.0, 0.0)) == []
    assert s.planner.revision == revision
    assert s.velocity(VelocityCommand(2.0, 0.0)).outcome is VelocityOutcome.REPEATED
    assert s.velocity(VelocityCommand(1.0, 0.0)).outcome is VelocityOutcome.APPLIED
    assert s.planner.revision == revision + 1


def test_cmd_vel_timeout_stops_within_the_ramp_and_commands_bring_it_back(config, robot):
    """Driving at 2 m/s, the commander goes silent at 4 s: 0.5 s later the plan ramps to
    zero speed and yaw rate at the limits (one time-out, said with the speed and the
    stopping distance; WARN status until the next cmd_vel), and the reference stops
    within the jerk-limited stopping distance; a new cmd_vel drives again."""
    s = started(config, robot, timeout=0.5)
    assert _drive(s, 4 * S, VelocityCommand(2.0, 0.1)) == []
    assert s.planner.sample(4.0).forward_speed == pytest.approx(2.0)
    assert s.timeout_status() is None
    lines = _drive(s, 4 * S + 60 * TICK, None)
    assert len(lines) == 1 and lines[0].startswith(
        "cmd_vel timed out: none for 0.5 s (the last at 3.920 s): stopping from 2.00 m/s")
    assert s.counts.cmd_vel_timeouts == 1 and "cmd_vel timed out" in s.timeout_status()
    start = s.clock.now()
    _drive(s, 10 * S, None)
    assert s.counts.cmd_vel_timeouts == 1, "one time-out per silence"
    ts = [start + k * 0.01 for k in range(round((10.0 - start) / 0.01) + 1)]
    speeds = [s.planner.sample(t).forward_speed for t in ts]
    travelled = sum(0.01 * v for v in speeds)
    assert speeds[-1] == pytest.approx(0.0, abs=1e-9)
    assert s.planner.sample(10.0).yaw_rate == pytest.approx(0.0, abs=1e-9)
    assert travelled <= stopping_distance(2.0, config.max_forward_acceleration,
                                          config.max_forward_jerk) + 0.02
    answer = s.velocity(VelocityCommand(1.0, 0.0))
    assert answer.outcome is VelocityOutcome.APPLIED
    assert answer.line.startswith("cmd_vel back after its time-out")
    assert s.timeout_status() is None


def test_cmd_vel_timeout_lets_a_jump_finish_and_ignores_a_stop_command(config, robot):
    """Silent during a jump: the stop is deferred to the jump's end (the plan's jump is
    flown as planned); a zero cmd_vel never times out (nothing to stop); off (0) never."""
    s = started(config, robot, timeout=0.5)
    _drive(s, 4 * S, VelocityCommand(1.0, 0.0))
    answer = s.jump(jump(0.35), 0.0)
    assert answer.decision.accepted
    plan = answer.decision.plan
    lines = _drive(s, 5 * S, None)
    assert len(lines) == 1 and "deferred until jump 1 ends" in lines[0]
    assert s.planner.plan is not None and s.planner.plan.end_time == plan.end_time
    still = started(config, robot, timeout=0.5)
    still.velocity(VelocityCommand(0.0, 0.0))
    assert _drive(still, 3 * S, None) == []
    off = started(config, robot)
    off.velocity(VelocityCommand(1.0, 0.0))
    assert _drive(off, 3 * S, None) == []


def test_a_refined_timed_command_replaces_the_waiting_jump_on_jump_status(config, robot):
    """The answer to a timed command that replaces a waiting timed jump is ACCEPTED with
    the new id and says which jump it replaced; a later refinement replaces that one."""
    s = started(config, robot)
    s.velocity(VelocityCommand(2.0, 0.0))
    run_to(s, 4 * S)
    timed = dict(H_pt=0.0, obstacle_height=0.30, has_distance=True, obstacle_depth=0.1)
    first = s.jump(jump(stamp_ns=4 * S, distance_to_obstacle=3.0, **timed), 0.0)
    assert first.decision.accepted and first.status.jump_id == 1
    run_to(s, 4 * S + 10 * TICK)
    second = s.jump(jump(stamp_ns=4 * S + 10 * TICK, distance_to_obstacle=2.6, **timed), 0.0)
    status = second.status
    assert status.event is StatusEvent.ACCEPTED and status.jump_id == 2
    assert "replaces jump 1" in status.reason and second.decision.replaced == 1
    assert s.counts.jumps_accepted == 2
