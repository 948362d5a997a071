"""input_faults.py: stamp checks and the throttled, counted refusals."""

import math

from wheelleg_common.input_faults import InputFaults, non_finite, stamp_problem


def test_stamp_problems():
    """Negative seconds and nanoseconds outside [0, 1e9) are refused (rclpy raises on
    both); 0 and large valid stamps are fine (whether they are plausible is the node's
    call)."""
    assert "negative" in stamp_problem(-1, 0)
    assert "nanosec" in stamp_problem(0, 1_000_000_000)
    assert "nanosec" in stamp_problem(0, -1)
    assert stamp_problem(0, 0) is None
    assert stamp_problem(2**31 - 1, 999_999_999) is None


def test_non_finite():
    assert non_finite([1.0, math.nan], "effort") == "effort is not finite (nan)"
    assert non_finite([1.0, -math.inf], "x").startswith("x is not finite")
    assert non_finite([0.0, 1.0], "x") is None


def test_refusals_are_counted_and_logged_once_a_period():
    """The first refusal logs at once; the next ones within log_period are counted only;
    the next line says how many were refused since the last one."""
    now = [0.0]
    faults = InputFaults(log_period=1.0, clock=lambda: now[0])
    assert faults.refuse("/jump_command", "stamp", "negative stamp (sec -1)") == (
        "/jump_command: refused a message: negative stamp (sec -1)")
    for _ in range(4):
        now[0] += 0.1
        assert faults.refuse("/jump_command", "stamp", "negative stamp (sec -1)") is None
    assert faults.refuse("/cmd_vel", "nan", "linear.x is not finite (nan)") is not None
    now[0] = 1.5
    assert faults.refuse("/jump_command", "stamp", "negative stamp (sec -2)") == (
        "/jump_command: refused 5 message(s): negative stamp (sec -2)")
    assert faults.total == 7
    assert faults.totals() == {"/cmd_vel nan": 1, "/jump_command stamp": 6}
    assert faults.last_reasons()["/jump_command stamp"] == "negative stamp (sec -2)"
