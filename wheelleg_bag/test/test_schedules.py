"""The recorder's loop schedule and the player's (replay timer, re-simulation, topics
to play), without DDS and without waiting: the clocks are the test's."""

from __future__ import annotations

import pytest

from wheelleg_bag.playback import (PlayerConfig, ReplayTimer, ResimSchedule, SimTimeline,
                                   bag_timeline, topics_to_play)
from wheelleg_bag.recorder_schedule import Due, RecorderSchedule, drain_after_stop
from wheelleg_bag.dict_bag import stamp, write_bag
from wheelleg_bag.reader import Bag


def test_recorder_tasks_due_a_period_after_they_ran():
    """Discovery in the first round, then every discovery period; the flush and the news
    a period after the start, then a period after the round that ran them."""
    schedule = RecorderSchedule(10.0, discovery_period=0.2, flush_period=0.5,
                                report_period=1.0)
    assert schedule.due(10.0) == Due(True, False, False)
    assert schedule.due(10.1) == Due(False, False, False)
    assert schedule.due(10.25) == Due(True, False, False)
    assert schedule.due(10.5) == Due(True, True, False)
    assert schedule.due(10.6) == Due(False, False, False)
    assert schedule.due(11.0) == Due(True, True, True)
    assert schedule.due(11.6) == Due(True, True, False)


def test_drain_after_stop_until_quiet_or_the_limit():
    now = [0.0]
    takes = iter([5, 3, 0, 2, 0, 0, 7])
    slept = []

    def sleep(s: float) -> None:
        slept.append(s)
        now[0] += s

    drain_after_stop(lambda: next(takes), clock=lambda: now[0], sleep=sleep)
    assert slept == [0.05, 0.05], "nothing taken twice, 0.05 s apart: done"
    assert next(takes) == 7
    now[0] = 0.0
    calls = []

    def busy() -> int:
        calls.append(1)
        now[0] += 0.3
        return 1

    drain_after_stop(busy, clock=lambda: now[0], sleep=sleep)
    assert len(calls) == 4, "at most 1 s"


def test_replay_timer_keeps_the_spacing_over_the_rate():
    """A message is due (log time - first) / rate after the start; the player sleeps
    until then, at most 0.05 s at a time."""
    timer = ReplayTimer(100.0, rate=2.0, clock_hz=0.0)
    first = timer.step(100.0, 5_000_000_000)
    assert first.send and first.clock_ns is None
    step = timer.step(100.0, 5_200_000_000)  # due 0.1 s after the start
    assert not step.send and step.sleep == pytest.approx(0.05)
    step = timer.step(100.07, 5_200_000_000)
    assert not step.send and step.sleep == pytest.approx(0.03)
    assert timer.step(100.1, 5_200_000_000).send


def test_replay_timer_clock_from_bag_time_never_past_the_next_message():
    timer = ReplayTimer(0.0, rate=1.0, clock_hz=100.0)
    step = timer.step(0.0, 1_000_000_000)
    assert step.clock_ns == 1_000_000_000 and step.send
    step = timer.step(0.004, 1_050_000_000)
    assert step.clock_ns is None and step.sleep == pytest.approx(0.006), "next /clock"
    step = timer.step(0.013, 1_050_000_000)
    assert step.clock_ns == 1_013_000_000 and not step.send
    step = timer.step(0.2, 1_050_000_000)  # a late wake-up
    assert step.clock_ns == 1_050_000_000 and step.send


def test_resim_sends_each_command_once_the_live_clock_reached_it():
    timeline = SimTimeline([(100, 0), (200, 2_000_000), (300, 4_000_000)])
    schedule = ResimSchedule(timeline, [(150, "a"), (250, "b"), (260, "c"), (400, "d")])
    assert len(schedule) == 4 and not schedule.done
    assert schedule.due(-1) == []
    assert schedule.due(0) == [(0, "a")]
    assert schedule.due(1_000_000) == []
    assert schedule.due(3_000_000) == [(2_000_000, "b"), (2_000_000, "c")]
    assert schedule.due(9_000_000) == [(4_000_000, "d")]
    assert schedule.done and schedule.sent == 4


def test_topics_to_play_and_the_bag_timeline(tmp_path):
    rows = [("/clock", "rosgraph_msgs/msg/Clock", 10**9 + k * 10**7, {"clock": stamp(k * 10**7)})
            for k in range(3)]
    rows.append(("/cmd_vel", "geometry_msgs/msg/Twist", 10**9 + 15 * 10**6, {}))
    write_bag(tmp_path / "b", rows)
    config = PlayerConfig("b", 1.0, "", False, 0.0, 10, 0, False, "")
    with Bag(tmp_path / "b") as bag:
        assert topics_to_play(bag.topics, config) == ["/clock", "/cmd_vel"]
        clocked = PlayerConfig("b", 1.0, "", False, 100.0, 10, 0, False, "")
        assert topics_to_play(bag.topics, clocked) == ["/cmd_vel"]
        with pytest.raises(ValueError, match="no topic of b matches"):
            topics_to_play(bag.topics, PlayerConfig("b", 1.0, "/x", False, 0.0, 10, 0,
                                                    False, ""))
        assert bag_timeline(bag).sim_time_at(10**9 + 15 * 10**6) == 10**7
    write_bag(tmp_path / "no_clock", rows[-1:])
    with Bag(tmp_path / "no_clock") as bag, pytest.raises(ValueError, match="/clock"):
        bag_timeline(bag)
