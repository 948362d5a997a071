"""The lockstep peers (no rclpy): the nodes besides the commander whose outputs a run
depends on, and how far sim time may run ahead of them.

A peer (the planner, the scenario player) publishes ``lockstep_progress`` in its robot's
namespace: the sim time it has processed up to, every input of that time handled and
every output it caused published (the contract: :mod:`wheelleg_common.lockstep`). The simulator
steps to sim time t only while every awaited peer has reported at least t - ``lag``, so
that what a peer sends at a sim time (a jump command sent ``lead_time`` ahead, the plan
of that jump) is in the graph before sim time passes the point it is due at, whatever
the load on the machine: a lockstep run is the same run on a busy machine as on an idle
one. A peer that keeps up (at ``lag``, 5 /clock periods) never holds the world, so the
per-period path stays simulator <-> controller.

A peer is awaited while its publisher is in the ROS graph (or it was heard since the
last look at the graph, which discovery may lag) and until it says it is done; a peer
named in ``lockstep_peers`` also before the graph shows it, until its first report
(sim time does not start before: discovery of a new node can take seconds). One that
holds the world for ``lockstep_timeout`` (hung: alive in the graph, not answering; killed,
until DDS notices) is silent: it holds nothing until it is heard again. Times: sim time
in ns, wall time in s (monotonic), passed in.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from wheelleg_common.lockstep import DONE_SEC


@dataclass
class Peer:
    """One peer: its node's fully qualified name, the robot (index) on whose
    ``lockstep_progress`` it reports, the latest sim time it reported [ns] (None: none
    yet)."""

    name: str
    robot: int
    progress_ns: int | None = None
    in_graph: bool = False  # its publisher was in the graph at the last look
    heard: bool = False  # it reported since the last look at the graph
    silent: bool = False  # it held the world for lockstep_timeout; until heard again
    done: bool = False  # it said it is done
    expected: bool = False  # named in lockstep_peers: awaited until its first report

    @property
    def awaited(self) -> bool:
        """The world waits for it when it lags."""
        return ((self.in_graph or self.heard or (self.expected and self.progress_ns is None))
                and not self.silent and not self.done)

    def progress_text(self) -> str:
        """'1.230 s', 'done' or 'none yet'."""
        if self.done:
            return "done"
        return "none yet" if self.progress_ns is None else f"{self.progress_ns * 1e-9:.3f} s"


class PeerBarrier:
    """The peers of a simulator's robots and the sim time they let it step to.

    ``lag_ns``: how far sim time may run ahead of a peer's progress [ns]."""

    def __init__(self, lag_ns: int) -> None:
        if lag_ns < 0:
            raise ValueError(f"the peers' lag must be >= 0, got {lag_ns} ns")
        self.lag_ns = lag_ns
        self.peers: dict[tuple[int, str], Peer] = {}
        self.waits = 0  # steps the peers held back
        self.wait_max = 0.0  # the longest of those waits [s wall]

    def _peer(self, robot: int, name: str) -> Peer:
        key = (robot, name)
        if key not in self.peers:
            self.peers[key] = Peer(name, robot)
        return self.peers[key]

    def expect(self, robot: int, name: str) -> None:
        """``name`` (fully qualified) is awaited on robot ``robot`` until it reports,
        whether the graph shows it yet or not."""
        self._peer(robot, name).expected = True

    def heard(self, robot: int, name: str, stamp_sec: int, stamp_nanosec: int) -> Peer:
        """``name`` reported progress (a stamp) on robot ``robot``'s topic."""
        peer = self._peer(robot, name)
        peer.heard, peer.silent = True, False
        if stamp_sec >= DONE_SEC:
            peer.done = True
        else:
            peer.done = False
            peer.progress_ns = stamp_sec * 1_000_000_000 + stamp_nanosec
        return peer

    def graph_seen(self, robot: int, names: Iterable[str]) -> list[Peer]:
        """The nodes publishing robot ``robot``'s progress topic now; the peers new to
        the graph."""
        names = {n for n in names if "_NODE_NAME_UNKNOWN_" not in n}  # not discovered yet
        new = [name for name in names if (robot, name) not in self.peers]
        for (r, name), peer in self.peers.items():
            if r == robot:
                peer.in_graph, peer.heard = name in names, False
        for name in new:
            self._peer(robot, name).in_graph = True
        return [self.peers[(robot, name)] for name in new]

    def holding(self, step_to_ns: int) -> list[Peer]:
        """The awaited peers that do not let sim time step to ``step_to_ns`` [ns] (one
        that has reported nothing yet counts as at sim time 0)."""
        need = step_to_ns - self.lag_ns
        return [p for p in self.peers.values() if p.awaited
                and (p.progress_ns if p.progress_ns is not None else 0) < need]

    def unreported(self) -> list[Peer]:
        """The awaited peers that have reported nothing yet."""
        return [p for p in self.peers.values() if p.awaited and p.progress_ns is None]

    def waited(self, seconds: float) -> None:
        """A step was held ``seconds`` [s wall] by the peers."""
        self.waits += 1
        self.wait_max = max(self.wait_max, seconds)

    def of_robot(self, robot: int) -> list[Peer]:
        """The peers reporting on robot ``robot``'s topic, by name."""
        return sorted((p for p in self.peers.values() if p.robot == robot),
                      key=lambda p: p.name)

    def describe(self, robot: int) -> str:
        """'/planner 1.230 s, /scenario done' (the awaited ones), or 'none'."""
        peers = [p for p in self.of_robot(robot) if p.awaited or p.done]
        return ", ".join(f"{p.name} {p.progress_text()}" for p in peers) or "none"

