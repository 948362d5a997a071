"""A battery case's figures and outcome (wheelleg_eval.battery.results)."""

from __future__ import annotations

from wheelleg_eval.battery.results import ERROR, FAIL, PASS, REJECTED, CaseResult, Figure


def test_figure_text_has_its_unit_and_three_decimals():
    """Floats with 3 decimals, tiny ones with 3 significant digits; texts as they are."""
    assert Figure("a", 0.4912, "rad/s").text() == "0.491 rad/s"
    assert Figure("a", 3.3e-8, "rad/s").text() == "3.3e-08 rad/s"
    assert Figure("a", 0.0, "m").text() == "0.000 m"
    assert Figure("fall", "no").text() == "no"
    assert Figure("jumps", "1 of 1", "").text() == "1 of 1"


def test_fail_and_error_are_failures():
    def result(status: str) -> CaseResult:
        return CaseResult("c", status, (), (), 0.0, 0.0)

    assert result(FAIL).failed and result(ERROR).failed
    assert not result(PASS).failed and not result(REJECTED).failed
