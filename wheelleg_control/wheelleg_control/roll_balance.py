"""Sideways balance in stance: the lean into a turn and the moment that holds the CoM
over the track (our addition; the paper's N_x is a PD on roll alone).

Seen from the front, the robot stands on two contact points a track b apart. Rolling
the torso moves the whole-robot CoM sideways by y_c (the legs roll with it: the hips
pitch only), and gravity then tips it further with the moment M g y_c about the
contact midpoint: a negative stiffness of M g h per radian of roll (h: CoM height above
the ground; ~420 N m/rad for this robot). Measured on main, the PD's 300 N m/rad is
less: a 50 N sideways push or a turn at 0.75 m/s^2 grew the roll until the robot fell.
In a turn the centripetal acceleration a = v w needs the ground's side force M a below
the CoM, which tips the robot outward with M a h.

So the legs are asked, on top of the PD, for the moment that balances both,

    N_x_ff = M (g y_c - a h),

and the roll reference leans into the turn by atan(a / g), where both cancel (y_c =
a h / g). y_c, h: the CoM from the mid-axle point, natural frame (heading x, z up), h
measured to the ground. Positive N_x rolls the torso about its x (REP-103).
"""

from __future__ import annotations

import math


def turn_lean(forward_speed: float, yaw_rate: float, gravity: float) -> float:
    """Roll [rad] that leans into a turn at ``forward_speed`` [m/s] and ``yaw_rate``
    [rad/s]: negative (left side down) turning left going forward."""
    return -math.atan2(forward_speed * yaw_rate, gravity)


def com_in_natural_frame(rel_x: float, rel_y: float, rel_z: float, roll: float,
                         pitch: float) -> tuple[float, float]:
    """(y, z) [m] in the natural frame of a torso-frame vector (rel_x, rel_y, rel_z) [m]
    with the torso at ``roll`` and ``pitch`` [rad] (R = Ry(pitch) Rx(roll), yaw removed)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    y = cr * rel_y - sr * rel_z
    z = -sp * rel_x + cp * (sr * rel_y + cr * rel_z)
    return y, z


def lateral_moment(total_mass: float, gravity: float, com_lateral: float,
                   com_height: float, lateral_acceleration: float) -> float:
    """N_x_ff [N m]: M (g y_c - a h) with y_c [m] the CoM left of the contact midpoint,
    h [m] its height above the ground and a [m/s^2] the centripetal acceleration (+ left)."""
    return total_mass * (gravity * com_lateral - lateral_acceleration * com_height)
