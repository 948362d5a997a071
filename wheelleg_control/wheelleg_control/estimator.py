"""State estimation from the IMU and the joint encoders only (no ground truth).

Natural frame: x along the torso's heading, z up, origin on the ground below the torso
CoM. Attitude and rates come from the IMU. In stance, height and vertical speed come
from the leg kinematics (axle below the torso, wheel of radius R on flat ground) and
the forward speed from wheel rolling (axle speed = R x absolute wheel spin rate, minus
the axle's motion relative to the torso). In flight they are integrated from the IMU's
specific force (a = R f + g). Wheel contact comes from the estimated wheel load with
hysteresis: the vertical ground force on each wheel from the torso-rooted leg dynamics,
F = J_c^{-T}(M ddq + h - tau), with ddq from differentiated joint rates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.rotations import quat_to_rows, rows_to_rpy
from wheelleg_control.torso_frame_model import TorsoFrameModel


@dataclass(frozen=True)
class EstimatorConfig:
    """contact_on / contact_off: wheel-load thresholds of the hysteresis [N];
    contact_height: a wheel off the ground regains contact only when its estimated
    lowest point is below this height [m] and it rises slower than contact_rise_speed
    [m/s] (in flight the load estimate, which leaves out the torso's angular
    acceleration, is too noisy to decide alone: just after liftoff the wheel is still
    low, but rising);
    filter_time: time constant of the differentiated rates (joint and axle) [s];
    accel_filter_time: time constant of the forward acceleration's low-pass [s] (it is
    fed back by Eq. 12's sliding surface; unfiltered, Bullet's step-to-step contact
    ripple drives that loop into a 250 Hz limit cycle)."""

    contact_on: float
    contact_off: float
    contact_height: float
    contact_rise_speed: float
    filter_time: float
    accel_filter_time: float

    def __post_init__(self) -> None:
        if not 0.0 <= self.contact_off < self.contact_on:
            raise ValueError(
                f"need 0 <= contact_off < contact_on, got {self.contact_off}, {self.contact_on}")
        if not (self.filter_time >= 0.0 and self.accel_filter_time >= 0.0):
            raise ValueError(
                f"filter times must be >= 0 s, got {self.filter_time}, {self.accel_filter_time}")


@dataclass(frozen=True)
class Measurements:
    """One sample of the sensors (what joint_states and imu/data carry)."""

    time: float  # [s]
    q: np.ndarray  # joint positions [rad], JOINT_NAMES order
    dq: np.ndarray  # joint velocities [rad/s]
    tau: np.ndarray  # applied joint efforts [N m]
    orientation: np.ndarray  # IMU orientation (x, y, z, w), world <- torso
    angular_velocity: np.ndarray  # IMU rate, torso frame [rad/s]
    specific_force: np.ndarray  # IMU linear acceleration incl. gravity, torso frame [m/s^2]


@dataclass(frozen=True)
class EstimatedState:
    """The torso's state in the natural frame and the legs' contact."""

    time: float  # [s]
    roll: float  # [rad]
    pitch: float  # [rad]
    yaw: float  # [rad]
    roll_rate: float  # [rad/s]
    pitch_rate: float  # [rad/s]
    yaw_rate: float  # about world z [rad/s]
    height: float  # torso CoM above the ground [m]
    vertical_velocity: float  # [m/s]
    forward_speed: float  # along the heading [m/s]
    forward_acceleration: float  # low-passed, see EstimatorConfig [m/s^2]
    axle_acceleration: np.ndarray  # per side (LEG_SIDES), along the heading [m/s^2]
    lean: float  # whole-robot CoM ahead of the mean axle, along the heading [m]
    lean_rate: float  # [m/s]
    com_height: float  # whole-robot CoM above the mean axle [m]
    wheel_load: np.ndarray  # per side, vertical ground force on the wheel [N]
    wheel_height: np.ndarray  # per side, lowest wheel point above the ground [m]
    contact: tuple[bool, bool]  # per side


class StateEstimator:
    """Recursive estimator; call :meth:`update` once per control tick."""

    def __init__(self, config: EstimatorConfig, model: TorsoFrameModel, gravity: float,
                 torso_mass: float) -> None:
        self.config = config
        self.model = model
        self.gravity = gravity
        self.torso_mass = torso_mass
        self.reset()

    def reset(self) -> None:
        """Forget the past (contact assumed on both wheels)."""
        self._last: Measurements | None = None
        self._ddq = [0.0] * 6  # joint accelerations [rad/s^2], JOINT_NAMES order
        self._last_dq: list[float] = []
        self._axle_speed = [0.0, 0.0]
        self._axle_accel = [0.0, 0.0]
        self._contact = [True, True]
        self._height = 0.0
        self._vz = 0.0
        self._vx = 0.0
        self._ax = 0.0

    def update(self, m: Measurements) -> EstimatedState:
        """The state at ``m.time`` from this and the previous measurements.

        3-vectors are plain floats here (see torso_frame_model's docstring: numpy's
        per-call overhead on them cost most of the control tick)."""
        cfg = self.config
        last = self._last
        dt = 0.0 if last is None else m.time - last.time
        rot = quat_to_rows(m.orientation)
        roll, pitch, yaw = rows_to_rpy(rot)
        # heading frame: yaw removed; natural-frame vectors = Rz(yaw)^T (world vectors)
        tilt = _tilt(rot, math.cos(yaw), math.sin(yaw))  # natural <- torso, rows
        tilt_x, tilt_y, tilt_z = tilt
        omega = m.angular_velocity.tolist()  # torso frame
        force = m.specific_force.tolist()
        accel_x = _dot(tilt_x, force)  # natural frame, a = R f + g
        accel_z = _dot(tilt_z, force) - self.gravity

        alpha = self._alpha(dt)
        dq = m.dq.tolist()
        if dt > 0.0:  # low-passed differences of the joint rates [rad/s^2]
            self._ddq = [a + alpha * ((v - v_last) / dt - a)
                         for a, v, v_last in zip(self._ddq, dq, self._last_dq)]
        self._last_dq = dq
        model = self.model
        model.update(m.q, m.dq, m.specific_force)

        r_wheel = model.wheel_radius
        heights, vz_kin, vx_kin = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
        loads, wheel_heights = [0.0, 0.0], [0.0, 0.0]
        # ground force on the wheel: tau = M ddq + h - J_c^T F  =>  J_c^T F = residual
        residual = model.dynamics_residual(np.array(self._ddq), m.tau)
        legs = (model.leg_kinematics(0), model.leg_kinematics(1))
        for side, leg in enumerate(legs):
            axle = leg.axle
            p_z = _dot(tilt_z, axle)  # axle below the torso CoM, natural frame
            v_rel = _add(_cross(omega, axle), leg.axle_velocity)  # torso frame
            v_rel_x, v_rel_z = _dot(tilt_x, v_rel), _dot(tilt_z, v_rel)
            axle_speed = r_wheel * (omega[1] + leg.spin_rate)
            heights[side] = -p_z + r_wheel
            vz_kin[side] = -v_rel_z
            vx_kin[side] = axle_speed - v_rel_x
            if dt > 0.0:
                raw = (axle_speed - self._axle_speed[side]) / dt
                self._axle_accel[side] += alpha * (raw - self._axle_accel[side])
            self._axle_speed[side] = axle_speed
            hip, knee, wheel = leg.joints
            loads[side] = _wheel_load(tilt_x, tilt_z, leg.contact_jacobian,
                                      (residual[hip], residual[knee], residual[wheel]))
            # lowest wheel point: from the last height estimate (in flight: IMU-integrated)
            wheel_heights[side] = self._height + self._vz * dt + p_z - r_wheel
            rising = self._vz + v_rel_z > cfg.contact_rise_speed
            if self._contact[side] and loads[side] < cfg.contact_off:
                self._contact[side] = False
            elif (not self._contact[side] and loads[side] > cfg.contact_on
                  and wheel_heights[side] < cfg.contact_height and not rising):
                self._contact[side] = True

        # whole-robot CoM relative to the mid-axle point
        com, com_v = model.com_position_velocity(self.torso_mass)
        left, right = legs
        rel = _sub(com.tolist(), _mid(left.axle, right.axle))
        rel_v = _sub(_add(_cross(omega, rel), com_v.tolist()),
                     _mid(left.axle_velocity, right.axle_velocity))
        contact = (self._contact[0], self._contact[1])
        if contact[0] or contact[1]:
            self._height = _contact_mean(heights, contact)
            self._vz = _contact_mean(vz_kin, contact)
            self._vx = _contact_mean(vx_kin, contact)
        else:  # flight: integrate the IMU
            self._height += self._vz * dt + 0.5 * accel_z * dt * dt
            self._vz += accel_z * dt
            self._vx += accel_x * dt
        self._ax += self._alpha(dt, cfg.accel_filter_time) * (accel_x - self._ax)
        self._last = m
        return EstimatedState(
            time=m.time, roll=roll, pitch=pitch, yaw=yaw,
            roll_rate=_dot(tilt_x, omega), pitch_rate=_dot(tilt_y, omega),
            yaw_rate=_dot(tilt_z, omega), height=self._height, vertical_velocity=self._vz,
            forward_speed=self._vx, forward_acceleration=self._ax,
            axle_acceleration=np.array(self._axle_accel), lean=_dot(tilt_x, rel),
            lean_rate=_dot(tilt_x, rel_v), com_height=_dot(tilt_z, rel),
            wheel_load=np.array(loads),
            wheel_height=np.array([0.0 if contact[0] else wheel_heights[0],
                                   0.0 if contact[1] else wheel_heights[1]]),
            contact=contact,
        )

    def _alpha(self, dt: float, tau: float | None = None) -> float:
        tau = self.config.filter_time if tau is None else tau
        return 1.0 if tau <= 0.0 or dt <= 0.0 else dt / (tau + dt)


# -- plain-float 3-vector helpers (sequences of 3 floats) ---------------------------------

def _tilt(rot, cy: float, sy: float) -> tuple[tuple[float, float, float], ...]:
    """Rows of Rz(yaw)^T R for R as row-major floats (rotations.quat_to_rows)."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    return ((cy * r00 + sy * r10, cy * r01 + sy * r11, cy * r02 + sy * r12),
            (-sy * r00 + cy * r10, -sy * r01 + cy * r11, -sy * r02 + cy * r12),
            (r20, r21, r22))


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _add(a, b) -> tuple[float, float, float]:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _sub(a, b) -> tuple[float, float, float]:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _mid(a, b) -> tuple[float, float, float]:
    """0.5 (a + b)."""
    return (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2]))


