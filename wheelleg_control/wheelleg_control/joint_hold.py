"""Joint-space hold: a bring-up controller that keeps hips and knees where they start.

Not a balance controller: the wheels get only damping, so the robot, an inverted
pendulum on wheels, tips over from its standing start. The whole-body controller
replaces it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wheelleg_common.joints import JOINT_NAMES

_IS_WHEEL = np.array([name.endswith("_wheel") for name in JOINT_NAMES])


@dataclass(frozen=True)
class JointHoldConfig:
    """Gains: kp [N m/rad], kd [N m s/rad] on hips and knees; wheel_kd [N m s/rad]."""

    kp: float
    kd: float
    wheel_kd: float

    def __post_init__(self) -> None:
        for name in ("kp", "kd", "wheel_kd"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")


class JointHold:
    """PD on hips and knees towards fixed angles, damping on the wheels."""

    def __init__(self, config: JointHoldConfig, q_ref: np.ndarray) -> None:
        self.config = config
        self.q_ref = np.array(q_ref, dtype=float)

    def torques(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Joint torques [N m] in JOINT_NAMES order for positions q [rad], dq [rad/s]."""
        c = self.config
        tau = c.kp * (self.q_ref - q) - c.kd * dq
        tau[_IS_WHEEL] = -c.wheel_kd * dq[_IS_WHEEL]
        return tau
