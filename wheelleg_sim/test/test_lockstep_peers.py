"""The lockstep peers (wheelleg_sim.lockstep_peers, no DDS): who is awaited, how far sim
time may run ahead of their progress."""

from __future__ import annotations

import pytest

from wheelleg_common.lockstep import DONE_SEC
from wheelleg_sim.lockstep_peers import PeerBarrier

LAG = 50_000_000  # [ns] 0.05 s


def test_a_peer_in_the_graph_holds_sim_time_beyond_its_progress_plus_the_lag():
    barrier = PeerBarrier(LAG)
    barrier.graph_seen(0, ["/planner"])
    assert barrier.holding(LAG) == [], "no report yet: sim time may still run the lag"
    assert [p.name for p in barrier.holding(LAG + 2_000_000)] == ["/planner"]
    barrier.heard(0, "/planner", 1, 0)
    assert barrier.holding(1_000_000_000 + LAG) == []
    assert [p.name for p in barrier.holding(1_000_000_000 + LAG + 1)] == ["/planner"]


def test_a_peer_heard_before_the_graph_shows_it_is_awaited():
    """Discovery may lag the first message: heard since the last look = awaited."""
    barrier = PeerBarrier(LAG)
    barrier.heard(0, "/scenario", 0, 500_000_000)
    assert barrier.holding(600_000_000) != []
    barrier.graph_seen(0, [])  # gone from the graph and not heard since: not awaited
    assert barrier.holding(600_000_000) == []


def test_done_silent_and_gone_peers_hold_nothing_and_a_silent_one_heard_again_does():
    barrier = PeerBarrier(LAG)
    barrier.graph_seen(0, ["/planner", "/scenario"])
    barrier.heard(0, "/scenario", DONE_SEC, 0)
    assert [p.name for p in barrier.holding(10**9)] == ["/planner"], "done: not awaited"
    assert barrier.describe(0) == "/planner none yet, /scenario done"
    (planner,) = barrier.holding(10**9)
    planner.silent = True
    assert barrier.holding(10**9) == []
    barrier.heard(0, "/planner", 0, 100_000_000)
    assert barrier.holding(10**9) != [], "heard again: awaited again"


def test_peers_of_each_robot_are_kept_apart():
    """Two robots' planners of the same name (in their namespaces) are two peers."""
    barrier = PeerBarrier(LAG)
    barrier.graph_seen(0, ["/robot1/planner"])
    barrier.graph_seen(1, ["/robot2/planner"])
    barrier.heard(0, "/robot1/planner", 2, 0)
    held = barrier.holding(2 * 10**9)
    assert [(p.robot, p.name) for p in held] == [(1, "/robot2/planner")]
    barrier.graph_seen(1, [])  # robot 2's look at the graph does not touch robot 1's
    assert barrier.holding(2 * 10**9) == []
    assert barrier.of_robot(0)[0].in_graph


def test_a_negative_lag_is_refused():
    with pytest.raises(ValueError, match="lag"):
        PeerBarrier(-1)


def test_an_expected_peer_is_awaited_before_the_graph_shows_it_until_it_reports():
    barrier = PeerBarrier(LAG)
    barrier.expect(0, "/scenario")
    assert [p.name for p in barrier.unreported()] == ["/scenario"]
    barrier.graph_seen(0, [])  # not in the graph yet (discovery): still awaited
    assert [p.name for p in barrier.unreported()] == ["/scenario"]
    barrier.heard(0, "/scenario", 0, 0)
    assert barrier.unreported() == []
    barrier.graph_seen(0, [])  # it left the graph after reporting: no longer awaited
    assert barrier.holding(10**9) == []
