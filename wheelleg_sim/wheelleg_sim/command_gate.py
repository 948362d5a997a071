"""Validation of incoming torque commands and the simulator's safe fallback (no rclpy).

The simulator applies, each control period, either the command that answers the state
it published, the last valid command (for at most ``hold_time``), or the safe command:
zero wheel torque and viscous damping on hips and knees.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.safety import safe_torques


class CommandSource(enum.Enum):
    """Where the torques applied in one control period came from."""

    COMMAND = "command"  # the command received for this period
    HELD = "held"  # the last valid command, within hold_time
    SAFE = "safe"  # the safe command (no valid command, or too old)


@dataclass(frozen=True)
class GateConfig:
    """Parameters of :class:`CommandGate`.

    hold_time: how long the last valid command is reused when none (or a bad one)
        arrives [s of sim time].
    safe_damping: viscous damping of hips and knees in the safe command [N m s/rad].
    """

    hold_time: float
    safe_damping: float

    def __post_init__(self) -> None:
        if not self.hold_time >= 0.0:
            raise ValueError(f"hold_time must be >= 0 s, got {self.hold_time}")
        if not self.safe_damping >= 0.0:
            raise ValueError(f"safe_damping must be >= 0 N m s/rad, got {self.safe_damping}")


def parse_command(names: Sequence[str], efforts: Sequence[float]) -> np.ndarray:
    """Efforts in JOINT_NAMES order from a named command; ValueError says what is wrong.

    Every joint must be named exactly once, with one finite effort per name [N m].
    """
    if len(names) != len(efforts):
        raise ValueError(f"{len(names)} names but {len(efforts)} efforts")
    unknown = sorted(set(names) - set(JOINT_NAMES))
    if unknown:
        raise ValueError(f"unknown joint name(s) {unknown}; expected {list(JOINT_NAMES)}")
    if len(set(names)) != len(names):
        raise ValueError("a joint is named twice")
    missing = sorted(set(JOINT_NAMES) - set(names))
    if missing:
        raise ValueError(f"missing joint(s) {missing}: every command sets all six joints")
    tau = np.empty(len(JOINT_NAMES))
    for name, effort in zip(names, efforts):
        tau[JOINT_NAMES.index(name)] = effort
    if not np.all(np.isfinite(tau)):
        raise ValueError(f"non-finite effort in {tau.tolist()}")
    return tau


class CommandGate:
    """Chooses the torques for each control period from what arrived."""

    def __init__(self, config: GateConfig) -> None:
        self._config = config
        self._last_valid: np.ndarray | None = None
        self._last_valid_time = -np.inf

    def accept(self, tau: np.ndarray, time: float) -> None:
        """Record a valid command received for sim time ``time`` [s]."""
        self._last_valid = np.array(tau, dtype=float)
        self._last_valid_time = time

    def fallback(self, time: float, joint_velocities: np.ndarray) -> tuple[np.ndarray, CommandSource]:
        """Torques when no valid command answers the period starting at ``time`` [s]."""
        if self._last_valid is not None and time - self._last_valid_time <= self._config.hold_time:
            return self._last_valid.copy(), CommandSource.HELD
        return safe_torques(joint_velocities, self._config.safe_damping), CommandSource.SAFE

    def reset(self) -> None:
        """Forget the last valid command."""
        self._last_valid = None
        self._last_valid_time = -np.inf
