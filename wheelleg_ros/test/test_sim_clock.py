"""sim_clock.py: the /clock check (pure) and the SimClock that replaces rclpy's
TimeSource subscription on a node (over DDS, in this process)."""

from __future__ import annotations

import time

import pytest

from wheelleg_common.input_faults import InputFaults
from wheelleg_common.clock_guard import ClockGate, SimClockConfig

S = 1_000_000_000


def gate(max_jump: float = 1.0, resync_count: int = 3) -> ClockGate:
    return ClockGate(SimClockConfig(max_jump=max_jump, resync_count=resync_count))


def running(g: ClockGate, sec: int) -> ClockGate:
    """``g`` with its clock walked from 0 to ``sec`` in steps of max_jump (1 s)."""
    for k in range(sec + 1):
        assert g.check(k, 0).accepted
    return g


def test_config_is_checked():
    with pytest.raises(ValueError, match="max_clock_jump"):
        SimClockConfig(max_jump=0.0, resync_count=1)
    with pytest.raises(ValueError, match="clock_resync_count"):
        SimClockConfig(max_jump=1.0, resync_count=0)


def test_first_clock_then_steps_within_max_jump_are_accepted():
    g = gate()
    first = g.check(0, 0)
    assert first.accepted and first.new and first.t_ns == 0
    repeat = g.check(0, 0)
    assert repeat.accepted and not repeat.new  # a lockstep simulator repeats its start
    assert g.check(0, 2_000_000).new
    assert g.check(1, 2_000_000).new  # exactly max_jump ahead
    assert g.last_ns == S + 2_000_000


def test_malformed_stamps_are_refused_and_change_nothing():
    g = running(gate(), 5)
    for sec, nanosec in ((-1, 0), (0, S), (-2**31, 0)):
        verdict = g.check(sec, nanosec)
        assert not verdict.accepted and verdict.kind == "stamp", verdict
    assert g.last_ns == 5 * S
    assert "negative" in g.check(-1, 0).reason


def test_a_jump_ahead_is_refused_and_the_real_clock_goes_on():
    g = running(gate(), 5)
    verdict = g.check(1_000_000_000, 0)
    assert not verdict.accepted and verdict.kind == "jump"
    assert "max_clock_jump 1 s" in verdict.reason and "ahead of the last" in verdict.reason
    assert g.check(5, 10_000_000).new  # the simulator's next tick
    assert g.last_ns == 5 * S + 10_000_000


def test_a_step_back_is_refused():
    g = running(gate(), 5)
    verdict = g.check(0, 0)
    assert not verdict.accepted and verdict.kind == "backward"
    assert "before the last accepted" in verdict.reason
    assert g.check(5, 10_000_000).new


def test_a_timeline_of_its_own_is_followed_after_resync_count_ticks():
    """A restarted simulator (back to 0) is followed on its third tick (resync_count 3);
    the first two are refused as backward."""
    g = running(gate(resync_count=3), 5)
    assert g.check(0, 0).kind == "backward"
    assert g.check(0, 10_000_000).kind == "backward"
    verdict = g.check(0, 20_000_000)
    assert verdict.accepted and verdict.new and verdict.resynced
    assert "after 3 consecutive ticks" in verdict.reason
    assert g.last_ns == 20_000_000
    assert g.check(0, 30_000_000).new and not g.check(0, 40_000_000).resynced


def test_first_clock_must_be_the_start_of_sim_time_or_confirmed():
    """A first clock within max_jump of 0 is accepted at once (a simulator starting); a
    stranger's 1e9 s first is refused and the real clock then accepted; a graph already
    running (first clock 5 s) is followed on its resync_count-th tick, not a resync."""
    g = gate(resync_count=3)
    verdict = g.check(1_000_000_000, 0)
    assert not verdict.accepted and verdict.kind == "jump"
    assert "not the start of sim time" in verdict.reason
    assert g.check(0, 0).new and g.last_ns == 0
    g = gate(resync_count=3)
    assert not g.check(5, 0).accepted and not g.check(5, 10_000_000).accepted
    verdict = g.check(5, 20_000_000)
    assert verdict.accepted and verdict.new and not verdict.resynced
    assert "first clock 5.020 s" in verdict.reason


def test_a_restarted_lockstep_simulator_is_followed_on_its_republished_start():
    """A lockstep simulator restarted at 0 republishes its start state (the same stamp)
    until a controller answers: at the start of sim time repeats count towards the
    resync, elsewhere they do not."""
    g = running(gate(resync_count=3), 5)
    assert not g.check(0, 0).accepted and not g.check(0, 0).accepted
    verdict = g.check(0, 0)
    assert verdict.resynced and g.last_ns == 0


