"""The `jump` action's bookkeeping, without rclpy: goal -> jump command, and what one
accepted jump's goal reports (feedback, result) from what the robot measures.

A goal is a JumpCommand stamped 0 (the planner node sends it through the same path as
``jump_command``: same checks, same jump_status events). Once the planner accepted the
jump, a :class:`JumpTracker` follows it: the node feeds it the planned phase changes,
``wbc/status`` (the controller's estimate: torso CoM height above the ground,
IMU-integrated in flight; roll, pitch; wheel contacts; forward speed and the reference it
tracked; the wheel clearance, which the controller computes from that estimate and the
joint angles of the state it answered through the robot's leg kinematics,
RobotModel.wheel_clearance); never ground truth. Times are the planner core's [s] (sim
time from 0 with use_sim_time).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from wheelleg_planner.jump_plan import Phase

#: The goal's fields, JumpCommand's without the header (same names, meanings and units).
GOAL_FIELDS: tuple[str, ...] = (
    "obstacle_height", "wheel_clearance", "has_distance", "distance_to_obstacle",
    "obstacle_depth")

#: What the result's measured values come from (Jump.Result.measured_from).
MEASURED_FROM = (
    "wbc/status estimate (torso CoM height above the ground, IMU-integrated in flight; "
    "roll, pitch; wheel contacts; forward speed vs its reference; the wheel clearance from "
    "that estimate and the answered joint angles through the leg kinematics); no ground "
    "truth")

#: Feedback's phase names: before takeoff, the jump's phases, stance after the buffer.
PHASE_NAMES = {Phase.TAKEOFF: "takeoff", Phase.FLIGHT: "flight", Phase.BUFFER: "buffer"}

#: Without wbc/status after the landing window, the result is given this long [s of the
#: planner's clock] after the window's end (the status lags the clock a little).
STATUS_GRACE = 0.2

#: Stamps within this of a window's end count as at it [s] (float sums of periods).
TIME_TOLERANCE = 1e-6


@dataclass(frozen=True)
class JumpActionConfig:
    """The action's parameters (config/planner.yaml, keys ``action_*``).

    landing_window: the landing is measured over this long after touchdown [s].
    upright_tilt: the robot stayed upright if |pitch| and |roll| stayed below this [rad].
    feedback_period: feedback between phase changes, every this long [s of the clock].
    clock_timeout: a goal whose jump sees no /clock for this long is aborted [s of wall
        time] (a stopped simulator: its end would never come).
    """

    landing_window: float
    upright_tilt: float
    feedback_period: float
    clock_timeout: float

    def __post_init__(self) -> None:
        for name in ("landing_window", "upright_tilt", "feedback_period", "clock_timeout"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"action_{name} must be finite and > 0, got {value}")


def command_fields(goal: object) -> dict[str, float | bool]:
    """The JumpCommand fields of a Jump goal (any object with GOAL_FIELDS attributes)."""
    return {name: getattr(goal, name) for name in GOAL_FIELDS}


@dataclass(frozen=True)
class StatusSample:
    """What one wbc/status says [s, m, rad, m/s]; ``wheel_clearance``: the lower wheel's
    lowest point above the ground [m] (NaN if the status has none)."""

    time: float
    torso_height: float
    roll: float
    pitch: float
    left_contact: bool
    right_contact: bool
    forward_speed: float
    reference_speed: float
    wheel_clearance: float = math.nan


@dataclass(frozen=True)
class JumpTimes:
    """An accepted jump's plan [s]: takeoff p0, liftoff p1, touchdown p3, end p4."""

    takeoff: float
    liftoff: float
    touchdown: float
    end: float


@dataclass(frozen=True)
class Feedback:
    """One Jump.Feedback."""

    phase: int
    phase_name: str
    jump_id: int
    time_since_takeoff: float
    torso_height: float
    wheel_clearance: float
    forward_speed: float


@dataclass(frozen=True)
class Outcome:
    """The measured part of a Jump.Result (NaN where not measured)."""

    measured: bool
    apex_clearance: float
    liftoff_time: float
    touchdown_time: float
    touchdown_delay: float
    landing_speed_error: float
    max_tilt: float
    upright: bool
    window_cut: float = math.inf  # the next jump's takeoff, if it cut the window [s]

    def summary(self) -> str:
        """'landed at 4.012 s (+0.004 s), apex clearance 0.459 m, ...' for the reason."""
        if not self.measured:
            return "nothing measured (no wbc/status during the jump)"
        parts = []
        if math.isfinite(self.touchdown_time):
            parts.append(f"landed at {self.touchdown_time:.3f} s ({self.touchdown_delay:+.3f} s "
                         "of the plan)")
        else:
            parts.append("no touchdown seen")
        parts.append(f"apex clearance {self.apex_clearance:.3f} m"
                     if math.isfinite(self.apex_clearance) else "apex clearance unknown")
        parts.append(f"speed error after landing {self.landing_speed_error:.3f} m/s"
                     if math.isfinite(self.landing_speed_error) else "no landing measured")
        parts.append(f"{'upright' if self.upright else 'NOT upright'} (max tilt "
                     f"{self.max_tilt:.3f} rad)")
        if math.isfinite(self.window_cut):
            parts.append(f"landing window cut at {self.window_cut:.3f} s (the next jump)")
        return ", ".join(parts)


