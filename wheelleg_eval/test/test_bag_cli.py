"""``scripts/bag`` (bag_cli.py) as a user runs it: ``info`` prints the bag's summary and
exits 0, a bag that is not there exits 2 with the reason, ``recover`` says what it
rebuilt."""

from __future__ import annotations

import shutil
from pathlib import Path

from wheelleg_bag.dict_bag import stamp, write_bag
from wheelleg_eval.bag_cli import main as bag_main


def _clock_bag(folder: Path) -> Path:
    rows = [("/clock", "rosgraph_msgs/msg/Clock", 10**9 + k * 10**7, {"clock": stamp(k)})
            for k in range(11)]
    write_bag(folder, rows)
    return folder


def test_info_and_a_missing_bag(tmp_path: Path, capsys):
    bag = _clock_bag(tmp_path / "b")
    assert bag_main(["info", str(bag)]) == 0
    out = capsys.readouterr().out
    assert "Storage id:        mcap" in out and "Count: 11" in out
    assert bag_main(["info", str(tmp_path / "missing")]) == 2
    assert "missing" in capsys.readouterr().err


def test_recover_says_what_it_rebuilt(tmp_path: Path, capsys):
    bag = _clock_bag(tmp_path / "b")
    cut = tmp_path / "cut"
    cut.mkdir()
    shutil.copy(next(bag.glob("*.mcap")), cut / "cut_0.mcap")
    assert bag_main(["recover", str(cut)]) == 0
    out = capsys.readouterr().out
    assert "recovered 11 messages on 1 topics" in out and "cut file kept" in out
