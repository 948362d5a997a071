"""The planner package's node parameters describe themselves: every parameter the planner
node declares (its own, the shared settings, ``planner.*`` and ``planner.design.*``) and
the scenario node's have a spec (what, unit, range), the derived ones say so, and the
project's files lie within every declared range."""

from __future__ import annotations

import pytest

from wheelleg_common.params import read_project_params
from wheelleg_planner.config import DERIVED_FIELDS
from wheelleg_planner.ros.planner_params import PlannerNodeConfig
from wheelleg_planner.ros.scenario_node import ScenarioNodeConfig
from wheelleg_ros.parameters import leaf_fields


@pytest.mark.parametrize("cls", [PlannerNodeConfig, ScenarioNodeConfig])
def test_every_declared_parameter_has_a_spec(cls):
    """Each leaf field has a spec's text and unit entry (the unit may be '' for names,
    flags and plain numbers)."""
    missing = [name for name, field, _ in leaf_fields(cls) if not field.metadata.get("text")]
    assert not missing, f"{cls.__name__}: no spec for {missing}"
    assert all("unit" in field.metadata for _, field, _ in leaf_fields(cls))


def test_derived_planner_parameters_say_so():
    """A planner.* value derived from the URDF when 0 says '0 = derived'."""
    specs = {name: field.metadata["text"] for name, field, _ in leaf_fields(PlannerNodeConfig)}
    for name in DERIVED_FIELDS:
        assert "0 = derived" in specs[f"planner.{name}"], name


def test_project_values_lie_in_the_declared_ranges():
    """The values the planner node gets from the project's files are within every
    declared low/high (ROS enforces a range given at both ends at declaration)."""
    values = read_project_params("planner")
    for name, field, _ in leaf_fields(PlannerNodeConfig):
        low, high = field.metadata.get("low"), field.metadata.get("high")
        value = values[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        assert low is None or value >= low, (name, value, low)
        assert high is None or value <= high, (name, value, high)
