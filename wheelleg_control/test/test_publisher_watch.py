"""The watched topics' publishers (publisher_watch.py, no DDS)."""

from __future__ import annotations

from wheelleg_common.levels import ERROR, OK
from wheelleg_control.publisher_watch import RENAME_WAIT, PublisherWatch
from wheelleg_control.reference_supervisor import Endpoint

SIM = Endpoint("/simulator", b"\1" * 16)
ROGUE = Endpoint("/rogue", b"\2" * 16)
NAMELESS = Endpoint("", b"\3" * 16)


def test_a_crowd_is_an_error_once_and_its_end_is_said():
    """Two publishers on joint_states: one ERROR line naming both (not again while the
    set stays), the problem kept for the status; one again: an OK line."""
    watch = PublisherWatch(0.5)
    assert watch.judge("joint_states", [SIM], "") is None
    news = watch.judge("joint_states", [SIM, ROGUE], "")
    assert news.level == ERROR
    assert news.text == ("2 publishers on joint_states: /simulator, /rogue: messages cannot "
                         "be told apart")
    assert watch.problems == {"joint_states": "2 publishers on joint_states: /simulator, /rogue"}
    assert watch.judge("joint_states", [SIM, ROGUE], "") is None
    back = watch.judge("joint_states", [SIM], "")
    assert back.level == OK and back.text == "joint_states: one publisher again (/simulator)"
    assert not watch.problems


def test_what_a_crowd_means_per_topic():
    watch = PublisherWatch(0.5)
    assert watch.judge("body_plan", [SIM, ROGUE], "the rule").text.endswith(": the rule")
    assert watch.judge("body_reference", [SIM, ROGUE], "").text.endswith(
        ": the planner's liveness cannot be told from a stranger's")


def test_names_and_a_quick_second_look_for_a_nameless_publisher():
    """The names for diagnostics ('0' for none); a publisher the graph does not name yet
    brings the next count forward to RENAME_WAIT after this one."""
    watch = PublisherWatch(0.5)
    watch.begin(10.0)
    watch.seen("imu/data", [], 10.0)
    watch.seen("joint_states", [SIM], 10.0)
    assert watch.names == {"imu/data": "0", "joint_states": "1: /simulator"}
    assert not watch.due(10.0 + RENAME_WAIT)
    watch.seen("body_plan", [NAMELESS], 10.0)
    assert watch.names["body_plan"] == "1: (node not known yet)"
    assert watch.due(10.0 + RENAME_WAIT) and not watch.due(10.0 + RENAME_WAIT / 2)
