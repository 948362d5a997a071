"""The planner's state machine: velocity commands, jump requests and the body reference.

Driven by the caller's clock (sim time, s); no wall clock, no threads, so the same
calls give the same reference. Frames as in wheelleg_msgs/BodyReference: natural frame,
heights above the ground, the wheel reference relative to the torso CoM.

The references are kept as what they are, a :class:`wheelleg_common.plan.ReferencePlan`
of piecewise cubics (:attr:`JumpPlanner.reference`): every accepted command splices its
change into it at the time it takes effect, and :meth:`JumpPlanner.sample` samples it.
The node graph publishes that plan (wheelleg_msgs/BodyPlan) whenever it changes; the
controller samples its copy each control period.

While a jump is planned or under way, velocity commands are deferred: they take effect
when the jump ends. A forward-speed ramp under way when the jump is planned runs on the
ground (until liftoff) and pauses in flight, where the wheels cannot drive: from liftoff
to touchdown the speed reference is the torso's whole-body ballistic speed
(wheelleg_planner.whole_body.FlightHorizontal: the whole CoM keeps its liftoff speed, the
torso's changes as the legs swing), and from touchdown the ramp starts again from the
speed the torso lands with (and zero acceleration) towards the same target.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from wheelleg_common.plan import PiecewiseCubic, ReferencePlan
from wheelleg_common.reference import BodyReferenceSample

from .config import PlannerConfig, PlannerRobot
from .jump_plan import JumpPlan, Phase
from .obstacle_timing import WheelHeightProfile, time_takeoff
from .speed_ramp import SpeedRamp
from .whole_body import flight_speed_pieces
from .validation import (
    command_problem,
    grip_acceleration_limit,
    leg_loads,
    load_problem,
    reach_problem,
    speed_problem,
)


@dataclass(frozen=True)
class JumpRequest:
    """A jump command (wheelleg_msgs/JumpCommand).

    distance_to_obstacle: from the wheels' contact point to the obstacle's near edge
    along the heading [m], at the time passed to :meth:`JumpPlanner.request_jump`.
    """

    obstacle_height: float  # H_pt, wheel clearance at the apex [m]
    has_distance: bool  # time the takeoff for the obstacle; else jump at once
    distance_to_obstacle: float  # [m]
    obstacle_depth: float  # along the heading [m]; 0 = thin


@dataclass(frozen=True)
class JumpDecision:
    """Answer to a jump request."""

    accepted: bool
    reason: str  # why rejected, or a one-line summary of the plan
    plan: JumpPlan | None  # None when rejected
    jump_id: int  # counts accepted jumps from 1; 0 when rejected


@dataclass(frozen=True)
class VelocityDecision:
    """Answer to a velocity command; reason tells about clamping or deferral ('' if none)."""

    accepted: bool
    reason: str


@dataclass(frozen=True)
class PhaseChange:
    """A jump entered ``phase`` at ``time`` [s] (the plan's boundary time)."""

    jump_id: int
    phase: Phase
    time: float


class JumpPlanner:
    """Forward-speed ramp, yaw rate and at most one jump at a time."""

    def __init__(
        self, config: PlannerConfig, robot: PlannerRobot, start_time: float = 0.0
    ) -> None:
        """Stance at H0, speed 0, from ``start_time`` [s]; ValueError if the legs cannot reach
        the liftoff height or min_buffer_torso_height."""
        for height in (config.liftoff_height, config.min_buffer_torso_height):
            problem = reach_problem(height, robot)
            if problem is not None:
                raise ValueError(problem)
        self._config = config
        self._robot = robot
        self._ramp = SpeedRamp(
            config.max_forward_acceleration, config.max_forward_jerk, start_time, 0.0
        )
        self._yaw_rate = 0.0
        self._plan: JumpPlan | None = None
        self._jump_id = 0
        self._phase = Phase.STANCE
        self._events: list[PhaseChange] = []
        self._reference = ReferencePlan.standing(
            start_time, config.stand_height, config.wheel_x, config.pitch_reference)
        self._revision = 1
        self._changed_from = start_time

    @property
    def phase(self) -> Phase:
        """Phase as of the last call."""
        return self._phase

    @property
    def plan(self) -> JumpPlan | None:
        """The jump planned or under way, if any."""
        return self._plan

    @property
    def reference(self) -> ReferencePlan:
        """The references of every time from the start on, as piecewise cubics."""
        return self._reference

    @property
    def revision(self) -> int:
        """Counts the changes of :attr:`reference` (1 = the initial stance)."""
        return self._revision

    @property
    def changed_from(self) -> float:
        """Earliest time [s] that the last change of :attr:`reference` affects."""
        return self._changed_from

    def set_velocity_command(
        self, forward_speed: float, yaw_rate: float, t: float
    ) -> VelocityDecision:
        """cmd_vel: forward speed [m/s] and yaw rate [rad/s] at t [s], clamped to the limits."""
        self._advance(t)
        if not (math.isfinite(forward_speed) and math.isfinite(yaw_rate)):
            return VelocityDecision(
                False, f"velocity command is not finite ({forward_speed}, {yaw_rate})"
            )
        notes = []
        speed = _clamp(forward_speed, self._config.max_forward_speed)
        if speed != forward_speed:
            notes.append(f"forward speed {forward_speed} clamped to {speed} m/s")
        yaw = _clamp(yaw_rate, self._config.max_yaw_rate)
        if yaw != yaw_rate:
            notes.append(f"yaw rate {yaw_rate} clamped to {yaw} rad/s")
        if self._plan is not None:
            notes.append(f"deferred until jump {self._jump_id} ends")
            t = self._plan.end_time
        self._apply_velocity(speed, yaw, t)
        return VelocityDecision(True, "; ".join(notes))

    def request_jump(self, command: JumpRequest, t: float) -> JumpDecision:
        """Plan a jump at t [s], timed for the obstacle if it has a distance."""
        self._advance(t)
        outcome = self._plan_jump(command, t)
        if isinstance(outcome, str):
            return JumpDecision(False, outcome, None, 0)
        plan, timing = outcome
        self._jump_id += 1
        self._plan = plan
        takeoff, liftoff, touchdown, end = plan.boundaries()
        reference = self._reference.with_channel(
            "torso_height", takeoff, plan.torso_height_pieces())
        reference = reference.with_channel("wheel_z", takeoff, plan.wheel_z_pieces())
        # The speed ramp pauses in flight: the ballistic torso speed from liftoff, the ramp
        # again from touchdown, from the speed the torso lands with.
        liftoff_speed = reference.forward_speed.sample(liftoff)[0]
        flight, touchdown_speed = flight_speed_pieces(plan, self._body_model(), liftoff_speed)
        reference = reference.with_channel("forward_speed", liftoff, flight)
        self._ramp.set_target(self._ramp.target, touchdown, (touchdown_speed, 0.0))
        reference = reference.with_channel("forward_speed", touchdown, self._ramp.pieces())
        ids = (self._jump_id,) * 3 + (0,)
        self._changed(reference.with_phases(
            takeoff, (takeoff, liftoff, touchdown, end),
            (Phase.TAKEOFF, Phase.FLIGHT, Phase.BUFFER, Phase.STANCE), ids), takeoff)
        self._advance(t)
        return JumpDecision(True, self._summary(plan) + timing, plan, self._jump_id)

    def _plan_jump(self, command: JumpRequest, t: float) -> tuple[JumpPlan, str] | str:
        """(plan, timing summary) for ``command`` at t, or why it cannot be flown."""
        config = self._config
        problem = command_problem(
            command.obstacle_height,
            command.has_distance,
            command.distance_to_obstacle,
            command.obstacle_depth,
            config,
        )
        if problem is not None:
            return problem
        if self._plan is not None:
            return (
                f"jump {self._jump_id} is already planned or under way "
                f"(phase {self._phase.name})"
            )
        speed = self._reference.forward_speed.sample(t)[0]
        problem = speed_problem(speed, self._ramp.target, config)
        if problem is not None:
            return problem
        plan = JumpPlan.create(
            config.stand_height,
            config.liftoff_height,
            config.retracted_height,
            command.obstacle_height,
            config.gravity,
            config.buffer_dip,
            grip_acceleration_limit(config, self._robot),
            t,
            config.wheel_x,
            self._robot.leg_momentum_factor if config.whole_body_ballistics else 0.0,
        )
        problem = load_problem(plan, config, self._robot)
        if problem is not None:
            return problem
        if not command.has_distance:
            return plan, ""
        if not self._ramp.settled_at(t):
            return (
                f"forward speed still ramping ({speed:.3f} -> {self._ramp.target:.3f} m/s); "
                "a timed jump needs a constant speed"
            )
        timing = time_takeoff(
            WheelHeightProfile.from_plan(plan, config.timing_grid_step),
            speed,
            command.distance_to_obstacle,
            command.obstacle_depth,
            self._robot.wheel_radius,
            command.obstacle_height - config.obstacle_margin,
            config.min_timed_jump_speed,
            config.max_takeoff_delay,
            config.timing_grid_step,
        )
        if not timing.accepted:
            return timing.reason
        return dataclasses.replace(plan, t_start=t + timing.delay), f", {timing.reason}"

    def _body_model(self) -> PlannerRobot | None:
        """The robot whose legs' mass the flight's physics uses: None (massless legs, the
        paper's model) unless whole_body_ballistics."""
        return self._robot if self._config.whole_body_ballistics else None

    def sample(self, t: float) -> BodyReferenceSample:
        """The body reference at t [s]; also records phase changes up to t."""
        self._advance(t)
        return self._reference.sample(t)

    def prune(self, t: float) -> None:
        """Forget the references before t [s] (keeps the plan message short)."""
        self._reference = self._reference.pruned(t)

    def poll_phase_changes(self) -> list[PhaseChange]:
        """Phase changes since the last poll, oldest first."""
        events, self._events = self._events, []
        return events

    def _advance(self, t: float) -> None:
        """Record every phase boundary of the current jump at or before t."""
        plan = self._plan
        while plan is not None:
            boundaries = {
                Phase.STANCE: (plan.t_start, Phase.TAKEOFF),
                Phase.TAKEOFF: (plan.liftoff_time, Phase.FLIGHT),
                Phase.FLIGHT: (plan.touchdown_time, Phase.BUFFER),
                Phase.BUFFER: (plan.end_time, Phase.STANCE),
            }
            time, phase = boundaries[self._phase]
            if time > t:
                return
            self._phase = phase
            self._events.append(PhaseChange(self._jump_id, phase, time))
            if phase is Phase.STANCE:
                self._plan = plan = None

    def _apply_velocity(self, speed: float, yaw_rate: float, t: float) -> None:
        """Re-target the speed ramp and set the yaw rate from t [s] on."""
        reference = self._reference
        if speed != self._ramp.target:
            v, a, _ = reference.forward_speed.sample(t)
            self._ramp.set_target(speed, t, (v, a))
            reference = reference.with_channel("forward_speed", t, self._ramp.pieces())
        if yaw_rate != self._yaw_rate:
            self._yaw_rate = yaw_rate
            reference = reference.with_channel(
                "yaw_rate", t, PiecewiseCubic.constant(t, yaw_rate))
        if reference is not self._reference:
            self._changed(reference, t)

    def _changed(self, reference: ReferencePlan, t: float) -> None:
        self._reference = reference
        self._revision += 1
        self._changed_from = t

    def _summary(self, plan: JumpPlan) -> str:
        keys = plan.keys
        loads = leg_loads(plan, self._robot)
        allowed = self._robot.knee_torque_limit * self._config.torque_safety_factor
        return (
            f"jump {self._jump_id}: H_pt {keys.obstacle_height:.3f} m, takeoff at "
            f"{plan.t_start:.3f} s, v1 {keys.liftoff_speed:.3f} m/s, flight "
            f"{keys.flight_duration:.3f} s, knee torque takeoff {loads.takeoff_knee_torque:.0f} / "
            f"buffer {loads.buffer_knee_torque:.0f} N·m (allowed {allowed:.0f})"
        )


def _clamp(value: float, limit: float) -> float:
    return min(max(value, -limit), limit)
