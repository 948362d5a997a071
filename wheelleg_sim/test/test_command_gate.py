"""Command validation and the held/safe fallback of the simulator (no DDS)."""

import numpy as np
import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_sim.command_gate import (
    ERROR,
    OK,
    WARN,
    ClampCounter,
    CommandError,
    CommandGate,
    CommandSource,
    Escalation,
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
    "names, efforts, kind, message",
    [
        (JOINT_NAMES, [0.0] * 5, "size", "6 names but 5 efforts"),
        (JOINT_NAMES, [0.0] * 7, "size", "6 names but 7 efforts"),
        ([], [], "names", "missing joint"),
        ([*JOINT_NAMES[:5], "tail"], [0.0] * 6, "names", "unknown joint"),
        (JOINT_NAMES[:5], [0.0] * 5, "names", "missing joint"),
        ([*JOINT_NAMES[:5], JOINT_NAMES[0]], [0.0] * 6, "names", "named twice"),
        ([*JOINT_NAMES, JOINT_NAMES[0]], [0.0] * 7, "names", "named twice"),
        ([f"j{i}" for i in range(1000)], [0.0] * 1000, "names", r"unknown .*\.\.\."),
        (JOINT_NAMES, [0.0] * 5 + [float("nan")], "non-finite", "non-finite"),
        (JOINT_NAMES, [0.0] * 5 + [float("inf")], "non-finite", "non-finite"),
        (JOINT_NAMES, [float("-inf")] + [0.0] * 5, "non-finite", "non-finite"),
        (list(reversed(JOINT_NAMES)), [0.0] * 5 + [float("nan")], "non-finite", "non-finite"),
    ],
)
def test_parse_command_rejects_bad_input(names, efforts, kind, message):
    """Wrong sizes, unknown, missing or repeated names and NaN/inf are rejected, saying
    why, with a kind for the counts (the fast path for JOINT_NAMES order included)."""
    with pytest.raises(CommandError, match=message) as info:
        parse_command(names, efforts)
    assert info.value.kind == kind
    assert isinstance(info.value, ValueError)


def test_clamp_counter_counts_per_joint_and_throttles_its_line():
    """Efforts beyond the URDF limits are counted per joint; the log line comes at most
    once per log_period and counts the commands since the last one."""
    limits = [250.0, 400.0, 60.0] * 2
    clamps = ClampCounter(limits, log_period=1.0)
    assert clamps.check(np.array(limits), wall=0.0) is None, "at the limit: not clamped"
    line = clamps.check(np.array([0, 1e6, 0, 0, 0, -61.0]), wall=0.0)
    assert "left_knee 1e+06 to 400 N m" in line and "right_wheel -61 to 60 N m" in line
    assert clamps.check(np.array([0, 401.0, 0, 0, 0, 0]), wall=0.5) is None, "throttled"
    line = clamps.check(np.array([0, 401.0, 0, 0, 0, 0]), wall=1.2)
    assert line.startswith("joint_commands: clamped 2 command(s)")
    assert clamps.commands == 3
    assert clamps.counts() == {"left_knee": 3, "right_wheel": 1}
    assert clamps.text() == ("clamped efforts (beyond the URDF limits) in 3 commands: "
                             "left_knee 3, right_wheel 1")


def test_escalation_names_held_and_safe_apart():
    """Lockstep: the first held period is a WARN, the first safe one an ERROR with the
    time it began, the return to commands an INFO; diagnostics name the current one."""
    esc = Escalation(hold_time=0.02, safe_damping=20.0, held_report=1)
    assert esc.record(CommandSource.COMMAND, 0.0, 0.0, wall=0.0) is None
    assert esc.status() is None
    level, line = esc.record(CommandSource.HELD, 0.002, 0.0, wall=0.1)
    assert level == WARN and "holding the last one (of t = 0.000 s" in line
    assert esc.status()[0] == WARN
    assert esc.record(CommandSource.HELD, 0.004, 0.0, wall=0.2) is None
    level, line = esc.record(CommandSource.SAFE, 0.022, 0.0, wall=0.3)
    assert level == ERROR
    assert line == ("no valid command for 20 ms: safe command (damping 20 N m s/rad, zero "
                    "wheel torque) since t = 0.022 s")
    assert esc.status() == (ERROR, line)
    assert (esc.held_since, esc.safe_since) == (0.002, 0.022)
    level, line = esc.record(CommandSource.COMMAND, 0.03, 0.03, wall=0.4)
    assert level == OK and "valid commands again at t = 0.030 s after 3 periods" in line
    assert esc.status() is None and esc.safe_since is None
    # A second safe stretch within log_period: not logged, counted in the next line.
    esc.record(CommandSource.SAFE, 0.04, 0.03, wall=0.5)
    esc.record(CommandSource.COMMAND, 0.05, 0.05, wall=0.6)
    _, line = esc.record(CommandSource.SAFE, 0.06, 0.05, wall=1.5)
    assert line.endswith("(1 more such since the last line)")
    assert esc.safe_stretches == 3


def test_escalation_free_running_reports_only_a_longer_hold():
    """Free-running, a period or two of lateness is not escalated; a hold of
    held_report periods is."""
    esc = Escalation(hold_time=0.02, safe_damping=20.0, held_report=5)
    for k in range(4):
        assert esc.record(CommandSource.HELD, 0.002 * k, 0.0, wall=0.0) is None
    assert esc.status() is None
    assert esc.record(CommandSource.HELD, 0.008, 0.0, wall=0.0)[0] == WARN
    assert esc.record(CommandSource.COMMAND, 0.010, 0.010, wall=0.0)[0] == OK
    esc.record(CommandSource.HELD, 0.012, 0.010, wall=0.0)
    assert esc.record(CommandSource.COMMAND, 0.014, 0.014, wall=0.0) is None, \
        "an unreported hold ends silently"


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
