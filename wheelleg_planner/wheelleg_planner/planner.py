"""The planner's state machine: velocity commands, jump requests and the body reference.

Driven by the caller's clock (sim time, s); no wall clock, no threads, so the same
calls give the same reference. Frames as in wheelleg_msgs/BodyReference: natural frame,
heights above the ground, the wheel reference relative to the torso CoM.

While a jump is planned or under way the forward-speed ramp and the yaw rate are
held: velocity commands are stored and applied when the jump ends (the takeoff
timing assumes a constant speed, and in flight the wheels cannot drive).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from wheelleg_common.reference import BodyReferenceSample

from .config import PlannerConfig, PlannerRobot
from .jump_plan import JumpPlan, Phase
from .obstacle_timing import WheelHeightProfile, time_takeoff
from .speed_ramp import SpeedRamp
from .validation import command_problem, leg_loads, load_problem, reach_problem, speed_problem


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
        self._deferred: tuple[float, float] | None = None
        self._plan: JumpPlan | None = None
        self._jump_id = 0
        self._phase = Phase.STANCE
        self._stance_since = start_time
        self._events: list[PhaseChange] = []

    @property
    def phase(self) -> Phase:
        """Phase as of the last call."""
        return self._phase

    @property
    def plan(self) -> JumpPlan | None:
        """The jump planned or under way, if any."""
        return self._plan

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
            self._deferred = (speed, yaw)
            notes.append(f"deferred until jump {self._jump_id} ends")
        else:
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
        speed, _ = self._ramp.sample(t)
        problem = speed_problem(speed, self._ramp.target, config)
        if problem is not None:
            return problem
        plan = JumpPlan.create(
            config.stand_height,
            config.liftoff_height,
            config.retracted_height,
            command.obstacle_height,
            config.gravity,
            config.buffer_duration,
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

    def sample(self, t: float) -> BodyReferenceSample:
        """The body reference at t [s]; also records phase changes up to t."""
        self._advance(t)
        speed, acceleration = self._ramp.sample(t)
        config = self._config
        if self._plan is not None and self._phase is not Phase.STANCE:
            jump = self._plan.sample(t)
            return BodyReferenceSample(
                phase=jump.phase,
                phase_elapsed=jump.phase_elapsed,
                torso_height=jump.torso_height,
                torso_vertical_velocity=jump.torso_velocity,
                torso_vertical_acceleration=jump.torso_acceleration,
                forward_speed=speed,
                forward_acceleration=acceleration,
                roll=0.0,
                pitch=config.pitch_reference,
                yaw_rate=self._yaw_rate,
                wheel_x=jump.wheel_x,
                wheel_z=jump.wheel_z,
                wheel_vx=jump.wheel_vx,
                wheel_vz=jump.wheel_vz,
            )
        return BodyReferenceSample(
            phase=Phase.STANCE,
            phase_elapsed=max(t - self._stance_since, 0.0),
            torso_height=config.stand_height,
            torso_vertical_velocity=0.0,
            torso_vertical_acceleration=0.0,
            forward_speed=speed,
            forward_acceleration=acceleration,
            roll=0.0,
            pitch=config.pitch_reference,
            yaw_rate=self._yaw_rate,
            wheel_x=config.wheel_x,
            wheel_z=-config.stand_height,
            wheel_vx=0.0,
            wheel_vz=0.0,
        )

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
                self._stance_since = time
                if self._deferred is not None:
                    self._apply_velocity(*self._deferred, time)
                    self._deferred = None

    def _apply_velocity(self, speed: float, yaw_rate: float, t: float) -> None:
        if speed != self._ramp.target:
            self._ramp.set_target(speed, t)
        self._yaw_rate = yaw_rate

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
