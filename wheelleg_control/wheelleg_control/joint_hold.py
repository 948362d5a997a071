"""Joint-space hold: a bring-up controller that keeps hips and knees where they start.

Not a balance controller: the wheels get only damping, so the robot, an inverted
pendulum on wheels, tips over from its standing start. The whole-body controller
replaces it. :class:`JointHoldSession` is the joint_hold node's policy: the angles of the
first joint state are held; a state without every joint gets no answer.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.levels import ERROR, OK
from wheelleg_common.params import spec

_IS_WHEEL = np.array([name.endswith("_wheel") for name in JOINT_NAMES])


@dataclass(frozen=True)
class JointHoldConfig:
    """Gains: kp [N m/rad], kd [N m s/rad] on hips and knees; wheel_kd [N m s/rad]."""

    kp: float = spec("hip and knee stiffness", "N m/rad", low=0.0)
    kd: float = spec("hip and knee damping", "N m s/rad", low=0.0)
    wheel_kd: float = spec("wheel damping (the wheels are otherwise free)", "N m s/rad",
                           low=0.0)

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


@dataclass(frozen=True)
class HoldAnswer:
    """The answer to one joint state: torques [N m] in JOINT_NAMES order (None: no
    command), and a line to log at ``level`` ('' for none)."""

    torques: np.ndarray | None
    level: int = OK
    text: str = ""


class JointHoldSession:
    """Answers each joint state with the hold of the first state's hip and knee angles."""

    def __init__(self, config: JointHoldConfig) -> None:
        self.config = config
        self.controller: JointHold | None = None

    def answer(self, names: Sequence[str], position: Sequence[float],
               velocity: Sequence[float]) -> HoldAnswer:
        """The torques for a joint state (names, positions [rad], velocities [rad/s])."""
        try:
            index = [names.index(n) for n in JOINT_NAMES]
        except ValueError:
            return HoldAnswer(None, ERROR, f"joint_states lacks one of {JOINT_NAMES}: "
                                           f"{list(names)}")
        q = np.asarray(position)[index]
        dq = np.asarray(velocity)[index]
        text = ""
        if self.controller is None:
            self.controller = JointHold(self.config, q)
            text = f"holding joints at {np.round(q, 3).tolist()} rad"
        return HoldAnswer(self.controller.torques(q, dq), OK, text)
