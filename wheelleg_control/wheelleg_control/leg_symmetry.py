"""Keeps the two legs together in stance: a virtual spring between the axles (our addition).

The force distribution of Eqs. 13-15 sets each leg's wrench on the torso, not its pose:
nothing in it holds the two legs at the same pitch. Their difference, the two axles
moving fore and aft against each other in the torso frame ("scissoring"), is a free
mode, and every differential wheel torque (the yaw control, a push, a wheel slipping)
drives it. Measured on main with a yaw-rate command: axles up to 0.45 m apart, no turn.

The spring acts along the torso's x, between the axles only (the common mode is the
lean balance's and the speed control's):

    d = x_right - x_left  (axle x positions in the torso frame [m]),
    F_right = -(k d + c d') / 2,   F_left = +(k d + c d') / 2   [N, along torso x],
    tau_hip, tau_knee += J_x^T F   (each leg's axle Jacobian, x row).

Its reaction on the torso is the yaw moment (b_hip / 2)(k d + c d') that turns the torso
with the legs (b_hip: hip spacing).
"""

from __future__ import annotations

from dataclasses import dataclass

from wheelleg_common.params import spec


@dataclass(frozen=True)
class SymmetryGains:
    """stiffness k [N/m] and damping c [N s/m] of the spring on the axles' x difference."""

    stiffness: float = spec(
        "k of the spring on the axles' x difference; 0 = derived from the URDF", "N/m", low=0.0)
    damping: float = spec("c of that spring; 0 = derived from the URDF", "N s/m", low=0.0)

    def __post_init__(self) -> None:
        if not (self.stiffness >= 0.0 and self.damping >= 0.0):
            raise ValueError(f"leg symmetry gains must be >= 0, got {self.stiffness}, "
                             f"{self.damping}")


def scissor_force(gains: SymmetryGains, right_x: float, left_x: float, right_vx: float,
                  left_vx: float) -> float:
    """F_right [N] along the torso's x (F_left = -F_right) from the axles' x [m] and x
    velocities [m/s] relative to the torso, torso frame."""
    return -0.5 * (gains.stiffness * (right_x - left_x) + gains.damping * (right_vx - left_vx))
