"""The planner node's state and rules, without rclpy: one :class:`JumpPlanner` for the
robot of robot_description, the commands it takes, what jump_status says and the counts.

:class:`PlannerSession` is driven by the node's callbacks and answers in plain data: a
jump command is admitted (jump_command.admit_jump) or refused, an admitted one planned
(its obstacle distance moved from its stamp to the time it is planned at) and answered
(jump_status.JumpStatusData); a cmd_vel is refused, held until the first tick, rejected,
applied or, the same as the last one applied, taken as a keep-alive only
(velocity_command.VelocityAnswer); with none for ``cmd_vel_timeout`` s while the robot
was commanded to move, the robot is stopped (cmd_vel_timeout.py); each tick samples the
plan and gives the phase changes the clock has passed. A restarted clock starts the
plan again from stance with the last velocity command. Times: core seconds
(plan_clock.PlanClock).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from wheelleg_common.plan import ReferencePlan
from wheelleg_common.reference import BodyReferenceSample
from wheelleg_description.robot_model import RobotModel
from wheelleg_planner.cmd_vel_timeout import CmdVelTimeout
from wheelleg_planner.config import PlannerConfig
from wheelleg_planner.jump_command import (JumpAdmission, StampedJumpRequest, StampWindow,
                                           admit_jump, compensated_distance)
from wheelleg_planner.jump_plan import Phase
from wheelleg_planner.jump_status import JumpStatusData, decision_status, phase_status
from wheelleg_planner.limits import Limit, accepted_limits, stopping_distance
from wheelleg_planner.plan_clock import PlanClock, ReferenceSchedule
from wheelleg_planner.planner import JumpDecision, JumpPlanner, PhaseChange
from wheelleg_planner.refusal import Refusal
from wheelleg_planner.velocity_command import (VelocityAnswer, VelocityCommand,
                                               VelocityOutcome, velocity_problem)


@dataclass(frozen=True)
class JumpAnswer:
    """A jump command's outcome: the decision, the refusal before planning (if any), its
    jump_status answer and the line to log ('jump (H_pt 0.45 m) accepted: ...')."""

    decision: JumpDecision
    refusal: Refusal | None
    status: JumpStatusData
    line: str


@dataclass(frozen=True)
class PlanUpdate:
    """A changed plan to publish: the references from ``reference``'s start, the
    revision and the earliest time the change affects [s]."""

    reference: ReferencePlan
    revision: int
    changed_from: float


@dataclass
class Counts:
    """What the planner counts for diagnostics (besides refused input)."""

    jumps_accepted: int = 0
    jumps_rejected: int = 0  # by the planner core or refused before it
    cmd_vel_clamped: int = 0
    cmd_vel_timeouts: int = 0

    def values(self) -> dict[str, int]:
        return {"jumps_accepted": self.jumps_accepted, "jumps_rejected": self.jumps_rejected,
                "cmd_vel_clamped": self.cmd_vel_clamped,
                "cmd_vel_timeouts": self.cmd_vel_timeouts}


@dataclass
class PlannerSession:
    """The planner of one node: none until :meth:`start` (robot_description)."""

    clock: PlanClock
    window: StampWindow
    plan_history: float  # [s] the published plan keeps this much of the past
    references: ReferenceSchedule
    planner: JumpPlanner | None = None
    config: PlannerConfig | None = None  # derived for the robot of robot_description
    robot: RobotModel | None = None
    published_revision: int = 0  # the plan revision last published (0: none yet)
    counts: Counts = field(default_factory=Counts)
    cmd_vel_timeout: CmdVelTimeout = field(default_factory=lambda: CmdVelTimeout(0.0))
    limits: tuple[Limit, ...] = ()  # the accepted velocity limits, once started
    _phase_events: list[PhaseChange] = field(default_factory=list)  # due when the clock is
    _jump_heights: dict[int, float] = field(default_factory=dict)  # H_pt of jumps not over
    _held: VelocityCommand | None = None  # a cmd_vel that came before the first tick
    _last_velocity: VelocityCommand | None = None  # the last applied (replayed on a restart)
    payload: float = 0.0  # the controller's payload estimate [kg] (payload_estimate)

    # -- start and restart --------------------------------------------------------------

    def start(self, config: PlannerConfig, robot: RobotModel) -> None:
        """Plan for ``robot`` with ``config`` from now on, in stance (ValueError if the
        legs cannot reach the planner's heights: the session is left as it was)."""
        planner = JumpPlanner(config, robot, start_time=self.clock.now())
        planner.set_payload(self.payload)
        self.planner, self.config, self.robot = planner, config, robot
        self.limits = accepted_limits(config, robot)

    def describe(self) -> str:
        """One line about what the planner plans with, for the log."""
        robot, config = self.robot, self.config
        return (f"planning with knee torque limit {robot.knee_torque_limit:g} N m, torso "
                f"{robot.torso_mass:g} kg; jumps {config.min_jump_height:g}-"
                f"{config.max_jump_height:g} m; stand height {config.stand_height:g} m "
                "(derived from robot_description)")

    def restart(self, t_ns: int) -> bool:
        """/clock went back to ``t_ns`` [ns] (a restarted simulator): sim time starts
        again, the phase changes not yet published are dropped and the plan starts again
        from stance at ``t_ns``, with the last velocity command held for the first tick.
        False if there is no planner yet."""
        self.clock.restart()
        self.references.restart()
        self._phase_events.clear()
        self._jump_heights.clear()
        if self.planner is None:
            return False
        self.planner = JumpPlanner(self.config, self.robot,
                                   start_time=self.clock.plan_time(t_ns))
        self.planner.set_payload(self.payload)
        self.published_revision = 0
        self._held = self._last_velocity
        self.cmd_vel_timeout.restart()
        return True

    def set_payload(self, mass: float) -> str | None:
        """The controller's payload estimate [kg]: the jumps planned from now on use it
        (wheelleg_planner.planner.JumpPlanner.set_payload). Returns why it is refused
        (not finite), else None."""
        if not math.isfinite(mass):
            return f"payload estimate is not finite ({mass})"
        self.payload = mass
        if self.planner is not None:
            self.planner.set_payload(mass)
        return None

    def not_ready(self) -> str | None:
        """Why commands cannot be planned yet, if so."""
        if self.planner is None:
            return "no robot_description yet"
        return self.clock.not_ready()

    # -- commands -----------------------------------------------------------------------

    def jump(self, command: StampedJumpRequest, wall_time: float) -> JumpAnswer:
        """Admit, plan and answer a jump command (``wall_time`` [s since the epoch]: only
        the wording of a wall-clock stamp's rejection depends on it)."""
        admission: JumpAdmission = admit_jump(command, self.config, self.not_ready(),
                                              self.clock, self.window, wall_time)
        if admission.admitted:
            t = admission.due
            distance = compensated_distance(command, self.clock.plan_time(command.stamp_ns),
                                            t, lambda at: self.planner.sample(at).forward_speed)
            decision = self.planner.request_jump(command.request(distance), t)
        else:
            decision = JumpDecision(False, admission.reason, None, 0)
        if decision.accepted:
            self.counts.jumps_accepted += 1
            self._jump_heights[decision.jump_id] = decision.plan.keys.obstacle_height
        else:
            self.counts.jumps_rejected += 1
        phase = self.planner.phase if self.planner is not None else Phase.STANCE
        verdict = "accepted" if decision.accepted else "rejected"
        return JumpAnswer(decision, admission.refusal,
                          decision_status(command, decision, phase, self.clock),
                          f"jump {command.describe()} {verdict}: {decision.reason}")

    def velocity(self, command: VelocityCommand) -> VelocityAnswer:
        """Check a cmd_vel, hold it until the first tick if the planner cannot plan yet,
        else apply it (:meth:`apply_velocity`)."""
        problem = velocity_problem(command)
        if problem is not None:
            return VelocityAnswer(VelocityOutcome.REFUSED, problem[1], refusal=problem[0])
        not_ready = self.not_ready()
        if not_ready is not None:
            self._held = command
            return VelocityAnswer(VelocityOutcome.HELD,
                                  f"cmd_vel held until the first tick: {not_ready}")
        last, watchdog = self._last_velocity, self.cmd_vel_timeout
        if (last is not None and not watchdog.timed_out
                and (command.forward_speed, command.yaw_rate) == (last.forward_speed,
                                                                  last.yaw_rate)):
            watchdog.heard(self.clock.now(), _moving(last))  # a keep-alive: nothing replanned
            return VelocityAnswer(VelocityOutcome.REPEATED, "")
        return self.apply_velocity(command)

    def apply_velocity(self, command: VelocityCommand) -> VelocityAnswer:
        """The planner core takes ``command`` at the clock's effective time."""
        answer = VelocityAnswer.of(self.planner.set_velocity_command(
            command.forward_speed, command.yaw_rate, self.clock.effective_time()))
        if answer.outcome is VelocityOutcome.APPLIED:
            self._last_velocity = command
            if answer.clamped:
                self.counts.cmd_vel_clamped += 1
        last = self._last_velocity
        if self.cmd_vel_timeout.heard(self.clock.now(), last is not None and _moving(last)):
            answer = VelocityAnswer(answer.outcome, _join(
                "cmd_vel back after its time-out", answer.line), answer.refusal, answer.clamped)
        return answer

    def check_cmd_vel(self, t: float) -> str | None:
        """At ``t`` [s]: if the last cmd_vel asked for motion and has timed out, command
        zero speed and yaw rate (ramped at the limits; after a jump in progress) and
        return the line to log and put on diagnostics; else None."""
        watchdog = self.cmd_vel_timeout
        if self.planner is None or not watchdog.expired(t):
            return None
        self.counts.cmd_vel_timeouts += 1
        speed = self.planner.sample(t).forward_speed
        decision = self.planner.set_velocity_command(0.0, 0.0, self.clock.effective_time())
        self._last_velocity = VelocityCommand(0.0, 0.0)
        c = self.config
        distance = stopping_distance(speed, c.max_forward_acceleration, c.max_forward_jerk)
        return (f"cmd_vel timed out: none for {watchdog.describe()} (the last at "
                f"{watchdog.last_heard:.3f} s): stopping from {speed:.2f} m/s at <= "
                f"{c.max_forward_acceleration:g} m/s^2, <= {c.max_forward_jerk:g} m/s^3 "
                f"(~{distance:.2f} m)" + (f"; {decision.reason}" if decision.reason else ""))

    def timeout_status(self) -> str | None:
        """While stopped by the cmd_vel time-out: what diagnostics says (WARN)."""
        watchdog = self.cmd_vel_timeout
        if not watchdog.timed_out:
            return None
        return (f"cmd_vel timed out (none for {watchdog.describe()} since "
                f"{watchdog.last_heard:.3f} s): stopped; the next cmd_vel drives again")

    def take_held_velocity(self) -> VelocityCommand | None:
        """The cmd_vel held for the first tick, if any (given once)."""
        held, self._held = self._held, None
        return held

    # -- the plan -----------------------------------------------------------------------

    def advance(self, t: float
                ) -> tuple[BodyReferenceSample, list[tuple[PhaseChange, JumpStatusData]]]:
        """The plan at ``t`` [s] and the phase changes the clock has passed with their
        PHASE_CHANGE statuses (oldest first; each given once)."""
        sample = self.planner.sample(t)
        self._phase_events += self.planner.poll_phase_changes()
        due = []
        while self._phase_events and self._phase_events[0].time <= t:
            change = self._phase_events.pop(0)
            # The planner drops its plan on the return to stance: the height is kept here.
            height = self._jump_heights.get(change.jump_id, 0.0)
            if change.phase is Phase.STANCE:
                self._jump_heights.pop(change.jump_id, None)
            due.append((change, phase_status(change, height, self.clock)))
        return sample, due

    def plan_update(self) -> PlanUpdate | None:
        """The plan to publish if it changed since the last one (then counted as
        published), its past pruned to plan_history (or to the change, if earlier)."""
        planner = self.planner
        if planner.revision == self.published_revision:
            return None
        self.published_revision = planner.revision
        planner.prune(min(self.clock.now() - self.plan_history, planner.changed_from))
        return PlanUpdate(planner.reference, planner.revision, planner.changed_from)

    def diagnostics_values(self) -> dict[str, object]:
        """The planner's key/values on diagnostics: the time, plan revision, phase and
        the counts."""
        phase = Phase(int(self.planner.phase)).name.lower() if self.planner else "-"
        age = self.cmd_vel_timeout.age(self.clock.now())
        return {"sim_time" if self.clock.sim_time else "time": f"{self.clock.now():.3f}",
                "plan_revision": self.published_revision, "phase": phase,
                **self.counts.values(), "cmd_vel_timeout": self.cmd_vel_timeout.describe(),
                "payload [kg]": f"{self.planner.payload if self.planner else self.payload:g}",
                "cmd_vel_age": "-" if age is None or not math.isfinite(age) else f"{age:.3f}",
                **{f"limit {lim.name} [{lim.unit}]": f"{lim.value:g}" for lim in self.limits}}


def _moving(command: VelocityCommand) -> bool:
    return command.forward_speed != 0.0 or command.yaw_rate != 0.0


def _join(*parts: str) -> str:
    return ": ".join(part for part in parts if part)
