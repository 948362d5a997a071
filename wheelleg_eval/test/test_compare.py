"""``bag compare`` reports the largest differences of two runs at their common stamps."""

from __future__ import annotations

from pathlib import Path

import pytest

from wheelleg_bag.dict_bag import stamp, write_bag
from wheelleg_eval.bag_cli import main as bag_main
from wheelleg_eval.compare import compare_runs


def _run(folder: Path, steps: int, dz: float) -> None:
    rows = [("/ground_truth/odom", "nav_msgs/msg/Odometry", 10 + k, {
        "header": {"stamp": stamp(k * 2_000_000)},
        "pose": {"pose": {"position": {"z": 0.85 + (dz if k == 5 else 0.0)},
                          "orientation": {"w": 1.0}}}}) for k in range(steps)]
    write_bag(folder, rows)


def test_differences_at_common_stamps(tmp_path: Path, capsys):
    """A 1 cm torso height difference at one stamp is found; extra stamps are counted."""
    _run(tmp_path / "a", 50, 0.0)
    _run(tmp_path / "b", 60, 0.01)
    result = compare_runs(tmp_path / "a", tmp_path / "b")
    assert (result.common_steps, result.only_in_a, result.only_in_b) == (50, 0, 10)
    assert result.max_abs["z"] == pytest.approx(0.01)
    assert result.max_abs["x"] == 0.0
    assert bag_main(["compare", str(tmp_path / "a"), str(tmp_path / "b")]) == 0
    assert "max |A - B| z" in capsys.readouterr().out
