"""wheelleg_planner.limits: the accepted velocity limits in SI units and the stopping
distance of the jerk-limited ramp."""

from __future__ import annotations

import pytest

from wheelleg_common.ramp import ramp_sample, ramp_segments
from wheelleg_planner.limits import accepted_limits, stopping_distance
from wheelleg_planner.validation import lateral_limits


def test_limits_are_the_derived_configs_in_si(config, robot):
    """Each limit is the derived planner config's value (the default robot's 3 m/s, 0.8
    m/s^2, ...), with its unit; the lateral one is the turning rule's."""
    limits = {lim.name: lim for lim in accepted_limits(config, robot)}
    assert list(limits) == ["max_forward_speed", "max_forward_acceleration",
                            "max_forward_jerk", "max_yaw_rate", "max_yaw_acceleration",
                            "max_lateral_acceleration"]
    assert limits["max_forward_speed"].value == config.max_forward_speed
    assert limits["max_forward_speed"].unit == "m/s"
    assert limits["max_forward_speed"].value == pytest.approx(3.0, abs=0.01)
    assert limits["max_forward_jerk"].unit == "m/s^3"
    assert limits["max_lateral_acceleration"].value == lateral_limits(config,
                                                                     robot).acceleration


@pytest.mark.parametrize("speed", [0.05, 0.3, 2.0, 3.0])
def test_stopping_distance_is_the_ramps(speed):
    """The closed form equals the integral of the project's jerk-limited ramp from speed
    to 0 (both the short profile that never reaches the acceleration bound and the long
    one)."""
    a_max, j_max = 0.8, 1.6
    segments = ramp_segments(speed, 0.0, 0.0, a_max, j_max)
    duration = sum(d for d, _ in segments)
    n = 20000
    dt = duration / n
    travelled = sum(ramp_sample(0.0, speed, 0.0, segments, 0.0, (k + 0.5) * dt)[0] * dt
                    for k in range(n))
    assert stopping_distance(speed, a_max, j_max) == pytest.approx(travelled, rel=1e-4)
    assert stopping_distance(0.0, a_max, j_max) == 0.0
