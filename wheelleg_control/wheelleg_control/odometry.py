"""Dead reckoning of the torso in the plane: REP-105's odom frame from the estimate, with
the covariance of its error model.

The controller's estimator gives the forward speed along the heading (wheel rolling,
blended with the accelerometer; the IMU alone in flight) and the yaw rate about the
vertical, corrected by the gyro bias it learns from the two wheels' speed difference.
:class:`PlanarOdometry` integrates both over each interval between two estimates, with
the interval's mean speed and mean heading (second order):
heading' = yaw rate, x' = v cos(heading), y' = v sin(heading). The heading starts at the
first estimate's yaw (the AHRS's) and then integrates the bias-corrected rate: a 6-axis
AHRS's yaw drifts with the gyro's uncorrected z bias (with the simulator's BMI088 preset
the AHRS yaw is 0.23 rad off after the 9 s paper scenario; the integrated rate 0.016).

The result is continuous and drifts (REP-105's odom): wheel slip, lateral sliding (the
wheels do not roll sideways) and the gyro's residual bias are not observed. Ground truth
is the simulator's ``ground_truth/odom``, never this.

Covariance of (x, y, heading), propagated as an extended Kalman filter's prediction
P' = F P F^T + G Q G^T with the two noises of :class:`OdometryNoise`: the distance of
each interval (variance proportional to the distance) and the heading (variance
proportional to time). Frame: odom, x and y at the torso CoM's start (0, 0) [m];
heading [rad] about z from the odom x axis, wrapped to (-pi, pi].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.params import spec


@dataclass(frozen=True)
class OdometryNoise:
    """The odometry's error model (``odom.*`` of config/controller.yaml, where each value's
    measurement is given): what the covariances on ``odom`` are made of."""

    distance_variance_rate: float = spec(
        "variance of the distance driven, per metre driven (wheel slip, rolling radius, "
        "the flights' IMU-integrated speed)", "m^2/m", low=0.0)
    heading_variance_rate: float = spec(
        "growth of the heading's variance (the gyro's residual bias and noise)",
        "rad^2/s", low=0.0)
    height_variance: float = spec("variance of the estimated torso height", "m^2", low=0.0)
    tilt_variance: float = spec("variance of the estimated roll and pitch", "rad^2", low=0.0)
    speed_variance: float = spec("variance of the estimated linear velocity, per axis",
                                 "m^2/s^2", low=0.0)
    rate_variance: float = spec("variance of the estimated angular velocity, per axis",
                                "rad^2/s^2", low=0.0)

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"odom.{name} must be finite and >= 0, got {value}")


#: No noise: the covariance stays zero (for tests of the integration alone).
NO_NOISE = OdometryNoise(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


class PlanarOdometry:
    """x, y [m] and heading [rad] of the torso in the odom frame, and their covariance;
    :meth:`update` with every estimate (each costs a few microseconds)."""

    def __init__(self, noise: OdometryNoise = NO_NOISE) -> None:
        self.noise = noise
        self.reset()

    def reset(self, x: float = 0.0, y: float = 0.0) -> None:
        """Start again at (x, y) [m], covariance zero; the next update sets the time and
        heading origin."""
        self.x, self.y, self.heading = x, y, 0.0
        # covariance of (x, y, heading): xx, xy, xh, yy, yh, hh [m^2, m^2, m rad, ...]
        self._p = [0.0] * 6
        self._last: tuple[float, float, float] | None = None  # (time, speed, yaw rate)

    @property
    def covariance(self) -> tuple[tuple[float, float, float], ...]:
        """The 3 x 3 covariance of (x [m], y [m], heading [rad]), rows."""
        xx, xy, xh, yy, yh, hh = self._p
        return ((xx, xy, xh), (xy, yy, yh), (xh, yh, hh))

    def update(self, time: float, forward_speed: float, yaw_rate: float,
               yaw: float) -> tuple[float, float]:
        """The position at ``time`` [s] given the forward speed [m/s] along the heading and
        the yaw rate [rad/s] then; ``yaw`` [rad] (the estimate's attitude) is only the first
        update's heading. An estimate not later than the last one, or with a non-finite
        value, moves nothing (and a non-finite one is not kept)."""
        if not all(map(math.isfinite, (time, forward_speed, yaw_rate, yaw))):
            return self.x, self.y
        last = self._last
        if last is None:
            self.heading = math.remainder(yaw, math.tau)
        else:
            t0, v0, w0 = last
            dt = time - t0
            if dt <= 0.0:
                return self.x, self.y
            turn = 0.5 * (w0 + yaw_rate) * dt
            mid = self.heading + 0.5 * turn
            distance = 0.5 * (v0 + forward_speed) * dt
            c, s = math.cos(mid), math.sin(mid)
            self.x += distance * c
            self.y += distance * s
            self.heading = math.remainder(self.heading + turn, math.tau)
            self._propagate(distance, c, s, dt)
        self._last = (time, forward_speed, yaw_rate)
        return self.x, self.y

    def _propagate(self, distance: float, c: float, s: float, dt: float) -> None:
        """P' = F P F^T + G Q G^T for one interval: F = d(x, y, h)'/d(x, y, h) (the heading
        error turns the interval's displacement), G the noises' directions (the distance
        along the mean heading; the heading, whose half moves the interval's midpoint)."""
        xx, xy, xh, yy, yh, hh = self._p
        a, b = -distance * s, distance * c  # d(x, y)/d(heading)
        xx, xy, yy = xx + 2 * a * xh + a * a * hh, xy + a * yh + b * xh + a * b * hh, \
            yy + 2 * b * yh + b * b * hh
        xh, yh = xh + a * hh, yh + b * hh
        qs = self.noise.distance_variance_rate * abs(distance)
        qh = self.noise.heading_variance_rate * dt
        xx += qs * c * c + qh * a * a / 4
        yy += qs * s * s + qh * b * b / 4
        xy += qs * c * s + qh * a * b / 4
        xh += qh * a / 2
        yh += qh * b / 2
        hh += qh
        self._p = [xx, xy, xh, yy, yh, hh]
