"""The robot seen from its torso: legs as chains rooted at the torso (Pinocchio).

Used for the leg kinematics of the estimator (axle positions and velocities relative
to the torso CoM), the swing-leg model of flight (paper Eq. 6 and Eq. 16: hip/knee
C + G terms and the foot Jacobian) and the wheel-load estimate.

The torso is taken as the fixed base. It is not inertial: its acceleration enters as an
effective gravity g_eff = g - a_torso = -f, where f is the IMU's specific force in the
torso frame (f = +g z at rest; f = 0 in free fall, where the legs weigh nothing relative
to the torso). Frames: the torso frame (x forward, y left, z up; REP-103).

Per control tick the Pinocchio calls cost ~0.5 us each; what costs is the Python around
them. So :meth:`TorsoFrameModel.update` does only the algorithms, and
:meth:`TorsoFrameModel.leg_kinematics` hands one leg's kinematics over as plain floats
(the per-tick callers do their 3-vector arithmetic on floats, not small numpy arrays).
"""

from __future__ import annotations

import math
import operator
from typing import NamedTuple, Sequence

import numpy as np
import pinocchio as pin

from wheelleg_common.joints import JOINT_NAMES, LEG_JOINTS, LEG_SIDES

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

Vec3 = Sequence[float]


class LegKinematics(NamedTuple):
    """One leg at the last :meth:`TorsoFrameModel.update`, torso frame, as plain floats.

    joints: the leg's (hip, knee, wheel) indices in JOINT_NAMES;
    axle / axle_velocity: axle_position / axle_velocity [m, m/s];
    spin_rate: wheel_spin_rate [rad/s];
    jacobian / contact_jacobian: rows x, y, z of axle_jacobian / contact_jacobian over
    the leg's (hip, knee, wheel) columns [m/rad] (the other leg's columns are zero)."""

    joints: tuple[int, int, int]
    axle: Vec3
    axle_velocity: Vec3
    spin_rate: float
    jacobian: Sequence[Vec3]
    contact_jacobian: Sequence[Vec3]


