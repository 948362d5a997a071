"""leg_symmetry.py: the spring between the axles acts on their difference only."""

import pytest

from wheelleg_control.leg_symmetry import SymmetryGains, scissor_force

GAINS = SymmetryGains(stiffness=4000.0, damping=250.0)


def test_pulls_the_leading_axle_back():
    """Right axle 2 cm ahead of the left, closing at 0.1 m/s: F_right = -(4000 * 0.02 +
    250 * -0.1) / 2 = -(80 - 25) / 2 = -27.5 N (back), the left gets +27.5 N."""
    assert scissor_force(GAINS, 0.05, 0.03, -0.05, 0.05) == pytest.approx(-27.5)


def test_common_mode_is_left_alone():
    """Both axles 5 cm ahead and moving together: no force (that is the lean's job)."""
    assert scissor_force(GAINS, 0.05, 0.05, 0.3, 0.3) == 0.0


def test_gains_must_be_non_negative():
    with pytest.raises(ValueError):
        SymmetryGains(stiffness=-1.0, damping=0.0)