@dataclass
class JumpTracker:
    """Follows one accepted jump for its goal: phases (as the planner publishes them),
    the estimate, the wheels' clearance; says when the result is due and what it is."""

    jump_id: int
    times: JumpTimes
    config: JumpActionConfig
    phase: Phase = Phase.STANCE
    landed: bool = False  # the planner published the return to stance
    samples: list[StatusSample] = field(default_factory=list)
    cutoff: float = math.inf  # the next jump's takeoff: the landing window ends there [s]
    _last_feedback: float = -math.inf
    _feedback_phase: str = ""
    _latest: StatusSample | None = None  # newest finite status, any time (for feedback)

    # -- input ------------------------------------------------------------------------

    def on_phase(self, phase: Phase) -> None:
        """The planner published that the jump entered ``phase``."""
        if phase is Phase.STANCE:
            self.landed = True
        self.phase = phase

    def on_next_jump(self, takeoff: float) -> None:
        """Another jump was accepted, taking off at ``takeoff`` [s]: this one's landing
        window ends there (what follows is the other jump's)."""
        self.cutoff = min(self.cutoff, takeoff)
        self.samples = [s for s in self.samples if s.time < self.cutoff]

    def on_status(self, sample: StatusSample) -> None:
        """A wbc/status (its stamp as ``sample.time``); kept from takeoff to the window's
        end, non-finite ones dropped."""
        values = (sample.time, sample.torso_height, sample.roll, sample.pitch,
                  sample.forward_speed, sample.reference_speed)
        if not all(math.isfinite(v) for v in values):
            return
        if self._latest is None or sample.time >= self._latest.time:
            self._latest = sample
        if not self.times.takeoff <= sample.time <= self.window_end() + TIME_TOLERANCE:
            return
        if sample.time >= self.cutoff:
            return
        if self.samples and sample.time <= self.samples[-1].time:
            return  # a repeated (stale) status is not a tick
        self.samples.append(sample)

    # -- output -----------------------------------------------------------------------

    def phase_name(self) -> str:
        if self.landed:
            return "landed"
        return PHASE_NAMES.get(self.phase, "waiting")

    def feedback(self, t: float) -> Feedback | None:
        """A feedback at the planner's time t [s] if one is due: on a phase change (as
        the planner published it), else every feedback_period; with the newest estimate
        received (NaN before the first)."""
        name = self.phase_name()
        if name == self._feedback_phase and t - self._last_feedback < self.config.feedback_period:
            return None
        self._feedback_phase, self._last_feedback = name, t
        last = self._latest
        return Feedback(
            phase=int(Phase.STANCE if self.landed else self.phase), phase_name=name,
            jump_id=self.jump_id, time_since_takeoff=t - self.times.takeoff,
            torso_height=last.torso_height if last else math.nan,
            wheel_clearance=last.wheel_clearance if last else math.nan,
            forward_speed=last.forward_speed if last else math.nan)

    def touchdown(self) -> tuple[float, float]:
        """(measured liftoff, touchdown) [s]: the first status with neither wheel in
        contact after takeoff, the first with a wheel in contact after that (NaN if not
        seen)."""
        liftoff = touchdown = math.nan
        for s in self.samples:
            airborne = not (s.left_contact or s.right_contact)
            if math.isnan(liftoff):
                if airborne:
                    liftoff = s.time
            elif not airborne:
                touchdown = s.time
                break
        return liftoff, touchdown

    def window_end(self) -> float:
        """End of the landing window [s]: landing_window after the measured touchdown
        (the planned one until it is seen), never before the plan's end."""
        touchdown = self.times.touchdown
        if self.samples:
            seen = self.touchdown()[1]
            if math.isfinite(seen):
                touchdown = seen
        return min(max(touchdown + self.config.landing_window, self.times.end), self.cutoff)

    def due(self, t: float) -> bool:
        """The result is due at the planner's time t [s]: the planner published the
        return to stance, and a status of the window's end came in (or the clock passed
        it by STATUS_GRACE: the status is missing)."""
        if not self.landed:
            return False
        end = self.window_end()
        if self.samples and self.samples[-1].time >= end - TIME_TOLERANCE:
            return True
        return t >= end + STATUS_GRACE

    def outcome(self) -> Outcome:
        """What was measured (so far: also for a goal aborted before its end)."""
        if not self.samples:
            nan = math.nan
            return Outcome(False, nan, nan, nan, nan, nan, nan, False)
        liftoff, touchdown = self.touchdown()
        end = self.window_end()
        in_window = [s for s in self.samples if s.time <= end + TIME_TOLERANCE]
        # apex: over the status ticks in the air, liftoff to touchdown (the planned flight
        # if none was)
        last = touchdown if math.isfinite(touchdown) else end
        airborne = [i for i, s in enumerate(self.samples)
                    if math.isfinite(liftoff) and liftoff <= s.time < last]
        if not airborne:
            airborne = [i for i, s in enumerate(self.samples)
                        if self.times.liftoff <= s.time <= self.times.touchdown]
        heights = [h for h in (self.samples[i].wheel_clearance for i in airborne)
                   if math.isfinite(h)]
        apex = max(heights) if heights else math.nan
        errors = [s.forward_speed - s.reference_speed for s in in_window
                  if math.isfinite(touchdown) and s.time >= touchdown]
        speed_error = math.sqrt(sum(e * e for e in errors) / len(errors)) if errors else math.nan
        tilt = max(max(abs(s.pitch), abs(s.roll)) for s in in_window)
        return Outcome(
            measured=True, apex_clearance=apex, liftoff_time=liftoff, touchdown_time=touchdown,
            touchdown_delay=touchdown - self.times.touchdown, landing_speed_error=speed_error,
            max_tilt=tilt, upright=tilt < self.config.upright_tilt,
            window_cut=self.cutoff if self.cutoff < end + TIME_TOLERANCE else math.inf)
