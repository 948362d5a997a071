"""One leg in stance as a planar chain rooted at the wheel axle (paper Eqs. 5 and 15).

The chain (sagittal plane x-z, world-aligned axes): the axle translates along x and z
(the moving base, carrying the wheel's mass), then the shank's absolute pitch
theta_c = pitch + hip + knee about the axle, then the knee, then the hip, whose child
frame is the torso at the hip point. Built with Pinocchio from the URDF's link
inertias, re-expressed at the new joint origins.

Eq. 15: tau_i = J_i^T W_i + C_i + G_i + I(q_w) a_w, with W_i = (f_x, f_z, n_y) the
wrench the leg applies on the torso at the hip (world-aligned), J_i the hip frame's
Jacobian (x, z, pitch rows) and a_w the axle acceleration as base acceleration. The
generalized force on theta_c is the torque on the shank at the axle, which the wheel
motor supplies as its reaction: tau_wheel = -f_c.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

#: Indices in the chain's v: axle x, axle z, shank pitch, knee, hip.
_AX, _AZ, _SHANK, _KNEE, _HIP = range(5)
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class LegTorques:
    """Joint torques of one leg [N m] (URDF joint signs)."""

    hip: float
    knee: float
    wheel: float


class StanceLegModel:
    """Eq. 15 for one leg; both legs are identical, so one model serves both."""

    def __init__(self, urdf_xml: str, side: str = "left") -> None:
        urdf = pin.buildModelFromXML(urdf_xml)
        hip = urdf.getJointId(f"{side}_hip")
        knee = urdf.getJointId(f"{side}_knee")
        wheel = urdf.getJointId(f"{side}_wheel")
        thigh_inertia = urdf.inertias[hip]  # in the thigh frame (at the hip joint)
        shank_inertia = urdf.inertias[knee]  # in the shank frame (at the knee joint)
        wheel_mass = urdf.inertias[wheel].mass
        knee_in_thigh = urdf.jointPlacements[knee].translation
        axle_in_shank = urdf.jointPlacements[wheel].translation

        m = pin.Model()
        m.name = "stance_leg"
        ax = m.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "axle_x")
        az = m.addJoint(ax, pin.JointModelPZ(), pin.SE3.Identity(), "axle_z")
        m.appendBodyToJoint(az, pin.Inertia(wheel_mass, np.zeros(3), np.zeros((3, 3))),
                            pin.SE3.Identity())
        # Joints about -y so that their coordinates are the URDF knee and hip angles.
        minus_y = np.array([0.0, -1.0, 0.0])
        shank = m.addJoint(az, pin.JointModelRY(), pin.SE3.Identity(), "shank_pitch")
        m.appendBodyToJoint(shank, _moved(shank_inertia, axle_in_shank), pin.SE3.Identity())
        knee_j = m.addJoint(shank, pin.JointModelRevoluteUnaligned(minus_y),
                            pin.SE3(np.eye(3), -axle_in_shank), "knee")
        m.appendBodyToJoint(knee_j, _moved(thigh_inertia, knee_in_thigh), pin.SE3.Identity())
        hip_j = m.addJoint(knee_j, pin.JointModelRevoluteUnaligned(minus_y),
                           pin.SE3(np.eye(3), -knee_in_thigh), "hip")
        self._hip_frame = m.addFrame(
            pin.Frame("hip_point", hip_j, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME)
        )
        self.model = m
        self.data = m.createData()
        self.gravity = float(-urdf.gravity.linear[2])
        # rnea's q, v, a: the axle's position and velocity are 0 (the chain is rooted there)
        self._q, self._v, self._a = np.zeros(m.nq), np.zeros(m.nv), np.zeros(m.nv)

    def torques(
        self,
        pitch: float,
        q_hip: float,
        q_knee: float,
        pitch_rate: float,
        dq_hip: float,
        dq_knee: float,
        axle_acceleration: float,
        wrench,
    ) -> LegTorques:
        """Eq. 15 at torso pitch [rad], joint angles [rad] and rates [rad/s], axle
        acceleration along x [m/s^2] and the wrench (f_x [N], f_z [N], n_y [N m]) the leg
        must apply on the torso at the hip, world-aligned sagittal axes (a 3-sequence)."""
        q, v, a = self._q, self._v, self._a
        q[_SHANK], q[_KNEE], q[_HIP] = pitch + q_hip + q_knee, q_knee, q_hip
        v[_SHANK], v[_KNEE], v[_HIP] = pitch_rate + dq_hip + dq_knee, dq_knee, dq_hip
        a[_AX] = axle_acceleration
        tau = pin.rnea(self.model, self.data, q, v, a).tolist()
        jx, jz, jp = self._hip_jacobian_rows(q)
        f_x, f_z, n_y = map(float, wrench)
        # tau + J^T W on the three joints that matter
        return LegTorques(
            hip=tau[_HIP] + (jx[_HIP] * f_x + jz[_HIP] * f_z + jp[_HIP] * n_y),
            knee=tau[_KNEE] + (jx[_KNEE] * f_x + jz[_KNEE] * f_z + jp[_KNEE] * n_y),
            wheel=-(tau[_SHANK] + (jx[_SHANK] * f_x + jz[_SHANK] * f_z + jp[_SHANK] * n_y)),
        )

    def _hip_jacobian_rows(self, q: np.ndarray) -> list[list[float]]:
        """Rows x, z, pitch of the hip frame's Jacobian (world-aligned) as float lists."""
        rows = pin.computeFrameJacobian(self.model, self.data, q, self._hip_frame, _LWA).tolist()
        return [rows[0], rows[2], rows[4]]

    def hip_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Rows x, z, pitch of the hip frame's Jacobian (world-aligned), 3 x 5."""
        return np.array(self._hip_jacobian_rows(np.asarray(q, dtype=float)))

    def hip_position(self, pitch: float, q_hip: float, q_knee: float) -> np.ndarray:
        """Hip point relative to the axle (x, z), world-aligned [m]."""
        q = np.array([0.0, 0.0, pitch + q_hip + q_knee, q_knee, q_hip])
        pin.framesForwardKinematics(self.model, self.data, q)
        p = self.data.oMf[self._hip_frame].translation
        return np.array([p[0], p[2]])


def _moved(inertia: pin.Inertia, origin: np.ndarray) -> pin.Inertia:
    """The same body inertia expressed in a parallel frame whose origin is ``origin``."""
    return pin.Inertia(inertia.mass, inertia.lever - origin, inertia.inertia)
