"""The battery's cases (wheelleg_eval.battery.catalogue): names, descriptions, the
fast subset, the families, selection by name."""

from __future__ import annotations

import pytest

from wheelleg_eval.battery import catalogue
from wheelleg_eval.battery.events import Payload


def test_case_list():
    """Unique names; every description says what passes; the fast subset covers a turn,
    a push, IMU noise, low friction, latency (one tick, and late commands as free-running
    on a slow machine) and a box; the payload cases carry +-20 % and +25 % of the torso,
    the +25 % also 5 cm ahead of its CoM."""
    cases = catalogue.all_cases()
    assert len({c.name for c in cases}) == len(cases)
    assert all("Pass" in c.description for c in cases)
    groups = {c.group for c in catalogue.fast_cases()}
    assert groups == {"turning", "pushes", "IMU noise", "low friction", "latency", "boxes"}
    assert len(catalogue.fast_cases()) == 7
    assert {c.name for c in catalogue.fast_cases() if c.group == "latency"} == {
        "latency_1tick", "late_commands"}
    payloads = [(e.mass, e.offset) for c in cases for e in c.script
                if isinstance(e, Payload) and c.group == "payload"]
    assert sorted(set(payloads)) == [(-8.0, (0.0, 0.0, 0.0)), (8.0, (0.0, 0.0, 0.0)),
                                     (10.0, (0.0, 0.0, 0.0)), (10.0, (0.05, 0.0, 0.0))]


def test_families_are_their_parameter_grids():
    """Turning: speeds x yaw rates; boxes: heights x depths (each prepared before it
    runs); IMU noise: one case per seed; in table order, 56 cases."""
    cases = catalogue.all_cases()
    names = [c.name for c in cases]
    assert len(cases) == 56
    turns = [c for c in cases if c.group == "turning"]
    assert len(turns) == len(catalogue.TURN_SPEEDS) * len(catalogue.TURN_YAW_RATES)
    assert names[:3] == ["turn_v0_w0", "turn_v0_w0.5", "turn_v0_w1"]
    boxes = [c for c in cases if c.group == "boxes"]
    assert len(boxes) == len(catalogue.BOX_HEIGHTS) * len(catalogue.BOX_DEPTHS)
    assert all(c.prepare is not None and c.script == () for c in boxes)
    assert [c.name for c in cases if c.group == "IMU noise"] == [
        f"imu_bmi088_seed{s}" for s in catalogue.IMU_SEEDS]
    assert names[-1] == "jump_in_ramp_0.35"


def test_paper_script_is_the_scenario_file():
    """config/scenario.yaml: 0 -> 2 m/s, two 0.45 m jumps."""
    script, duration = catalogue.paper_script()
    jumps = [e for e in script if type(e).__name__ == "Jump"]
    assert [j.height for j in jumps] == [0.45, 0.45] and duration > jumps[-1].t


def test_select_by_pattern():
    assert [c.name for c in catalogue.select(["turn_v1_*"])] == ["turn_v1_w0", "turn_v1_w0.5",
                                                                 "turn_v1_w1"]
    assert [c.name for c in catalogue.select(["turn_v1_w1", "turn_v0_w0"])] == [
        "turn_v0_w0", "turn_v1_w1"], "in table order, once each"
    assert [c.name for c in catalogue.select(fast=True)] == [
        c.name for c in catalogue.fast_cases()]
    with pytest.raises(ValueError):
        catalogue.select(["no_such_case"])
    with pytest.raises(ValueError, match="fast subset"):
        catalogue.select(["turn_v0_w0"], fast=True)
    assert catalogue.case_named("late_commands").group == "latency"
