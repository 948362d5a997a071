"""reference_supervisor.py without DDS: which plans are the planner's, the controlled stop
when it falls silent (wall and sim time), and the resume without a step."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_common.params import config_dir, dataclass_from_params, read_params_file
from wheelleg_common.plan import PiecewiseCubic
from wheelleg_common.reference import Phase
from wheelleg_control.plan_check import PlanLimits
from wheelleg_control.reference_supervisor import (ERROR, OK, WARN, Endpoint, Mode,
                                                   ReferenceSupervisor)
from wheelleg_control.stop_plan import StopConfig
from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.parameters import load_planner_config
from wheelleg_planner.planner import JumpPlanner, JumpRequest

PERIOD_NS = 2_000_000
PLANNER = Endpoint("/planner", b"planner-1")
RESTARTED = Endpoint("/planner", b"planner-2")
ROGUE = Endpoint("/rogue_planner", b"rogue")


def _derived():
    """config/controller.yaml derived for the package URDF."""
    from wheelleg_control.controller_parameters import load_derived_controller
    from wheelleg_description.files import urdf_path

    return load_derived_controller(RobotModel.from_file(urdf_path()))


class Run:
    """A supervisor ticked at 500 Hz of sim time, ``rtf`` sim seconds per wall second,
    with a planner core whose plans it is offered; the planner speaks (body_reference
    every 10 ms of sim time) while ``alive``; ``graph``: the body_plan publishers the
    graph shows (checked every 0.5 s of sim time)."""

    def __init__(self, robot_model, rtf: float = 1.0) -> None:
        derived = _derived()
        self.limits, self.stop = derived.plan_limits, derived.stop
        self.robot_model, self.rtf = robot_model, rtf
        self.sup = ReferenceSupervisor(self.limits, self.stop, 0.5, robot_model)
        self.planner = self.new_planner(0.0)
        self.endpoint = PLANNER
        self.alive = True
        self.graph = [PLANNER]
        self.k = 0
        self.samples: list = []
        self.events: list = []
        self.sup.graph([PLANNER], 0.0)
        assert self.publish().accepted

    @property
    def t(self) -> float:
        return self.k * PERIOD_NS * 1e-9

    @property
    def wall(self) -> float:
        return self.t / self.rtf

    def new_planner(self, t: float) -> JumpPlanner:
        return JumpPlanner(load_planner_config(), self.robot_model,
                           start_time=t)

    def publish(self, planner: JumpPlanner | None = None, publishers=None):
        planner = planner or self.planner
        return self.sup.offer(planner.reference, 0, planner.revision, planner.changed_from,
                              publishers if publishers is not None else [self.endpoint],
                              self.wall)

    def run(self, seconds: float) -> None:
        for _ in range(round(seconds / (PERIOD_NS * 1e-9))):
            self.k += 1
            t_ns = self.k * PERIOD_NS
            if self.alive and self.k % 5 == 0:
                sample = self.planner.sample(self.t)
                self.sup.heard(self.wall, sample if self.sup.needs_reference_content else None,
                               t_ns)
            if self.k % 250 == 0:
                self.sup.graph(self.graph, self.wall)
            self.samples.append((self.t, self.sup.reference(t_ns, self.wall)))
            self.events += self.sup.events
            self.sup.events.clear()

    def series(self, field: str, since: float = 0.0) -> np.ndarray:
        return np.array([getattr(s, field) for t, s in self.samples if t >= since])


def assert_no_step(run: Run, since: float = 0.0) -> None:
    """Speed, height and yaw rate move by at most their bounds per tick (outside jumps)."""
    dt = PERIOD_NS * 1e-9
    stance = np.array([s.phase == Phase.STANCE for t, s in run.samples if t >= since])
    both = stance[1:] & stance[:-1]
    for field, bound in (("forward_speed", run.stop.max_forward_acceleration),
                         ("torso_height", run.stop.max_height_speed),
                         ("yaw_rate", run.stop.max_yaw_acceleration)):
        steps = np.abs(np.diff(run.series(field, since)))[both]
        assert np.max(steps, initial=0.0) <= bound * dt * 1.01 + 1e-5, \
            f"{field} steps by {np.max(steps):.3g} in one tick"


def test_a_silent_planner_brings_the_robot_to_a_controlled_stop(robot_model):
    """At 2 m/s the planner stops speaking: 0.5 s later (wall and sim) the controller
    ramps the speed to 0 with the planner's bounds (3.0 s from 2 m/s), says so at ERROR,
    and stays stopped."""
    run = Run(robot_model)
    run.planner.set_velocity_command(2.0, 0.3, 0.0)
    assert run.publish().accepted
    run.run(4.0)
    assert run.sup.mode == Mode.TRACKING and run.series("forward_speed")[-1] == 2.0
    run.alive = False
    run.run(0.49)
    assert run.sup.mode == Mode.TRACKING, "not before planner_timeout"
    assert any(lvl == WARN and "half of planner_timeout" in e for lvl, e in run.events)
    run.run(0.03)
    assert run.sup.mode == Mode.STOPPING
    level, text = run.sup.status()
    assert level == ERROR and "controlled stop" in text and "no body_reference" in text
    assert any(lvl == ERROR and "planner silent" in e for lvl, e in run.events)
    run.run(4.0)
    v = run.series("forward_speed", 4.5)
    assert v[-1] == 0.0 and run.series("yaw_rate")[-1] == 0.0
    assert run.series("torso_height")[-1] == 0.85
    stopped_at = 4.0 + 0.5 + 3.0  # detection + 2/0.8 + 0.8/1.6
    assert run.samples[-1][0] > stopped_at
    assert_no_step(run)


def test_a_paused_simulation_or_a_fast_one_is_no_dead_planner(robot_model):
    """No body_reference for 0.5 s of sim time but 0.1 s of wall (RTF 5), or for 2 s of
    wall while sim time stood still: not silent."""
    run = Run(robot_model, rtf=5.0)
    run.run(1.0)
    run.alive = False
    run.run(0.5)
    assert run.sup.mode == Mode.TRACKING
    run2 = Run(robot_model)
    run2.run(0.2)
    # the simulation pauses: no tick, no reference for 2 s of wall
    assert run2.sup.silence(run2.k * PERIOD_NS, run2.wall + 2.0) is None


def test_silent_mid_flight_the_jump_is_flown_before_the_stop(robot_model):
    """Killed just before a 0.45 m jump at 2 m/s: the jump is flown as planned, the stop
    begins at its end."""
    run = Run(robot_model)
    run.planner.set_velocity_command(2.0, 0.0, 0.0)
    run.publish()
    run.run(3.0)
    assert run.planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.45),
                                    3.05).accepted
    assert run.publish().accepted
    plan = run.planner.reference
    run.alive = False
    run.run(1.0)
    assert run.sup.mode == Mode.STOPPING
    flown = [(t, s) for t, s in run.samples if 3.0 < t < 4.0]
    assert all(s == plan.sample(t) for t, s in flown), "the jump as planned"
    assert {s.phase for _, s in flown} >= {Phase.TAKEOFF, Phase.FLIGHT}
    assert any("after the jump under way" in e for _, e in run.events)
    run.run(4.0)
    assert run.series("forward_speed")[-1] == 0.0
    assert_no_step(run)


def test_the_planner_back_with_its_plan_resumes_without_a_step(robot_model):
    """A planner stalled for 1 s (its plan unchanged, 2 m/s): the controller has begun to
    stop; when the references come again and match the plan it has, it blends back up to
    the plan's 2 m/s within the same bounds and tracks the plan again."""
    run = Run(robot_model)
    run.planner.set_velocity_command(2.0, 0.5, 0.0)
    run.publish()
    run.run(4.0)
    run.alive = False
    run.run(1.0)
    assert run.sup.mode == Mode.STOPPING
    run.alive = True
    run.run(0.02)
    assert run.sup.mode in (Mode.RESUMING, Mode.TRACKING)
    run.run(4.0)
    assert run.sup.mode == Mode.TRACKING and run.sup.following
    assert run.series("forward_speed")[-1] == 2.0 and run.series("yaw_rate")[-1] == 0.5
    assert run.sup.status()[0] == OK
    assert_no_step(run)


