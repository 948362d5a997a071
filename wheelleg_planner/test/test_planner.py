"""Tests of the planner state machine: commands, jumps, phases and the reference."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from wheelleg_planner.jump_plan import Phase
from wheelleg_planner.planner import JumpPlanner, JumpRequest

DT = 0.002  # 500 Hz control rate [s]


def jump(H_pt: float, distance: float | None = None, depth: float = 0.0) -> JumpRequest:
    """A jump of explicit wheel clearance H_pt [m] (no obstacle top given)."""
    return JumpRequest(0.0, distance is not None, distance or 0.0, depth, wheel_clearance=H_pt)


def box(top: float, distance: float | None = None, depth: float = 0.0) -> JumpRequest:
    """A jump over an obstacle of top ``top`` [m]: the planner chooses H_pt."""
    return JumpRequest(top, distance is not None, distance or 0.0, depth)


def cruising(config, robot, speed: float = 2.0) -> JumpPlanner:
    """A planner that has ramped to ``speed`` (settled by t = 4 s)."""
    planner = JumpPlanner(config, robot, start_time=0.0)
    assert planner.set_velocity_command(speed, 0.0, 0.0).accepted
    return planner


def run(planner: JumpPlanner, t0: float, t1: float) -> list:
    return [planner.sample(t) for t in np.arange(t0, t1, DT)]


def test_velocity_command_clamped_and_nan_rejected(config, robot):
    """cmd_vel is clamped to max_forward_speed / max_yaw_rate and by the turning rule (at
    3 m/s the massless-leg robot, CoM at 0.85 m, leaning up to 0.2 rad, may turn at
    (g tan(0.2) + 0.7 g 0.15 / 0.85) / 3 = 1.06688 rad/s); NaN is rejected with a reason."""
    planner = JumpPlanner(config, robot)
    decision = planner.set_velocity_command(5.0, -4.0, 0.0)
    assert decision.accepted
    assert "clamped to 3.0 m/s" in decision.reason and "clamped to -1.5 rad/s" in decision.reason
    assert "clamped to -1.067 rad/s: at 3.000 m/s" in decision.reason
    assert planner.sample(20.0).forward_speed == pytest.approx(3.0)
    limit = 9.81 * math.tan(0.2) + 0.7 * 9.81 * 0.15 / 0.85
    assert planner.sample(20.0).yaw_rate == pytest.approx(-limit / 3.0)
    rejected = planner.set_velocity_command(math.nan, 0.0, 20.0)
    assert not rejected.accepted and "not finite" in rejected.reason
    assert planner.sample(30.0).forward_speed == pytest.approx(3.0)


def test_paper_run_two_jumps(config, robot):
    """Paper §4.1: 0 -> 2 m/s in 3 s, jumps at 3.35 s and 5.85 s; phases in order, then stance."""
    planner = cruising(config, robot)
    assert planner.sample(3.0).forward_speed == pytest.approx(2.0)
    first = planner.request_jump(jump(0.45), 3.35)
    assert first.accepted and first.jump_id == 1 and first.plan.t_start == 3.35
    samples = run(planner, 3.35, 5.85)
    phases = [s.phase for s in samples]
    assert phases[0] is Phase.TAKEOFF and phases[-1] is Phase.STANCE
    changes = [i for i in range(1, len(phases)) if phases[i] != phases[i - 1]]
    assert [phases[i] for i in changes] == [Phase.FLIGHT, Phase.BUFFER, Phase.STANCE]
    events = planner.poll_phase_changes()
    plan = first.plan
    assert [(e.jump_id, e.phase, e.time) for e in events] == [
        (1, Phase.TAKEOFF, plan.t_start),
        (1, Phase.FLIGHT, plan.liftoff_time),
        (1, Phase.BUFFER, plan.touchdown_time),
        (1, Phase.STANCE, plan.end_time),
    ]
    assert planner.poll_phase_changes() == []
    assert planner.plan is None and planner.phase is Phase.STANCE
    second = planner.request_jump(jump(0.45), 5.85)
    assert second.accepted and second.jump_id == 2


def test_reference_fields(config, robot):
    """The sample carries the plan's torso/wheel values, the ramp's speed and the config pitch."""
    planner = cruising(config, robot)
    plan = planner.request_jump(jump(0.35), 4.0).plan
    apex = planner.sample(plan.apex_time)
    assert apex.phase is Phase.FLIGHT
    assert apex.torso_height == pytest.approx(1.15)
    assert apex.torso_vertical_acceleration == pytest.approx(-9.81)
    assert apex.torso_height + apex.wheel_z == pytest.approx(0.35)
    assert (apex.roll, apex.pitch, apex.wheel_x, apex.wheel_vx) == (0.0, config.pitch_reference,
                                                                   config.wheel_x, 0.0)
    assert (apex.forward_speed, apex.forward_acceleration) == pytest.approx((2.0, 0.0))
    stance = planner.sample(plan.end_time + 0.5)
    assert stance.phase is Phase.STANCE and stance.phase_elapsed == pytest.approx(0.5)
    assert (stance.torso_height, stance.wheel_z) == (config.stand_height, -config.stand_height)


def test_rejects_second_jump_while_planned_or_under_way(config, robot):
    """A jump request while one is planned (timed, waiting) or flying is rejected."""
    planner = cruising(config, robot)
    timed = planner.request_jump(box(0.30, distance=3.0), 4.0)
    assert timed.accepted and timed.plan.t_start > 4.5
    waiting = planner.request_jump(jump(0.30), 4.1)
    assert not waiting.accepted and "already planned or under way (phase STANCE)" in waiting.reason
    planner.sample(timed.plan.liftoff_time + 0.01)
    flying = planner.request_jump(jump(0.30), timed.plan.liftoff_time + 0.01)
    assert not flying.accepted and "(phase FLIGHT)" in flying.reason and flying.jump_id == 0


@pytest.mark.parametrize(
    "request_, message",
    [
        (JumpRequest(math.nan, False, 0.0, 0.0), "not a finite number"),
        (JumpRequest(-0.1, False, 0.0, 0.0), "must be >= 0"),
        (jump(0.6), "outside the accepted range"),
        (box(0.50), "obstacle top 0.5 m needs H_pt 0.543 m > max_jump_height 0.515 m"),
        (JumpRequest(0.30, False, 0.0, 0.0, wheel_clearance=0.33), "is below obstacle_height"),
        (box(0.30, distance=0.2), "too close to take off in time"),
        (box(0.30, distance=1.5, depth=1.5), "too short for the 1.5 m deep obstacle"),
    ],
)
def test_rejections_through_the_planner(config, robot, request_, message):
    """Malformed, out-of-range and unflyable commands are rejected with their reason."""
    planner = cruising(config, robot)
    decision = planner.request_jump(request_, 4.0)
    assert not decision.accepted and decision.plan is None and decision.jump_id == 0
    assert message in decision.reason
    assert planner.request_jump(jump(0.35), 4.0).jump_id == 1  # a rejection leaves no state


def test_rejects_too_fast_and_too_slow(config, robot):
    """Above max_jump_speed no jump; below min_timed_jump_speed no timed jump."""
    fast = cruising(config, robot, speed=2.8)
    assert "above max_jump_speed" in fast.request_jump(jump(0.35), 10.0).reason
    slow = cruising(config, robot, speed=0.1)
    assert "speed too low" in slow.request_jump(box(0.30, distance=1.0), 10.0).reason
    assert slow.request_jump(jump(0.35), 10.0).accepted  # untimed jumps do not need speed


def test_max_jump_height_is_where_the_knee_binds(config, robot, urdf_robot):
    """max_jump_height 0.515 m is where the knee torque rule binds (400 N·m x 0.9 = 360):
    the buffer needs 359 N·m with the URDF's legs (357 massless); with the range opened to
    0.6 m, 0.52 m is refused by the torque rule (buffer 362.2 / 360.1 N·m)."""
    for model, buffer, above in ((urdf_robot, 359, 362.2), (robot, 357, 360.1)):
        decision = cruising(config, model).request_jump(jump(0.515), 4.0)
        assert decision.accepted, decision.reason
        assert f"buffer {buffer} N·m (allowed 360)" in decision.reason
        wider = cruising(dataclasses.replace(config, max_jump_height=0.6), model)
        refused = wider.request_jump(jump(0.52), 4.0)
        assert not refused.accepted and f"buffer needs {above} N·m" in refused.reason


def test_rejects_above_torque_limits(config, robot):
    """With a 300 N·m knee the 0.45 m jump is refused by the torque rule."""
    planner = cruising(config, robot.with_effort_limit("knee", 300.0))
    decision = planner.request_jump(jump(0.45), 4.0)
    assert not decision.accepted and "above what the torque limits allow" in decision.reason


def test_timed_jump_while_the_speed_ramps(config, robot):
    """A timed jump during the 0 -> 2 m/s ramp (at 1.5 s, 1.2 m/s) is timed on the ramp's
    own distance: the wheels' contact point at liftoff is the ramp's integral, and the box
    is cleared by the margins (checked on the sampled reference, massless legs: the
    wheels fly at the liftoff speed)."""
    planner = cruising(config, robot)
    t0, d, depth, top = 1.5, 3.0, 0.1, 0.25
    decision = planner.request_jump(box(top, distance=d, depth=depth), t0)
    assert decision.accepted, decision.reason
    plan = decision.plan
    times = np.arange(t0, plan.end_time + 0.3, 1e-4)
    samples = [planner.sample(t) for t in times]
    speed = np.array([s.forward_speed for s in samples])
    x = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * 1e-4)])
    flight = (times >= plan.liftoff_time) & (times < plan.touchdown_time)
    bottom = np.array([s.torso_height + s.wheel_z for s in samples]) - 0.013
    assert planner.sample(plan.liftoff_time).forward_speed > 1.5  # still ramping then
    assert _disc_to_box(x[flight], bottom[flight], d, depth, top) >= 0.03 - 1e-3
    assert x[times < plan.liftoff_time][-1] < d - 0.15 - 0.03 + 1e-3
    assert x[times >= plan.touchdown_time][0] > d + depth + 0.15 + 0.03 - 1e-3


def _disc_to_box(axle_x, bottom, d, depth, top, R=0.15):
    """Smallest distance [m] from the wheel discs (axle at (x, bottom + R)) to the box."""
    dx = np.maximum(np.maximum(d - axle_x, axle_x - (d + depth)), 0.0)
    dz = np.maximum(bottom + R - top, 0.0)
    return float((np.hypot(dx, dz) - R).min())


def test_velocity_command_deferred_during_a_jump(config, robot):
    """cmd_vel during a jump is held and applied, continuously, at the jump's end."""
    planner = cruising(config, robot)
    plan = planner.request_jump(jump(0.45), 4.0).plan
    decision = planner.set_velocity_command(1.0, 0.5, 4.2)
    assert decision.accepted and "deferred until jump 1 ends" in decision.reason
    during = planner.sample(plan.end_time - 1e-6)
    assert (during.forward_speed, during.yaw_rate) == (pytest.approx(2.0), 0.0)
    after = planner.sample(plan.end_time + 0.1)
    assert after.yaw_rate == pytest.approx(0.08)  # ramped at 0.8 rad/s^2
    assert planner.sample(plan.end_time + 0.625).yaw_rate == pytest.approx(0.5)
    assert after.forward_speed == pytest.approx(2.0 - 0.5 * 1.6 * 0.1**2)  # jerk-limited start
    assert planner.sample(plan.end_time + 5.0).forward_speed == pytest.approx(1.0)


