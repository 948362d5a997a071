"""The cmd_vel time-out (no rclpy): a velocity command holds only while it keeps coming.

As ros2_control's diff_drive_controller (``cmd_vel_timeout``, 0.5 s by default): a
commanding node publishes its cmd_vel repeatedly (teleop, Nav2's controller server at
its control rate); when none has come for ``timeout`` s of the planner's clock (sim time
on a sim-time graph, so that a lockstep run is the same under any load) while the robot
was commanded to move, the planner commands zero speed and yaw rate, which it ramps
within its limits (a jump in progress is finished first: the planner defers velocity
commands to its end). The next cmd_vel drives again.
"""

from __future__ import annotations

import math


class CmdVelTimeout:
    """``timeout`` [s] > 0, or 0 = off (a cmd_vel holds until the next one)."""

    def __init__(self, timeout: float) -> None:
        if not (timeout >= 0.0 and math.isfinite(timeout)):
            raise ValueError(f"cmd_vel_timeout must be finite and >= 0 s, got {timeout}")
        self.timeout = timeout
        self.last_heard: float | None = None  # [s] plan time of the last cmd_vel
        self.moving = False  # the last command asked for motion
        self.timed_out = False  # stopped by the time-out, no cmd_vel since
        self.count = 0  # time-outs so far

    def heard(self, t: float, moving: bool) -> bool:
        """A cmd_vel at ``t`` [s] (``moving``: a non-zero speed or yaw rate); True if it
        ends a time-out (commands are back)."""
        was = self.timed_out
        self.last_heard, self.moving, self.timed_out = t, moving, False
        return was

    def expired(self, t: float) -> bool:
        """True once when, at ``t`` [s], the last cmd_vel asked for motion and is older
        than the time-out."""
        if (self.timeout == 0.0 or not self.moving or self.timed_out
                or self.last_heard is None or t - self.last_heard <= self.timeout):
            return False
        self.timed_out, self.moving = True, False
        self.count += 1
        return True

    def restart(self) -> None:
        """A restarted clock: the last cmd_vel's time was on the old timeline (the
        session replays the last command on the new one, which is heard then)."""
        self.last_heard, self.moving, self.timed_out = None, False, False

    def age(self, t: float) -> float | None:
        """Seconds since the last cmd_vel at ``t``, None before any."""
        return None if self.last_heard is None else t - self.last_heard

    def describe(self) -> str:
        """The time-out's value, for the log and diagnostics."""
        return f"{self.timeout:g} s" if self.timeout > 0.0 else "off"
