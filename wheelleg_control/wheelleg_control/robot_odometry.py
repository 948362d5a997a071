"""The robot's odometry as nav_msgs/Odometry carries it (no rclpy): pose in ``odom``,
twist in ``base_link``, both with covariances from the estimator's error model.

:class:`RobotOdometry` integrates every control tick's estimate (PlanarOdometry: x, y and
heading; the estimate's height, roll and pitch as they are) and, on the first tick at or
after each multiple of 1 / rate of sim time, gives an :class:`OdomSample`. The pose it
holds is also what /tf's ``odom -> base_link`` carries (tf_frames.py): the same floats
and the same quaternion function, so that the two agree to the last digit.

Frames (REP-103/105): pose = base_link (the torso CoM, the URDF's root) in odom, R =
Rz(heading) Ry(pitch) Rx(roll); twist in base_link, as diff_drive_controller's: linear
= R_tilt^T (v, 0, vz) with v the forward speed along the heading and vz the vertical
speed, angular = R_tilt^T (roll rate, pitch rate, yaw rate), the estimate's rates about
the heading frame's axes, R_tilt = Ry(pitch) Rx(roll).

Covariances (6 x 6, row-major, order x, y, z, rotation about x, y, z, as the message
says): x, y, heading and their cross terms from PlanarOdometry; z height_variance; roll
and pitch tilt_variance; the twist's diagonal speed_variance and rate_variance
(OdometryNoise, config/controller.yaml ``odom.*``, values measured there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_common.rotations import rpy_to_quat_xyzw
from wheelleg_control.estimator import EstimatedState
from wheelleg_control.odometry import OdometryNoise, PlanarOdometry
from wheelleg_control.tick_schedule import TickSchedule

Pose = tuple[float, float, float, float, float, float]  # x, y, z [m], roll, pitch, yaw [rad]


@dataclass(frozen=True)
class OdomSample:
    """One nav_msgs/Odometry's content (see the module doc for frames and order)."""

    stamp_ns: int  # [ns of sim time]
    position: tuple[float, float, float]  # [m] in odom
    orientation: tuple[float, float, float, float]  # (x, y, z, w) of base_link in odom
    linear: tuple[float, float, float]  # [m/s] in base_link
    angular: tuple[float, float, float]  # [rad/s] in base_link
    pose_covariance: tuple[float, ...]  # 36, row-major
    twist_covariance: tuple[float, ...]  # 36, row-major


class RobotOdometry:
    """See the module doc. ``rate`` [Hz of sim time] > 0: the odom topic's rate."""

    def __init__(self, noise: OdometryNoise, rate: float) -> None:
        if not (rate > 0.0 and math.isfinite(rate)):
            raise ValueError(f"odom_rate must be finite and > 0 Hz, got {rate}")
        self.noise = noise
        self.planar = PlanarOdometry(noise)
        self.schedule = TickSchedule(rate)
        self._estimate: EstimatedState | None = None

    def reset(self) -> None:
        """A new timeline (a restarted simulator): from (0, 0) again."""
        self.planar.reset()
        self.schedule.reset()
        self._estimate = None

    def update(self, estimate: EstimatedState) -> None:
        """Integrate one tick's estimate (a non-finite one moves nothing)."""
        self.planar.update(estimate.time, estimate.forward_speed, estimate.yaw_rate,
                           estimate.yaw)
        self._estimate = estimate

    @property
    def pose(self) -> Pose | None:
        """(x, y, z [m], roll, pitch, heading [rad]) of base_link in odom, None before the
        first estimate."""
        e = self._estimate
        if e is None:
            return None
        p = self.planar
        return (p.x, p.y, e.height, e.roll, e.pitch, p.heading)

    def sample(self, stamp_ns: int) -> OdomSample | None:
        """The odom message of this tick if one is due and the pose is finite, else None.
        ValueError (nothing to send) for a non-finite pose or twist."""
        e = self._estimate
        if e is None or not self.schedule.due(stamp_ns):
            return None
        pose = self.pose
        roll, pitch = e.roll, e.pitch
        linear = _untilt(roll, pitch, (e.forward_speed, 0.0, e.vertical_velocity))
        angular = _untilt(roll, pitch, (e.roll_rate, e.pitch_rate, e.yaw_rate))
        if not all(map(math.isfinite, pose + linear + angular)):
            raise ValueError(f"non-finite odometry pose {pose} or twist {linear + angular}: "
                             f"no odom at {stamp_ns * 1e-9:.3f} s")
        n = self.noise
        (xx, xy, xh), (_, yy, yh), (_, _, hh) = self.planar.covariance
        t = n.tilt_variance
        pose_cov = (
            xx, xy, 0.0, 0.0, 0.0, xh,
            xy, yy, 0.0, 0.0, 0.0, yh,
            0.0, 0.0, n.height_variance, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, t, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0, t, 0.0,
            xh, yh, 0.0, 0.0, 0.0, hh,
        )
        s, r = n.speed_variance, n.rate_variance
        twist_cov = tuple(([s, s, s, r, r, r][i] if i == j else 0.0)
                          for i in range(6) for j in range(6))
        return OdomSample(stamp_ns, pose[:3], rpy_to_quat_xyzw(*pose[3:]), linear, angular,
                          pose_cov, twist_cov)


def _untilt(roll: float, pitch: float,
            v: tuple[float, float, float]) -> tuple[float, float, float]:
    """(Ry(pitch) Rx(roll))^T v: a heading-frame vector in base_link."""
    cp, sp, cr, sr = math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
    x, y, z = v
    # Ry^T v, then Rx^T
    x1, z1 = cp * x - sp * z, sp * x + cp * z
    return (x1, cr * y + sr * z1, -sr * y + cr * z1)