def test_one_stamp_repeated_or_interleaved_strays_never_move_the_clock():
    g = running(gate(resync_count=3), 5)
    for _ in range(10):  # ros2 topic pub -r 10 /clock "{clock: {sec: 1000000000}}"
        assert not g.check(1_000_000_000, 0).accepted
    t = 5 * S
    for k in range(10):  # a moving stray timeline interleaved with the real one
        assert not g.check(1_000_000_000 + k, 0).accepted
        t += 10_000_000
        assert g.check(t // S, t % S).new
    assert g.last_ns == t


# -- SimClock on a node over DDS -------------------------------------------------------


@pytest.mark.dds
@pytest.mark.parametrize("executor_type", ["events", "single_threaded"])
def test_sim_clock_drives_the_node_clock_and_survives_bad_clocks(ros_domain, ros_client,
                                                                 executor_type):
    """With use_sim_time true, the node keeps one /clock subscription (SimClock's, not
    rclpy's TimeSource's), its clock and sim-time timers follow /clock (with the nodes'
    EventsExecutor and the default one), a negative and a 1e9 s /clock are refused and
    counted, the node spins on; use_sim_time cannot change."""
    import rclpy
    from builtin_interfaces.msg import Time as TimeMsg
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.experimental import EventsExecutor
    from rclpy.parameter import Parameter
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.time_source import TimeSource
    from rosgraph_msgs.msg import Clock

    from wheelleg_ros.sim_clock import SimClock

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("sim_clock_test", context=context, parameter_overrides=[
        Parameter("use_sim_time", value=True)])
    executor = (EventsExecutor if executor_type == "events" else SingleThreadedExecutor)(
        context=context)
    executor.add_node(node)
    try:
        faults = InputFaults()
        times: list[int] = []
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        resyncs: list[tuple[int, int]] = []
        clock = SimClock(node, SimClockConfig(max_jump=1.0, resync_count=3), faults,
                         on_time=times.append, qos=reliable,
                         on_resync=lambda old, new: resyncs.append((old, new)))
        assert clock.enabled
        subs = [s for s in node.subscriptions if s.topic_name == "/clock"]
        assert len(subs) == 1 and subs[0] is clock.subscription
        assert not isinstance(getattr(subs[0].callback, "__self__", None), TimeSource)
        fired: list[int] = []
        node.create_timer(0.01, lambda: fired.append(node.get_clock().now().nanoseconds))

        pub = ros_client.node.create_publisher(Clock, "/clock", reliable)

        def spin_until(condition, what: str, timeout: float = 10.0) -> None:
            deadline = time.monotonic() + timeout
            while not condition():
                assert time.monotonic() < deadline, f"timed out waiting for {what}"
                ros_client.executor.spin_once(timeout_sec=0.005)
                executor.spin_once(timeout_sec=0.005)

        def send(sec: int, nanosec: int = 0) -> None:
            pub.publish(Clock(clock=TimeMsg(sec=sec, nanosec=nanosec)))

        spin_until(lambda: pub.get_subscription_count() > 0, "the /clock match")
        send(1)
        spin_until(lambda: node.get_clock().now().nanoseconds == S, "the clock at 1 s")
        send(-1)
        send(1_000_000_000)
        send(1, 20_000_000)
        spin_until(lambda: times and times[-1] == S + 20_000_000, "the clock at 1.02 s")
        assert node.get_clock().now().nanoseconds == S + 20_000_000
        assert times == [S, S + 20_000_000]
        assert faults.totals() == {"/clock jump": 1, "/clock stamp": 1}
        spin_until(lambda: fired, "a sim-time timer")
        send(1, 20_000_000)  # a repeat goes to on_time too (a lockstep start state)
        spin_until(lambda: len(times) == 3, "the repeated tick")
        for k in (1, 2, 3):  # a restarted simulator: followed on its third tick
            send(0, k * 10_000_000)
        spin_until(lambda: resyncs, "the resync")
        assert resyncs == [(S + 20_000_000, 30_000_000)] and times[-1] == 30_000_000
        assert node.get_clock().now().nanoseconds == 30_000_000
        assert faults.totals()["/clock backward"] == 2
        result = node.set_parameters([Parameter("use_sim_time", value=False)])[0]
        assert not result.successful and "read at start" in result.reason
        assert node.get_parameter("use_sim_time").value is True
        assert [s for s in node.subscriptions if s.topic_name == "/clock"] == subs
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


@pytest.mark.dds
def test_sim_clock_without_sim_time_subscribes_nothing(ros_domain):
    import rclpy
    from rclpy.parameter import Parameter

    from wheelleg_ros.sim_clock import SimClock

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("wall_clock_test", context=context)
    try:
        clock = SimClock(node, SimClockConfig(max_jump=1.0, resync_count=3), InputFaults())
        assert not clock.enabled and clock.subscription is None
        assert not [s for s in node.subscriptions if s.topic_name == "/clock"]
        reader = SimClock(node, SimClockConfig(max_jump=1.0, resync_count=3), InputFaults(),
                          read_without_sim_time=True)
        assert not reader.enabled
        assert [s for s in node.subscriptions if s.topic_name == "/clock"] == [
            reader.subscription]
        node.destroy_subscription(reader.subscription)
        result = node.set_parameters([Parameter("use_sim_time", value=True)])[0]
        assert not result.successful  # rclpy's TimeSource would subscribe /clock again
        assert not [s for s in node.subscriptions if s.topic_name == "/clock"]
        assert not node.get_clock().ros_time_is_active
    finally:
        node.destroy_node()
        context.try_shutdown()
