"""ReferencePlan <-> wheelleg_msgs/BodyPlan (plan_message.py)."""

from __future__ import annotations

import math

import pytest

from wheelleg_common.plan import PiecewiseCubic, ReferencePlan


def test_message_round_trip_is_exact_and_bad_plans_are_refused():
    """plan -> BodyPlan -> plan gives the same numbers to the last bit; a message with
    uneven sizes, decreasing knots, a NaN, an unknown phase or a last segment that is not
    constant is refused with a reason."""
    from wheelleg_ros.plan_message import plan_from_message, plan_to_message

    plan = ReferencePlan.standing(0.0, 0.85, 0.0, 0.0).with_channel(
        "forward_speed", 0.5, PiecewiseCubic((0.5, 1.5), (0.0, 0.1, 0.4, 0.0, 0.5, 0.0, 0.0, 0.0)))
    msg = plan_to_message(plan, 2, 0.5, 0, "base_footprint")
    back = plan_from_message(msg)
    assert back == plan
    assert back.sample(1.0) == plan.sample(1.0)

    def broken(edit):
        m = plan_to_message(plan, 2, 0.5, 0, "base_footprint")
        edit(m)
        with pytest.raises(ValueError) as err:
            plan_from_message(m)
        return str(err.value)

    assert "coefficients" in broken(lambda m: m.forward_speed.coefficients.pop())
    assert "strictly increase" in broken(lambda m: setattr(m.forward_speed, "knots",
                                                           type(m.forward_speed.knots)("d", [0.0, 1.5, 0.5])))
    assert "non-finite" in broken(lambda m: m.torso_height.coefficients.__setitem__(0, math.nan))
    assert "unknown phase" in broken(lambda m: m.phases.__setitem__(0, 7))
    assert "not constant" in broken(lambda m: m.forward_speed.coefficients.__setitem__(-2, 1.0))
