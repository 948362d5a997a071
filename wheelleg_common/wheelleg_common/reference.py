"""The body reference: what the planner asks of the whole-body controller.

Mirrors wheelleg_msgs/BodyReference; shared by the planner (which makes it) and the
controller (which tracks it) so neither depends on the other.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum


class Phase(IntEnum):
    """Jump phase; the numbers are wheelleg_msgs/BodyReference.PHASE_*."""

    STANCE = 0
    TAKEOFF = 1
    FLIGHT = 2
    BUFFER = 3


@dataclass(frozen=True)
class BodyReferenceSample:
    """One body reference (wheelleg_msgs/BodyReference) at a time."""

    phase: Phase
    phase_elapsed: float  # [s]
    torso_height: float  # torso CoM above the ground [m]
    torso_vertical_velocity: float  # [m/s]
    torso_vertical_acceleration: float  # [m/s²]
    forward_speed: float  # along the heading [m/s]
    forward_acceleration: float  # [m/s²]
    roll: float  # [rad]
    pitch: float  # [rad]
    yaw_rate: float  # [rad/s]
    wheel_x: float  # wheel bottom relative to the torso CoM [m]
    wheel_z: float  # [m]
    wheel_vx: float  # [m/s]
    wheel_vz: float  # [m/s]
    yaw_acceleration: float = 0.0  # d(yaw_rate)/dt [rad/s²]