def test_timed_jump_clears_the_box(config, urdf_robot):
    """At 2 m/s, a box of top 0.30 m, 0.2 m deep, 1.5 m ahead (URDF robot, legs of mass):
    the planner picks the smallest H_pt that clears (0.433 m, above 0.30 + 0.043), and the
    sampled reference (wheel x from the whole-CoM model, its bottom 1.3 cm lower) keeps
    the disc >= 3 cm from the box; a 2 mm lower H_pt would not clear."""
    planner = cruising(config, urdf_robot)
    t0, d, depth, top = 4.0, 1.5, 0.2, 0.30
    decision = planner.request_jump(box(top, distance=d, depth=depth), t0)
    assert decision.accepted, decision.reason
    plan = decision.plan
    assert 0.343 < plan.keys.obstacle_height < 0.45
    assert f"H_pt {plan.keys.obstacle_height:.3f} m (from 0.343)" in decision.reason
    from wheelleg_planner.whole_body import com_offset

    times = np.arange(plan.liftoff_time, plan.touchdown_time, 2e-4)
    samples = [plan.sample(t) for t in times]
    wz = np.array([s.wheel_z for s in samples])
    c_x = com_offset(urdf_robot, 0.0, wz)[0]
    v_lo = planner.sample(plan.liftoff_time).forward_speed
    v_com = planner.sample(plan.touchdown_time).forward_speed  # the whole CoM's speed
    x_lo = 2.0 * (plan.liftoff_time - t0)
    x = x_lo + v_com * (times - plan.liftoff_time) - (c_x - c_x[0])
    assert v_lo == pytest.approx(2.0)
    bottom = np.array([s.wheel_bottom_height for s in samples]) - 0.013
    assert _disc_to_box(x, bottom, d, depth, top) == pytest.approx(0.03, abs=3e-3)
    lower = JumpPlanner(config, urdf_robot)
    lower.set_velocity_command(2.0, 0.0, 0.0)
    h = plan.keys.obstacle_height - 0.002
    worse = lower.request_jump(JumpRequest(top, True, d, depth, wheel_clearance=h), t0)
    assert not worse.accepted and f"needs wheel_clearance >= " in worse.reason


