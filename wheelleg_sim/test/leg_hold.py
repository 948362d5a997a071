"""Test helper: step a world with the hips and knees held by a stiff joint PD."""

from __future__ import annotations

import numpy as np

from wheelleg_common.joints import JOINT_NAMES, LEG_SIDES
from wheelleg_sim.world import SimWorld

WHEELS = [JOINT_NAMES.index(f"{side}_wheel") for side in LEG_SIDES]
KP = np.array([5000.0, 5000.0, 0.0] * 2)  # hip/knee PD stiffness [N m/rad]
KD = np.array([50.0, 50.0, 0.0] * 2)  # [N m s/rad]


def hold_legs(world: SimWorld, q_ref: np.ndarray, wheel_torque: float, steps: int) -> None:
    """Step ``steps`` physics steps with hip/knee held at q_ref [rad] by the PD and a
    constant torque [N m] on both wheels."""
    for _ in range(steps):
        state = world.state()
        tau = KP * (q_ref - state.q) - KD * state.dq
        tau[WHEELS] = wheel_torque
        world.apply_torques(tau)
        world.step()
