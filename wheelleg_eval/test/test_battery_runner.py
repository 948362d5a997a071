"""Running the battery (wheelleg_eval.battery.runner): a case that cannot run is an
ERROR result, and the fast subset played in the in-process loop (a turn, a push, IMU
noise, low friction, one tick of latency, late commands, a box; ~10 s of wall time on
2 cores) passes."""

from __future__ import annotations

import dataclasses

import pytest

from wheelleg_eval.battery.catalogue import case_named, fast_cases
from wheelleg_eval.battery.report import format_result, format_table
from wheelleg_eval.battery.results import ERROR, CaseResult
from wheelleg_eval.battery.runner import run_battery, run_case


def test_a_case_that_raises_is_an_error_result():
    case = dataclasses.replace(case_named("turn_v0_w0"), sim=(("no_such_field", 1),))
    result = run_case(case)
    assert result.status == ERROR and result.failed and result.figures == ()
    assert "SimConfig has no field 'no_such_field'" in result.notes[0]
    assert result.notes[1].startswith("raised in ")


FAST = [c.name for c in fast_cases()]


@pytest.fixture(scope="module")
def fast_results() -> dict[str, CaseResult]:
    results = run_battery(fast_cases(), jobs=2)
    assert [r.name for r in results] == FAST, "in case order"
    print("\n" + format_table(results))
    return {r.name: r for r in results}


@pytest.mark.parametrize("name", FAST)
def test_fast_case(fast_results, name):
    """Each case of the fast subset passes (a box the planner rejects may be reported as
    rejected); the figures are printed."""
    result = fast_results[name]
    text = "\n".join(format_result(result))
    print(text)
    assert not result.failed, text
