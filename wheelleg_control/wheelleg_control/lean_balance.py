"""Lean balance: the one term the paper's structure lacks (our addition, measured).

In stance the robot is a wheeled inverted pendulum. Eq. 15 gives each wheel the torque
that holds its leg's moment about the axle, which acts like a proportional feedback on
how far the whole-robot CoM is ahead of the axles (the lean) but has no damping. Measured
in the in-process loop without this term: driving, the lean rings at 2.7 Hz (8.6 mm
peak to peak, 0.1 mm with it); in the paper's scenario the robot falls after the first
landing (test_closed_loop.py). This term adds, on both wheels, the torque that gives
the axles the acceleration

    a = kp (lean - lean_ref) + kd (lean_rate - lean_rate_ref),
    tau_extra = M R a / 2 per wheel   (M the robot's mass, R the wheel radius),

with lean_ref = a_ref h / g, where the CoM must be for the commanded forward
acceleration a_ref (h: CoM height above the axles; the ZMP condition), lean_rate_ref = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

from wheelleg_common.params import spec


@dataclass(frozen=True)
class LeanGains:
    """enabled: add the term; kp [1/s^2], kd [1/s] on the lean [m] and its rate [m/s]."""

    enabled: bool = spec("add the lean balance term (false: the paper's structure alone)")
    kp: float = spec("on the CoM-ahead-of-axle lean; 0 = derived from the URDF", "1/s^2", low=0.0)
    kd: float = spec("on the lean's rate; 0 = derived from the URDF", "1/s", low=0.0)

    def __post_init__(self) -> None:
        if not (self.kp >= 0.0 and self.kd >= 0.0):
            raise ValueError(f"lean gains must be >= 0, got kp={self.kp}, kd={self.kd}")


def lean_balance_torque(gains: LeanGains, lean: float, lean_rate: float, com_height: float,
                        accel_ref: float, total_mass: float, wheel_radius: float,
                        gravity: float) -> float:
    """Extra torque on each wheel [N m] (positive rolls forward)."""
    if not gains.enabled:
        return 0.0
    lean_ref = accel_ref * com_height / gravity
    accel = gains.kp * (lean - lean_ref) + gains.kd * lean_rate
    return 0.5 * total_mass * wheel_radius * accel