def test_timed_rejections_name_what_would_work(config, urdf_robot):
    """At 2 m/s a rejected box says the speed at which it would clear (at max_jump_height
    0.515 m): 0.35 x 0.3 m from 2.15 m/s, 0.45 x 0.1 m from 2.25 m/s; or that none up to
    max_jump_speed does (0.45 x 0.3 m), and which shallower box of that top or lower top
    of that depth would clear at 2.5 m/s; too close says how far ahead it must be."""
    planner = cruising(config, urdf_robot)
    deep = planner.request_jump(box(0.35, distance=3.0, depth=0.3), 4.0)
    assert not deep.accepted and deep.reason.endswith(
        "with H_pt up to 0.515 m: needs forward speed >= 2.15 m/s"), deep.reason
    tall = planner.request_jump(box(0.45, distance=3.0, depth=0.1), 4.0)
    assert not tall.accepted and tall.reason.endswith("needs forward speed >= 2.25 m/s")
    high = planner.request_jump(box(0.45, distance=3.0, depth=0.3), 4.0)
    assert not high.accepted and high.reason.endswith(
        "no forward speed up to max_jump_speed 2.5 m/s clears it; at 2.5 m/s clears a "
        "0.45 m top up to 0.13 m deep or a 0.3 m deep box up to a 0.39 m top"), high.reason
    close = planner.request_jump(box(0.30, distance=0.3, depth=0.1), 4.0)
    assert "too close" in close.reason and "it must be at least" in close.reason


