"""The safe command: what the robot gets when no valid controller output is available."""

from __future__ import annotations

import numpy as np

from wheelleg_common.joints import JOINT_NAMES

_IS_WHEEL = np.array([name.endswith("_wheel") for name in JOINT_NAMES])


def safe_torques(joint_velocities: np.ndarray, damping: float) -> np.ndarray:
    """Zero wheel torque, damping ``-damping * dq`` on hips and knees [N m].

    The legs fold slowly instead of collapsing and the wheels roll free; JOINT_NAMES
    order, dq in [rad/s], damping in [N m s/rad]."""
    tau = -damping * np.asarray(joint_velocities, dtype=float)
    tau[_IS_WHEEL] = 0.0
    return tau
