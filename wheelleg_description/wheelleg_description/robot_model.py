"""The robot model: one description of the wheeled biped, read from its URDF (no rclpy).

The URDF (``wheelleg_description/urdf/wheelleg.urdf`` by default) is the single source
of the robot's numbers; :class:`RobotModel` holds them (read by
:func:`~wheelleg_description.urdf_reader.read_urdf`) and what follows from them: the
legs' kinematics and reach, the leg-momentum factor kappa of the whole-body jump, the
robot's natural units (:class:`NaturalUnits`) and its motion envelope
(:meth:`RobotModel.envelope`). The simulator, the planner, the controller and the
evaluation tools all use this one model.

Frames (REP-103): torso frame ``base_link`` at the torso CoM, x forward, y left, z up.
Joint angles: every joint turns about +y; the knee bends forward (knee >= 0) and, with the
wheel below the hip, the hip angle is negative. A positive wheel rotation rolls forward.

Natural units (dimensional analysis, gravity g): length L = L1 + L2 (thigh + shank: hip
to axle with the leg straight), time sqrt(L / g), rate sqrt(g / L), speed sqrt(g L),
acceleration g, force M g (M the whole robot's mass), torque M g L, static wheel load
M g / 2. Size-dependent parameters are given in these units and derived for each robot,
rounded to 6 significant digits (``wheelleg_common.params.rounded``) so that the default
robot (L = 1 m, M = 51 kg) gets the project's tuned figures exactly.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.params import rounded
from wheelleg_common.settings import EnvelopeSettings
from wheelleg_description.envelope import RobotEnvelope
from wheelleg_description.urdf_reader import read_urdf

#: Indices in JOINT_NAMES of (hip, knee) per side (0 left, 1 right).
_HIP_KNEE = tuple((JOINT_NAMES.index(f"{side}_hip"), JOINT_NAMES.index(f"{side}_knee"))
                  for side in ("left", "right"))

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class NaturalUnits:
    """The natural units of a robot under gravity (see the module docstring)."""

    gravity: float  # g [m/s^2]
    length: float  # L = L1 + L2 [m]
    total_mass: float  # M [kg]

    @property
    def time(self) -> float:
        """sqrt(L / g) [s]."""
        return math.sqrt(self.length / self.gravity)

    @property
    def rate(self) -> float:
        """sqrt(g / L) [1/s]: the pendulum rate of the leg length."""
        return math.sqrt(self.gravity / self.length)

    @property
    def speed(self) -> float:
        """sqrt(g L) [m/s] (a speed over this is a Froude number)."""
        return math.sqrt(self.gravity * self.length)

    @property
    def weight(self) -> float:
        """M g [N]."""
        return self.total_mass * self.gravity

    @property
    def static_wheel_load(self) -> float:
        """M g / 2 [N]: what each wheel carries standing still."""
        return 0.5 * self.weight


@dataclass(frozen=True)
class RobotModel:
    """Dimensions [m], masses [kg], inertias [kg m^2] and limits of the robot.

    torso_mass: torso (``base_link``) mass, the link alone [kg].
    torso_size: torso collision box (L, w, h) along x, y, z [m] (zeros if not a box).
    thigh_length: L1, hip axis to knee axis [m].
    shank_length: L2, knee axis to wheel axle [m].
    wheel_radius: R [m].
    hip_offsets: hip joint positions (x, y, z) in the torso frame [m], per side in
        ``LEG_SIDES`` order (left, right).
    thigh_mass, shank_mass, wheel_mass: mass of one thigh / shank / wheel [kg].
    wheel_inertia: inertia of one wheel about its axle [kg m^2].
    total_mass: mass of the whole robot, every link (sensor links too) [kg].
    torso_inertia: (Ixx, Iyy, Izz) of the torso and what is fixed to it, about its CoM,
        the torso frame's axes [kg m^2].
    effort_limits: |torque| limits [N m], ``JOINT_NAMES`` order.
    velocity_limits: |speed| limits [rad/s], ``JOINT_NAMES`` order.
    position_lower, position_upper: angle limits [rad], ``JOINT_NAMES`` order
        (-inf / inf for the continuous wheel joints).
    urdf_xml: the URDF text it was read from ('' for a model made by hand), for the
        Pinocchio models of the cores.
    """

    torso_mass: float
    torso_size: Vec3
    thigh_length: float
    shank_length: float
    wheel_radius: float
    hip_offsets: tuple[Vec3, ...]
    thigh_mass: float
    shank_mass: float
    wheel_mass: float
    wheel_inertia: float
    total_mass: float
    torso_inertia: Vec3
    effort_limits: tuple[float, ...]
    velocity_limits: tuple[float, ...]
    position_lower: tuple[float, ...]
    position_upper: tuple[float, ...]
    urdf_xml: str = field(default="", repr=False, compare=False)

    @classmethod
    def from_urdf(cls, urdf_xml: str) -> RobotModel:
        """The model of the URDF text ``urdf_xml``; ValueError with the reason for a robot
        the planner and the controller cannot control (urdf_reader.read_urdf)."""
        return cls(**read_urdf(urdf_xml), urdf_xml=urdf_xml)

    @classmethod
    def from_file(cls, path: str | Path) -> RobotModel:
        """The model of the URDF file ``path``."""
        return cls.from_urdf(Path(path).read_text())

    # -- geometry ------------------------------------------------------------------------

    @property
    def hip_drop(self) -> float:
        """How far the hip joints sit below the torso CoM [m] (torso frame, from the
        URDF's hip joint origins)."""
        return -self.hip_offsets[0][2]

    @property
    def leg_length(self) -> float:
        """L = L1 + L2, hip to axle with the leg straight [m]: the robot's length scale."""
        return self.thigh_length + self.shank_length

    @property
    def track_width(self) -> float:
        """Lateral distance between the wheels' contact points [m]: the hips' spacing (the
        wheels stand below the hips)."""
        return self.hip_offsets[0][1] - self.hip_offsets[1][1]

    def effort_limit(self, joint: str) -> float:
        """The weaker side's |torque| limit of ``joint`` ('hip', 'knee' or 'wheel') [N m]."""
        return min(lim for name, lim in zip(JOINT_NAMES, self.effort_limits)
                   if name.endswith("_" + joint))

    @property
    def knee_torque_limit(self) -> float:
        """The weaker knee's |torque| limit [N m]."""
        return self.effort_limit("knee")

    # -- masses --------------------------------------------------------------------------

    @property
    def leg_mass(self) -> float:
        """One leg: thigh + shank + wheel [kg]."""
        return self.thigh_mass + self.shank_mass + self.wheel_mass

    @property
    def torso_and_legs_mass(self) -> float:
        """The torso and both legs [kg]: the mass of the planner's jump model (the sensor
        links, 1 g on the default robot, left out)."""
        return self.torso_mass + 2.0 * self.leg_mass

    @property
    def leg_momentum_factor(self) -> float:
        """kappa = m_legs rho / M: the whole CoM moves by kappa times the wheel's vertical
        motion relative to the torso (0: massless legs, the paper's Eq. 8).

        Folding the leg with the wheel under the hip (L1 = L2, CoMs mid-link), the knee is
        half-way down, so the thigh's CoM moves 1/4, the shank's 3/4 and the wheel's all of
        the wheel's vertical motion relative to the torso; two legs: kappa =
        2 (m_thigh/4 + 3 m_shank/4 + m_wheel) / M (exact for L1 = L2; the planner's
        whole_body.com_offset gives the general case). On the ground (wheel still, torso
        moving) the whole CoM moves by 1 - kappa times the torso's motion."""
        return 2.0 * (self.thigh_mass / 4 + 3 * self.shank_mass / 4
                      + self.wheel_mass) / self.torso_and_legs_mass

    def units(self, gravity: float) -> NaturalUnits:
        """The robot's natural units under ``gravity`` [m/s^2]."""
        return NaturalUnits(gravity=gravity, length=self.leg_length,
                            total_mass=self.total_mass)

    # -- leg kinematics ------------------------------------------------------------------

    def axle_in_torso(self, side: int, hip: float, knee: float) -> Vec3:
        """The wheel axle of leg ``side`` (index in ``LEG_SIDES``) in the torso frame [m]
        at hip and knee angles [rad]: the URDF's hip origin plus the planar chain (every
        joint about +y, thigh and shank along -z at zero angle, as read_urdf checks)."""
        x, y, z = self.hip_offsets[side]
        l1, l2 = self.thigh_length, self.shank_length
        return (x - l1 * math.sin(hip) - l2 * math.sin(hip + knee), y,
                z - l1 * math.cos(hip) - l2 * math.cos(hip + knee))

    def wheel_bottom_height(self, torso_height: float, roll: float, pitch: float,
                            hip: float, knee: float, side: int) -> float:
        """Height above flat ground [m] of the lowest point of one wheel (side 0 left,
        1 right): the torso CoM height plus the axle's height relative to it (torso frame
        rotated by roll about x, then pitch about y, REP-103) minus R."""
        x, y, z = self.axle_in_torso(side, hip, knee)
        # world z of a torso-frame vector: the third row of Ry(pitch) Rx(roll)
        up = (-math.sin(pitch), math.cos(pitch) * math.sin(roll),
              math.cos(pitch) * math.cos(roll))
        return torso_height + up[0] * x + up[1] * y + up[2] * z - self.wheel_radius

    def wheel_clearance(self, torso_height: float, roll: float, pitch: float,
                        q: "np.ndarray | tuple[float, ...]") -> float:
        """The lower wheel's lowest point above flat ground [m] (:meth:`wheel_bottom_height`
        of both sides) at joint positions ``q`` [rad] in JOINT_NAMES order."""
        return min(self.wheel_bottom_height(torso_height, roll, pitch, q[hip], q[knee], side)
                   for side, (hip, knee) in enumerate(_HIP_KNEE))

    def torso_height_for_leg_length(self, leg_length: float) -> float:
        """Torso CoM height [m] above flat ground with the torso level, the wheel touching
        the ground and the axle ``leg_length`` [m] straight below the hip."""
        return self.hip_drop + leg_length + self.wheel_radius

    def height_at_extension(self, extension: float) -> float:
        """Torso CoM height [m] with the hip-to-axle distance ``extension`` x L (wheel on
        flat ground straight below the hip, torso level)."""
        return self.torso_height_for_leg_length(extension * self.leg_length)

    def leg_length_for_torso_height(self, torso_height: float, wheel_x: float = 0.0) -> float:
        """Hip-to-axle distance [m] with the torso CoM at ``torso_height`` [m] above flat
        ground, the torso level and the axle ``wheel_x`` [m] ahead of the hip."""
        drop = torso_height + self.hip_offsets[0][2] - self.wheel_radius
        return math.hypot(wheel_x, drop)

    def knee_angle(self, reach: float) -> float:
        """Knee angle [rad] (0 = straight) that makes the hip-to-axle distance ``reach``."""
        l1, l2 = self.thigh_length, self.shank_length
        cos_knee = (reach * reach - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        return math.acos(max(-1.0, min(1.0, cos_knee)))

    def knee_lever(self, reach: float) -> float:
        """Knee torque per newton of vertical leg force [m] at hip-to-axle distance
        ``reach`` [m], the axle under the hip: L1 L2 sin(q) / d (the planner's torque
        rule)."""
        q = self.knee_angle(reach)
        return self.thigh_length * self.shank_length * math.sin(q) / reach

    def stance_joint_angles(
        self, torso_height: float, wheel_x: float = 0.0
    ) -> tuple[float, float, float]:
        """(hip, knee, wheel = 0) angles [rad] of one leg, knee forward, that put the axle
        ``wheel_x`` [m] ahead of the hip (torso frame, torso level) and the torso CoM at
        ``torso_height`` [m] above flat ground with the wheel touching it.

        ValueError if the leg cannot reach or the angles break the joint limits.
        """
        l1, l2 = self.thigh_length, self.shank_length
        drop = torso_height + self.hip_offsets[0][2] - self.wheel_radius
        reach = math.hypot(wheel_x, drop)
        if drop <= 0.0 or not abs(l1 - l2) < reach <= l1 + l2 + 1e-12:
            raise ValueError(
                f"torso height {torso_height} m with wheel_x {wheel_x} m needs a hip-to-axle "
                f"distance of {reach:.4f} m (axle {drop:.4f} m below the hip); the leg "
                f"reaches ({abs(l1 - l2)}, {l1 + l2}] m"
            )
        cos_knee = (reach * reach - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        knee = math.acos(min(1.0, cos_knee))
        cos_inner = (l1 * l1 + reach * reach - l2 * l2) / (2.0 * l1 * reach)
        # Axle direction from the hip: (x, z) = reach (-sin(beta), -cos(beta)).
        beta = math.atan2(-wheel_x, drop)
        hip = beta - math.acos(min(1.0, cos_inner))
        side_hip, side_knee = JOINT_NAMES.index("left_hip"), JOINT_NAMES.index("left_knee")
        for name, value, i in (("hip", hip, side_hip), ("knee", knee, side_knee)):
            if not self.position_lower[i] <= value <= self.position_upper[i]:
                raise ValueError(
                    f"stance {name} angle {value:.4f} rad is outside its limits "
                    f"[{self.position_lower[i]}, {self.position_upper[i]}] rad"
                )
        return hip, knee, 0.0

    def reach_problem(self, name: str, extension: float) -> str | None:
        """Why the hip-to-axle distance ``extension`` x L cannot be held (the leg's range
        and the knee's and hip's angle limits), None if it can; ``name`` says whose."""
        l1, l2 = self.thigh_length, self.shank_length
        reach = extension * self.leg_length
        if not abs(l1 - l2) < reach <= l1 + l2:
            return (f"{name}: hip-to-axle {reach:.4f} m ({extension:g} L) is outside the "
                    f"leg's reach ({abs(l1 - l2):.4f}, {l1 + l2:.4f}] m")
        try:
            self.stance_joint_angles(self.torso_height_for_leg_length(reach))
        except ValueError as exc:
            return f"{name} ({extension:g} L = {reach:.4f} m hip to axle): {exc}"
        return None

    # -- whole-body stance (Pinocchio) -----------------------------------------------------

    def whole_com(self, torso_height: float, wheel_x: float) -> np.ndarray:
        """Whole-robot CoM (x, y, z) [m] in the torso frame (torso level) with both legs in
        the stance that puts the axles ``wheel_x`` [m] ahead of the hips at
        ``torso_height``."""
        model = _pinocchio_model(self.urdf_xml)
        data = model.createData()
        hip, knee, _ = self.stance_joint_angles(torso_height, wheel_x)
        q = pinocchio.neutral(model)
        for name, angle in zip(JOINT_NAMES, (hip, knee, 0.0) * 2):
            joint = model.joints[model.getJointId(name)]
            if joint.nq == 2:  # continuous: (cos, sin)
                q[joint.idx_q:joint.idx_q + 2] = (math.cos(angle), math.sin(angle))
            else:
                q[joint.idx_q] = angle
        return np.asarray(pinocchio.centerOfMass(model, data, q), dtype=float)

    def balanced_wheel_x(self, torso_height: float) -> float:
        """Axle x ahead of the hip [m] (torso frame, level) that puts the whole robot's CoM
        over the axles at ``torso_height`` (Pinocchio), so that the robot starts balanced.

        Rounded to 1e-3 L (the CoM then within ~0.1 mm of the axle on the default robot).
        ValueError if no such stance is within the leg's reach and joint limits."""
        hip_x = self.hip_offsets[0][0]

        def ahead(x: float) -> float:  # CoM x minus axle x, torso frame
            return float(self.whole_com(torso_height, x)[0]) - (hip_x + x)

        # the legs' mass moves with the axle (partly): the CoM follows it by less than 1
        low, high = -0.5 * self.leg_length, 0.5 * self.leg_length
        try:
            f_low, f_high = ahead(low), ahead(high)
        except ValueError:
            low, high = -0.2 * self.leg_length, 0.2 * self.leg_length
            f_low, f_high = ahead(low), ahead(high)
        if f_low * f_high > 0.0:
            raise ValueError(f"no axle position within +-{high:.3f} m of the hip puts the CoM "
                             f"over the axles at torso height {torso_height:.4f} m")
        for _ in range(60):
            mid = 0.5 * (low + high)
            f_mid = ahead(mid)
            if f_mid * f_low > 0.0:
                low, f_low = mid, f_mid
            else:
                high = mid
        x = 0.5 * (low + high)
        step = 1e-3 * self.leg_length
        return round(round(x / step) * step, 9)

    # -- the motion envelope -------------------------------------------------------------

    def envelope(self, settings: EnvelopeSettings, gravity: float) -> RobotEnvelope:
        """The robot's motion envelope under ``gravity`` [m/s^2]: each value of
        ``settings`` that is 0 derived from its design number in the robot's units
        (rounded), another value kept. ValueError if the stand height is beyond the leg's
        reach or its joint limits."""
        design = settings.design
        problem = self.reach_problem("stand_leg_extension", design.stand_leg_extension)
        if problem is not None:
            raise ValueError(problem)
        u = self.units(gravity)
        derived = {
            "stand_height": rounded(self.height_at_extension(design.stand_leg_extension)),
            "max_forward_speed": rounded(design.max_forward_speed * u.speed),
            "max_forward_acceleration": rounded(design.max_forward_acceleration * gravity),
            "max_forward_jerk": rounded(design.max_forward_jerk * (gravity * u.rate)),
            "max_yaw_rate": rounded(design.max_yaw_rate * u.rate),
            "max_yaw_acceleration": rounded(design.max_yaw_acceleration * (gravity / u.length)),
        }
        values = {name: getattr(settings, name) or value for name, value in derived.items()}
        return RobotEnvelope(gravity=gravity, **values)

    def with_effort_limit(self, joint: str, limit: float) -> RobotModel:
        """The same robot with ``joint``'s ('hip', 'knee' or 'wheel') |torque| limit
        ``limit`` [N m] on both sides."""
        limits = tuple(limit if name.endswith("_" + joint) else value
                       for name, value in zip(JOINT_NAMES, self.effort_limits))
        return dataclasses.replace(self, effort_limits=limits)

    def with_legs(self, thigh_mass: float, shank_mass: float, wheel_mass: float) -> RobotModel:
        """The same robot with other leg masses [kg] (0: the paper's massless legs)."""
        return dataclasses.replace(self, thigh_mass=thigh_mass, shank_mass=shank_mass,
                                   wheel_mass=wheel_mass)


@lru_cache(maxsize=8)
def _pinocchio_model(urdf_xml: str) -> pinocchio.Model:
    if not urdf_xml:
        raise ValueError("this RobotModel was not read from a URDF: no Pinocchio model")
    return pinocchio.buildModelFromXML(urdf_xml, pinocchio.JointModelFreeFlyer())
