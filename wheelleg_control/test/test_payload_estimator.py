"""The payload estimate: m_p = sum(wheel loads) / g - M while quasi-static in stance,
low-passed, bounded, held otherwise, 0 within the deadband."""

import math

import pytest

from wheelleg_control.payload_estimator import PayloadConfig, PayloadEstimator

CONFIG = PayloadConfig(enabled=True, time_constant=0.5, max_fraction=0.5,
                       max_height_acceleration=0.3, max_vertical_speed=0.05, deadband=0.5)
M, TORSO, G = 51.0, 40.0, 9.81


def settle(estimator, loads, seconds, dt=0.002, **conditions):
    kwargs = dict(both_down=True, jump_planned=False, height_acceleration_ref=0.0,
                  vertical_speed=0.0) | conditions
    for _ in range(round(seconds / dt)):
        mass = estimator.update(dt, loads, **kwargs)
    return mass


def test_the_stance_weight_gives_the_payload_with_the_low_pass_time_constant():
    """Loads of (M + 10) g: after one time constant 1 - 1/e of 10 kg, after ten all."""
    estimator = PayloadEstimator(CONFIG, M, TORSO, G)
    loads = ((M + 10.0) * G / 2, (M + 10.0) * G / 2)
    assert settle(estimator, loads, 0.5) == pytest.approx(10.0 * (1 - math.exp(-1)), rel=2e-3)
    assert settle(estimator, loads, 4.5) == pytest.approx(10.0, rel=1e-4)


@pytest.mark.parametrize("condition", [{"both_down": False}, {"jump_planned": True},
                                       {"height_acceleration_ref": 2.0},
                                       {"vertical_speed": 0.3}])
def test_the_estimate_is_held_off_quasi_static_stance(condition):
    estimator = PayloadEstimator(CONFIG, M, TORSO, G)
    settle(estimator, ((M + 10.0) * G / 2,) * 2, 5.0)
    held = settle(estimator, (0.0, 0.0), 1.0, **condition)  # in flight the loads vanish
    assert held == pytest.approx(10.0, rel=1e-4) and not estimator.updating


def test_the_estimate_is_bounded_and_zero_within_the_deadband():
    estimator = PayloadEstimator(CONFIG, M, TORSO, G)
    assert settle(estimator, ((M + 100.0) * G / 2,) * 2, 10.0) == pytest.approx(0.5 * TORSO)
    estimator.reset()
    assert settle(estimator, ((M + 0.4) * G / 2,) * 2, 10.0) == 0.0
    assert estimator.raw == pytest.approx(0.4)


def test_disabled_it_never_moves():
    estimator = PayloadEstimator(PayloadConfig(**{**CONFIG.__dict__, "enabled": False}),
                                 M, TORSO, G)
    assert settle(estimator, ((M + 10.0) * G / 2,) * 2, 5.0) == 0.0
