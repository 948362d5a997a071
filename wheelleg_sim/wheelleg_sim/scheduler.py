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

Lockstep: the world steps when every robot has answered the current state. The wait
rests on the answers' arrival: while a robot's commander is in the ROS graph (or was
heard since the last graph check) the world waits for it up to ``lockstep_timeout``
(a bound for a hung commander; a WARN after :data:`STALL_REPORT`). A commander that
missed it is silent: from then on, and while no commander is in the graph, the robot
gets the held, then the safe command and does not hold the world back, which then
steps at real time (``real_time_factor``) if no robot answers, until it is heard again.

Free-running: one step per wall tick of 1 / (control_rate x real_time_factor), with
each robot's newest valid command; never faster to catch up: a tick missed by more than
a period is an overrun (counted for every robot) and the schedule is re-anchored.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from wheelleg_sim.command_intake import CommandIntake
from wheelleg_sim.sim_config import SimNodeConfig

#: Lockstep: a wait for an answer longer than this is a WARN on diagnostics [s wall].
STALL_REPORT = 1.0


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
    the robots (indices) in ``republish``."""

    until: float
    republish: tuple[int, ...] = ()
    notices: tuple[Notice, ...] = ()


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

    def __init__(self, config: SimNodeConfig, robots: Sequence[CommandIntake]) -> None:
        self.config = config
        self.robots = list(robots)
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
            self.started = True
            self._start(wall)
        return self._next_running(wall)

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

    def __init__(self, config: SimNodeConfig, robots: Sequence[CommandIntake]) -> None:
        super().__init__(config, robots)
        self.timeout = config.lockstep_timeout
        self._step_wall = -math.inf  # when the last step began [s, monotonic]
        self._stall_reported: set[int] = set()  # robots whose wait was reported this step

    def _due(self, robot: CommandIntake, wall: float) -> float:
        """When the unanswered ``robot`` lets the world step without its answer [s,
        monotonic]: after lockstep_timeout while it is awaited, else at real time."""
        if robot.awaited(wall):
            return self.state_wall + self.timeout
        return max(self._step_wall + self.wall_period, self.state_wall)

    def _next_running(self, wall: float) -> Action:
        pending = [i for i, r in enumerate(self.robots) if not r.answered]
        if not pending:
            return Step()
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

    def step_begins(self, wall: float) -> None:
        """The answers' waits end (the start state's wait, start-up, is not counted)."""
        self._step_wall = wall
        for r in self.robots:
            if r.answered and self.step_index > 0:
                r.answer_wait_max = max(r.answer_wait_max, wall - self.state_wall)
        self._stall_reported.clear()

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

    def __init__(self, config: SimNodeConfig, robots: Sequence[CommandIntake]) -> None:
        super().__init__(config, robots)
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


def make_scheduler(config: SimNodeConfig, robots: Sequence[CommandIntake]) -> Scheduler:
    """The scheduler of ``config``'s mode (lockstep or free-running) for ``robots``."""
    return (LockstepScheduler if config.lockstep else FreeRunScheduler)(config, robots)
