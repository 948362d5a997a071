"""A battery case's loop config (wheelleg_eval.battery.case.configure)."""

from __future__ import annotations

import dataclasses

import pytest

from wheelleg_eval.battery.case import configure
from wheelleg_eval.battery.catalogue import case_named
from wheelleg_eval.in_process_loop import LoopConfig


def test_configure_changes_the_sim_and_controller_fields_named():
    base = LoopConfig.from_files()
    case = case_named("friction_0.5")
    config = configure(case, base)
    assert config.sim.ground_friction == 0.5 and config.controller.ground_friction == 0.5
    world_only = configure(case_named("friction_0.5_world_only"), base)
    assert world_only.sim.ground_friction == 0.5
    assert world_only.controller == base.controller
    assert configure(case_named("turn_v0_w0"), base) == base


def test_configure_refuses_a_field_the_config_does_not_have():
    base = LoopConfig.from_files()
    case = case_named("turn_v0_w0")
    with pytest.raises(ValueError, match="SimConfig has no field 'no_such'"):
        configure(dataclasses.replace(case, sim=(("no_such", 1),)), base)
    with pytest.raises(ValueError, match="ControllerConfig has no field 'no_such'"):
        configure(dataclasses.replace(case, controller=(("no_such", 1),)), base)