def _cross(a, b) -> tuple[float, float, float]:
    """a x b."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _contact_mean(values, contact: tuple[bool, bool]) -> float:
    """Mean of the two sides' ``values`` over the sides in contact (at least one)."""
    if contact[0] and contact[1]:
        return (values[0] + values[1]) / 2
    return values[0] if contact[0] else values[1]


def _wheel_load(tilt_x, tilt_z, contact_jacobian, residual) -> float:
    """Vertical ground force on a wheel [N]: F_z of the F = (F_x, F_z) minimizing
    |jac^T F - residual|, jac the x and z rows (natural frame, rows ``tilt_x``,
    ``tilt_z`` of natural <- torso) of the contact Jacobian over the leg's three joints
    (torso frame, rows x, y, z), ``residual`` their M ddq + h - tau [N m]. By hand:
    the 2 x 2 normal equations; 0 where they are singular."""
    (cx0, cx1, cx2), (cy0, cy1, cy2), (cz0, cz1, cz2) = contact_jacobian
    tx0, tx1, tx2 = tilt_x
    tz0, tz1, tz2 = tilt_z
    jac_x = (tx0 * cx0 + tx1 * cy0 + tx2 * cz0, tx0 * cx1 + tx1 * cy1 + tx2 * cz1,
             tx0 * cx2 + tx1 * cy2 + tx2 * cz2)
    jac_z = (tz0 * cx0 + tz1 * cy0 + tz2 * cz0, tz0 * cx1 + tz1 * cy1 + tz2 * cz1,
             tz0 * cx2 + tz1 * cy2 + tz2 * cz2)
    a00, a01, a11 = _dot(jac_x, jac_x), _dot(jac_x, jac_z), _dot(jac_z, jac_z)
    rhs0, rhs1 = _dot(jac_x, residual), _dot(jac_z, residual)
    det = a00 * a11 - a01 * a01
    if abs(det) < 1e-12:  # straight legs: no torque measures the wheel load
        return 0.0
    return (a00 * rhs1 - a01 * rhs0) / det
