"""wbc/status series keep the controller's ticks only: the safe-command status a
controller sends when its inputs stop (the simulator stops first at the end of every
run) is stamped 0, or with the last state answered, after that tick's own status; it
must not replace that tick's status (the metrics once read 2.0 m/s cruising speed error
and F_z 0 N from it)."""

from __future__ import annotations

from pathlib import Path

from wheelleg_bag.dict_bag import stamp, write_bag
from wheelleg_eval import series
from wheelleg_bag.reader import Bag

WBC = "wheelleg_msgs/msg/WbcStatus"


def _status(t_ns: int, fz: float, level: int = 0) -> tuple:
    return ("/wbc/status", WBC, t_ns + 1, {
        "header": {"stamp": stamp(t_ns)}, "level": level,
        "virtual_wrench": {"force": {"z": fz}}, "reference": {"forward_speed": 2.0}})


def test_safe_status_after_the_last_tick_is_left_out(tmp_path: Path):
    rows = [_status(k * 10_000_000, 390.0) for k in range(1, 4)]
    rows.append(_status(30_000_000, 0.0, level=series.LEVEL_ERROR))  # stale: last tick's stamp
    rows.append(_status(0, 0.0, level=series.LEVEL_ERROR))  # stale, stamped 0 (older controllers)
    write_bag(tmp_path / "b", rows)
    with Bag(tmp_path / "b") as bag:
        wbc = series.wbc_status(bag)
    assert [round(t, 6) for t in wbc.t] == [0.01, 0.02, 0.03]
    assert list(wbc["Fz"]) == [390.0] * 3


def test_safe_status_with_a_new_stamp_is_left_out_but_an_error_tick_is_kept(tmp_path: Path):
    """At status_rate 100 Hz the last state answered may have had no status of its own:
    the stale status then comes with a new stamp (measured mid-flight on a loaded machine:
    the metrics split the flight in two). It carries no torques and is left out; a tick
    at ERROR (e.g. a QP failure) has its torques and stays."""
    rows = [_status(k * 10_000_000, 390.0) for k in range(1, 4)]
    rows.append(_status(38_000_000, 0.0, level=series.LEVEL_ERROR))  # stale, a new stamp
    tick = _status(40_000_000, 385.0, level=series.LEVEL_ERROR)
    tick[3]["joint_names"], tick[3]["joint_torques"] = ["left_hip"], [1.0]
    rows.append(tick)
    write_bag(tmp_path / "b", rows)
    with Bag(tmp_path / "b") as bag:
        wbc = series.wbc_status(bag)
    assert [round(t, 6) for t in wbc.t] == [0.01, 0.02, 0.03, 0.04]
    assert list(wbc["Fz"]) == [390.0] * 3 + [385.0]
