"""The robot's motion envelope in SI units (no rclpy).

Where the robot stands and how fast it may move: the stand height H0 and the speed,
acceleration, jerk and yaw-rate limits. ``RobotModel.envelope`` derives it from the
shared settings' design numbers (``config/robot.yaml`` ``envelope.*``, in the robot's
natural units) for one robot; the planner plans within it, the controller's controlled
stop and plan check use it, the simulator starts the robot at H0.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RobotEnvelope:
    """The envelope of one robot under gravity ``gravity``."""

    gravity: float  # g [m/s^2]
    stand_height: float  # H0: torso CoM height above flat ground in stance [m]
    max_forward_speed: float  # |forward speed| bound [m/s]
    max_forward_acceleration: float  # |forward acceleration| of the speed ramp [m/s^2]
    max_forward_jerk: float  # |forward jerk| of the speed ramp [m/s^3]
    max_yaw_rate: float  # |yaw rate| bound [rad/s]
    max_yaw_acceleration: float  # the yaw-rate reference ramps at this [rad/s^2]

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"envelope: {field.name} must be finite and > 0, got {value}")

    def describe(self) -> str:
        """The limits in one line, with units."""
        return (f"H0 {self.stand_height:g} m, speed <= {self.max_forward_speed:g} m/s, "
                f"acceleration <= {self.max_forward_acceleration:g} m/s^2, jerk <= "
                f"{self.max_forward_jerk:g} m/s^3, yaw rate <= {self.max_yaw_rate:g} rad/s, "
                f"yaw acceleration <= {self.max_yaw_acceleration:g} rad/s^2")