PROPOSAL = re.compile(r"at 2\.5 m/s clears a (?P<top>[0-9.]+) m top up to (?P<depth>[0-9.]+) "
                      r"m deep or a (?P<deep>[0-9.]+) m deep box up to a (?P<high>[0-9.]+) m top$")


@pytest.mark.parametrize("top, depth", [(0.45, 0.3), (0.45, 0.2), (0.40, 0.3), (0.47, 0.1)])
def test_refused_box_proposals_clear(config, urdf_robot, top, depth):
    """The boxes a refused box's rejection proposes (the deepest box of its top, the
    highest top of its depth, to 0.01 m) are accepted by the planner at max_jump_speed
    2.5 m/s from the distance the proposal was checked at (v x 1 s + 2 m = 4.5 m), and
    1 cm more (deeper, higher) is refused: the proposal is the limit, not rounded past it
    (a finer bisection rounded to the cm proposed 0.47 x 0.03 m, which does not clear)."""
    refused = cruising(config, urdf_robot, speed=2.5).request_jump(
        box(top, distance=4.5, depth=depth), 6.0)
    assert not refused.accepted
    proposal = PROPOSAL.search(refused.reason)
    assert proposal is not None, refused.reason
    assert float(proposal["top"]) == top and float(proposal["deep"]) == depth
    shallower, lower = float(proposal["depth"]), float(proposal["high"])
    assert shallower < depth and lower < top
    for size, fits in (((top, shallower), True), ((top, shallower + 0.01), False),
                       ((lower, depth), True), ((lower + 0.01, depth), False)):
        planner = cruising(config, urdf_robot, speed=2.5)
        assert planner.sample(6.0).forward_speed == pytest.approx(2.5)
        high, deep = (round(x, 2) for x in size)
        decision = planner.request_jump(box(high, distance=4.5, depth=deep), 6.0)
        assert decision.accepted == fits, (size, decision.reason)


