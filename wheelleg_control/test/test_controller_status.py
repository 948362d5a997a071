"""What the controller says in wbc/status and on diagnostics (controller_status.py, no DDS)."""

from __future__ import annotations

from wheelleg_common.input_faults import InputFaults
from wheelleg_common.levels import ERROR, OK, WARN
from wheelleg_control.controller_status import (diagnostics_status, diagnostics_values, join,
                                                reference_status)


def test_join_leaves_out_empty_parts():
    assert join("a", "", "b") == "a; b" and join("", "") == ""


def test_a_crowd_on_another_topic_is_an_error_body_plan_is_the_supervisors():
    """Without a supervisor the reference is OK; a crowd on joint_states is ERROR with its
    text, body_plan's left to the supervisor's status."""
    assert reference_status(None, {}) == (OK, "")
    problems = {"body_plan": "2 publishers on body_plan: /a, /b",
                "joint_states": "2 publishers on joint_states: /c, /d"}
    assert reference_status(None, problems) == (ERROR, "2 publishers on joint_states: /c, /d")


def test_diagnostics_level_from_refusals_stale_inputs_and_the_description():
    """A recent refusal: WARN with it; stale inputs: ERROR, said first; no description yet:
    at least WARN, said first."""
    assert diagnostics_status((OK, ""), None, None, True) == (OK, "")
    assert diagnostics_status((OK, ""), "imu/data stamp: negative", None, True) == (
        WARN, "refused imu/data stamp: negative")
    assert diagnostics_status((WARN, "resuming"), None, 0.5, True) == (
        ERROR, "no joint_states for 0.5 s: safe command; resuming")
    assert diagnostics_status((OK, ""), None, None, False) == (
        WARN, "waiting for robot_description")
    assert diagnostics_status((ERROR, "x"), None, None, False)[0] == ERROR


def test_diagnostics_values_before_the_description():
    """Every key, in order, with the refusals per topic and kind and the publishers."""
    faults = InputFaults()
    faults.refuse("imu/data", "stamp", "negative stamp (sec -1)")
    values = diagnostics_values(WARN, None, -1, 0.0, 3, faults, {"joint_states": "1: /sim"})
    assert list(values) == [
        "level", "last_tick", "mode", "plan_revision", "planner", "planner_silent",
        "body_reference_max_gap", "controlled_stops", "resumes", "late_plans",
        "skipped_states", "refused_total", "joint_states publishers",
        "refused imu/data stamp", "last refused imu/data stamp"]
    assert values["level"] == "WARN" and values["last_tick"] == "0.000"
    assert values["mode"] == "waiting for robot_description"
    assert values["skipped_states"] == 3 and values["refused_total"] == 1
    assert values["last refused imu/data stamp"] == "negative stamp (sec -1)"


def test_diagnostics_pace():
    """Every period of wall time, and at once on a level change."""
    from wheelleg_control.controller_status import DiagnosticsPace

    pace = DiagnosticsPace(1.0)
    assert pace.due(0.0, OK)
    pace.sent(0.0, OK)
    assert not pace.due(0.5, OK) and pace.due(0.5, WARN) and pace.due(1.0, OK)
