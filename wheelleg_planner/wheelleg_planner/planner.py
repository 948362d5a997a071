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

import copy
import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.plan import PiecewiseCubic, ReferencePlan, cubic_extremes
from wheelleg_common.reference import BodyReferenceSample

from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.config import PlannerConfig
from wheelleg_planner.cubic import piecewise_values
from wheelleg_planner.flyable import build_jump, highest_flyable_jump
from wheelleg_planner.jump_plan import JumpPlan, Phase
from wheelleg_planner.obstacle_timing import (
    SPEED_RESOLUTION,
    Box,
    ClearanceMargins,
    FlightProfile,
    GroundMotion,
    TakeoffTiming,
    choose_clearance,
    time_takeoff,
)
from wheelleg_planner.speed_ramp import SpeedRamp
from wheelleg_planner.whole_body import flight_speed_pieces
from wheelleg_planner.validation import (
    clearance_range,
    command_problem,
    lateral_limits,
    leg_loads,
    reach_problem,
    speed_problem,
)


#: Relative tolerance of the turning rule (a yaw rate clamped to the limit is at it).
LATERAL_TOLERANCE = 1e-9

#: Time step [s] of the check of v x yaw rate along ramps (the product of a cubic and a
#: linear ramp is smooth: at 1 ms it is within ~1e-6 m/s^2 of its peak).
LATERAL_GRID = 0.001


@dataclass(frozen=True)
class JumpRequest:
    """A jump command (wheelleg_msgs/JumpCommand).

    obstacle_height: the obstacle's top above the ground [m]; 0 = none given.
    wheel_clearance: H_pt [m], the wheels' lowest point above the ground at the apex;
        0 = the planner chooses it (obstacle_height + margin; with a distance, the
        smallest that clears the depth). At least one of the two must be > 0.
    distance_to_obstacle: from the wheels' contact point to the obstacle's near edge
        along the heading [m], at the time passed to :meth:`JumpPlanner.request_jump`.
    """

    obstacle_height: float  # top of the obstacle [m]; 0 = not given
    has_distance: bool  # time the takeoff for the obstacle; else jump at once
    distance_to_obstacle: float  # [m]
    obstacle_depth: float  # along the heading [m]; 0 = thin
    wheel_clearance: float = 0.0  # H_pt [m]; 0 = chosen by the planner


@dataclass(frozen=True)
class JumpDecision:
    """Answer to a jump request."""

    accepted: bool
    reason: str  # why rejected, or a one-line summary of the plan
    plan: JumpPlan | None  # None when rejected
    jump_id: int  # counts accepted jumps from 1; 0 when rejected
    replaced: int = 0  # the id of the waiting jump this one replaced; 0 for none


@dataclass(frozen=True)
class VelocityDecision:
    """Answer to a velocity command; reason tells about clamping or deferral ('' if none)."""

    accepted: bool
    reason: str
    clamped: bool = False  # the speed or the yaw rate was clamped to a limit


@dataclass(frozen=True)
class PhaseChange:
    """A jump entered ``phase`` at ``time`` [s] (the plan's boundary time)."""

    jump_id: int
    phase: Phase
    time: float


@dataclass(frozen=True)
class _BeforeJump:
    """The planner's state just before a timed jump was planned, so that a timed command
    can replace that jump until its takeoff: the reference and the speed ramp (the jump
    changed both from its takeoff on; nothing before), the jump's id."""

    reference: ReferencePlan
    ramp: SpeedRamp
    jump_id: int


#: The payload estimate is rounded to this before the planner uses it [kg]: 0.25 % of the
#: default robot, and a plan is not rebuilt for every tick's estimate.
PAYLOAD_STEP = 0.1


