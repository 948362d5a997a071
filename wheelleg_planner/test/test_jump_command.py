"""wheelleg_planner.jump_command: a jump command's checks in order, the stamp window and
its wording, when an admitted command is planned, and the obstacle distance at that
time."""

from __future__ import annotations

import math

import pytest

from wheelleg_planner.jump_command import (StampedJumpRequest, StampWindow, admit_jump,
                                           compensated_distance)
from wheelleg_planner.plan_clock import PlanClock
from wheelleg_planner.refusal import Refusal

S = 1_000_000_000
WALL = 1.8e9  # the wall clock [s since the epoch]
WINDOW = StampWindow(max_schedule_ahead=10.0, max_command_age=1.0, sim_time=True)


def command(stamp_ns: int = 0, sec: int | None = None, nanosec: int | None = None,
            **fields) -> StampedJumpRequest:
    values = dict(obstacle_height=0.0, wheel_clearance=0.45, has_distance=False,
                  distance_to_obstacle=0.0, obstacle_depth=0.0)
    values.update(fields)
    return StampedJumpRequest(stamp_sec=stamp_ns // S if sec is None else sec,
                              stamp_nanosec=stamp_ns % S if nanosec is None else nanosec,
                              **values)


def clock_at(t_ns: int, first_ns: int = 0, lead: float = 0.03) -> PlanClock:
    clock = PlanClock(sim_time=True, origin_ns=0, command_lead=lead, wall_ns=lambda: 0)
    clock.on_clock(first_ns)
    clock.on_clock(t_ns)
    return clock


def admit(cmd, config, clock=None, not_ready=None, window=WINDOW, wall=WALL):
    return admit_jump(cmd, config, not_ready, clock or clock_at(2 * S), window, wall)


def test_checks_come_in_order(config):
    """A malformed stamp is refused before the fields are looked at, malformed fields
    before the planner's readiness (fields only once the planner has a config), and a
    planner that is not ready before the stamp window."""
    bad_stamp = command(sec=-1, nanosec=0, wheel_clearance=math.nan)
    assert admit(bad_stamp, config).refusal is Refusal.STAMP
    assert "negative stamp (sec -1)" in admit(bad_stamp, config).reason
    assert admit(command(sec=0, nanosec=S + 5), config).refusal is Refusal.STAMP
    nan = command(wheel_clearance=math.nan)
    admission = admit(nan, config, not_ready="no robot_description yet")
    assert admission.refusal is Refusal.VALUE and "not a finite number" in admission.reason
    admission = admit(nan, None, not_ready="no robot_description yet")
    assert admission.refusal is Refusal.NOT_READY and not admission.refusal.bad_input
    assert admission.reason == "no robot_description yet"
    far = command(stamp_ns=100 * S)
    assert admit(far, config, not_ready="no /clock yet").refusal is Refusal.NOT_READY
    assert all(r.bad_input for r in Refusal if r is not Refusal.NOT_READY)


def test_stamp_window_and_its_wording(config):
    """Due more than max_schedule_ahead ahead: FUTURE, named wall-clock time when the stamp
    is near the wall clock on a sim-time graph; more than max_command_age old: STALE; both
    say to send stamp 0 or the /clock time."""
    ahead = admit(command(stamp_ns=13 * S), config)
    assert ahead.refusal is Refusal.FUTURE
    assert ahead.reason == (
        "stamped 13.000 s, 11.000 s ahead of the clock (2.000 s; more than "
        "max_schedule_ahead 10 s); for a jump now send stamp 0 (= now) or the /clock time")
    wall = admit(command(stamp_ns=int(WALL) * S), config)
    assert wall.refusal is Refusal.FUTURE
    assert ("that is wall-clock time (header: auto or now on a sim-time graph); send stamp 0 "
            "(= now) or the /clock time") in wall.reason
    on_wall_time = StampWindow(10.0, 1.0, sim_time=False)
    assert "wall-clock" not in admit(command(stamp_ns=int(WALL) * S), config,
                                     window=on_wall_time).reason
    stale = admit(command(stamp_ns=S // 2), config)
    assert stale.refusal is Refusal.STALE
    assert stale.reason == (
        "stamped 0.500 s, 1.500 s before the clock (2.000 s; more than max_command_age 1 s): "
        "a stale command does not fire now; for a jump now send stamp 0 (= now) or the "
        "/clock time")


def test_admitted_commands_are_planned_at_their_stamp_or_after_the_lead(config):
    """Stamp 0 or in the past (within max_command_age): the clock's effective time (the
    clock plus command_lead, the clock itself before sim time started); ahead of the clock
    (within max_schedule_ahead): its stamp."""
    clock = clock_at(2 * S)
    now = admit(command(), config, clock)
    assert now.admitted and now.due == pytest.approx(2.03)
    assert admit(command(stamp_ns=S + S // 2), config, clock).due == pytest.approx(2.03)
    assert admit(command(stamp_ns=2 * S), config, clock).due == pytest.approx(2.03)
    assert admit(command(stamp_ns=2 * S + 20_000_000), config, clock).due == pytest.approx(2.02)
    first = clock_at(2 * S, first_ns=2 * S)
    assert admit(command(), config, first).due == pytest.approx(2.0)


def test_distance_is_moved_from_the_stamp_to_the_planned_time():
    """A distance measured at a stamp before the planned time shrinks by the reference
    speed times the time in between; stamp 0, a later stamp, no distance or a non-finite
    one: as sent (the reference is not even sampled)."""
    asked: list[float] = []

    def speed(t: float) -> float:
        asked.append(t)
        return 2.0

    timed = command(stamp_ns=S, has_distance=True, distance_to_obstacle=3.0)
    assert compensated_distance(timed, 1.0, 1.25, speed) == pytest.approx(2.5)
    assert asked == [1.25]
    for cmd, stamp in ((command(has_distance=True, distance_to_obstacle=3.0), 0.0),
                       (timed, 1.25),
                       (command(stamp_ns=S, distance_to_obstacle=3.0), 1.0),
                       (command(stamp_ns=S, has_distance=True, distance_to_obstacle=math.inf),
                        1.0)):
        assert compensated_distance(cmd, stamp, 1.25, speed) == cmd.distance_to_obstacle
    assert asked == [1.25]


def test_request_echo_and_description():
    """The request carries the fields and the moved distance; a rejection echoes the asked
    H_pt (wheel_clearance unless 0, else the obstacle's top, NaN too); the log names what
    was asked."""
    cmd = command(obstacle_height=0.3, wheel_clearance=0.0, has_distance=True,
                  distance_to_obstacle=2.0, obstacle_depth=0.2)
    request = cmd.request(1.5)
    assert (request.obstacle_height, request.wheel_clearance, request.has_distance,
            request.distance_to_obstacle, request.obstacle_depth) == (0.3, 0.0, True, 1.5, 0.2)
    assert cmd.asked_clearance == 0.3 and command().asked_clearance == 0.45
    assert math.isnan(command(wheel_clearance=0.0, obstacle_height=math.nan).asked_clearance)
    assert cmd.describe() == "(obstacle top 0.3 m, 2 m ahead, 0.2 m deep)"
    assert command().describe() == "(H_pt 0.45 m)"
    assert command(wheel_clearance=0.0).describe() == "(no height)"
    assert command(stamp_ns=3 * S + 7).stamp_ns == 3 * S + 7
