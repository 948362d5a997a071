"""input_report.py: the diagnostics level, message and counts of refused inputs."""

from __future__ import annotations

import math

import pytest

from wheelleg_common.input_faults import InputFaults
from wheelleg_ros.input_report import ERROR, OK, WARN, DiagnosticsConfig, InputReport


def make(hold: float = 10.0):
    now = [0.0]
    faults = InputFaults(clock=lambda: now[0])
    return now, faults, InputReport(faults, warn_hold=hold, clock=lambda: now[0])


def test_config_is_checked():
    with pytest.raises(ValueError, match="diagnostics.period"):
        DiagnosticsConfig(period=0.0, warn_hold=1.0)


def test_ok_then_warn_for_warn_hold_after_a_refusal_with_the_counts():
    now, faults, report = make()
    first = report.report(clock_accepted=0.0)
    assert first.level == OK and first.message == "running"
    assert first.values["refused_total"] == "0"
    faults.refuse("cmd_vel", "value", "cmd_vel is not finite (nan)")
    now[0] = 1.0
    warn = report.report(clock_accepted=1.0, extra={"jumps_rejected": 2})
    assert warn.level == WARN and "cmd_vel is not finite" in warn.message
    assert warn.values["refused cmd_vel value"] == "1"
    assert warn.values["last_reason cmd_vel value"] == "cmd_vel is not finite (nan)"
    assert warn.values["jumps_rejected"] == "2" and warn.values["level"] == "WARN"
    now[0] = 11.5
    assert report.report(clock_accepted=11.5).level == OK  # the hold is over; counts stay
    assert report.report(clock_accepted=11.5).values["refused_total"] == "1"


def test_not_ready_is_a_warning():
    _, _, report = make()
    status = report.report(not_ready="no robot_description yet")
    assert status.level == WARN and status.message == "waiting: no robot_description yet"


def test_error_while_clock_is_refused_and_none_accepted():
    """/clock refused and no /clock accepted within warn_hold: sim time stands (ERROR);
    a refused clock while the real one goes on is only a warning."""
    now, faults, report = make(hold=2.0)
    faults.refuse("/clock", "jump", "/clock 1e9 s jumps ...")
    now[0] = 0.5
    assert report.report(clock_accepted=0.4).level == WARN
    now[0] = 3.0
    faults.refuse("/clock", "backward", "/clock 0 s is before ...")
    status = report.report(clock_accepted=0.4)
    assert status.level == ERROR and "sim time stands" in status.message
    assert "before" in status.message
    assert report.report(clock_accepted=math.inf).level == WARN  # a wall-clock node
