"""The robot seen from its torso: legs as chains rooted at the torso (Pinocchio).

Used for the leg kinematics of the estimator (axle positions and velocities relative
to the torso CoM), the swing-leg model of flight (paper Eq. 6 and Eq. 16: hip/knee
C + G terms and the foot Jacobian) and the wheel-load estimate.

The torso is taken as the fixed base. It is not inertial: its acceleration enters as an
effective gravity g_eff = g - a_torso = -f, where f is the IMU's specific force in the
torso frame (f = +g z at rest; f = 0 in free fall, where the legs weigh nothing relative
to the torso). Frames: the torso frame (x forward, y left, z up; REP-103).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from wheelleg_common.joints import JOINT_NAMES, LEG_SIDES


class TorsoFrameModel:
    """Kinematics and dynamics of both legs with the torso as the base."""

    def __init__(self, urdf_xml: str, wheel_radius: float) -> None:
        self.model = pin.buildModelFromXML(urdf_xml)
        self.data = self.model.createData()
        self.wheel_radius = wheel_radius
        names = [self.model.names[i] for i in range(1, self.model.njoints)]
        if tuple(names) != JOINT_NAMES:
            raise ValueError(f"URDF joints {names} are not {list(JOINT_NAMES)}")
        self._axle_frames = [
            self.model.getFrameId(f"{side}_wheel", pin.FrameType.JOINT) for side in LEG_SIDES
        ]
        # v index of each joint (JOINT_NAMES order) and q index (continuous wheels: cos, sin)
        self._idx_v = [self.model.joints[i].idx_v for i in range(1, self.model.njoints)]
        self._q = pin.neutral(self.model)
        self._dq = np.zeros(self.model.nv)
        self._jacobians: list[np.ndarray] = []

    def _to_pin_q(self, q: np.ndarray) -> np.ndarray:
        out = self._q
        for i, joint_id in enumerate(range(1, self.model.njoints)):
            joint = self.model.joints[joint_id]
            if joint.nq == 2:  # continuous joint: (cos, sin)
                out[joint.idx_q] = np.cos(q[i])
                out[joint.idx_q + 1] = np.sin(q[i])
            else:
                out[joint.idx_q] = q[i]
        return out

    def update(self, q: np.ndarray, dq: np.ndarray, specific_force: np.ndarray) -> None:
        """Compute kinematics and dynamics at joint angles q [rad], rates dq [rad/s]
        (JOINT_NAMES order) with the IMU specific force [m/s^2] in the torso frame."""
        pin_q = self._to_pin_q(np.asarray(q, dtype=float))
        self._dq[self._idx_v] = dq
        self.model.gravity.linear = -np.asarray(specific_force, dtype=float)
        pin.computeJointJacobians(self.model, self.data, pin_q)
        pin.updateFramePlacements(self.model, self.data)
        self._jacobians = [
            pin.getFrameJacobian(self.model, self.data, f, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            for f in self._axle_frames
        ]
        self._bias = pin.rnea(self.model, self.data, pin_q, self._dq, np.zeros(self.model.nv))
        pin.centerOfMass(self.model, self.data, pin_q, self._dq)
        self._mass = pin.crba(self.model, self.data, pin_q)
        self._mass = np.triu(self._mass) + np.triu(self._mass, 1).T

    def axle_position(self, side: int) -> np.ndarray:
        """Wheel axle of leg ``side`` (LEG_SIDES index) from the torso CoM, torso frame [m]."""
        return self.data.oMf[self._axle_frames[side]].translation.copy()

    def axle_velocity(self, side: int) -> np.ndarray:
        """Axle velocity relative to the torso from joint motion, torso frame [m/s]."""
        return self._jacobians[side][:3] @ self._dq

    def axle_jacobian(self, side: int) -> np.ndarray:
        """d(axle position)/d(q) in the torso frame, 3 x 6 (JOINT_NAMES columns) [m/rad]."""
        return self._jacobians[side][:3][:, self._idx_v]

    def wheel_spin_rate(self, side: int) -> float:
        """Wheel angular velocity about the torso's y axis relative to the torso [rad/s]."""
        return float(self._jacobians[side][4] @ self._dq)

    def com_position_velocity(self, torso_mass: float) -> tuple[np.ndarray, np.ndarray]:
        """Whole-robot CoM from the torso CoM [m] and its velocity from joint motion
        [m/s], torso frame. (Pinocchio's CoM of a fixed-base model leaves the base out:
        the torso's mass, at the origin, is added here.)"""
        legs = self.data.mass[0]
        scale = legs / (legs + torso_mass)
        return self.data.com[0] * scale, self.data.vcom[0] * scale

    def bias_torques(self) -> np.ndarray:
        """C(q, dq) dq + G_eff(q) with the torso fixed, JOINT_NAMES order [N m]."""
        return self._bias[self._idx_v].copy()

    def mass_matrix(self) -> np.ndarray:
        """Joint-space inertia M(q), 6 x 6, JOINT_NAMES order [kg m^2]."""
        return self._mass[np.ix_(self._idx_v, self._idx_v)]

    def contact_jacobian(self, side: int) -> np.ndarray:
        """Jacobian of the wheel's lowest point (a material point of the wheel, R below
        the axle along the torso's -z), torso frame, 3 x 6 [m/rad]."""
        jac = self._jacobians[side]
        r = np.array([0.0, 0.0, -self.wheel_radius])
        return (jac[:3] - pin.skew(r) @ jac[3:])[:, self._idx_v]