class JumpPlanner:
    """Forward-speed ramp, yaw rate and at most one jump at a time."""

    def __init__(
        self, config: PlannerConfig, robot: RobotModel, start_time: float = 0.0
    ) -> None:
        """Stance at H0, speed 0, from ``start_time`` [s]; ValueError if the legs cannot reach
        the liftoff height or min_buffer_torso_height."""
        for height in (config.liftoff_height, config.min_buffer_torso_height):
            problem = reach_problem(height, robot)
            if problem is not None:
                raise ValueError(problem)
        self._config = config
        self._robot = robot
        self._nominal_robot = robot
        self._payload = 0.0  # [kg] on the torso, from the controller's estimate
        self._ramp = SpeedRamp(
            config.max_forward_acceleration, config.max_forward_jerk, start_time, 0.0
        )
        self._yaw_target = 0.0  # the commanded yaw rate (clamped) [rad/s]
        self._lateral = lateral_limits(config, robot)
        self._flyable: float | None = None  # see highest_flyable
        self._plan: JumpPlan | None = None
        self._before_jump: _BeforeJump | None = None  # set while a timed jump waits
        self._deferred: tuple[float, float] | None = None  # cmd_vel kept for after a jump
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
        """cmd_vel: forward speed [m/s] and yaw rate [rad/s] at t [s], clamped to the limits.

        The speed ramps (jerk-limited), the yaw rate ramps at max_yaw_acceleration. The
        yaw rate is clamped to max_yaw_rate and so that the lateral acceleration
        |v x yaw rate| stays within the turning rule (validation.lateral_limits) at the
        commanded speed; while both ramp, |v x yaw rate| is checked along them: if it would
        exceed the limit, the yaw ramp waits for the speed to come down (turning harder)
        or the speed ramp waits for the yaw rate to come down (turning less)."""
        self._advance(t)
        if not (math.isfinite(forward_speed) and math.isfinite(yaw_rate)):
            return VelocityDecision(
                False, f"velocity command is not finite ({forward_speed}, {yaw_rate})"
            )
        notes = []
        clamped = False
        speed = _clamp(forward_speed, self._config.max_forward_speed)
        if speed != forward_speed:
            clamped = True
            notes.append(f"forward speed {forward_speed} clamped to {speed} m/s")
        yaw = _clamp(yaw_rate, self._config.max_yaw_rate)
        if yaw != yaw_rate:
            clamped = True
            notes.append(f"yaw rate {yaw_rate} clamped to {yaw} rad/s")
        deferred = None
        if self._plan is not None:
            notes.append(f"deferred until jump {self._jump_id} ends")
            deferred = (forward_speed, yaw_rate)
            t = self._plan.end_time
        ramp, speed_tail, speed_from = self._speed_tail(speed, t, t)
        fastest = max(abs(speed), 1e-9)
        limit = self._lateral.acceleration
        if abs(yaw) * fastest > limit * (1.0 + LATERAL_TOLERANCE):
            allowed = math.copysign(limit / fastest, yaw)
            notes.append(
                f"yaw rate {yaw:g} rad/s clamped to {allowed:.3f} rad/s: at {fastest:.3f} m/s "
                f"it would ask a lateral acceleration of {abs(yaw) * fastest:.3f} m/s^2 > "
                f"{limit:.3f} m/s^2 allowed ({self._lateral.describe()})"
            )
            yaw = allowed
            clamped = True
        yaw_now = self._reference.yaw_rate.sample(t)[0]
        alpha = self._config.max_yaw_acceleration
        yaw_tail = _yaw_pieces(t, yaw_now, yaw, alpha)

        def too_much(speed_from: float, speed_tail: PiecewiseCubic, yaw_tail: PiecewiseCubic
                     ) -> bool:
            peak = self._lateral_peak(speed_from, speed_tail, yaw_tail, t)
            return peak > limit * (1.0 + LATERAL_TOLERANCE)

        if too_much(speed_from, speed_tail, yaw_tail):
            if abs(yaw) > abs(yaw_now):
                # turning harder while the speed comes down: the yaw ramp starts once the
                # speed is low enough (bisection: a later start never asks more)
                early, late = t, max(speed_tail.knots[-1], t)
                for _ in range(40):
                    middle = 0.5 * (early + late)
                    if too_much(speed_from, speed_tail, _yaw_then(t, yaw_now, middle, yaw, alpha)):
                        early = middle
                    else:
                        late = middle
                    if late - early < 1e-4:
                        break
                yaw_tail = _yaw_then(t, yaw_now, late, yaw, alpha)
                notes.append(f"the yaw ramp waits {late - t:.3f} s for the speed to come down")
            else:
                # turning less while the speed rises: the speed ramp starts when the yaw
                # rate has come down
                wait = yaw_tail.knots[-1]
                ramp, speed_tail, speed_from = self._speed_tail(speed, t, wait)
                notes.append(f"the speed ramp waits {wait - t:.3f} s for the yaw rate to "
                             f"come down to {yaw:.3f} rad/s")
            if too_much(speed_from, speed_tail, yaw_tail):
                peak = self._lateral_peak(speed_from, speed_tail, yaw_tail, t)
                return VelocityDecision(
                    False, f"v x yaw rate would reach {peak:.3f} m/s^2 > {limit:.3f} m/s^2 "
                    f"while the references ramp ({self._lateral.describe()})")
        self._ramp = ramp
        self._yaw_target = yaw
        self._deferred = deferred
        reference = self._reference.with_channel("forward_speed", speed_from, speed_tail)
        reference = reference.with_channel("yaw_rate", t, yaw_tail)
        if (reference.forward_speed != self._reference.forward_speed
                or reference.yaw_rate != self._reference.yaw_rate):
            self._changed(reference, t)
        return VelocityDecision(True, "; ".join(notes), clamped)

    def _speed_tail(self, speed: float, t: float, start: float
                    ) -> tuple[SpeedRamp, PiecewiseCubic, float]:
        """(the ramp, the speed reference from ``start`` on, ``start``) for a command of
        ``speed`` [m/s] at t [s]: the ramp re-targeted at ``start`` >= t from the
        reference's state there (a copy: nothing changes until the caller keeps it)."""
        ramp = copy.deepcopy(self._ramp)
        if speed != ramp.target or start != t:
            v, a, _ = self._reference.forward_speed.sample(start)
            ramp.set_target(speed, start, (v, a))
            return ramp, ramp.pieces(), start
        return ramp, self._reference.forward_speed.pruned(t), t

    def _lateral_peak(self, speed_from: float, speed_tail: PiecewiseCubic,
                      yaw_tail: PiecewiseCubic, t: float) -> float:
        """max |v x yaw rate| [m/s^2] from t [s] until both references are constant, on a
        LATERAL_GRID step (the speed spliced into the reference at ``speed_from``)."""
        speed = self._reference.forward_speed.spliced(speed_from, speed_tail)
        end = max(speed.knots[-1], yaw_tail.knots[-1], t)
        times = np.append(np.arange(t, end, LATERAL_GRID), end)
        return float(np.max(np.abs(piecewise_values(speed, times) * piecewise_values(yaw_tail, times))))

    def request_jump(self, command: JumpRequest, t: float) -> JumpDecision:
        """Plan a jump at t [s], timed for the obstacle if it has a distance.

        A timed command (has_distance) while a timed jump waits for its takeoff replaces
        that jump (a better estimate of the same obstacle, or another one): the planner
        goes back to its reference without the waiting jump and plans the new command; if
        the new command cannot be flown, the waiting jump stays as it was and the
        rejection says so. A jump that has started (takeoff on) is never replaced."""
        self._advance(t)
        replaced = self._withdraw_waiting_jump(command, t)
        outcome = self._plan_jump(command, t)
        if isinstance(outcome, str):
            if replaced is not None:
                old_plan, old_reference, old_ramp, old_before = replaced
                self._plan, self._reference, self._ramp = old_plan, old_reference, old_ramp
                self._before_jump = old_before
                outcome += (f"; jump {self._jump_id} stays planned (takeoff at "
                            f"{old_plan.t_start:.3f} s)")
            return JumpDecision(False, outcome, None, 0)
        plan, timing = outcome
        if command.has_distance:
            self._before_jump = _BeforeJump(self._reference, copy.deepcopy(self._ramp),
                                            self._jump_id + 1)
        if replaced is not None:
            timing += (f"; replaces jump {self._jump_id} (its takeoff was at "
                       f"{replaced[0].t_start:.3f} s)")
        self._jump_id += 1
        self._plan = plan
        takeoff, liftoff, touchdown, end = plan.boundaries()
        changed_from = takeoff
        reference = self._reference
        if _max_abs_from(reference.yaw_rate, t) > 0.0 or self._yaw_target != 0.0:
            # No yaw in flight (see _plan_jump): down to 0 from t, back up after the jump.
            alpha = self._config.max_yaw_acceleration
            down = _yaw_pieces(t, reference.yaw_rate.sample(t)[0], 0.0, alpha)
            reference = reference.with_channel("yaw_rate", t, down)
            reference = reference.with_channel(
                "yaw_rate", end, _yaw_pieces(end, 0.0, self._yaw_target, alpha))
            changed_from = t
        reference = reference.with_channel(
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
        if replaced is not None:  # the reference changes from the withdrawn takeoff too
            changed_from = min(changed_from, replaced[0].t_start)
        self._changed(reference.with_phases(
            takeoff, (takeoff, liftoff, touchdown, end),
            (Phase.TAKEOFF, Phase.FLIGHT, Phase.BUFFER, Phase.STANCE), ids), changed_from)
        self._advance(t)
        decision = JumpDecision(True, self._summary(plan) + timing, plan, self._jump_id,
                                replaced[3].jump_id if replaced is not None else 0)
        if replaced is not None and self._deferred is not None:
            # a cmd_vel deferred to the withdrawn jump's end now waits for this one's
            self.set_velocity_command(*self._deferred, t)
        return decision

    def _withdraw_waiting_jump(self, command: JumpRequest, t: float
                               ) -> tuple[JumpPlan, ReferencePlan, SpeedRamp,
                                          _BeforeJump] | None:
        """If ``command`` is timed and a timed jump waits for its takeoff after ``t``: take
        that jump back (the reference and ramp from before it); what was withdrawn (plan,
        reference, ramp, the state before it), to put back if the new command fails."""
        before, plan = self._before_jump, self._plan
        if (not command.has_distance or before is None or plan is None
                or before.jump_id != self._jump_id or self._phase is not Phase.STANCE
                or not t < plan.t_start):
            return None
        withdrawn = (plan, self._reference, self._ramp, before)
        self._plan, self._before_jump = None, None
        self._reference, self._ramp = before.reference, copy.deepcopy(before.ramp)
        return withdrawn

    def _plan_jump(self, command: JumpRequest, t: float) -> tuple[JumpPlan, str] | str:
        """(plan, timing summary) for ``command`` at t, or why it cannot be flown."""
        config = self._config
        problem = command_problem(
            command.obstacle_height,
            command.wheel_clearance,
            command.has_distance,
            command.distance_to_obstacle,
            command.obstacle_depth,
            config,
        )
        if problem is not None:
            return problem
        heights = clearance_range(command.obstacle_height, command.wheel_clearance,
                                  command.has_distance, config)
        if isinstance(heights, str):
            return heights
        if self._plan is not None:
            waiting = (self._before_jump is not None and self._phase is Phase.STANCE
                       and t < self._plan.t_start)
            return (
                f"jump {self._jump_id} is already planned or under way "
                f"(phase {self._phase.name})" + (
                    "; a timed jump command (has_distance) would replace it" if waiting
                    and not command.has_distance else "")
            )
        speed = self._reference.forward_speed.sample(t)[0]
        problem = speed_problem(speed, self._ramp.target, config)
        if problem is not None:
            return problem
        low, high = heights
        if not command.has_distance:
            plan = self._build(low, t)
            if isinstance(plan, str):
                return plan
            # The yaw rate is brought to 0 by liftoff: in flight the heading would turn on
            # (angular momentum) while the velocity does not (no horizontal force), and the
            # wheels would land sliding sideways at v sin(yaw rate x flight time) (at the
            # turning limit ~1.4 m/s^2 x 0.53 s = 0.7 m/s), a lateral friction impulse at
            # the ground that rolls the robot over its outer wheel.
            yaw_now = self._reference.yaw_rate.sample(t)[0]
            down = abs(yaw_now) / config.max_yaw_acceleration
            wait = max(down - plan.keys.takeoff_duration, 0.0)
            if wait == 0.0:
                return plan, ""
            return dataclasses.replace(plan, t_start=t + wait), (
                f", takeoff delayed {wait:.3f} s: the yaw rate {yaw_now:.3f} rad/s ramps to 0 "
                f"by liftoff (max_yaw_acceleration {config.max_yaw_acceleration:g} rad/s^2)")
        yawing = _max_abs_from(self._reference.yaw_rate, t)
        if yawing > 0.0:
            return (
                f"a timed jump needs a straight approach: the yaw rate reference reaches "
                f"{yawing:.3f} rad/s (distance_to_obstacle is along the heading); command "
                "yaw rate 0 first")
        margins = self._margins()
        # no obstacle top given: the box is taken as high as the given H_pt clears
        top = command.obstacle_height if command.obstacle_height > 0.0 else (
            command.wheel_clearance - margins.vertical)
        box = Box(command.distance_to_obstacle, command.obstacle_depth, top)
        # far enough ahead for the longest wait, the takeoff and the flight
        horizon = config.max_takeoff_delay + 2.0
        ground = GroundMotion.from_reference(self._reference.forward_speed, t, horizon,
                                             config.timing_grid_step)
        if high > low:  # the search stays below what the knees and the grip allow
            high = max(min(high, self.highest_flyable()), low)
        chosen, found, timing = choose_clearance(
            low, high, lambda h: self._time(h, t, ground, box, margins))
        if chosen is None:
            return self._timing_rejection(found, timing, box, low, high, speed, t, margins)
        plan = found
        summary = (f", obstacle top {box.top:.3f} m, {box.depth:g} m deep: H_pt {chosen:.3f} m "
                   f"(from {low:.3f}), {timing.reason}")
        return dataclasses.replace(plan, t_start=t + timing.delay), summary

    def set_payload(self, mass: float) -> None:
        """A payload of ``mass`` [kg] on the torso (the controller's estimate, rounded to
        PAYLOAD_STEP): the jumps planned from now on fly and are checked (torques, the
        flyable height) with the torso that heavy. Non-finite: ignored."""
        if not math.isfinite(mass):
            return
        mass = round(mass / PAYLOAD_STEP) * PAYLOAD_STEP
        if mass == self._payload:
            return
        self._payload = mass
        r = self._nominal_robot
        self._robot = dataclasses.replace(r, torso_mass=r.torso_mass + mass,
                                          total_mass=r.total_mass + mass)
        self._flyable = None

    @property
    def payload(self) -> float:
        """The payload the jumps are planned with [kg]."""
        return self._payload

    def highest_flyable(self) -> float:
        """The highest H_pt [m] up to max_jump_height whose plan passes the reach, grip and
        torque rules (flyable.highest_flyable_jump; computed once)."""
        if self._flyable is None:
            self._flyable = highest_flyable_jump(self._config, self._robot)
        return self._flyable

    def _margins(self) -> ClearanceMargins:
        c = self._config
        return ClearanceMargins(c.wheel_height_tracking_error, c.wheel_x_tracking_error,
                                c.required_obstacle_clearance)

    def _build(self, H_pt: float, t: float) -> JumpPlan | str:
        """The plan of a jump of wheel clearance H_pt [m] from t [s], or why the robot
        cannot fly it (reach, grip, knee torque)."""
        return build_jump(self._config, self._robot, H_pt, t)

    def _time(self, H_pt: float, t: float, ground: GroundMotion, box: Box,
              margins: ClearanceMargins) -> tuple[JumpPlan, TakeoffTiming] | str:
        """The plan of H_pt [m] and its takeoff timing over ``box`` (or why no plan)."""
        plan = self._build(H_pt, t)
        if isinstance(plan, str):
            return plan
        config = self._config
        profile = FlightProfile.from_plan(plan, self._body_model(), config.timing_grid_step)
        return plan, time_takeoff(profile, ground, box, self._robot.wheel_radius, margins,
                                  config.min_timed_jump_speed, config.max_takeoff_delay,
                                  config.timing_grid_step)

    def _timing_rejection(self, reason: str, timing: TakeoffTiming | None, box: Box,
                          low: float, high: float, speed: float, t: float,
                          margins: ClearanceMargins) -> str:
        """The rejection of a timed jump, with what would work: the speeds at which the
        box would clear (no takeoff time clears it at this speed), how far ahead it must be
        (too close)."""
        if timing is None or timing.kind not in ("depth", "close"):
            return reason
        heights = f"H_pt {high:.3f} m" if low == high else f"H_pt up to {high:.3f} m"
        if timing.kind == "close":
            needed = box.distance - timing.delay * max(speed, 0.0)
            return f"{reason}: at {speed:.3f} m/s it must be at least {needed:.2f} m ahead"
        config = self._config
        if low == high:  # an explicit wheel_clearance: would a higher one do?
            higher, _, _ = choose_clearance(
                low, config.max_jump_height,
                lambda h: self._time(h, t, GroundMotion.from_reference(
                    self._reference.forward_speed, t, config.max_takeoff_delay + 2.0,
                    config.timing_grid_step), box, margins))
            if higher is not None:
                return (f"{reason} with {heights}: needs wheel_clearance >= {higher:.3f} m at "
                        "this speed (0: the planner chooses)")

        def clears(v: float, depth: float = box.depth, top: float = box.top) -> bool:
            # at a constant speed v, from far enough ahead that only the depth matters
            far = Box(v * 1.0 + 2.0, depth, top)
            ground = GroundMotion.constant(v, config.max_takeoff_delay + 2.0)
            outcome = self._time(high, t, ground, far, margins)
            return not isinstance(outcome, str) and outcome[1].accepted

        fastest = config.max_jump_speed
        if not clears(fastest):
            hint = f"no forward speed up to max_jump_speed {fastest:g} m/s clears it"
            # what would clear at that speed: a shallower box of this top, a lower top of
            # this depth (a box clears or not monotonically in each; this box does not)
            deepest = _largest(lambda d: clears(fastest, depth=d), box.depth)
            highest = _largest(lambda h: clears(fastest, top=h), box.top)
            works = []
            if deepest is not None:
                works.append(f"a {box.top:g} m top up to {deepest:.2f} m deep")
            if highest is not None:
                works.append(f"a {box.depth:g} m deep box up to a {highest:.2f} m top")
            if works:
                hint += f"; at {fastest:g} m/s clears " + " or ".join(works)
        else:
            slow, fast = config.min_timed_jump_speed, fastest
            if clears(slow):
                fast = slow
            while fast - slow > SPEED_RESOLUTION:  # a faster flight is longer: bisection
                middle = 0.5 * (slow + fast)
                if clears(middle):
                    fast = middle
                else:
                    slow = middle
            hint = f"needs forward speed >= {fast:.2f} m/s"
            if fast <= speed:
                hint = (f"clears from {fast:.2f} m/s at a constant speed; the speed changes on "
                        f"the way ({speed:.3f} m/s now)")
        return f"{reason} with {heights}: {hint}"

    def _body_model(self) -> RobotModel | None:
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
            if phase is Phase.TAKEOFF:
                self._before_jump = None  # under way: no longer replaced
            if phase is Phase.STANCE:
                self._plan = plan = None
                self._deferred = None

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


def _yaw_pieces(t: float, start: float, target: float, acceleration: float) -> PiecewiseCubic:
    """The yaw rate [rad/s] from t [s] on: from ``start`` to ``target`` at the constant
    ``acceleration`` [rad/s^2] (linear), then ``target``."""
    duration = abs(target - start) / acceleration
    if t + duration <= t:  # equal, or a ramp too short to move t in floating point
        return PiecewiseCubic.constant(t, target)
    slope = math.copysign(acceleration, target - start)
    return PiecewiseCubic((t, t + duration), (start, slope, 0.0, 0.0, target, 0.0, 0.0, 0.0))


def _yaw_then(t: float, start: float, begin: float, target: float, acceleration: float
              ) -> PiecewiseCubic:
    """The yaw rate [rad/s] from t [s] on: ``start`` until ``begin`` [s], then ramped to
    ``target`` (see _yaw_pieces)."""
    ramp = _yaw_pieces(begin, start, target, acceleration)
    if begin <= t:
        return ramp
    return PiecewiseCubic((t,) + ramp.knots, (start, 0.0, 0.0, 0.0) + ramp.coefficients)


def _max_abs_from(channel: PiecewiseCubic, t: float) -> float:
    """max |y| of ``channel`` from t [s] on (each segment's extremes, the one holding t
    from t)."""
    best = abs(channel.sample(t)[0])
    for start, end, c in channel.segments():
        if end <= t:
            continue
        if start < t:  # re-expand around t
            s_ = t - start
            c0, c1, c2, c3 = c
            c = (((c3 * s_ + c2) * s_ + c1) * s_ + c0, (3 * c3 * s_ + 2 * c2) * s_ + c1,
                 3 * c3 * s_ + c2, c3)
            start = t
        low, high, _ = cubic_extremes(c, end - start)
        best = max(best, abs(low), abs(high))
    return best


#: Resolution of the box sizes a rejection proposes [m]: it proposes multiples of it.
BOX_RESOLUTION = 0.01


def _largest(ok, above: float) -> float | None:
    """The largest multiple of BOX_RESOLUTION in [0, above) with ok(x), for an ok that holds
    up to some x and fails beyond it (and at ``above``); None if ok(0) fails. Bisection on
    the grid: the value returned is one ok was called with, so a proposal rounded to the
    resolution is one that was checked (rounding a finer bisection could round up, past
    the limit). About log2(above / BOX_RESOLUTION) + 1 calls."""
    def at(i: int) -> float:
        return round(i * BOX_RESOLUTION, 9)

    low, high = 0, math.ceil(above / BOX_RESOLUTION - 1e-9) - 1  # at(high) < above
    if high < 0 or not ok(at(low)):
        return None
    while low < high:  # ok(at(low)); every index above high fails
        middle = (low + high + 1) // 2
        if ok(at(middle)):
            low = middle
        else:
            high = middle - 1
    return at(low)
