"""Running the battery (wheelleg_eval.battery.runner): a case that cannot run is an
ERROR result, and the fast subset played in the in-process loop (a turn, a push, IMU
noise, low friction, one tick of latency, late commands, a box; ~10 s of wall time on
2 cores) passes."""

from __future__ import annotations

import dataclasses

import pytest

from wheelleg_eval.battery.catalogue import case_named, fast_cases
from wheelleg_eval.battery.report import format_result, format_table
from wheelleg_eval.battery.results import ERROR
from wheelleg_eval.battery.runner import run_battery, run_case

def test_a_case_that_raises_is_an_error_result():
    case = dataclasses.replace(case_named("turn_v0_w0"), sim=(("no_such_field", 1),))
    result = run_case(case)
    assert result.status == ERROR and result.failed and result.figures == ()
    assert "SimConfig has no field 'no_such_field'" in result.notes[0]
    assert result.notes[1].startswith("raised in ")


FAST = [c.name for c in fast_cases()]


def test_the_pool_gives_the_results_in_case_order():
    """run_battery with 2 jobs (the workers look the cases up by name): every case's
    result, in the cases' order, as one process gives it (to round-off: a process's
    floating-point results differ at ~1e-14 with what ran in it before)."""
    names = ["turn_v0_w0.5", "turn_v0_w0"]  # the shortest cases, 3.5 s each
    pooled = run_battery([case_named(n) for n in names], jobs=2)
    assert [r.name for r in pooled] == names
    for together, alone in zip(pooled, [run_case(n) for n in names]):
        assert (together.status, len(together.figures)) == (alone.status, len(alone.figures))
        for a, b in zip(together.figures, alone.figures):
            assert (a.name, a.ok) == (b.name, b.ok)
            assert a.value == (pytest.approx(b.value, rel=1e-9, abs=1e-12)
                               if isinstance(b.value, float) else b.value)
    print("\n" + format_table(pooled))


@pytest.mark.slow
@pytest.mark.parametrize("name", FAST)
def test_fast_case(name):
    """Each case of the fast subset passes (a box the planner rejects may be reported as
    rejected); the figures are printed. One case per test, so that parallel workers
    share the subset."""
    result = run_case(name)
    text = "\n".join(format_result(result))
    print(text)
    assert not result.failed, text
