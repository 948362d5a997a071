"""Traction limit of the wheel torques in stance (our addition).

A wheel can push on the ground with at most mu F_z (F_z: its load, estimated from the
leg dynamics, estimator.py), so a wheel torque beyond R mu F_z plus what spins the wheel
up only spins it: the wheel slips, the rolling-speed estimate is fooled and the feedback
that follows drives the torque to its limit. Measured on main with the world's friction
0.5 (the controller told 1.0): at the end of the 0.45 m jump's buffer the load fell to
27 N, the balance asked 14 N m (traction for 2 N m), the wheels spun and the robot fell.

    |tau_wheel| <= R mu s F_z + tau_spin,

mu the ground's friction coefficient (config), s = 1, or slip_friction_scale while the
estimator sees that wheel slip, tau_spin [N m] the allowance for the wheel's own inertia.
"""

from __future__ import annotations

from dataclasses import dataclass

from wheelleg_common.params import spec


@dataclass(frozen=True)
class TractionConfig:
    """enabled: clamp the stance wheel torques; torque_allowance tau_spin [N m];
    slip_friction_scale s [-] in (0, 1] while a wheel slips."""

    enabled: bool = spec("clamp the stance wheel torques to what the ground can take")
    torque_allowance: float = spec(
        "tau_spin, the allowance for the wheel's own inertia; 0 = derived from the URDF",
                                   "N m", low=0.0)
    slip_friction_scale: float = spec("the cap's share of mu while the wheel slips", "",
                                      low=0.0, high=1.0)

    def __post_init__(self) -> None:
        if not self.torque_allowance >= 0.0:
            raise ValueError(f"torque_allowance must be >= 0 N m, got {self.torque_allowance}")
        if not 0.0 < self.slip_friction_scale <= 1.0:
            raise ValueError(
                f"slip_friction_scale must be in (0, 1], got {self.slip_friction_scale}")


def wheel_torque_limit(config: TractionConfig, ground_friction: float, wheel_radius: float,
                       load: float, slipping: bool) -> float:
    """The largest |wheel torque| [N m] the ground can take at ``load`` [N]."""
    scale = config.slip_friction_scale if slipping else 1.0
    return wheel_radius * ground_friction * scale * max(load, 0.0) + config.torque_allowance
