"""What happens to the robot during a battery run: the events of a case's script
(speed commands, jumps, pushes, payloads, each at a time [s] of sim time) and the
:class:`Schedule` that says which are due when. Applying them to a loop is the
player's job (:mod:`.player`)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Sequence, Union

#: Time between the settled speed and a scripted disturbance or jump [s].
SETTLE = 0.5
#: Two times closer than this are the same tick [s].
_TIME_EPS = 1e-12


@dataclass(frozen=True)
class Velocity:
    """cmd_vel at t [s]: forward speed [m/s], yaw rate [rad/s]."""

    t: float
    speed: float
    yaw_rate: float = 0.0


@dataclass(frozen=True)
class Jump:
    """A jump at once at t [s], wheel clearance H_pt = ``height`` [m]."""

    t: float
    height: float


@dataclass(frozen=True)
class BoxJump:
    """At t [s], a jump timed by the planner (has_distance) over box ``box`` of the world
    (SimConfig.obstacle_*): its top and depth as they are, the distance from the wheels'
    contact points (below the axles, ground truth at t) to its near edge."""

    t: float
    box: int = 0


@dataclass(frozen=True)
class Push:
    """A force [N] (world frame) on the torso CoM from t [s] for ``duration`` [s]. With
    ``after_touchdown`` = j > 0, t counts from the planned touchdown of the run's j-th
    accepted jump."""

    t: float
    force: tuple[float, float, float]
    duration: float
    after_touchdown: int = 0


@dataclass(frozen=True)
class Payload:
    """From t [s] on, a payload of ``mass`` [kg] at ``offset`` [m] (torso frame, from the
    torso CoM) that the controller is not told of (SimWorld.set_payload)."""

    t: float
    mass: float
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


Event = Union[Velocity, Jump, BoxJump, Push, Payload]


def _anchored(event: Event) -> bool:
    """A push timed from a touchdown (its time is not known before the jump's plan)."""
    return isinstance(event, Push) and event.after_touchdown > 0


class Schedule:
    """The events of a script in time order. Events with a time are due from that time
    on; a push anchored to the j-th accepted jump (``after_touchdown`` = j) joins them
    when that jump is accepted (:meth:`jump_accepted`), at its planned touchdown + t.
    Also keeps the end of the running push [s]."""

    def __init__(self, script: Sequence[Event]) -> None:
        self._pending: list[Event] = sorted((e for e in script if not _anchored(e)),
                                            key=lambda e: e.t)
        self._anchored: list[Push] = [e for e in script if isinstance(e, Push) and _anchored(e)]
        self._push_end = math.inf

    def next_due(self, t: float) -> Event | None:
        """The earliest pending event due at sim time ``t`` [s] (removed from the
        schedule), or None."""
        if self._pending and self._pending[0].t <= t + _TIME_EPS:
            return self._pending.pop(0)
        return None

    def jump_accepted(self, accepted: int, touchdown: float) -> None:
        """The run's ``accepted``-th jump was accepted with its planned touchdown at
        ``touchdown`` [s]: the pushes anchored to it become due at touchdown + their t."""
        for push in [p for p in self._anchored if p.after_touchdown == accepted]:
            self._anchored.remove(push)
            self._pending.append(dataclasses.replace(push, t=touchdown + push.t,
                                                     after_touchdown=0))
        self._pending.sort(key=lambda e: e.t)

    def push_started(self, t: float, duration: float) -> None:
        """A push began at ``t`` [s] for ``duration`` [s]."""
        self._push_end = t + duration

    def push_over(self, t: float) -> bool:
        """True (once) at the first sim time ``t`` [s] at or after the running push's end:
        its force is to be removed."""
        if t >= self._push_end - _TIME_EPS:
            self._push_end = math.inf
            return True
        return False

    @property
    def waiting(self) -> tuple[Push, ...]:
        """The anchored pushes whose jump has not been accepted yet."""
        return tuple(self._anchored)
