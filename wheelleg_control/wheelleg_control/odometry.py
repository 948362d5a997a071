"""Dead reckoning of the torso in the plane: REP-105's odom frame from the estimate.

The controller's estimator gives the forward speed along the heading and the yaw (IMU
attitude), not a position. :class:`PlanarOdometry` integrates the speed along the yaw,
x' = v cos(yaw), y' = v sin(yaw), over each interval between two estimates with the
interval's mean speed and mean heading (second order). The result is continuous and
drifts (REP-105's odom): wheel slip, the IMU's yaw drift and lateral motion (the wheels
do not roll sideways) are not observed. Ground truth is the simulator's
``ground_truth/odom``, never this.

Frame: odom, x and y at the torso CoM's start (0, 0) [m]; yaw [rad] about z from the
odom x axis, as the estimate's.
"""

from __future__ import annotations

import math


class PlanarOdometry:
    """x, y [m] of the torso in the odom frame; :meth:`update` with each estimate or
    every few (the controller: at its /tf rate, as accurate there, see tf_frames)."""

    def __init__(self) -> None:
        self.reset()

    def reset(self, x: float = 0.0, y: float = 0.0) -> None:
        """Start again at (x, y) [m]; the next update only sets the time origin."""
        self.x, self.y = x, y
        self._last: tuple[float, float, float] | None = None  # (time, speed, yaw)

    def update(self, time: float, forward_speed: float, yaw: float) -> tuple[float, float]:
        """The position at ``time`` [s] given the forward speed [m/s] along the heading
        ``yaw`` [rad] then. An estimate not later than the last one, or with a
        non-finite value, moves nothing (and a non-finite one is not kept)."""
        if not (math.isfinite(time) and math.isfinite(forward_speed) and math.isfinite(yaw)):
            return self.x, self.y
        last = self._last
        if last is not None:
            t0, v0, yaw0 = last
            dt = time - t0
            if dt <= 0.0:
                return self.x, self.y
            # mean heading over the interval, through the short way round (+-pi)
            heading = yaw0 + 0.5 * math.remainder(yaw - yaw0, math.tau)
            distance = 0.5 * (v0 + forward_speed) * dt
            self.x += distance * math.cos(heading)
            self.y += distance * math.sin(heading)
        self._last = (time, forward_speed, yaw)
        return self.x, self.y
