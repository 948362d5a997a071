"""Study files (wheelleg_eval.sweep.study): the least study the docs give runs as
written; grids, ranges, linspaces and seeded samples make the same cases every time with
stable keys; what cannot run is refused with the reason; the case's parameters reach the
loop's config (world only, shared, scenario lists, a scaled robot)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from wheelleg_common.params import overriding, read_project_params
from wheelleg_eval.sweep.study import StudyError, load_study, parse_study
from wheelleg_eval.sweep.study_case import check_names, loop_config, node_overrides, script

REPO = Path(__file__).resolve().parents[2]
LEAST = {"scenario": "paper", "parameters": {"world.ground_friction": [0.5, 1.0],
                                             "world.imu_noise_model": ["bmi088"],
                                             "world.noise_seed": [7, 8]}}


def test_the_least_study_is_a_grid_of_four_cases_with_stable_unique_keys():
    study = parse_study(LEAST)
    cases = study.cases()
    assert [dict(c.parameters) for c in cases] == [
        {"world.ground_friction": f, "world.imu_noise_model": "bmi088", "world.noise_seed": s}
        for f in (0.5, 1.0) for s in (7, 8)]
    keys = [c.key for c in cases]
    assert len(set(keys)) == 4 and keys == [c.key for c in parse_study(LEAST).cases()]
    assert study.judges == ("fall", "clearance", "tracking")
    assert study.default_map_axes() == ("world.ground_friction", "world.noise_seed")
    assert parse_study({"parameters": {"world.noise_seed": [1, 2]}}).default_map_axes() == (
        "world.noise_seed", None)


def test_the_project_studies_parse():
    for path in sorted((REPO / "config" / "studies").glob("*.yaml")):
        study = load_study(path)
        assert study.cases(), path


def test_ranges_linspaces_and_a_seeded_sample():
    study = parse_study({"scenario": "jump", "parameters": {
        "jump.speed": {"linspace": [0.0, 1.0, 3]}, "world.noise_seed": {"range": [3, 5]}},
        "sample": {"count": 4, "seed": 2, "parameters": {
            "payload.mass": {"uniform": [-1.0, 1.0]},
            "world.noise_seed": {"integers": [0, 10]}}}})
    cases = study.cases()
    assert len(cases) == 3 * 2 * 4
    speeds = sorted({dict(c.parameters)["jump.speed"] for c in cases})
    assert speeds == [0.0, 0.5, 1.0]
    masses = [dict(c.parameters)["payload.mass"] for c in cases]
    assert all(-1.0 <= m <= 1.0 for m in masses) and len(set(masses)) == 4
    assert masses == [dict(c.parameters)["payload.mass"] for c in study.cases()]
    # the sample's draw replaces the grid's value of the same name
    assert all(0 <= dict(c.parameters)["world.noise_seed"] < 10 for c in cases)


@pytest.mark.parametrize("document, message", [
    ({"scenario": "walk"}, "scenario must be one of"),
    ({"scenario": "paper", "parameters": {"jump.speed": [1.0]}}, "'jump' scenario"),
    ({"scenario": "jump", "parameters": {"scenario.duration": [3.0]}}, "paper scenario"),
    ({"parameters": {"robot.height": [1.0]}}, "unknown parameter robot.height"),
    ({"parameters": {"world.noise_seed": []}}, "empty list"),
    ({"parameters": {"world.noise_seed": {"range": [0.5, 3]}}}, "range"),
    ({"judges": ["fall", "style"]}, "judges must be"),
    ({"pass": {"clearance_ratio": 2.0}}, "clearance_ratio"),
    ({"parameters": {"world.noise_seed": [1, 2]}, "map": {"x": "world.noise_seed",
                                                         "y": "jump.speed"}}, "map:"),
    ({"sample": {"count": 0, "parameters": {"payload.mass": {"uniform": [0, 1]}}}}, "count"),
    ({"sample": {"count": 3, "parameters": {"payload.mass": {"normal": [0, 1]}}}}, "uniform"),
    ({"scenarios": "paper"}, "unknown key"),
])
def test_a_study_that_cannot_run_is_refused_with_the_reason(document, message):
    with pytest.raises(StudyError, match=message):
        parse_study(document)


def test_a_node_parameter_no_file_has_is_refused():
    check_names({"world.ground_friction": 0.5, "controller.design.speed_gain": 1.0,
                 "ground_friction": 0.8, "scenario.duration": 3.0})
    with pytest.raises(ValueError, match="unknown parameter controler.design.speed_gain"):
        check_names({"controler.design.speed_gain": 1.0})


def test_overrides_go_to_the_nodes_that_have_them():
    with overriding({"world.ground_friction": 0.5, "gravity": 9.0, "odom_rate": 10.0}):
        sim, controller = read_project_params("simulator"), read_project_params("controller")
    assert sim["world.ground_friction"] == 0.5 and "world.ground_friction" not in controller
    assert sim["gravity"] == controller["gravity"] == 9.0
    assert controller["odom_rate"] == 10.0 and "odom_rate" not in sim
    assert "world.ground_friction" not in read_project_params("simulator")  # block over


def test_world_friction_is_the_worlds_only_shared_friction_is_everyones(tmp_path):
    world = loop_config({"world.ground_friction": 0.5}, tmp_path)
    shared = loop_config({"ground_friction": 0.5}, tmp_path)
    assert (world.sim.ground_friction, world.controller.ground_friction) == (0.5, 1.0)
    assert (shared.sim.ground_friction, shared.controller.ground_friction) == (0.5, 0.5)


def test_a_single_number_fills_a_scenario_list_and_the_jump_scenario_times_its_jump(tmp_path):
    assert node_overrides({"scenario.jump_clearances": 0.3, "jump.speed": 1.0}) == {
        "scenario.jump_clearances": [0.3, 0.3]}
    config = loop_config({}, tmp_path)
    events, duration = script("paper", {"scenario.jump_clearances": 0.3}, config)
    assert [e.height for e in events if hasattr(e, "height")] == [0.3, 0.3]
    assert math.isclose(duration, 9.0)
    events, duration = script("jump", {"jump.speed": 1.0, "jump.wheel_clearance": 0.4,
                                       "payload.mass": 2.0}, config)
    payload, velocity, jump = events
    assert (payload.mass, velocity.speed, jump.height) == (2.0, 1.0, 0.4)
    assert jump.t > 1.0 and math.isclose(duration, jump.t + 3.0)


def test_a_scaled_robot_is_made_for_the_case(tmp_path):
    config = loop_config({"robot.scale": 0.7}, tmp_path)
    default = loop_config({}, tmp_path)
    assert config.urdf == tmp_path / "robot.urdf"
    assert config.planner.stand_height == pytest.approx(0.7 * default.planner.stand_height,
                                                        rel=0.02)
