"""Which reference the controller tracks, and when it stops the robot itself (no rclpy).

The controller node hands every received plan, every sign of the planner's life and the
ROS graph's publishers of ``body_plan`` to a :class:`ReferenceSupervisor`, and asks it
for the reference of each tick. It decides:

**Which plans are the planner's.** The first plan's publisher is the planner. When the
node takes each plan with its publisher's GID (rclpy jazzy's message info has none; the
node takes body_plan through rcl, wheelleg_ros/gid_inbox.py), only the planner's GID
plans; a new endpoint of the planner's node name is the planner restarted once the old
one is silent or gone (judged again at each graph check until then). Without GIDs, plans
are told apart by what they say: the planner's contract (wheelleg_msgs/BodyPlan) is that
a new revision agrees with the one before it up to ``changed_from``, so a plan
*continues* the planner's if its revision is higher and it agrees with the planner's plan
just before the time it changes it (or now, if that is earlier). A continuing plan is
accepted; one that does not continue it (a restarted planner: revision 1 again), or
changes it from before now, is accepted only while every publisher of ``body_plan`` in
the graph is the planner (its endpoint, or a node of the same name). A publisher the
graph does not name yet is waited for (a restarted planner's transient-local plan comes
before its node's name). A stranger that copies the planner's plan and revisions cannot
be told apart without GIDs (nor, by anyone, without DDS security).

**Physics.** Every plan goes through plan_check (bounds, jump phases) and, if it is to be
tracked at once, :func:`~wheelleg_control.plan_check.phase_problem` against the phase
the robot tracks (a FLIGHT under way while nothing took off is refused).

**Liveness.** The planner is silent when its ``body_reference`` stream (100 Hz of sim
time) has been quiet for ``planner_timeout`` of both wall and sim time (a paused
simulation is not a dead planner; a fast one does not make a busy planner dead), or
when its ``body_plan`` endpoint has been out of the graph that long. Then the
controller stops the robot (stop_plan.py: after the jump under way, speed and yaw rate
ramped to 0, height to H0) and says so at ERROR. The planner is back when its
references come again *and* agree with the newest plan the controller has of it (a
restarted planner's references match only once its new plan is in).

**No step.** A plan that does not agree with the reference tracked now (back from a
stop, a restarted planner) is reached through a :class:`ReferenceBlend` (the stop's
bounds), begun outside any jump; a plan that agrees is switched to at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from wheelleg_description.robot_model import RobotModel
from wheelleg_common.plan import ReferencePlan
from wheelleg_common.publisher_id import gid_bytes
from wheelleg_common.reference import BodyReferenceSample, Phase
from wheelleg_control.plan_check import PlanLimits, phase_problem, plan_problem
from wheelleg_control.reference_blend import ReferenceBlend
from wheelleg_control.stop_plan import StopConfig, stop_plan, stop_tail

from wheelleg_common.levels import ERROR, OK, WARN  # noqa: F401 (re-exported)
#: Two samples agree when every value is within this (and each rate within 100 x it).
AGREE = 1e-6
#: A plan refused only for a publisher the ROS graph cannot name yet (its node's
#: discovery info comes after its endpoint's: a restarted planner's transient-local plan
#: arrives first) is judged again once the graph names it, or after this long [s wall]
#: (a DDS writer of no ROS node stays nameless: then it is a stranger).
NAMING_TIME = 2.0


class Mode(Enum):
    """What the tracked reference is."""

    NONE = "no reference"
    HOLD = "holding (no plan yet)"
    TRACKING = "tracking the planner"
    STOPPING = "controlled stop (planner silent)"
    RESUMING = "resuming (blending into the planner's plan)"
    WAITING = "waiting for the jump under way to end before blending"


@dataclass(frozen=True)
class Endpoint:
    """A publisher in the ROS graph: fully qualified node name ('' if the graph does
    not know it yet) and endpoint GID."""

    node: str
    gid: bytes

    @staticmethod
    def of(node_namespace: str, node_name: str, gid) -> Endpoint:
        gid = gid_bytes(gid)
        if not node_name or node_name.startswith("_NODE_"):
            return Endpoint("", gid)
        ns = node_namespace.rstrip("/")
        return Endpoint(f"{ns}/{node_name}", gid)


@dataclass(frozen=True)
class TimedPlan:
    """A plan with its time origin [ns] and revision."""

    plan: ReferencePlan
    origin_ns: int
    revision: int

    def t(self, t_ns: int) -> float:
        return (t_ns - self.origin_ns) * 1e-9

    def sample(self, t_ns: int) -> BodyReferenceSample:
        return self.plan.sample(self.t(t_ns))


@dataclass(frozen=True)
class Verdict:
    """What became of an offered plan: accepted or not, the refusal kind (for
    InputFaults: 'limits', 'phase', 'publisher') and reason; ``note`` a line to log at
    ``level`` for an accepted one ('' for none)."""

    accepted: bool
    kind: str = ""
    reason: str = ""
    note: str = ""
    level: int = OK


_VALUES = ("torso_height", "forward_speed", "roll", "pitch", "yaw_rate", "wheel_x", "wheel_z")
_RATES = ("torso_vertical_velocity", "forward_acceleration", "yaw_acceleration", "wheel_vx",
          "wheel_vz")


def agree(a: BodyReferenceSample, b: BodyReferenceSample, tol: float = AGREE,
          rates: bool = True) -> bool:
    """Same phase and the same references (values within tol and, with ``rates``, their
    rates within 100 tol)."""
    if a.phase != b.phase:
        return False
    return (all(abs(getattr(a, k) - getattr(b, k)) <= tol for k in _VALUES)
            and (not rates or all(abs(getattr(a, k) - getattr(b, k)) <= 100 * tol
                                  for k in _RATES)))


class ReferenceSupervisor:
    """See the module doc. Times: ``t_ns`` the state stamps the controller answers
    (sim time in the graph), ``wall`` seconds of a monotonic clock."""

    def __init__(self, limits: PlanLimits, stop: StopConfig, planner_timeout: float,
                 robot: RobotModel) -> None:
        self.limits, self.stop, self.robot = limits, stop, robot
        self.timeout = planner_timeout
        self.planner: TimedPlan | None = None  # the planner's newest accepted plan
        self.planner_id: Endpoint | None = None
        self.active: TimedPlan | None = None  # sampled when not blending
        self.blend: ReferenceBlend | None = None
        self.following = False  # active is the planner's plan
        self.mode = Mode.NONE
        self.stop_reason = ""
        self.back_note = ""  # while stopping: why the planner heard again is not back
        self.stop_start = 0.0  # [s of the stop plan's time] when the stop began
        self.last_ns = -1  # the last tick
        self.last_sample: BodyReferenceSample | None = None
        self.heard_ns = -1  # the tick when the planner was last heard from
        self.heard_wall = 0.0
        self.absent_since: float | None = None  # wall time the planner's endpoint left
        self.matches = False  # the planner's last reference agrees with its plan
        self.publishers: list[Endpoint] = []  # of body_plan, at the last graph check
        #: what is accepted from a crowd (the node knows whether plans carry their GID)
        self.crowd_rule = "only plans that continue the planner's are accepted"
        self.deferred: tuple | None = None  # a plan waiting for its publisher's name
        self.events: list[tuple[int, str]] = []  # (level, text) to log, drained by the node
        self.late_plans = 0
        self.max_gap = (0.0, 0.0)  # longest body_reference gap seen [s wall, s sim]
        self.gap_warned = False  # this gap passed half the timeout: said once
        self.stops = 0
        self.resumes = 0

    # -- inputs ---------------------------------------------------------------------

    def hold(self, height: float, t_ns: int) -> None:
        """Balance in place at ``height`` [m] until a plan comes (no planner yet)."""
        self.active = TimedPlan(ReferencePlan.standing(t_ns * 1e-9, height, 0.0, 0.0), 0, 0)
        self.mode = Mode.HOLD

    def offer(self, plan: ReferencePlan, origin_ns: int, revision: int, changed_from: float,
              publishers: list[Endpoint], wall: float, gid: bytes | None = None,
              final: bool = False) -> Verdict:
        """Judge a received plan (decoded: structure checked) against physics and the
        planner's identity; an accepted one becomes the planner's (tracked at once if it
        continues what is tracked, else reached by a blend). ``gid``: the publisher of
        the message, when the node can tell (then identity is by GID, else by content,
        see the module doc). A plan whose publisher cannot be judged yet (not named by
        the graph yet; a second node of the planner's name while the first still
        speaks) is kept for :meth:`graph` to judge again (``final``: no more waiting):
        neither accepted nor refused (kind '')."""
        problem = plan_problem(plan, self.robot, self.limits)
        if problem is not None:
            return Verdict(False, "limits", problem)
        new = TimedPlan(plan, origin_ns, revision)
        effective_ns = origin_ns + round(changed_from * 1e9)
        continues = self._continues(new, effective_ns)
        late = 0 <= effective_ns < self.last_ns if self.last_ns >= 0 else False
        note, level = "", OK
        identity = self.planner_id
        if gid is not None:
            sender = next((p for p in publishers if p.gid == gid), Endpoint("", gid))
            judged = self._judge_sender(sender, revision, final)
            if judged is not None:
                if not judged.kind:
                    self.deferred = (plan, origin_ns, revision, changed_from, wall, gid)
                return judged
            if self.planner is not None and sender.gid != self.planner_id.gid:
                identity = sender
                note, level = (f"revision {revision} from {sender.node} "
                               f"({sender.gid.hex()}): the planner restarted", WARN)
            elif self.planner is None:
                identity = sender
        else:
            strangers = [p for p in publishers if not self._is_planner(p)]
            crowded = bool(strangers) if self.planner_id is not None else len(publishers) > 1
            if self.planner is not None and crowded and (late or not continues):
                if not final and all(not p.node for p in strangers) and strangers:
                    self.deferred = (plan, origin_ns, revision, changed_from, wall, None)
                    return Verdict(False, "", (
                        f"revision {revision} does not continue revision "
                        f"{self.planner.revision} and body_plan has a publisher the ROS graph "
                        "does not name yet: judged again once it does"))
                why = ("changes it from before now" if continues else
                       f"does not continue the planner's revision {self.planner.revision}")
                return Verdict(False, "publisher", (
                    f"revision {revision} {why}, and body_plan has a publisher other than the "
                    f"planner {self._planner_name()}: {_names(strangers or publishers)}"))
            if self.planner is None:
                identity = publishers[0] if len(publishers) == 1 else None
            elif not continues and publishers:
                # the restarted planner: its new endpoint, not a lingering old one
                old = self.planner_id.gid if self.planner_id is not None else None
                identity = next((p for p in publishers if p.gid != old), publishers[0])
        direct = continues and self.following and self.mode == Mode.TRACKING
        if self.last_ns >= 0:
            problem = phase_problem(plan, new.t(self.last_ns), self._tracked_phase(),
                                    stance_ok=not direct)
            if problem is not None:
                return Verdict(False, "phase", problem)
        self.planner_id = identity
        if self.planner is None and len(publishers) > 1:
            note, level = (f"first plan, with {len(publishers)} publishers on body_plan "
                           f"({_names(publishers)}): its publisher "
                           f"{identity.node if identity else '(unknown)'} taken as the planner",
                           ERROR)
        elif self.planner is not None and not continues:
            guess = " (a restarted planner)" if gid is None else ""
            note, level = (_join(note, f"revision {revision} does not continue revision "
                                       f"{self.planner.revision}{guess}: reached without a "
                                       "step"), WARN)
        if direct and late:
            self.late_plans += 1
            note, level = (f"revision {revision} came {(self.last_ns - effective_ns) * 1e-6:.1f}"
                           f" ms (sim time) after it took effect ({self.late_plans} late so "
                           "far): used from now on", WARN)
        if self.mode == Mode.STOPPING and not continues:
            self.matches = False  # the planner is back once its references match this plan
        self.planner = new
        if self.heard_ns < 0 and self.heard_wall == 0.0:  # liveness counts from here
            self.heard_ns, self.heard_wall = self.last_ns, wall
        self.absent_since = None  # it is in the graph: its plan came
        if direct:
            self.active = new
        elif self.mode in (Mode.NONE, Mode.HOLD, Mode.TRACKING):
            self.following = False
            if self.active is None:  # the very first reference
                self.active, self.following, self.mode = new, True, Mode.TRACKING
            elif self.blend is None:
                self.mode = Mode.WAITING
        return Verdict(True, note=note, level=level)

    def heard(self, wall: float, reference: BodyReferenceSample | None = None,
              stamp_ns: int = 0) -> None:
        """A ``body_reference`` came at ``wall``; with its content while stopping (then
        it must agree with the planner's plan at ``stamp_ns`` for the planner to be back)."""
        if self.heard_wall > 0.0 and self.last_ns >= 0:  # the longest gap, while ticking
            self.max_gap = (max(self.max_gap[0], wall - self.heard_wall),
                            max(self.max_gap[1], (self.last_ns - max(self.heard_ns, 0)) * 1e-9))
        self.heard_ns, self.heard_wall, self.gap_warned = self.last_ns, wall, False
        if reference is not None and self.planner is not None:
            # body_reference carries no yaw acceleration: values only
            self.matches = agree(reference, self.planner.sample(stamp_ns), rates=False)

    @property
    def needs_reference_content(self) -> bool:
        """Whether :meth:`heard` wants the reference itself (only while stopping)."""
        return self.mode == Mode.STOPPING

    def graph(self, publishers: list[Endpoint], wall: float) -> tuple[int, Verdict] | None:
        """The publishers of ``body_plan`` now; (revision, verdict) of a plan kept for
        its publisher's name (see :meth:`offer`), once judged again."""
        self.publishers = publishers
        pid = self.planner_id
        if pid is None and len(publishers) == 1 and self.planner is not None:
            self.planner_id = pid = publishers[0]
        for p in publishers:
            if pid is not None and p.gid == pid.gid and not pid.node and p.node:
                self.planner_id = pid = p  # the graph knows the node's name now
        present = any(self._is_planner(p) for p in publishers)
        if present or pid is None:
            self.absent_since = None
        elif self.absent_since is None:
            self.absent_since = wall
        if self.deferred is not None:
            plan, origin_ns, revision, changed_from, since, gid = self.deferred
            self.deferred = None
            verdict = self.offer(plan, origin_ns, revision, changed_from, publishers, wall,
                                 gid=gid, final=wall - since > NAMING_TIME + self.timeout)
            if self.deferred is not None:  # still waiting
                self.deferred = self.deferred[:4] + (since, gid)
                return None
            return revision, verdict
        return None

    # -- the reference of a tick --------------------------------------------------------

    def silence(self, t_ns: int, wall: float) -> str | None:
        """Why the planner counts as silent at this tick, or None."""
        if self.planner is None or self.timeout <= 0.0:
            return None
        quiet_wall = wall - self.heard_wall
        quiet_sim = (t_ns - max(self.heard_ns, 0)) * 1e-9 if self.heard_ns >= 0 else t_ns * 1e-9
        if quiet_wall > self.timeout and quiet_sim > self.timeout:
            return (f"no body_reference for {quiet_wall:.2f} s (wall), {quiet_sim:.2f} s "
                    f"(sim); planner_timeout {self.timeout:g} s")
        if self.absent_since is not None and wall - self.absent_since > self.timeout:
            return (f"the planner {self._planner_name()} left the ROS graph "
                    f"{wall - self.absent_since:.2f} s ago")
        return None

    def reference(self, t_ns: int, wall: float) -> BodyReferenceSample | None:
        """The reference of the tick at ``t_ns`` (None: no reference yet)."""
        if self.active is None and self.blend is None:
            return None
        if self.last_ns < 0 and self.heard_ns < 0:
            self.heard_ns = t_ns  # sim time is counted from the first tick
        silent = self.silence(t_ns, wall)
        if (silent is None and not self.gap_warned and self.planner is not None
                and self.timeout > 0.0 and self.mode != Mode.STOPPING
                and min(wall - self.heard_wall, (t_ns - self.heard_ns) * 1e-9)
                > 0.5 * self.timeout):
            self.gap_warned = True
            self.events.append((WARN, (
                f"no body_reference for {wall - self.heard_wall:.2f} s (wall), "
                f"{(t_ns - self.heard_ns) * 1e-9:.2f} s (sim): half of planner_timeout "
                f"{self.timeout:g} s (a busy planner?)")))
        if silent is not None and self.mode != Mode.STOPPING:
            self._begin_stop(t_ns, silent)
        elif self.mode == Mode.STOPPING and silent is None:
            if self.matches:
                self.mode, self.following, self.back_note = Mode.WAITING, False, ""
                self.events.append((WARN, f"planner back (revision {self.planner.revision}):"
                                          " resuming without a step"))
            else:
                self.back_note = ("its body_reference is back but does not match its newest "
                                  f"body_plan (revision {self.planner.revision}): waiting "
                                  "for its plan")
        elif self.mode == Mode.STOPPING:
            self.back_note = ""
        if self.mode in (Mode.WAITING, Mode.RESUMING):
            sample = self._converge(t_ns)
        else:
            sample = self.active.sample(t_ns)
        self.last_ns, self.last_sample = t_ns, sample
        return sample

    def status(self) -> tuple[int, str]:
        """(level, text) of the reference for wbc/status and diagnostics."""
        level, parts = OK, []
        if len(self.publishers) > 1:
            level = ERROR
            parts.append(f"{len(self.publishers)} publishers on body_plan "
                         f"({_names(self.publishers)}): {self.crowd_rule}")
        if self.mode == Mode.STOPPING:
            level = ERROR
            parts.insert(0, f"controlled stop from t = {self.stop_start:.3f} s: "
                            f"{self.stop_reason}" + (f"; {self.back_note}" if self.back_note
                                                     else ""))
        elif self.mode in (Mode.RESUMING, Mode.WAITING):
            level = max(level, WARN)
            parts.insert(0, f"{self.mode.value}: revision "
                            f"{self.planner.revision if self.planner else 0}")
        return level, "; ".join(parts)

    # -- internals --------------------------------------------------------------------

    def _tracked_phase(self) -> Phase:
        return self.last_sample.phase if self.last_sample is not None else Phase.STANCE

    def _continues(self, new: TimedPlan, effective_ns: int) -> bool:
        old = self.planner
        if old is None or new.revision <= old.revision:
            return False
        at = (min(self.last_ns, effective_ns) if self.last_ns >= 0 else effective_ns) - 1000
        return agree(old.sample(at), new.sample(at))

    def _judge_sender(self, sender: Endpoint, revision: int, final: bool) -> Verdict | None:
        """By GID: None if ``sender`` may plan (the planner, the first publisher, or the
        planner restarted: a new endpoint of its node name while the old one is silent or
        gone); else a refusal, or a deferral (kind '') unless ``final``."""
        pid = self.planner_id
        if self.planner is None or pid is None or sender.gid == pid.gid:
            return None
        if not sender.node:
            if not final:
                return Verdict(False, "", f"revision {revision} from {sender.gid.hex()}, a "
                                          "publisher the ROS graph does not name yet: judged "
                                          "again once it does")
            return Verdict(False, "publisher", (
                f"revision {revision} from a publisher the ROS graph does not name "
                f"({sender.gid.hex()}), not the planner {self._planner_name()}"))
        if sender.node != pid.node:
            return Verdict(False, "publisher", (
                f"revision {revision} from {sender.node} ({sender.gid.hex()}), not the "
                f"robot's planner {self._planner_name()} ({pid.gid.hex()})"))
        old_speaks = (self.mode != Mode.STOPPING and self.absent_since is None
                      and any(p.gid == pid.gid for p in self.publishers))
        if not old_speaks:
            return None  # the planner restarted
        if not final:
            return Verdict(False, "", (
                f"revision {revision} from a second {sender.node} ({sender.gid.hex()}) while "
                f"the planner's endpoint ({pid.gid.hex()}) still speaks: judged again when "
                "it falls silent"))
        return Verdict(False, "publisher", (
            f"revision {revision} from a second {sender.node} ({sender.gid.hex()}): the "
            f"planner's endpoint ({pid.gid.hex()}) still speaks"))

    def _is_planner(self, p: Endpoint) -> bool:
        pid = self.planner_id
        return pid is not None and (p.gid == pid.gid or (bool(p.node) and p.node == pid.node))

    def _planner_name(self) -> str:
        pid = self.planner_id
        return (pid.node or "(node not known yet)") if pid is not None else "(unknown)"

    def _begin_stop(self, t_ns: int, reason: str) -> None:
        if self.blend is not None or self.active is None:
            sample = self.last_sample
            start_ns = self.last_ns
            plan = TimedPlan(stop_tail(sample, start_ns * 1e-9, self.stop), 0, 0)
            start = start_ns * 1e-9
        else:
            stopped, start = stop_plan(self.active.plan, self.active.t(t_ns), self.stop)
            plan = TimedPlan(stopped, self.active.origin_ns, 0)
        self.active, self.blend, self.following = plan, None, False
        self.mode, self.stop_reason, self.stop_start, self.matches = (
            Mode.STOPPING, reason, start, False)
        self.stops += 1
        when = ("now" if start <= plan.t(t_ns) + 1e-9
                else f"at t = {start:.3f} s, after the jump under way")
        self.events.append((ERROR, f"planner silent: {reason}. Controlled stop {when}: "
                                   f"speed and yaw rate to 0, torso to "
                                   f"{self.stop.stand_height:g} m"))

    def _converge(self, t_ns: int) -> BodyReferenceSample:
        """WAITING / RESUMING: reach the planner's plan without a step."""
        target = self.planner.sample(t_ns)
        if self.blend is None:
            current = self.active.sample(t_ns)
            if agree(current, target):
                return self._arrive(target, "agrees with the tracked reference")
            if current.phase != Phase.STANCE:
                self.mode = Mode.WAITING
                return current  # the jump under way goes on
            start = self.last_sample if self.last_sample is not None else current
            self.blend = ReferenceBlend(start, self.last_ns if self.last_ns >= 0 else t_ns,
                                        self.stop)
            self.mode = Mode.RESUMING
            self.events.append((WARN, (
                f"blending into the planner's revision {self.planner.revision}: speed "
                f"{current.forward_speed:.3f} -> {target.forward_speed:.3f} m/s, height "
                f"{current.torso_height:.3f} -> {target.torso_height:.3f} m, yaw rate "
                f"{current.yaw_rate:.3f} -> {target.yaw_rate:.3f} rad/s")))
        sample = self.blend.step(t_ns, target)
        if self.blend.done:
            skipped = " (a jump of it came while blending: not flown)" if self.blend.skipped_jump else ""
            return self._arrive(sample, "blend done" + skipped)
        return sample

    def _arrive(self, sample: BodyReferenceSample, how: str) -> BodyReferenceSample:
        self.active, self.blend, self.following, self.mode = (
            self.planner, None, True, Mode.TRACKING)
        self.resumes += 1
        self.events.append((OK, f"tracking the planner's revision {self.planner.revision} "
                                f"({how})"))
        return sample


def _join(*parts: str) -> str:
    return "; ".join(p for p in parts if p)


def _names(endpoints: list[Endpoint]) -> str:
    return ", ".join(p.node or "(node not known yet)" for p in endpoints)
