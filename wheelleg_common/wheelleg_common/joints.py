"""Joint names and order used on every topic and in every array of joint values."""

from __future__ import annotations

#: Order of joint values in every array the cores exchange (joint_states keeps names).
JOINT_NAMES: tuple[str, ...] = (
    "left_hip",
    "left_knee",
    "left_wheel",
    "right_hip",
    "right_knee",
    "right_wheel",
)

LEG_SIDES: tuple[str, ...] = ("left", "right")
LEG_JOINTS: tuple[str, ...] = ("hip", "knee", "wheel")


def joint_index(name: str) -> int:
    """Index of ``name`` in :data:`JOINT_NAMES` (ValueError if unknown)."""
    return JOINT_NAMES.index(name)
