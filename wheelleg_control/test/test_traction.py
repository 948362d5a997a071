"""traction.py: the wheel torque the ground can take."""

import pytest

from wheelleg_control.traction import TractionConfig, wheel_torque_limit

CONFIG = TractionConfig(enabled=True, torque_allowance=1.0, slip_friction_scale=0.5)


def test_limit_is_friction_times_load_at_the_radius():
    """R mu F_z + allowance: 0.15 * 0.5 * 250 + 1 = 19.75 N m; slipping, half the mu:
    0.15 * 0.25 * 250 + 1 = 10.375 N m; unloaded (or a negative estimate), the allowance."""
    assert wheel_torque_limit(CONFIG, 0.5, 0.15, 250.0, False) == pytest.approx(19.75)
    assert wheel_torque_limit(CONFIG, 0.5, 0.15, 250.0, True) == pytest.approx(10.375)
    assert wheel_torque_limit(CONFIG, 0.5, 0.15, -30.0, False) == pytest.approx(1.0)


def test_config_is_checked():
    for changes in ({"torque_allowance": -1.0}, {"slip_friction_scale": 0.0},
                    {"slip_friction_scale": 1.5}):
        with pytest.raises(ValueError):
            TractionConfig(**{**CONFIG.__dict__, **changes})