def test_a_restarted_planner_is_followed_once_its_plan_is_in(robot_model):
    """Killed, then restarted (same node name, new endpoint, revision 1 at rest): its
    references do not match the old plan, so the stop goes on until its plan comes; then
    the controller blends into it and follows its next command, all without a step."""
    run = Run(robot_model)
    run.planner.set_velocity_command(1.5, 0.0, 0.0)
    run.publish()
    run.run(3.0)
    run.alive = False
    run.run(1.0)
    assert run.sup.mode == Mode.STOPPING
    # killed (SIGKILL): its old endpoint stays in the graph until DDS times it out
    run.planner, run.endpoint, run.alive = run.new_planner(run.t), RESTARTED, True
    run.graph = [PLANNER, RESTARTED]
    run.run(0.6)  # its references, before its plan
    assert run.sup.mode == Mode.STOPPING
    assert "does not match" in run.sup.status()[1]
    verdict = run.publish()
    assert verdict.accepted and verdict.level == WARN and "restarted planner" in verdict.note
    run.run(0.1)
    assert run.sup.mode in (Mode.RESUMING, Mode.TRACKING)
    run.run(3.0)
    assert run.sup.mode == Mode.TRACKING and run.series("forward_speed")[-1] == 0.0
    run.planner.set_velocity_command(1.0, 0.0, run.t + 0.03)
    assert run.publish().accepted
    run.run(3.0)
    assert run.series("forward_speed")[-1] == 1.0
    assert_no_step(run)