def test_deterministic(config, robot):
    """The same calls give identical references."""
    def script() -> list:
        planner = cruising(config, robot)
        planner.request_jump(box(0.25, distance=2.5, depth=0.1), 4.0)
        return run(planner, 3.5, 6.0)

    assert script() == script()


@pytest.mark.parametrize("kappa", [0.0, 0.142])
@pytest.mark.parametrize("H_pt", [0.25, 0.35, 0.45])
def test_plan_pieces_equal_the_jump_plans_own_sampling(config, H_pt, kappa):
    """The jump as piecewise cubics (what body_plan carries: takeoff cubic, ballistic
    flight as two cubics split at the apex, the buffer's two cubics, then H0) gives the torso and
    wheel references of JumpPlan.sample (Eq. 8/9 and the ballistic torso) to 1e-12, with
    the rates, on a fine grid over every phase."""
    from wheelleg_planner.jump_plan import JumpPlan

    plan = JumpPlan.create(config.stand_height, config.liftoff_height, config.retracted_height,
                           H_pt, config.gravity, config.buffer_dip, 8.0, 1.0, 0.0, kappa)
    torso, wheel = plan.torso_height_pieces(), plan.wheel_z_pieces()
    for t in np.arange(1.0, plan.end_time + 0.1, 1e-3):
        expected = plan.sample(t)
        z, dz, ddz = torso.sample(t)
        wz, wvz, _ = wheel.sample(t)
        assert (z, dz, ddz) == pytest.approx(
            (expected.torso_height, expected.torso_velocity, expected.torso_acceleration),
            abs=1e-12), t
        assert (wz, wvz) == pytest.approx((expected.wheel_z, expected.wheel_vz), abs=1e-12), t


def test_reference_plan_is_what_sample_gives_and_a_change_only_moves_the_future(config, robot):
    """JumpPlanner.reference (the plan the node publishes) samples to exactly what
    JumpPlanner.sample gives; each accepted command bumps the revision and changes the
    plan only from its effective time (changed_from) on; a speed command during a jump
    takes effect at the jump's end."""
    planner = JumpPlanner(config, robot, start_time=0.0)
    assert planner.revision == 1
    before = planner.reference
    planner.set_velocity_command(2.0, 0.0, 0.5)
    assert planner.revision == 2 and planner.changed_from == 0.5
    assert all(planner.reference.sample(t) == before.sample(t) for t in (0.0, 0.25, 0.499))
    assert planner.reference.sample(1.0).forward_speed > 0.0
    ramped = planner.reference
    decision = planner.request_jump(jump(0.45), 4.0)
    assert decision.accepted and planner.revision == 3 and planner.changed_from == 4.0
    assert all(planner.reference.sample(t) == ramped.sample(t) for t in np.arange(0.0, 4.0, 0.01))
    deferred = planner.set_velocity_command(1.0, 0.3, 4.1)
    assert "deferred" in deferred.reason
    assert planner.changed_from == pytest.approx(decision.plan.end_time)
    for t in np.arange(4.0, 8.0, DT):
        assert planner.reference.sample(t) == planner.sample(t)
    assert planner.sample(decision.plan.end_time - 1e-6).yaw_rate == 0.0
    assert planner.sample(decision.plan.end_time).yaw_acceleration == 0.8
    assert planner.sample(decision.plan.end_time + 0.375).yaw_rate == pytest.approx(0.3)


def test_jump_at_exactly_max_jump_speed(config, robot):
    """Commanding exactly max_jump_speed (2.5 m/s) ramps to exactly 2.5 m/s, and jumps are
    accepted there (the comparison has a relative tolerance of 1e-9); above it they are not."""
    planner = cruising(config, robot, speed=config.max_jump_speed)
    assert planner.sample(10.0).forward_speed == config.max_jump_speed
    decision = planner.request_jump(jump(0.35), 10.0)
    assert decision.accepted, decision.reason
    over = cruising(config, robot, speed=config.max_jump_speed + 1e-6)
    assert "above max_jump_speed" in over.request_jump(jump(0.35), 10.0).reason


