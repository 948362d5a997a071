"""How the simulator's main loop spends a wait for commands (no rclpy): when it looks at
the publishers of each robot's joint_commands and of /clock, when it serves the node's
parameter services, and how long one wait on the commands lasts (at most
:data:`MAX_WAIT`, so that signals, the graph checks, diagnostics and the services get
their turn). Times: wall time [s, monotonic], passed in."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from wheelleg_sim.command_intake import CommandIntake

#: The longest single wait on the commands [s wall].
MAX_WAIT = 0.1
#: Serve the parameter services this often [s wall].
SERVICE_PERIOD = 0.1


@dataclass(frozen=True)
class Chores:
    """What to do before a wait: look at the publishers of the robots (indices) in
    ``graph``, at /clock's (``clocks``), serve the parameter services (``service``)."""

    graph: tuple[int, ...]
    clocks: bool
    service: bool


class InputPacer:
    """The chores of each wait and its length; ``graph_check_period`` [s wall] between
    two looks at /clock's publishers (each robot keeps its own graph check time,
    :meth:`CommandIntake.graph_check_due`)."""

    def __init__(self, graph_check_period: float) -> None:
        self.graph_check_period = graph_check_period
        self._next_clock_check = -math.inf
        self._next_service = -math.inf

    def chores(self, wall: float, robots: Sequence[CommandIntake], serve: bool) -> Chores:
        """The chores due at ``wall``; ``serve``: the node has services to serve."""
        graph = tuple(i for i, r in enumerate(robots) if r.graph_check_due(wall))
        clocks = wall >= self._next_clock_check
        if clocks:
            self._next_clock_check = wall + self.graph_check_period
        service = serve and wall >= self._next_service
        if service:
            self._next_service = wall + SERVICE_PERIOD
        return Chores(graph, clocks, service)

    @staticmethod
    def timeout(wall: float, until: float, robots: Sequence[CommandIntake]) -> float:
        """How long to wait on the commands from ``wall`` [s]: until ``until``, at most
        MAX_WAIT, and not beyond the next graph check (<= 0: do not wait)."""
        next_check = min(r.next_graph_check for r in robots)
        return min(until - wall, MAX_WAIT, next_check - wall)
