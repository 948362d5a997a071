"""Stale inputs (stale_inputs.py, no DDS)."""

from __future__ import annotations

from wheelleg_control.stale_inputs import StaleInputs


def test_stale_once_after_the_timeout_and_back_with_a_state():
    """Not before a state was seen and answered; once past the timeout (not again while
    stale); a state ends it (said by heard's True once)."""
    inputs = StaleInputs(0.5, wall=0.0)
    assert not inputs.lapsed(10.0, answered=True), "no state seen yet"
    assert not inputs.heard(1.0)
    assert not inputs.lapsed(2.0, answered=False), "none answered yet"
    assert not inputs.lapsed(1.5, answered=True)
    assert inputs.lapsed(1.6, answered=True) and inputs.stale
    assert not inputs.lapsed(5.0, answered=True)
    assert inputs.heard(5.1) and not inputs.stale
    assert not inputs.heard(5.2)