def test_a_second_publisher_cannot_drive_the_robot(robot_model):
    """With a rogue on body_plan: absurd plans are refused by physics (speed 1e6, FLIGHT on
    the ground, vertical acceleration 1e6), a plausible plan that does not continue the
    planner's is refused as not the planner's; the planner's own next plan is accepted;
    status ERROR naming both nodes."""
    run = Run(robot_model)
    run.planner.set_velocity_command(1.0, 0.0, 0.0)
    run.publish()
    run.run(1.0)
    both = [PLANNER, ROGUE]
    run.sup.graph(both, run.wall)
    level, text = run.sup.status()
    assert level == ERROR and "/planner" in text and "/rogue_planner" in text
    good = run.planner.reference
    fast = dataclasses.replace(good, forward_speed=PiecewiseCubic.constant(0.0, 1e6))
    flight = dataclasses.replace(good, phase_starts=good.phase_starts + (1.5, 1.8),
                                 phases=good.phases + (Phase.FLIGHT, Phase.STANCE),
                                 jump_ids=good.jump_ids + (7, 0))
    lift = dataclasses.replace(good, torso_height=PiecewiseCubic(
        (1.5, 1.501), (0.85, 0.0, 5e5, -1e6 / 0.003, 0.85, 0.0, 0.0, 0.0)))
    for plan, kind, reason in ((fast, "limits", "forward_speed reaches 1e+06"),
                               (flight, "limits", "nothing took off"),
                               (lift, "limits", "vertical acceleration 1e+06")):
        verdict = run.sup.offer(plan, 0, 99, 0.0, both, run.wall)
        assert not verdict.accepted and verdict.kind == kind and reason in verdict.reason
    rogue = run.new_planner(0.0)
    rogue.set_velocity_command(2.5, 1.0, 0.0)  # plausible, but not the planner's
    verdict = run.sup.offer(rogue.reference, 0, 1, 0.0, both, run.wall)
    assert not verdict.accepted and verdict.kind == "publisher" and "/rogue_planner" in verdict.reason
    run.planner.set_velocity_command(0.5, 0.0, run.t + 0.03)
    assert run.publish(publishers=both).accepted, "the planner's continuation"
    run.run(3.0)
    assert run.series("forward_speed")[-1] == 0.5
    assert_no_step(run)


def test_plans_of_another_node_are_refused_even_alone(robot_model):
    """The planner gone, a node of another name alone on body_plan: its plans are not the
    planner's (a restart keeps the node's name)."""
    run = Run(robot_model)
    run.run(0.5)
    other = run.new_planner(run.t)
    other.set_velocity_command(1.0, 0.0, run.t)
    verdict = run.sup.offer(other.reference, 0, 1, run.t, [ROGUE], run.wall)
    assert not verdict.accepted and verdict.kind == "publisher"


