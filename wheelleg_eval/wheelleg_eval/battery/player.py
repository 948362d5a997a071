"""Plays a battery case in an :class:`~wheelleg_eval.in_process_loop.InProcessLoop`
(deterministic, no DDS). The loop is used as it is: the case's events go in through its
``on_tick`` callback, latency through a proxy around ``loop.controller``; the ground
truth is recorded each tick. A run stops AFTER_FALL s after a fall, or at a box jump the
planner rejects."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from wheelleg_common.reference import BodyReferenceSample
from wheelleg_common.rotations import quat_to_rpy
from wheelleg_common.scenario import Scenario
from wheelleg_control.whole_body_controller import ControlOutput, WholeBodyController
from wheelleg_eval.battery.case import Case, configure
from wheelleg_eval.battery.events import BoxJump, Event, Jump, Payload, Push, Schedule, \
    Velocity
from wheelleg_eval.battery.latency import DelayedController, LateCommands
from wheelleg_eval.battery.measures import fall_time
from wheelleg_eval.battery.planner_queries import jump_request
from wheelleg_eval.battery.record import Box, JumpRecord, Run, VelocityRecord
from wheelleg_eval.battery.recorder import BoxContacts, TickRecorder
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig
from wheelleg_eval.metrics import fall_height
from wheelleg_sim.world import SimState

#: A run goes on this long after a fall, then stops [s].
AFTER_FALL = 0.5


class _Stop(Exception):
    """Ends a run early (a fall, or a box jump the planner rejected)."""


class _Player:
    """Plays a case's script into an InProcessLoop through its on_tick callback and
    records the ground truth."""

    def __init__(self, loop: InProcessLoop, case: Case) -> None:
        self.loop = loop
        self.case = case
        self.world = loop.world
        cfg = loop.config.sim
        self.boxes = tuple(Box(*b) for b in zip(cfg.obstacle_x, cfg.obstacle_depth,
                                                cfg.obstacle_width, cfg.obstacle_height))
        self.contacts = BoxContacts(self.world)
        self.schedule = Schedule(case.script)
        self.recorder = TickRecorder()
        self.velocity: list[VelocityRecord] = []
        self.jumps: list[JumpRecord] = []
        self.k = 0
        self.fall_at: float | None = None
        self.fall_height = fall_height(loop.robot)
        self.stopped = ""

    def time(self, k: int) -> float:
        """Sim time of tick k [s], as InProcessLoop.run counts it."""
        return k * self.loop.period_ns * 1e-9

    def play(self) -> Run:
        """Run the case to its end (or its stop); the record."""
        self._apply_due(0.0)
        try:
            self.loop.run(Scenario(self.case.duration, (), ()), self._on_tick)
        except _Stop as stop:
            self.stopped = str(stop)
        return self._run()

    # -- events --------------------------------------------------------------------------

    def _apply_due(self, t: float) -> None:
        if self.schedule.push_over(t):
            self.world.clear_external_force()
        while (event := self.schedule.next_due(t)) is not None:
            self._apply(event, t)

    def _apply(self, event: Event, t: float) -> None:
        planner, world = self.loop.planner, self.world
        if isinstance(event, Velocity):
            d = planner.set_velocity_command(event.speed, event.yaw_rate, t)
            self.velocity.append((t, event.speed, event.yaw_rate, d.accepted, d.reason))
        elif isinstance(event, Jump):
            request = jump_request(h_pt=event.height)
            self._jumped(t, event.height, planner.request_jump(request, t))
        elif isinstance(event, BoxJump):
            self._box_jump(event, t)
        elif isinstance(event, Push):
            world.apply_external_force(np.array(event.force, dtype=float))
            self.schedule.push_started(t, event.duration)
        elif isinstance(event, Payload):
            world.set_payload(event.mass, np.array(event.offset, dtype=float))
        else:  # pragma: no cover
            raise TypeError(f"unknown event {event!r}")

    def _box_jump(self, event: BoxJump, t: float) -> None:
        """A jump timed for the box, its distance from the wheels' contact points (the
        state at t: the step just done); a rejection stops the run."""
        box = self.boxes[event.box]
        state = self.world.state()
        yaw = quat_to_rpy(state.base_orientation)[2]
        heading = np.array([math.cos(yaw), math.sin(yaw)])
        contact_x = float(np.mean(state.wheel_centers[:, :2] @ heading))
        distance = box.x0 - contact_x
        request = jump_request(top=box.height, distance=distance, depth=box.depth)
        self._jumped(t, box.height, self.loop.planner.request_jump(request, t), distance,
                     f"timed jump over the box (top {box.height:.2f} m, {distance:.3f} m "
                     "ahead)")
        if not self.jumps[-1].accepted:
            raise _Stop(f"box jump rejected at {t:.2f} s")

    def _jumped(self, t: float, asked: float, decision: Any, distance: float = math.nan,
                label: str = "") -> None:
        plan = decision.plan
        label = label or f"jump of H_pt {asked:.2f} m"
        if plan is None:
            self.jumps.append(JumpRecord(t, asked, False, decision.reason, distance=distance,
                                         label=label))
            return
        self.jumps.append(JumpRecord(
            t, asked, True, decision.reason, plan.keys.obstacle_height, plan.t_start,
            plan.liftoff_time, plan.touchdown_time, plan.end_time, distance, label))
        self.schedule.jump_accepted(len([j for j in self.jumps if j.accepted]),
                                    plan.touchdown_time)

    # -- per tick ------------------------------------------------------------------------

    def _on_tick(self, state: SimState, reference: BodyReferenceSample,
                 out: ControlOutput) -> None:
        t = self.time(self.k)
        self.recorder.add(t, state, reference,
                          self.contacts.count() if self.boxes else (0, 0))
        roll, pitch, _ = quat_to_rpy(state.base_orientation)
        if self.fall_at is None and fall_time(np.array([t]), np.array([state.base_position[2]]),
                                              np.array([roll]), np.array([pitch]),
                                              self.fall_height) is not None:
            self.fall_at = t
        if self.fall_at is not None and t >= self.fall_at + AFTER_FALL:
            raise _Stop(f"fell at {self.fall_at:.2f} s")
        self.k += 1
        self._apply_due(self.time(self.k))

    def _run(self) -> Run:
        controller = self.loop.controller
        return Run(
            **self.recorder.arrays(), velocity=self.velocity, jumps=self.jumps,
            boxes=self.boxes, wheel_radius=self.loop.robot.wheel_radius,
            duration=self.case.duration, world_friction=self.loop.config.sim.ground_friction,
            controller_friction=controller.config.ground_friction, stopped=self.stopped,
            fall_height=self.fall_height)


def play(case: Case, base: LoopConfig | None = None) -> Run:
    """Play ``case`` in a fresh in-process loop; its ground-truth record. Should the loop
    give its controller another config than the case's (e.g. the world's friction, where
    the case keeps the controller untold), the controller is made again with the case's."""
    config = configure(case, base or LoopConfig.from_files())
    loop = InProcessLoop(config)
    setup = []
    try:
        if loop.controller.config != config.controller:
            loop.controller = WholeBodyController(config.controller, loop.robot)
            setup.append("the loop configured its controller otherwise: made again with "
                         "the case's ControllerConfig")
        if case.latency_ticks:
            loop.controller = DelayedController(loop.controller, case.latency_ticks)
        if case.late_commands is not None:
            loop.controller = LateCommands(loop.controller, loop.period_ns * 1e-9,
                                           case.late_commands)
        run = _Player(loop, case).play()
        run.setup = tuple(setup)
        return run
    finally:
        loop.close()
