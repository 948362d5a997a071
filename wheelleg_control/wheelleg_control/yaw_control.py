"""Yaw of the whole robot by differential wheel torque: the paper's N_z (Eq. 12), made real.

The legs of the paper's model (and of this robot: hip and knee pitch joints only) apply
on the torso forces along its x and z and a moment about y; a yaw moment on the torso can
only come from the two hips pushing it fore and aft in opposite directions, and that
force has to come from the ground. So the yaw moment of Eq. 12,

    N_z = I_zz w'_d + k_w (w_d - w) + k_i int(w_d - w) dt,

(I_zz: the whole robot's yaw inertia about its CoM, from the URDF at the stand pose;
w: yaw rate about the world's z) is produced at the ground, by opposite wheel torques

    tau_right = +R N_z / b,   tau_left = -R N_z / b   (b: track width, R: wheel radius),

which push the right contact forward and the left one back by N_z / b each (positive
N_z turns left, REP-103). The torso is carried along by the legs: the torso's share of
N_z, (I_torso / I_zz) N_z, goes to the force distribution QP as its N_z, and
:mod:`leg_symmetry` keeps the legs from scissoring. The integral (clamped) takes up the
wheels' scrub, which grows with the turn rate and the load. Measured on main before this
module, with N_z to the QP only: the legs scissored (axles up to 0.45 m apart) and the
robot did not turn (0.001 rad/s for 0.5 asked).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from wheelleg_common.params import spec
from wheelleg_description.robot_model import RobotModel


@dataclass(frozen=True)
class YawGains:
    """rate_gain k_w [N m s/rad], integral_gain k_i [N m/rad], moment_max: bound of
    |N_z| and of the integral's share [N m]; inertia_pose_height: torso CoM height [m] of
    the stance pose at which the yaw inertias are computed (the stand height H0)."""

    rate_gain: float = spec(
        "k_w, on the yaw rate error; 0 = derived from the URDF", "N m s/rad", low=0.0)
    integral_gain: float = spec(
        "k_i, on the yaw rate error's integral; 0 = derived from the URDF", "N m/rad", low=0.0)
    moment_max: float = spec(
        "bound of |N_z| and of the integral's share; 0 = derived from the URDF", "N m", low=0.0)
    inertia_pose_height: float = spec(
        "torso height of the stance pose the yaw inertias are computed at; 0 = derived: "
        "the envelope's stand height", "m", low=0.0)

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not value >= 0.0:
                raise ValueError(f"yaw gain {name} must be >= 0, got {value}")


def yaw_inertias(robot: RobotModel, torso_height: float, wheel_x: float
                 ) -> tuple[float, float]:
    """(whole robot, torso) yaw inertia about the whole robot's CoM [kg m^2], at the stance
    pose with the torso CoM ``torso_height`` [m] above the ground and the axles
    ``wheel_x`` [m] ahead of the hips (Pinocchio's centroidal composite inertia)."""
    model = pin.buildModelFromXML(robot.urdf_xml, pin.JointModelFreeFlyer())
    data = model.createData()
    q = pin.neutral(model)
    hip, knee, _ = robot.stance_joint_angles(torso_height, wheel_x)
    for side in ("left", "right"):
        q[model.joints[model.getJointId(f"{side}_hip")].idx_q] = hip
        q[model.joints[model.getJointId(f"{side}_knee")].idx_q] = knee
    pin.ccrba(model, data, q, np.zeros(model.nv))
    whole = float(data.Ig.inertia[2, 2])
    torso = model.inertias[1]  # the free flyer's body: base_link
    pin.centerOfMass(model, data, q)
    offset = torso.lever - data.com[0]  # torso CoM from the whole CoM, torso frame = world
    torso_zz = float(torso.inertia[2, 2] + torso.mass * (offset[0] ** 2 + offset[1] ** 2))
    return whole, torso_zz


class YawControl:
    """N_z of Eq. 12 as a differential wheel torque; one instance per controller."""

    def __init__(self, gains: YawGains, yaw_inertia: float, torso_yaw_inertia: float,
                 track_width: float, wheel_radius: float) -> None:
        if not (yaw_inertia > 0.0 and 0.0 < torso_yaw_inertia <= yaw_inertia):
            raise ValueError(f"need 0 < torso yaw inertia {torso_yaw_inertia} <= "
                             f"yaw inertia {yaw_inertia} kg m^2")
        if not (track_width > 0.0 and wheel_radius > 0.0):
            raise ValueError(f"need track width {track_width} m and wheel radius "
                             f"{wheel_radius} m > 0")
        self.gains = gains
        self.yaw_inertia = yaw_inertia
        self.torso_share = torso_yaw_inertia / yaw_inertia
        self.track_width = track_width
        self.wheel_radius = wheel_radius
        self.integral = 0.0  # k_i int(e) dt [N m]

    def reset(self) -> None:
        """Forget the integral."""
        self.integral = 0.0

    def moment(self, yaw_rate_ref: float, yaw_acceleration_ref: float, yaw_rate: float,
               dt: float, grounded: bool) -> float:
        """N_z [N m] on the whole robot; the integral runs only while ``grounded``."""
        g = self.gains
        error = yaw_rate_ref - yaw_rate
        if grounded and math.isfinite(error):
            self.integral = _clip(self.integral + g.integral_gain * error * dt,
                                  -g.moment_max, g.moment_max)
        n_z = self.yaw_inertia * yaw_acceleration_ref + g.rate_gain * error + self.integral
        return _clip(n_z, -g.moment_max, g.moment_max)

    def wheel_torque(self, n_z: float) -> float:
        """The torque [N m] added to the right wheel and taken from the left for ``n_z``."""
        return self.wheel_radius * n_z / self.track_width


def _clip(value: float, low: float, high: float) -> float:
    """value limited to [low, high] (NaN stays NaN)."""
    return min(max(float(value), low), high)
