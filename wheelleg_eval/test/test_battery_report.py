"""The battery's table and JSON (wheelleg_eval.battery.report)."""

from __future__ import annotations

import json

from wheelleg_eval.battery.report import format_result, format_table, results_json
from wheelleg_eval.battery.results import ERROR, FAIL, PASS, CaseResult, Figure


def test_format_table_has_units_and_marks_failures():
    ok = CaseResult("a", PASS, (Figure("steady yaw rate", 0.49, "rad/s",
                                       "0.5 +- 0.05 rad/s", True),), (), 1.0, 0.1)
    bad = CaseResult("b", FAIL, (Figure("fall", "at 1.20", "s", "none", False),),
                     ("stopped: fell at 1.20 s",), 1.7, 0.2)
    table = format_table([ok, bad])
    assert "0.490 rad/s" in table and "at 1.20 s" in table and "<-- FAIL" in table
    assert "2 cases: 1 pass, 1 fail" in table and "failed: b" in table
    assert "note: stopped: fell at 1.20 s" in table


def test_table_columns():
    """Case name, status, figure, value, [limit]; following figures indented."""
    result = CaseResult("turn", PASS, (Figure("fall", "no", "", "none", True),
                                       Figure("max |roll|", 0.1234, "rad")), (), 1.0, 0.1)
    first, second = format_result(result, width=6)
    assert first == f"{'turn':<6} {'pass':<8} {'fall':<42} {'no':<22}  [none]"
    assert second == " " * 15 + f" {'max |roll|':<42} {'0.123 rad':<22}"


def test_an_error_shows_its_first_note_and_where():
    """A case that raised: its message as the figure, where it was raised as a note."""
    error = CaseResult("e", ERROR, (), ("ValueError: boom", "raised in x.py:3 (f)"), 0.0, 0.1)
    lines = format_result(error, width=4)
    assert "error" in lines[0] and "ValueError: boom" in lines[0]
    assert lines[1].endswith("note: raised in x.py:3 (f)") and len(lines) == 2
    assert "1 error" in format_table([error]) and "failed: e" in format_table([error])


def test_results_json_carries_descriptions_and_failed():
    result = CaseResult("turn_v0_w0", PASS, (Figure("fall", "no", "", "none", True),), (),
                        3.5, 1.0)
    (entry,) = json.loads(json.dumps(results_json([result])))
    assert entry["name"] == "turn_v0_w0" and entry["failed"] is False
    assert "Pass" in entry["description"]
    assert entry["figures"][0] == {"name": "fall", "value": "no", "unit": "", "limit": "none",
                                   "ok": True}
