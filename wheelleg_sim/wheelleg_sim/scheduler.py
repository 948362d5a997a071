"""When the simulator steps (no rclpy): the start of sim time, lockstep and free-running,
and when /clock goes out.

The node's main loop asks :meth:`Scheduler.next` with the wall time now [s, monotonic]
and carries out the answer: :class:`Wait` (take commands until ``until``, after giving
the start state again to the robots in ``republish``) or :class:`Step` (step the world
one control period, each robot on its :meth:`CommandIntake.period_command`), and first
logs its ``notices``. Sim time is counted here in control periods (exact, in ns).

Start (both modes): sim time starts once every robot has sent a valid command; until
then the start state is republished every ``start_state_period`` to the robots that
have not (a robot that has answered gets no second copy: its answer would be stale).
In lockstep, sim time also waits for every lockstep peer in the graph to have reported
(the scenario player does once it is ready: its first commands are then out), /clock
alone republished meanwhile; a WARN names them after :data:`STALL_REPORT`.


Lockstep: the world steps when every robot has answered the current state and no
lockstep peer (the planner, the scenario player: :mod:`wheelleg_sim.lockstep_peers`)
lags more than ``peer_lag`` behind the sim time of the step, and, with
``real_time_factor`` > 0, not before its wall tick (paced: ticks of 1 / (control_rate x
real_time_factor), a late step caught up, a schedule more than :data:`MAX_BEHIND` behind
re-anchored; 0 = as fast as the answers come). The wait rests on the answers' arrival:
while a robot's commander is in the ROS graph (or was heard since the last graph check)
the world waits for it up to ``lockstep_timeout`` (a bound for a hung commander; a WARN
after :data:`STALL_REPORT`), and so for a peer. A commander that missed it is silent:
from then on, and while no commander is in the graph, the robot gets the held, then the
safe command and does not hold the world back, which then steps at real time
(``real_time_factor``, 1 if that is 0) if no robot answers, until it is heard again.

Free-running: one step per wall tick of 1 / (control_rate x real_time_factor), with
each robot's newest valid command; never faster to catch up: a tick missed by more than
a period is an overrun (counted for every robot) and the schedule is re-anchored.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from wheelleg_sim.command_intake import CommandIntake
from wheelleg_sim.lockstep_peers import Peer, PeerBarrier
from wheelleg_sim.sim_config import SimNodeConfig

#: Lockstep: a wait for an answer longer than this is a WARN on diagnostics [s wall].
STALL_REPORT = 1.0
#: Paced lockstep: a schedule further behind than this is re-anchored, not caught up
#: [s wall]: a hung commander or peer (waited for up to lockstep_timeout) gives no burst
#: of steps afterwards, while the machine's own stalls of a few hundred ms (measured on a
#: 2-core machine) are caught up, so that sim time keeps to the wall clock.
MAX_BEHIND = 0.5


@dataclass(frozen=True)
class Notice:
    """A WARN line about the robot with index ``robot``: log it and report diagnostics
    now; ``remember``: also keep it as the robot's latest problem."""

    robot: int
    text: str
    remember: bool


@dataclass(frozen=True)
class Wait:
    """Take commands until ``until`` [s, monotonic]; first give the start state again to
    the robots (indices) in ``republish`` (and /clock with it, or alone if ``clock``)."""

    until: float
    republish: tuple[int, ...] = ()
    notices: tuple[Notice, ...] = ()
    clock: bool = False


@dataclass(frozen=True)
class Step:
    """Step the world one control period."""

    notices: tuple[Notice, ...] = ()


Action = Wait | Step