def test_speed_ramp_pauses_in_flight(config, robot):
    """Jump at 1.0 s while ramping 0 -> 2 m/s (massless legs): the ramp runs until liftoff,
    in flight the reference stays at the liftoff speed (the wheels cannot drive; before,
    it ramped on by 0.8 m/s^2 x 0.53 s = 0.42 m/s and the robot landed behind it), and
    from touchdown the ramp starts again from (v_lo, 0) with its jerk limit; it still
    ends exactly on 2 m/s."""
    planner = cruising(config, robot)
    plan = planner.request_jump(jump(0.45), 1.0).plan
    v_lo = planner.sample(plan.liftoff_time).forward_speed
    assert v_lo == pytest.approx(planner.sample(plan.liftoff_time - 1e-9).forward_speed, abs=1e-8)
    for t in np.linspace(plan.liftoff_time, plan.touchdown_time - 1e-9, 20):
        s = planner.sample(t)
        assert (s.forward_speed, s.forward_acceleration) == pytest.approx((v_lo, 0.0), abs=1e-12)
    tau = 0.1
    after = planner.sample(plan.touchdown_time + tau)
    assert after.forward_speed == pytest.approx(v_lo + 0.5 * config.max_forward_jerk * tau**2)
    assert planner.sample(10.0).forward_speed == 2.0
    # the un-paused ramp would be at 2.0 by 3.0 s; paused, it gets there a flight later
    assert planner.sample(3.0 + plan.keys.flight_duration - 0.05).forward_speed < 2.0


def test_flight_speed_is_the_whole_body_ballistic_torso_speed(config, urdf_robot):
    """With the URDF's legs (whole_body_ballistics): cruising at 2 m/s, the 0.45 m jump's
    flight reference starts at 2 m/s and lands at the whole CoM's speed 2 - 0.106 m/s
    (the legs still extend at liftoff, the knees swinging back), then ramps back to 2."""
    planner = cruising(config, urdf_robot)
    plan = planner.request_jump(jump(0.45), 4.0).plan
    assert planner.sample(plan.liftoff_time).forward_speed == pytest.approx(2.0, abs=1e-9)
    landing = planner.sample(plan.touchdown_time)
    assert landing.forward_speed == pytest.approx(2.0 - 0.106009, abs=2e-6)
    assert landing.forward_acceleration == 0.0
    assert planner.sample(plan.touchdown_time + 3.0).forward_speed == 2.0
    paper = cruising(dataclasses.replace(config, whole_body_ballistics=False), urdf_robot)
    plan = paper.request_jump(jump(0.45), 4.0).plan
    assert paper.sample(plan.touchdown_time).forward_speed == 2.0  # massless legs: v_lo


def test_yaw_rate_is_ramped(config, robot):
    """The yaw-rate reference ramps at max_yaw_acceleration (0.8 rad/s^2), no step:
    0 -> 0.5 rad/s in 0.625 s, then back to -0.3 in 1.0 s."""
    planner = JumpPlanner(config, robot)
    planner.set_velocity_command(1.0, 0.5, 1.0)
    assert planner.sample(1.0).yaw_rate == 0.0 and planner.sample(1.0).yaw_acceleration == 0.8
    assert planner.sample(1.25).yaw_rate == pytest.approx(0.2)
    assert planner.sample(1.625).yaw_rate == pytest.approx(0.5)
    assert planner.sample(1.7).yaw_acceleration == 0.0
    planner.set_velocity_command(1.0, -0.3, 3.0)
    assert planner.sample(3.5).yaw_rate == pytest.approx(0.1)
    assert planner.sample(4.0).yaw_rate == pytest.approx(-0.3)


