"""roll_balance.py: the lean into a turn and the moment about the contact line."""

import math

import pytest

from wheelleg_control.roll_balance import com_in_natural_frame, lateral_moment, turn_lean

G = 9.81


def test_turn_lean_balances_the_centripetal_moment():
    """At the lean of a left turn the CoM, h above the ground, sits y_c = h tan(lean) to
    the left, and M (g y_c - a h) = 0: the ground's side force tips no more."""
    v, w, h, m = 2.0, 0.75, 0.8, 51.0
    lean = turn_lean(v, w, G)
    assert lean == pytest.approx(-math.atan(1.5 / G))
    y_c = -h * math.tan(lean)  # negative roll puts the CoM to +y
    assert lateral_moment(m, G, y_c, h, v * w) == pytest.approx(0.0, abs=1e-9)
    assert turn_lean(-v, w, G) == pytest.approx(-lean)  # backing up: the other way


def test_gravity_moment_opposes_a_roll():
    """Rolled right (+roll) the CoM above the axles moves right (-y): N_x_ff = M g y_c < 0
    rolls back left; its size is M g h sin(roll) for a CoM straight above the mid-axle."""
    roll, h = 0.05, 0.7
    y, z = com_in_natural_frame(0.0, 0.0, h, roll, 0.0)
    assert y == pytest.approx(-h * math.sin(roll))
    assert z == pytest.approx(h * math.cos(roll))
    assert lateral_moment(51.0, G, y, z + 0.15, 0.0) == pytest.approx(-51.0 * G * h * math.sin(roll))


def test_pitch_moves_height_not_side():
    """A pitched torso moves the CoM along x and z, not y."""
    y, z = com_in_natural_frame(0.1, 0.0, 0.7, 0.0, 0.2)
    assert y == 0.0
    assert z == pytest.approx(-math.sin(0.2) * 0.1 + math.cos(0.2) * 0.7)
