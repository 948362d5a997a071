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

from dataclasses import dataclass

import numpy as np

from wheelleg_common.joints import LEG_SIDES
from wheelleg_common.rotations import matrix_to_rpy, quat_to_matrix
from wheelleg_control.torso_frame_model import TorsoFrameModel

_WHEEL_IDX = (2, 5)  # left, right wheels in JOINT_NAMES
_LEG_IDX = ((0, 1, 2), (3, 4, 5))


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
        self._ddq = np.zeros(6)
        self._axle_speed = np.zeros(2)
        self._axle_accel = np.zeros(2)
        self._contact = [True, True]
        self._height = 0.0
        self._vz = 0.0
        self._vx = 0.0
        self._ax = 0.0

    def update(self, m: Measurements) -> EstimatedState:
        """The state at ``m.time`` from this and the previous measurements."""
        dt = 0.0 if self._last is None else m.time - self._last.time
        rot = quat_to_matrix(m.orientation)
        roll, pitch, yaw = matrix_to_rpy(rot)
        # heading frame: yaw removed; natural-frame vectors = rot_h^T (world vectors)
        cy, sy = np.cos(yaw), np.sin(yaw)
        rot_h = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        tilt = rot_h.T @ rot  # natural <- torso
        omega_nat = tilt @ m.angular_velocity
        accel_nat = tilt @ m.specific_force - np.array([0.0, 0.0, self.gravity])

        model = self.model
        model.update(m.q, m.dq, m.specific_force)
        alpha = self._alpha(dt)
        if dt > 0.0:
            self._ddq += alpha * ((m.dq - self._last.dq) / dt - self._ddq)

        heights, vz_kin, vx_kin, loads = [], [], [], np.zeros(2)
        wheel_heights = np.zeros(2)
        com, com_v = model.com_position_velocity(self.torso_mass)
        axles, axle_vs = [], []
        mass, bias = model.mass_matrix(), model.bias_torques()
        residual = mass @ self._ddq + bias - m.tau
        for side in range(len(LEG_SIDES)):
            axle, axle_v = model.axle_position(side), model.axle_velocity(side)
            p = tilt @ axle
            v_rel = tilt @ (_cross(m.angular_velocity, axle) + axle_v)
            spin = m.angular_velocity[1] + model.wheel_spin_rate(side)
            axle_speed = model.wheel_radius * spin
            axles.append(axle)
            axle_vs.append(axle_v)
            heights.append(-p[2] + model.wheel_radius)
            vz_kin.append(-v_rel[2])
            vx_kin.append(axle_speed - v_rel[0])
            if dt > 0.0:
                raw = (axle_speed - self._axle_speed[side]) / dt
                self._axle_accel[side] += alpha * (raw - self._axle_accel[side])
            self._axle_speed[side] = axle_speed
            # ground force on the wheel: tau = M ddq + h - J_c^T F  =>  J_c^T F = residual
            idx = list(_LEG_IDX[side])
            jac = (tilt[[0, 2]] @ model.contact_jacobian(side))[:, idx]  # x, z rows: 2 x 3
            loads[side] = _least_squares_force(jac, residual[idx])[1]
            # lowest wheel point: from the last height estimate (in flight: IMU-integrated)
            wheel_heights[side] = self._height + self._vz * dt + p[2] - model.wheel_radius
            rising = self._vz + v_rel[2] > self.config.contact_rise_speed
            if self._contact[side] and loads[side] < self.config.contact_off:
                self._contact[side] = False
            elif (not self._contact[side] and loads[side] > self.config.contact_on
                  and wheel_heights[side] < self.config.contact_height and not rising):
                self._contact[side] = True

        rel = com - 0.5 * (axles[0] + axles[1])
        lean = tilt @ rel
        lean_v = tilt @ (_cross(m.angular_velocity, rel) + com_v - 0.5 * (axle_vs[0] + axle_vs[1]))
        in_contact = [s for s in range(2) if self._contact[s]]
        if in_contact:
            self._height = float(np.mean([heights[s] for s in in_contact]))
            self._vz = float(np.mean([vz_kin[s] for s in in_contact]))
            self._vx = float(np.mean([vx_kin[s] for s in in_contact]))
        else:  # flight: integrate the IMU
            self._height += self._vz * dt + 0.5 * accel_nat[2] * dt * dt
            self._vz += accel_nat[2] * dt
            self._vx += accel_nat[0] * dt
        self._ax += self._alpha(dt, self.config.accel_filter_time) * (accel_nat[0] - self._ax)
        self._last = m
        return EstimatedState(
            time=m.time, roll=roll, pitch=pitch, yaw=yaw,
            roll_rate=float(omega_nat[0]), pitch_rate=float(omega_nat[1]),
            yaw_rate=float(omega_nat[2]), height=self._height, vertical_velocity=self._vz,
            forward_speed=self._vx, forward_acceleration=self._ax,
            axle_acceleration=self._axle_accel.copy(), lean=float(lean[0]),
            lean_rate=float(lean_v[0]), com_height=float(lean[2]), wheel_load=loads,
            wheel_height=np.where(self._contact, 0.0, wheel_heights),
            contact=(self._contact[0], self._contact[1]),
        )

    def _alpha(self, dt: float, tau: float | None = None) -> float:
        tau = self.config.filter_time if tau is None else tau
        return 1.0 if tau <= 0.0 or dt <= 0.0 else dt / (tau + dt)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for 3-vectors (numpy's cross costs ~10 us a call on these)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _least_squares_force(jac: np.ndarray, residual: np.ndarray) -> np.ndarray:
    """F minimizing |jac^T F - residual| (jac 2 x 3): the normal equations, by hand."""
    a = jac @ jac.T
    rhs = jac @ residual
    det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
    if abs(det) < 1e-12:  # straight legs: no torque measures the wheel load
        return np.zeros(2)
    return np.array([a[1, 1] * rhs[0] - a[0, 1] * rhs[1],
                     a[0, 0] * rhs[1] - a[1, 0] * rhs[0]]) / det
