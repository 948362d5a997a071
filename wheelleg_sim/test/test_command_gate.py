"""Command validation and the held/safe fallback of the simulator (no DDS)."""

import numpy as np
import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_sim.command_gate import (
    CommandGate,
    CommandSource,
    GateConfig,
    parse_command,
    safe_torques,
)


def test_parse_command_reorders_by_name():
    """Efforts given in any joint order come back in JOINT_NAMES order."""
    names = list(reversed(JOINT_NAMES))
    tau = parse_command(names, [float(i) for i in range(6)])
    assert tau[JOINT_NAMES.index(names[0])] == 0.0
    assert tau[JOINT_NAMES.index(names[5])] == 5.0


@pytest.mark.parametrize(
    "names, efforts, message",
    [
        (JOINT_NAMES, [0.0] * 5, "6 names but 5 efforts"),
        ([*JOINT_NAMES[:5], "tail"], [0.0] * 6, "unknown joint"),
        (JOINT_NAMES[:5], [0.0] * 5, "missing joint"),
        ([*JOINT_NAMES[:5], JOINT_NAMES[0]], [0.0] * 6, "named twice"),
        (JOINT_NAMES, [0.0] * 5 + [float("nan")], "non-finite"),
        (JOINT_NAMES, [0.0] * 5 + [float("inf")], "non-finite"),
    ],
)
def test_parse_command_rejects_bad_input(names, efforts, message):
    """Wrong sizes, unknown, missing or repeated names and NaN/inf are rejected, saying why."""
    with pytest.raises(ValueError, match=message):
        parse_command(names, efforts)


def test_safe_torques_damp_legs_and_free_wheels():
    """The safe command is -d*dq on hips and knees and exactly zero on the wheels."""
    dq = np.arange(1.0, 7.0)
    tau = safe_torques(dq, damping=2.0)
    for i, name in enumerate(JOINT_NAMES):
        assert tau[i] == (0.0 if name.endswith("wheel") else -2.0 * dq[i])


def test_gate_holds_the_last_command_for_hold_time_then_goes_safe():
    """Within hold_time of the last valid command it is reused; after that, safe."""
    gate = CommandGate(GateConfig(hold_time=0.01, safe_damping=1.0))
    dq = np.ones(6)
    tau, source = gate.fallback(0.0, dq)
    assert source is CommandSource.SAFE, "nothing received yet"
    gate.accept(np.full(6, 3.0), time=1.0)
    tau, source = gate.fallback(1.009, dq)
    assert source is CommandSource.HELD and np.all(tau == 3.0)
    tau, source = gate.fallback(1.011, dq)
    assert source is CommandSource.SAFE
    np.testing.assert_array_equal(tau, safe_torques(dq, 1.0))


def test_gate_config_rejects_negative_values():
    """Negative hold time or damping is a configuration error."""
    with pytest.raises(ValueError, match="hold_time"):
        GateConfig(hold_time=-1.0, safe_damping=1.0)
    with pytest.raises(ValueError, match="safe_damping"):
        GateConfig(hold_time=0.0, safe_damping=-1.0)


def test_deadline_monitor_grades_counts_window_and_levels():
    """Totals and the sliding wall-time window of FRESH/LATE/SAFE, the command age
    median/max over applied commands, and WARN/ERROR against the thresholds."""
    from wheelleg_sim.command_gate import (
        ERROR, OK, WARN, Deadline, DeadlineConfig, DeadlineMonitor)

    monitor = DeadlineMonitor(DeadlineConfig(window=1.0, warn_ratio=0.01, error_ratio=0.1))
    for k in range(500):  # 1 s of 500 Hz, all fresh
        monitor.record(Deadline.FRESH, 0, wall=k * 0.002)
    assert monitor.level(monitor.window(0.998)) == OK
    for k in range(500, 520):  # 20 late periods of age 2: 4 % of the window
        monitor.record(Deadline.LATE, 2, wall=k * 0.002)
    window = monitor.window(519 * 0.002)
    assert window.late == 20 and window.periods == 500 and window.age_max == 2
    assert monitor.level(window) == WARN
    monitor.record(Deadline.SAFE, None, wall=520 * 0.002)
    assert monitor.level(monitor.window(520 * 0.002)) == ERROR, "any SAFE period is an error"
    total = monitor.totals()
    assert (total.periods, total.fresh, total.late, total.safe) == (521, 500, 20, 1)
    assert total.age_median == 0 and total.age_max == 2
    later = monitor.window(3.0)
    assert later.periods == 0 and monitor.level(later) == OK, "the window forgets"
    monitor.overrun()
    assert monitor.summary(1.0) == (
        "deadline summary: 521 periods, fresh 500 (96.0 %), late 20, safe 1, command age "
        "median 0 / max 2 periods, overruns 1, achieved RTF 1.00")


def test_deadline_config_rejects_inconsistent_thresholds():
    """warn_ratio above error_ratio, or a window of 0 s, is a configuration error."""
    from wheelleg_sim.command_gate import DeadlineConfig

    with pytest.raises(ValueError, match="warn_ratio"):
        DeadlineConfig(window=1.0, warn_ratio=0.2, error_ratio=0.1)
    with pytest.raises(ValueError, match="window"):
        DeadlineConfig(window=0.0, warn_ratio=0.01, error_ratio=0.1)
