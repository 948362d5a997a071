"""The `jump` action over DDS: an rclpy ActionClient in this process, the planner node in
another, this process its simulator (/clock, robot_description; no controller, so the
result says nothing was measured). A valid goal is accepted with feedback through every
phase and a result that matches the jump_status events; a goal whose jump the planner
rejects is rejected at request time, the reason on jump_status and in the planner's log;
a cancel is refused."""

from __future__ import annotations

import time

import pytest

from test_planner_faults import Graph, start_planner

pytestmark = pytest.mark.dds


@pytest.fixture
def action_graph(launch, ros_client):
    """A planner with sim time, connected, and an ActionClient on `jump` matched."""
    from rclpy.action import ActionClient
    from wheelleg_msgs.action import Jump

    node = start_planner(launch)
    g = Graph(ros_client)
    g.connect()
    g.node = node
    g.Jump = Jump
    g.client = ActionClient(ros_client.node, Jump, "jump")
    ros_client.spin_until(g.client.server_is_ready, 10.0, "the jump action server")
    return g


def send(g: Graph, feedback: list | None = None, **fields):
    """Send a goal, wait for the goal response; the goal handle."""
    future = g.client.send_goal_async(
        g.Jump.Goal(**fields),
        feedback_callback=(lambda m: feedback.append(m.feedback)) if feedback is not None else None)
    g.ros.spin_until(future.done, 5.0, "the goal response")
    return future.result()


def test_goal_flies_with_feedback_and_result(action_graph):
    """{wheel_clearance: 0.45}: accepted; feedback waiting/takeoff/flight/buffer/landed
    (phases and names as BodyReference.PHASE_*); the result (SUCCEEDED) has the jump id,
    H_pt and takeoff of jump_status's ACCEPTED event, and measured false (no wbc/status
    here); a cancel request is refused."""
    from action_msgs.msg import GoalStatus

    g = action_graph
    feedback: list = []
    handle = send(g, feedback, wheel_clearance=0.45)
    assert handle.accepted, "the planner accepted the jump"
    g.ros.spin_until(lambda: any(s.event == s.EVENT_ACCEPTED for s in g.statuses), 5.0,
                     "jump_status ACCEPTED")
    accepted = [s for s in g.statuses if s.event == s.EVENT_ACCEPTED][0]
    cancel = handle.cancel_goal_async()
    g.ros.spin_until(cancel.done, 5.0, "the cancel response")
    assert not cancel.result().goals_canceling  # refused (rclpy leaves return_code 0)
    result = handle.get_result_async()
    deadline = time.monotonic() + 20.0
    while not result.done():  # sim time: the jump (1.5 s), the landing window (1 s) and more
        assert time.monotonic() < deadline, "no result"
        g.tick()
    response = result.result()
    assert response.status == GoalStatus.STATUS_SUCCEEDED, response.result.reason
    r = response.result
    assert r.accepted and r.jump_id == accepted.jump_id == 1
    assert r.planned_clearance == pytest.approx(accepted.obstacle_height) == pytest.approx(0.45)
    assert (r.takeoff_time.sec, r.takeoff_time.nanosec) == (
        accepted.takeoff_time.sec, accepted.takeoff_time.nanosec)
    assert not r.measured and "nothing measured" in r.reason
    names = [f.phase_name for f in feedback]
    assert [n for i, n in enumerate(names) if i == 0 or names[i - 1] != n] == [
        "waiting", "takeoff", "flight", "buffer", "landed"]
    phases = {f.phase_name: f.phase for f in feedback}
    assert (phases["takeoff"], phases["flight"], phases["buffer"], phases["landed"]) == (1, 2, 3, 0)
    flight = [f for f in feedback if f.phase_name == "flight"][0]
    assert flight.time_since_takeoff == pytest.approx(accepted.takeoff_duration, abs=0.011)


def test_rejected_goal_is_rejected_with_the_reason_on_jump_status(action_graph):
    """{obstacle_height: 5.0} (above max_jump_height): the goal is rejected at request
    time (the goal response says not accepted; no result to wait for), with jump_status's
    REJECTED event (jump_id 0, the asked H_pt) and the planner's log giving the reason; an
    all-zero goal likewise (as an all-zero JumpCommand). A valid goal is accepted after
    them."""
    g = action_graph
    for fields, reason in (({"obstacle_height": 5.0}, "max_jump_height"), ({}, "both are 0")):
        first = len(g.statuses)
        handle = send(g, **fields)
        assert not handle.accepted
        g.ros.spin_until(lambda: any(s.event == s.EVENT_REJECTED for s in g.statuses[first:]),
                         5.0, "jump_status REJECTED")
        rejected = [s for s in g.statuses[first:] if s.event == s.EVENT_REJECTED][0]
        assert reason in rejected.reason and rejected.jump_id == 0 and not rejected.accepted
        assert rejected.obstacle_height == fields.get("obstacle_height", 0.0)
        assert not any(s.event == s.EVENT_ACCEPTED for s in g.statuses[first:])
        g.ros.spin_until(lambda: rejected.reason in g.node.output(), 5.0,
                         "the reason in the planner's log")
        assert "Traceback" not in g.node.output()
    assert send(g, wheel_clearance=0.45).accepted