class Scheduler:
    """Sim time and the start, common to both modes; :func:`make_scheduler` picks one.

    ``robots``: each robot's command intake, in the world's order. Call :meth:`begin`
    once the start state is out, then :meth:`next` in the loop; around each step
    :meth:`step_begins`, :meth:`step_ends` (before the new state is published) and
    :meth:`state_out` (after)."""

    def __init__(self, config: SimNodeConfig, robots: Sequence[CommandIntake],
                 peers: PeerBarrier | None = None) -> None:
        self.config = config
        self.robots = list(robots)
        self.peers = peers if peers is not None else PeerBarrier(config.peer_lag_ns)
        self.period_ns = config.period_ns
        self.clock_period_ns = config.clock_period_ns
        self.duration_ns = round(config.duration * 1e9)
        self.wall_period = config.wall_period
        self.step_index = 0  # control periods stepped so far
        self.started = False  # every robot sent a first valid command (sim time runs)
        self.state_wall = -math.inf  # the current state went out [s, monotonic]
        self._published = -math.inf  # the start state went out last [s, monotonic]

    @property
    def now_ns(self) -> int:
        """Sim time of the current state [ns] (exact, no float drift)."""
        return self.step_index * self.period_ns

    @property
    def done(self) -> bool:
        """True once sim time has reached ``duration`` (never with duration 0)."""
        return self.duration_ns > 0 and self.now_ns >= self.duration_ns

    def waiting_robots(self) -> list[int]:
        """The robots (indices) that have sent no valid command yet."""
        return [i for i, r in enumerate(self.robots) if not r.started]

    @property
    def clock_due(self) -> bool:
        """/clock goes out with the current state: every start state; else when sim time
        crosses a multiple of 1 / clock_rate (every period with clock_rate 0)."""
        cp = self.clock_period_ns
        if cp == 0 or self.step_index == 0:
            return True
        now = self.now_ns
        return now // cp != (now - self.period_ns) // cp

    @property
    def answers_since(self) -> float | None:
        """Lockstep, sim time running: when the current state went out, the wait for its
        answers began [s, monotonic]; None otherwise."""
        return self.state_wall if self.config.lockstep and self.started else None

    def begin(self, wall: float) -> None:
        """The start state went out at ``wall``."""
        self.state_wall = self._published = wall

    def next(self, wall: float) -> Action:
        """What to do now (``wall`` [s, monotonic])."""
        if not self.started:
            if not all(r.started for r in self.robots):
                period = self.config.start_state_period
                republish: tuple[int, ...] = ()
                if wall - self._published >= period:
                    republish, self._published = tuple(self.waiting_robots()), wall
                return Wait(self._published + period, republish)
            waiting = self._start_waits_for(wall)
            if waiting is not None:
                return waiting
            self.started = True
            self._start(wall)
        return self._next_running(wall)

    def _start_waits_for(self, wall: float) -> Wait | None:
        """Every robot has commanded: what else sim time waits for before it starts."""
        return None

    def step_begins(self, wall: float) -> None:
        """A step begins at ``wall`` (before the commands are taken)."""

    def step_ends(self) -> None:
        """The world stepped one period: sim time advances; answers are to the new state."""
        self.step_index += 1
        for r in self.robots:
            r.new_state()

    def state_out(self, wall: float) -> None:
        """The new state went out at ``wall``."""
        self.state_wall = wall

    def _start(self, wall: float) -> None:
        """Sim time starts (every robot has commanded)."""

    def _next_running(self, wall: float) -> Action:
        raise NotImplementedError