def test_flight_now_while_the_robot_stands_is_refused(robot_model):
    """A plan whose jump is under way at the controller's time while it tracked stance:
    nothing took off (the planner's plans take effect ahead of the controller's clock)."""
    run = Run(robot_model)
    run.run(2.0)
    late = run.new_planner(0.0)
    late.request_jump(JumpRequest(0.0, False, 0.0, 0.0, wheel_clearance=0.3), 1.7)
    verdict = run.sup.offer(late.reference, 0, 5, 1.7, [PLANNER], run.wall)
    assert not verdict.accepted and verdict.kind == "phase" and "nothing took off" in verdict.reason


def test_a_planner_that_leaves_the_graph_is_silent(robot_model):
    """A body_reference from someone else goes on, but the planner's body_plan endpoint is
    gone from the graph: silent 0.5 s after the graph check that missed it."""
    run = Run(robot_model)
    run.run(1.0)
    run.graph = []
    run.run(1.1)
    assert run.sup.mode == Mode.STOPPING
    assert "left the ROS graph" in run.sup.status()[1]


# -- with each plan's publisher GID (the node takes body_plan with it) --------------------


def _offer(run: Run, planner: JumpPlanner, sender: Endpoint, revision: int | None = None,
           publishers=None):
    return run.sup.offer(planner.reference, 0, revision or planner.revision,
                         planner.changed_from, publishers or run.graph, run.wall,
                         gid=sender.gid)


def test_by_gid_a_strangers_copy_of_the_plan_is_refused(robot_model):
    """With GIDs a stranger cannot drive even with the planner's own plan and a higher
    revision; the planner's plans from its GID are taken."""
    run = Run(robot_model)
    run.graph = [PLANNER, ROGUE]
    run.run(0.6)
    run.planner.set_velocity_command(1.0, 0.0, run.t + 0.03)
    verdict = _offer(run, run.planner, ROGUE, revision=99)
    assert not verdict.accepted and verdict.kind == "publisher"
    assert "/rogue_planner" in verdict.reason and "not the robot's planner /planner" in verdict.reason
    assert _offer(run, run.planner, PLANNER).accepted
    run.run(2.0)
    assert run.series("forward_speed")[-1] == 1.0


def test_by_gid_a_restarted_planner_waits_until_the_old_one_is_silent(robot_model):
    """A second endpoint of the planner's node name while the first still speaks: kept,
    judged again at the graph checks; taken once the first is silent (the stop began)."""
    run = Run(robot_model)
    run.planner.set_velocity_command(1.0, 0.0, 0.0)
    run.publish()
    run.run(2.0)
    run.alive = False  # killed: its endpoint lingers in the graph
    run.graph = [PLANNER, RESTARTED]
    restarted = run.new_planner(run.t)
    verdict = _offer(run, restarted, RESTARTED)
    assert not verdict.accepted and verdict.kind == "" and "still speaks" in verdict.reason
    run.run(0.6)
    assert run.sup.mode == Mode.STOPPING and run.sup.deferred is not None
    run.planner, run.endpoint, run.alive = restarted, RESTARTED, True
    run.run(1.0)  # the next graph check takes it; its references then match it
    assert run.sup.planner is not None and run.sup.planner_id == RESTARTED
    assert run.sup.mode in (Mode.RESUMING, Mode.TRACKING)
    run.run(3.0)
    assert run.sup.mode == Mode.TRACKING
    assert_no_step(run)


def test_by_gid_a_nameless_publisher_is_judged_once_named(robot_model):
    run = Run(robot_model)
    nameless = Endpoint("", ROGUE.gid)
    run.graph = [PLANNER, nameless]
    other = run.new_planner(0.0)
    verdict = _offer(run, other, nameless, revision=5)
    assert not verdict.accepted and verdict.kind == ""
    run.graph = [PLANNER, ROGUE]
    judged = run.sup.graph(run.graph, run.wall)
    assert judged is not None and judged[0] == 5
    assert not judged[1].accepted and judged[1].kind == "publisher"
