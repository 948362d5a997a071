"""The payload the controller is not told about, estimated online from the stance forces.

In stance the ground carries the whole robot: the vertical wheel loads the estimator
reads from the leg torques (EstimatedState.wheel_load, the torques that hold the torso up
mapped through each leg's contact Jacobian) sum to (M + m_p)(g + a_z), with M the URDF's
mass, m_p the payload and a_z the CoM's vertical acceleration. While the robot is
quasi-static vertically (both wheels down, no jump planned, the height reference not
accelerating, the torso not moving up or down) a_z ~ 0 and

    m_p = sum(wheel_load) / g - M,

low-passed with ``time_constant``, bounded to +-``max_fraction`` of the torso's mass, and 0
within ``deadband`` (the URDF's masses are not known better).
In flight and through a jump the estimate is held. The controller adds it to the torso
(at the torso's CoM: an off-centre payload's lever is left to the balance loop, which
leans the robot until the true CoM is over the wheels).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.params import spec


@dataclass(frozen=True)
class PayloadConfig:
    """``controller.payload.*`` of config/controller.yaml."""

    enabled: bool = spec("estimate the payload and use it (false: the URDF's mass)")
    time_constant: float = spec("low-pass of the stance weight", "s", low=1e-3)
    max_fraction: float = spec("|estimate| stays within this x the torso's URDF mass", "",
                               low=0.0)
    max_height_acceleration: float = spec(
        "updated only while |the height reference's acceleration| is below this", "m/s^2",
        low=0.0)
    max_vertical_speed: float = spec("... and |the torso's vertical speed| below this",
                                     "m/s", low=0.0)
    deadband: float = spec("an |estimate| below this is taken as 0 (no payload)", "kg",
                           low=0.0)


class PayloadEstimator:
    """m_p [kg] of a robot of URDF mass ``total_mass`` [kg] and torso mass
    ``torso_mass`` [kg] under ``gravity`` [m/s^2]."""

    def __init__(self, config: PayloadConfig, total_mass: float, torso_mass: float,
                 gravity: float) -> None:
        self.config = config
        self.total_mass = total_mass
        self.bound = config.max_fraction * torso_mass
        self.gravity = gravity
        self.raw = 0.0  # the low-passed estimate [kg]
        self.updating = False  # the last update took a measurement

    @property
    def mass(self) -> float:
        """The estimate the controller uses [kg]: 0 within the deadband."""
        return self.raw if abs(self.raw) >= self.config.deadband else 0.0

    def reset(self) -> None:
        """Back to no payload."""
        self.raw, self.updating = 0.0, False

    def update(self, dt: float, wheel_loads: tuple[float, float], both_down: bool,
               jump_planned: bool, height_acceleration_ref: float,
               vertical_speed: float) -> float:
        """One control tick of ``dt`` [s]: the wheel loads [N] (per side), whether both
        wheels are down, whether a jump is under way, the height reference's acceleration
        [m/s^2] and the torso's vertical speed [m/s]; returns the estimate [kg]."""
        c = self.config
        load = sum(wheel_loads)
        self.updating = (c.enabled and both_down and not jump_planned and dt > 0.0
                         and abs(height_acceleration_ref) <= c.max_height_acceleration
                         and abs(vertical_speed) <= c.max_vertical_speed
                         and math.isfinite(load))
        if self.updating:
            measured = load / self.gravity - self.total_mass
            self.raw += min(dt / c.time_constant, 1.0) * (measured - self.raw)
            self.raw = min(max(self.raw, -self.bound), self.bound)
        return self.mass