class LockstepScheduler(Scheduler):
    """Steps when every awaited robot has answered (see the module docstring)."""

    def __init__(self, config: SimNodeConfig, robots: Sequence[CommandIntake],
                 peers: PeerBarrier | None = None) -> None:
        super().__init__(config, robots, peers)
        self.timeout = config.lockstep_timeout
        self.idle_wall_period = config.idle_wall_period
        self._step_wall = -math.inf  # when the last step began [s, monotonic]
        self._next_tick = -math.inf  # paced: the next step's wall tick [s, monotonic]
        self._stall_reported: set[int] = set()  # robots whose wait was reported this step
        self._peer_stall_reported: set[str] = set()  # peers whose wait was reported
        self._peer_held = False  # the current step waited for a peer
        self._commanded_wall: float | None = None  # every robot had commanded [s]
        self._start_stall_reported = False

    def _due(self, robot: CommandIntake, wall: float) -> float:
        """When the unanswered ``robot`` lets the world step without its answer [s,
        monotonic]: after lockstep_timeout while it is awaited, else at real time."""
        if robot.awaited(wall):
            return self.state_wall + self.timeout
        return max(self._step_wall + self.idle_wall_period, self.state_wall)

    def _start(self, wall: float) -> None:
        self._next_tick = wall

    def _start_waits_for(self, wall: float) -> Wait | None:
        """The lockstep peers in the graph that have not reported yet: /clock goes out
        again every start_state_period (a peer ready once it has one), a WARN once
        after STALL_REPORT."""
        quiet = self.peers.unreported()
        if not quiet:
            return None
        if self._commanded_wall is None:
            self._commanded_wall = wall
        period = self.config.start_state_period
        clock = wall - self._published >= period
        if clock:
            self._published = wall
        notices = []
        if wall - self._commanded_wall >= STALL_REPORT and not self._start_stall_reported:
            self._start_stall_reported = True
            names = ", ".join(p.name for p in quiet)
            notices = [Notice(p.robot, f"sim time waits for the lockstep peer(s) {names} "
                                       "to report their progress (a scenario player "
                                       "reports once it is ready)", remember=False)
                       for p in quiet[:1]]
        return Wait(self._published + period, notices=tuple(notices), clock=clock)

    def _next_running(self, wall: float) -> Action:
        pending = [i for i, r in enumerate(self.robots) if not r.answered]
        if not pending:
            return self._after_answers(wall)
        due = max(self._due(self.robots[i], wall) for i in pending)
        if wall >= due:
            notices = []
            for i in pending:
                robot = self.robots[i]
                if robot.awaited(wall):
                    robot.silent = True
                    notices.append(Notice(i, self._timeout_text(robot), remember=True))
            return Step(tuple(notices))
        notices = []
        for i in pending:
            robot = self.robots[i]
            if (robot.awaited(wall) and i not in self._stall_reported
                    and wall - self.state_wall >= STALL_REPORT):
                self._stall_reported.add(i)
                notices.append(Notice(i, self._stall_text(robot, wall), remember=False))
        return Wait(due, notices=tuple(notices))

    def _after_answers(self, wall: float) -> Action:
        """Every robot has answered: the peers, then the pace."""
        holding = self.peers.holding(self.now_ns + self.period_ns)
        if holding:
            waited = wall - self.state_wall
            if waited >= self.timeout:
                notices = []
                for peer in holding:
                    peer.silent = True
                    notices.append(Notice(peer.robot, self._peer_timeout_text(peer),
                                          remember=True))
                return Step(tuple(notices))
            notices = []
            for peer in holding:
                if waited >= STALL_REPORT and peer.name not in self._peer_stall_reported:
                    self._peer_stall_reported.add(peer.name)
                    notices.append(Notice(peer.robot, self._peer_stall_text(peer, waited),
                                          remember=False))
            self._peer_held = True
            return Wait(self.state_wall + self.timeout, notices=tuple(notices))
        if wall < self._next_tick:
            return Wait(self._next_tick)
        return Step()

    def step_begins(self, wall: float) -> None:
        """The answers' waits end (the start state's wait, start-up, is not counted);
        paced, the next wall tick."""
        self._step_wall = wall
        for r in self.robots:
            if r.answered and self.step_index > 0:
                r.answer_wait_max = max(r.answer_wait_max, wall - self.state_wall)
        if self._peer_held:
            self.peers.waited(wall - self.state_wall)
            self._peer_held = False
        self._stall_reported.clear()
        self._peer_stall_reported.clear()
        if self.wall_period > 0:
            if wall - self._next_tick > MAX_BEHIND:
                self._next_tick = wall
            self._next_tick += self.wall_period

    def _peer_timeout_text(self, peer: Peer) -> str:
        return (f"lockstep peer {peer.name} reported no progress past "
                f"{peer.progress_text()} for {self.timeout:g} s at t = "
                f"{self.now_ns * 1e-9:.3f} s (in the graph): stepping without it until it "
                "reports again")

    def _peer_stall_text(self, peer: Peer, waited: float) -> str:
        return (f"lockstep: waiting {waited:.1f} s at t = {self.now_ns * 1e-9:.3f} s for "
                f"the peer {peer.name} (progress {peer.progress_text()}; time-out "
                f"{self.timeout:g} s)")

    def _timeout_text(self, robot: CommandIntake) -> str:
        return (f"no joint command for {self.timeout:g} s at t = {self.now_ns * 1e-9:.3f} s "
                f"from the commander {robot.commander.commander_label} (in the graph): "
                "stepping with the held or safe command at real time until it answers")

    def _stall_text(self, robot: CommandIntake, wall: float) -> str:
        return (f"lockstep: waiting {wall - self.state_wall:.1f} s for the answer to t = "
                f"{self.now_ns * 1e-9:.3f} s (the commander "
                f"{robot.commander.commander_label} is in the graph; time-out "
                f"{self.timeout:g} s)")


class FreeRunScheduler(Scheduler):
    """Steps on the wall clock's ticks (see the module docstring)."""

    def __init__(self, config: SimNodeConfig, robots: Sequence[CommandIntake],
                 peers: PeerBarrier | None = None) -> None:
        super().__init__(config, robots, peers)
        self._next_tick = math.inf  # the next step's wall time [s, monotonic]

    def _start(self, wall: float) -> None:
        self._next_tick = wall  # the first commands answer the start state: step

    def _next_running(self, wall: float) -> Action:
        if wall < self._next_tick:
            return Wait(self._next_tick)
        if wall - self._next_tick > self.wall_period:  # the simulator itself is late
            for r in self.robots:
                r.monitor.overrun()
            self._next_tick = wall
        self._next_tick += self.wall_period
        return Step()


def make_scheduler(config: SimNodeConfig, robots: Sequence[CommandIntake],
                   peers: PeerBarrier | None = None) -> Scheduler:
    """The scheduler of ``config``'s mode (lockstep or free-running) for ``robots`` (and,
    lockstep, the ``peers``)."""
    return (LockstepScheduler if config.lockstep else FreeRunScheduler)(config, robots, peers)