def test_turning_is_limited_by_tipping_and_friction(config, urdf_robot):
    """Without the controller's lean (max_turn_lean 0): URDF robot, CoM 0.7431 m high in
    stance, track 0.30 m: the inner wheel keeps 30 % of its load while v x yaw rate <= 0.7
    x 9.81 x 0.15 / 0.7431 = 1.3861 m/s^2, below the friction share 0.5 x 1.0 x 9.81 =
    4.905 m/s^2: at 2 m/s at most 0.693 rad/s. With mu 0.2 friction binds instead (0.981
    m/s^2 -> 0.4905 rad/s). The reason says why."""
    config = dataclasses.replace(config, max_turn_lean=0.0)
    planner = JumpPlanner(config, urdf_robot)
    decision = planner.set_velocity_command(2.0, 1.0, 0.0)
    assert decision.accepted
    assert "yaw rate 1 rad/s clamped to 0.693 rad/s: at 2.000 m/s" in decision.reason
    assert "lateral acceleration of 2.000 m/s^2 > 1.386 m/s^2 allowed (tipping: g tan(max_turn_lean 0 rad)" in decision.reason
    assert "CoM height 0.743 m" in decision.reason
    h = 0.85 - 5.45 / 51  # test_whole_body.test_com_offset_by_hand
    assert planner.sample(10.0).yaw_rate == pytest.approx(0.7 * 9.81 * 0.15 / h / 2.0)
    slippery = JumpPlanner(dataclasses.replace(config, ground_friction=0.2), urdf_robot)
    decision = slippery.set_velocity_command(2.0, -1.0, 0.0)
    assert "clamped to -0.491 rad/s" in decision.reason
    assert "allowed (friction: 0.5 x mu 0.2 x g = 0.981 m/s^2; tipping" in decision.reason
    # slowing down to 0.5 m/s and turning at 1.0 rad/s (0.5 m/s^2, fine): the yaw ramp
    # waits until the speed is low enough for the yaw rate of each instant
    slower = planner.set_velocity_command(0.5, 1.0, 20.0)
    assert "the yaw ramp waits" in slower.reason and "clamped" not in slower.reason
    samples = run(planner, 20.0, 26.0)
    assert max(abs(s.forward_speed * s.yaw_rate) for s in samples) <= 1.3861 * (1 + 1e-6)
    assert samples[-1].yaw_rate == 1.0 and samples[-1].forward_speed == 0.5


def test_speed_ramp_waits_for_a_slow_yaw_ramp(config, robot):
    """Without the lean (max_turn_lean 0), with a slow yaw ramp (0.05 rad/s^2), going from 1.5 m/s at the turning limit
    (0.808 rad/s) to 3 m/s (0.404 rad/s allowed) would exceed v x yaw rate while the yaw
    rate comes down: the speed ramp waits the 8.08 s of the yaw ramp, and the product
    never exceeds 1.212 m/s^2."""
    slow = dataclasses.replace(config, max_yaw_acceleration=0.05, max_turn_lean=0.0)
    planner = JumpPlanner(slow, robot)
    planner.set_velocity_command(1.5, 5.0, 0.0)
    limit = 0.7 * 9.81 * 0.15 / 0.85
    assert planner.sample(30.0).yaw_rate == pytest.approx(limit / 1.5)
    decision = planner.set_velocity_command(3.0, 5.0, 30.0)
    assert decision.accepted and "the speed ramp waits 8.079 s" in decision.reason
    assert planner.sample(38.0).forward_speed == pytest.approx(1.5)
    peak = max(abs(s.forward_speed * s.yaw_rate) for s in run(planner, 30.0, 45.0))
    assert peak <= limit * (1 + 1e-9)


