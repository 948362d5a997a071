"""scripts/sweep end to end in this process (wheelleg_eval.sweep.cli, --jobs 0): a small
study's rows in results.csv with its parameters and figures, the maps beside it, a
re-run that resumes (runs nothing again), a case that raises as an ERROR row, and the
CSV read back as it was written."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from wheelleg_eval.sweep.cli import main
from wheelleg_eval.sweep.results_table import read_table, write_table
from wheelleg_eval.sweep.study import StudyCase
from wheelleg_eval.sweep.study_case import run_study_case


def test_the_table_reads_back_as_written(tmp_path):
    rows = [{"key": "a", "status": "pass", "outcome": "cleared", "x": 0.5, "fell": False,
             "note": "a, b", "times": [1.0, 2.0], "nan": math.nan, "n": 3},
            {"key": "b", "status": "FAIL", "outcome": "fell", "x": 1.0, "extra": 7.25}]
    path = tmp_path / "r.csv"
    write_table(path, rows, ["x"])
    back = read_table(path)
    assert list(back[0])[:4] == ["key", "status", "outcome", "x"]
    assert back[0]["fell"] is False and back[0]["note"] == "a, b"
    assert back[0]["times"] == [1.0, 2.0] and back[0]["n"] == 3
    assert math.isnan(back[0]["nan"]) and math.isnan(back[0]["extra"])
    assert back[1]["extra"] == 7.25 and back[1]["x"] == 1.0


@pytest.mark.slow
def test_a_small_study_runs_resumes_and_draws_its_maps(tmp_path, capsys):
    study = tmp_path / "standstill.yaml"
    study.write_text("scenario: jump\nparameters:\n  jump.speed: [0.0]\n"
                     "  jump.wheel_clearance: [0.3, 0.6]\npass:\n  clearance_ratio: 0.97\n")
    out = tmp_path / "out"
    assert main([str(study), "--out", str(out), "--jobs", "0"]) == 0
    rows = {r["jump.wheel_clearance"]: r for r in read_table(out / "results.csv")}
    assert set(rows) == {0.3, 0.6}
    flown, refused = rows[0.3], rows[0.6]
    assert (flown["status"], flown["outcome"], flown["fell"]) == ("pass", "cleared", False)
    assert flown["jump1_clearance"] >= 0.97 * 0.3 and flown["jump1_accepted"] is True
    assert refused["status"] == "rejected" and "0.6" in refused["jump1_reason"]
    assert (out / "map.png").exists() and (out / "study.yaml").exists()
    capsys.readouterr()
    assert main([str(study), "--out", str(out), "--jobs", "0"]) == 0
    assert "2 already in" in capsys.readouterr().out and len(read_table(out / "results.csv")) == 2


def test_a_case_that_raises_is_an_error_row_that_names_the_parameter():
    row = run_study_case(StudyCase("paper", (("world.groud_friction", 0.5),), ("fall",), None))
    assert row["status"] == "ERROR" and "world.groud_friction" in row["error"], row
    assert row["world.groud_friction"] == 0.5


def test_a_study_that_cannot_run_exits_2_before_any_case(tmp_path, capsys):
    study = tmp_path / "bad.yaml"
    study.write_text("scenario: paper\nparameters:\n  controler.design.speed_gain: [1.0]\n")
    assert main([str(study), "--out", str(tmp_path / "out")]) == 2
    assert "unknown parameter controler.design.speed_gain" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_path_case_sets_the_followers_parameters_and_reports_its_figures():
    """The path scenario's case: the follower's parameters from the study (its duration
    and speed), the figures of wheelleg_eval.path_run; 3 s are too short for the goal, so
    the case says it stopped short of it, upright."""
    row = run_study_case(StudyCase("path", (("pursuit.desired_speed", 1.5),
                                            ("duration", 3.0)), ("fall",), None))
    assert row["error"] == "", row
    assert (row["status"], row["outcome"], row["fell"], row["completed"]) == (
        "FAIL", "stopped", False, False)
    assert 2.0 < row["travelled"] < 3.0 * 1.5, row  # on its way along the first side
    assert row["cross_track_max"] < 0.05 and math.isclose(row["end_time"], 2.998)


def test_maps_of_one_and_of_several_cases_per_cell(tmp_path):
    """An outcome map per case (the envelope's), a share map over seeds with a cell the
    planner rejected entirely, and the distributions: drawn from synthetic rows."""
    from wheelleg_eval.sweep.maps import write_maps
    from wheelleg_eval.sweep.study import parse_study

    def row(x, y, status, outcome, seed=0, margin=0.01):
        return {"key": f"{x}{y}{seed}", "status": status, "outcome": outcome, "a": x, "b": y,
                "seed": seed, "jump1_margin": margin, "jump1_clearance": 0.3 + margin,
                "max_pitch": 0.07 + margin}

    envelope = parse_study({"parameters": {"a": [1, 2], "b": [0.1, 0.2]}})
    rows = [row(1, 0.1, "pass", "cleared"), row(2, 0.1, "FAIL", "fell"),
            row(1, 0.2, "rejected", "rejected", margin=math.nan), row(2, 0.2, "pass", "short")]
    assert [p.name for p in write_maps(envelope, rows, tmp_path / "one")] == [
        "map.png", "distributions.png"]
    seeds = parse_study({"parameters": {"a": [1, 2], "b": [0.1, 0.2], "seed": [1, 2]},
                         "map": {"x": "a", "y": "b"}})
    rows = [row(x, y, "rejected" if (x, y) == (2, 0.2) else "pass", "cleared", seed)
            for x in (1, 2) for y in (0.1, 0.2) for seed in (1, 2)]
    paths = write_maps(seeds, rows, tmp_path / "several")
    assert all(p.stat().st_size > 1000 for p in paths) and len(paths) == 2