class TorsoFrameModel:
    """Kinematics and dynamics of both legs with the torso as the base."""

    def __init__(self, urdf_xml: str, wheel_radius: float) -> None:
        self.model = pin.buildModelFromXML(urdf_xml)
        self.data = self.model.createData()
        self.wheel_radius = wheel_radius
        model = self.model
        names = [model.names[i] for i in range(1, model.njoints)]
        if tuple(names) != JOINT_NAMES:
            raise ValueError(f"URDF joints {names} are not {list(JOINT_NAMES)}")
        self._axle_frames = [
            model.getFrameId(f"{side}_wheel", pin.FrameType.JOINT) for side in LEG_SIDES
        ]
        self._leg_joints = [
            tuple(JOINT_NAMES.index(f"{side}_{j}") for j in LEG_JOINTS) for side in LEG_SIDES
        ]
        joints = [model.joints[i] for i in range(1, model.njoints)]
        # v index of each joint (JOINT_NAMES order) and q index (continuous wheels: cos, sin)
        self._idx_v = [j.idx_v for j in joints]
        self._v_in_order = self._idx_v == list(range(model.nv))
        # picks a leg's (hip, knee, wheel) entries out of a Jacobian row (pin v order)
        self._leg_columns = [operator.itemgetter(*(self._idx_v[j] for j in joints))
                             for joints in self._leg_joints]
        self._q_revolute = [(i, j.idx_q) for i, j in enumerate(joints) if j.nq == 1]
        self._q_continuous = [(i, j.idx_q) for i, j in enumerate(joints) if j.nq == 2]
        self._q = pin.neutral(model)
        self._q_values = self._q.tolist()
        self._dq = np.zeros(model.nv)
        self._zero_v = np.zeros(model.nv)
        # crba fills the upper triangle of M: mirror it (M[i, j] = M[j, i] for i > j)
        self._upper = np.triu(np.ones((model.nv, model.nv), dtype=bool))
        self._jacobians: list[np.ndarray] = []
        self._mass: np.ndarray | None = None
        self._oMf = self.data.oMf  # the frame placements (a view: updated in place)
        self._gravity = model.gravity  # a view: setting its linear part sets the model's
        pin.centerOfMass(model, self.data, self._q)
        self._legs_mass = float(self.data.mass[0])  # what centerOfMass sums, constant
        self._legs: list[LegKinematics | None] = [None, None]

    def _to_pin_q(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio's configuration vector of joint angles q [rad] (JOINT_NAMES order)."""
        out = self._q_values
        values = np.asarray(q, dtype=float).tolist()
        for i, idx in self._q_revolute:
            out[idx] = values[i]
        for i, idx in self._q_continuous:  # continuous joint: (cos, sin)
            out[idx] = math.cos(values[i])
            out[idx + 1] = math.sin(values[i])
        self._q = np.array(out)
        return self._q

    def update(self, q: np.ndarray, dq: np.ndarray, specific_force: np.ndarray) -> None:
        """Compute kinematics and dynamics at joint angles q [rad], rates dq [rad/s]
        (JOINT_NAMES order) with the IMU specific force [m/s^2] in the torso frame."""
        model, data = self.model, self.data
        pin_q = self._to_pin_q(q)
        if self._v_in_order:
            self._dq[:] = dq
        else:
            self._dq[self._idx_v] = dq
        self._gravity.linear = -np.asarray(specific_force, dtype=float)
        pin.computeJointJacobians(model, data, pin_q)
        pin.updateFramePlacements(model, data)
        self._jacobians = [pin.getFrameJacobian(model, data, f, _LWA) for f in self._axle_frames]
        self._bias = pin.rnea(model, data, pin_q, self._dq, self._zero_v)
        self._com = pin.centerOfMass(model, data, pin_q, self._dq)
        self._mass = None  # by mass_matrix(), on demand
        self._legs = [None, None]

    def leg_kinematics(self, side: int) -> LegKinematics:
        """Leg ``side`` (LEG_SIDES index) as plain floats: see :class:`LegKinematics`."""
        legs = self._legs[side]
        if legs is None:
            jac = self._jacobians[side]
            v_x, v_y, v_z, _, spin, _ = (jac @ self._dq).tolist()  # relative to the torso
            lin_x, lin_y, lin_z, ang_x, ang_y, _ = map(self._leg_columns[side], jac.tolist())
            r = self.wheel_radius
            # contact point c = axle + (0, 0, -R): J_c = J_lin - skew(c - axle) J_ang
            contact = ((lin_x[0] - r * ang_y[0], lin_x[1] - r * ang_y[1], lin_x[2] - r * ang_y[2]),
                       (lin_y[0] + r * ang_x[0], lin_y[1] + r * ang_x[1], lin_y[2] + r * ang_x[2]),
                       lin_z)
            legs = LegKinematics(
                self._leg_joints[side], self._oMf[self._axle_frames[side]].translation.tolist(),
                (v_x, v_y, v_z), spin, (lin_x, lin_y, lin_z), contact)
            self._legs[side] = legs
        return legs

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
        legs = self._legs_mass
        scale = legs / (legs + torso_mass)
        return self._com * scale, self.data.vcom[0] * scale

    def dynamics_residual(self, ddq: np.ndarray, tau: np.ndarray) -> list[float]:
        """M(q) ddq + C(q, dq) dq + G_eff(q) - tau, JOINT_NAMES order [N m], as floats
        (by RNEA: no mass matrix needed): what the ground (J_c^T F) supplies beyond the
        joint torques ``tau``, given the joint accelerations ``ddq`` [rad/s^2]."""
        if self._v_in_order:
            return (pin.rnea(self.model, self.data, self._q, self._dq, ddq) - tau).tolist()
        pin_ddq = np.zeros(self.model.nv)
        pin_ddq[self._idx_v] = ddq
        total = pin.rnea(self.model, self.data, self._q, self._dq, pin_ddq)
        return (total[self._idx_v] - tau).tolist()

    def bias_torques(self) -> np.ndarray:
        """C(q, dq) dq + G_eff(q) with the torso fixed, JOINT_NAMES order [N m]."""
        if self._v_in_order:
            return self._bias.copy()
        return self._bias[self._idx_v]

    def mass_matrix(self) -> np.ndarray:
        """Joint-space inertia M(q), 6 x 6, JOINT_NAMES order [kg m^2]."""
        if self._mass is None:
            upper = pin.crba(self.model, self.data, self._q)  # fills the upper triangle
            self._mass = np.where(self._upper, upper, upper.T)
        if self._v_in_order:
            return self._mass.copy()
        return self._mass[np.ix_(self._idx_v, self._idx_v)]

    def contact_jacobian(self, side: int) -> np.ndarray:
        """Jacobian of the wheel's lowest point (a material point of the wheel, R below
        the axle along the torso's -z), torso frame, 3 x 6 [m/rad]."""
        jac = self._jacobians[side]
        r = np.array([0.0, 0.0, -self.wheel_radius])
        return (jac[:3] - pin.skew(r) @ jac[3:])[:, self._idx_v]