def test_yaw_rate_goes_to_zero_for_the_flight(config, robot):
    """Jumping while turning at 0.5 rad/s (1 m/s): the yaw rate ramps to 0 by liftoff
    (0.5 / 0.8 = 0.625 s, so the takeoff waits 0.625 - t01 = 0.625 - 0.1355 = 0.4895 s), is
    0 in flight and in the buffer, and ramps back to 0.5 rad/s after the jump. A timed
    jump while turning is refused: its distance is along a heading that turns."""
    planner = cruising(config, robot, speed=1.0)
    planner.set_velocity_command(1.0, 0.5, 0.0)
    decision = planner.request_jump(jump(0.45), 10.0)
    assert decision.accepted and "takeoff delayed 0.490 s" in decision.reason
    plan = decision.plan
    assert plan.t_start == pytest.approx(10.0 + 0.625 - plan.keys.takeoff_duration)
    assert planner.sample(10.3).yaw_rate == pytest.approx(0.5 - 0.8 * 0.3)
    assert planner.sample(plan.liftoff_time).yaw_rate == pytest.approx(0.0, abs=1e-12)
    for t in np.linspace(plan.liftoff_time, plan.end_time - 1e-9, 30):
        assert planner.sample(t).yaw_rate == pytest.approx(0.0, abs=1e-12)
    assert planner.sample(plan.end_time + 0.25).yaw_rate == pytest.approx(0.2)
    assert planner.sample(plan.end_time + 1.0).yaw_rate == pytest.approx(0.5)
    assert planner.changed_from == 10.0
    turning = cruising(config, robot, speed=1.0)
    turning.set_velocity_command(1.0, 0.5, 0.0)
    refused = turning.request_jump(jump(0.35, distance=2.0), 10.0)
    assert not refused.accepted and "a timed jump needs a straight approach" in refused.reason


def test_the_lean_into_a_turn_raises_the_tipping_limit(config, urdf_robot):
    """Leaning up to max_turn_lean 0.2 rad (the controller's roll_balance.py) moves the CoM
    h tan(0.2) to the inside: the limit grows by g tan(0.2) = 1.989 m/s^2 to 3.375 m/s^2:
    2 m/s at 1 rad/s (2 m/s^2) is not clamped; 3 m/s at 1.5 rad/s is, to 1.125 rad/s."""
    planner = JumpPlanner(config, urdf_robot)
    assert planner.set_velocity_command(2.0, 1.0, 0.0).reason == ""
    h = 0.85 - 5.45 / 51  # test_whole_body.test_com_offset_by_hand
    limit = 9.81 * math.tan(0.2) + 0.7 * 9.81 * 0.15 / h
    decision = planner.set_velocity_command(3.0, 1.5, 5.0)
    assert f"clamped to {limit / 3.0:.3f} rad/s: at 3.000 m/s" in decision.reason
    assert f"> {limit:.3f} m/s^2 allowed (tipping: g tan(max_turn_lean 0.2 rad)" in decision.reason
    assert planner.sample(20.0).yaw_rate == pytest.approx(limit / 3.0)


def test_velocity_commands_at_a_commanders_rate_keep_the_plan_knots_strictly_increasing(
        config, robot):
    """A path follower's cmd_vel at 50 Hz: the same speed with a changing yaw rate, and
    yaw rates a rounding error apart. Every channel's knot times strictly increase (the
    controller refuses a body_plan whose knots repeat)."""
    planner = cruising(config, robot, 1.5)
    t = 4.0
    for k in range(200):
        yaw = 0.3 * math.sin(0.05 * k) if k < 150 else 0.1 + (k % 2) * 1e-17
        planner.set_velocity_command(1.5, yaw, t)
        for name in ("forward_speed", "yaw_rate", "torso_height"):
            knots = getattr(planner.reference, name).knots
            assert all(b > a for a, b in zip(knots, knots[1:])), (name, k, knots)
        t += 0.02


def test_a_payload_lowers_the_highest_flyable_jump_by_the_knee_torque_rule(config, robot):
    """The knees land the buffer with the torso's weight: with +10 kg on 40 the highest
    H_pt whose buffer stays within 0.9 x the knee limit is lower; 0 gives back the URDF's
    robot; the estimate is rounded to PAYLOAD_STEP and a non-finite one ignored."""
    from wheelleg_planner.planner import PAYLOAD_STEP
    planner = JumpPlanner(config, robot)
    nominal = planner.highest_flyable()
    planner.set_payload(10.04)
    assert planner.payload == pytest.approx(10.0) and PAYLOAD_STEP == 0.1
    loaded = planner.highest_flyable()
    assert loaded < nominal - 0.05
    decision = planner.request_jump(jump(min(nominal, 0.45)), 0.0)
    assert not decision.accepted and "knee" in decision.reason
    planner.set_payload(math.nan)
    assert planner.payload == pytest.approx(10.0)
    planner.set_payload(0.0)
    assert planner.highest_flyable() == nominal
