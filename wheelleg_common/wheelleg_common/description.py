"""Robot geometry, masses and joint limits read from the wheelleg URDF.

The URDF (``wheelleg_sim/urdf/wheelleg.urdf``) is the single source of these numbers;
:class:`RobotGeometry` reads shape sizes, joint origins and limits with ``xml.etree`` and
the link masses through Pinocchio, so that the simulator, the planner and the controller
all use the same values.

Frames (REP-103): torso frame ``base_link`` at the torso CoM, x forward, y left, z up.
Joint angles: every joint turns about +y; the knee bends forward (knee >= 0) and, with the
wheel below the hip, the hip angle is negative. A positive wheel rotation rolls forward.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import pinocchio

from wheelleg_common.joints import JOINT_NAMES, LEG_SIDES

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class RobotGeometry:
    """Dimensions [m], masses [kg] and limits of the robot, as the URDF states them.

    torso_mass: torso (``base_link``) mass [kg].
    torso_size: torso box (L, w, h) along x, y, z [m].
    thigh_length: L1, hip axis to knee axis [m].
    shank_length: L2, knee axis to wheel axle [m].
    wheel_radius: R [m].
    hip_offsets: hip joint positions (x, y, z) in the torso frame [m], per side in
        ``LEG_SIDES`` order (left, right).
    thigh_mass, shank_mass, wheel_mass: mass of one thigh / shank / wheel [kg].
    wheel_inertia: inertia of one wheel about its axle [kg m^2].
    total_mass: mass of the whole robot [kg].
    effort_limits: |torque| limits [N m], ``JOINT_NAMES`` order.
    velocity_limits: |speed| limits [rad/s], ``JOINT_NAMES`` order.
    position_lower, position_upper: angle limits [rad], ``JOINT_NAMES`` order
        (-inf / inf for the continuous wheel joints).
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
    effort_limits: tuple[float, ...]
    velocity_limits: tuple[float, ...]
    position_lower: tuple[float, ...]
    position_upper: tuple[float, ...]

    @classmethod
    def from_urdf(cls, urdf_xml: str) -> RobotGeometry:
        """Parse the wheelleg URDF text (ValueError if a link or joint is missing)."""
        root = ET.fromstring(urdf_xml)
        links = {link.get("name"): link for link in root.iter("link")}
        joints = {joint.get("name"): joint for joint in root.iter("joint")}
        model = pinocchio.buildModelFromXML(urdf_xml, pinocchio.JointModelFreeFlyer())

        def joint(name: str) -> ET.Element:
            if name not in joints:
                raise ValueError(f"URDF has no joint '{name}'")
            return joints[name]

        def link(name: str) -> ET.Element:
            if name not in links:
                raise ValueError(f"URDF has no link '{name}'")
            return links[name]

        def body_mass(name: str) -> float:
            """Mass of the link ``name`` moved by a joint: Pinocchio lumps the links fixed
            to it into that joint's inertia and keeps their own on the fixed-joint frames."""
            frame_id = model.getFrameId(name, pinocchio.FrameType.BODY)
            if frame_id == len(model.frames):
                raise ValueError(f"Pinocchio model has no body '{name}'")
            parent = model.frames[frame_id].parentJoint
            lumped = sum(
                f.inertia.mass
                for f in model.frames
                if f.type == pinocchio.FrameType.FIXED_JOINT and f.parentJoint == parent
            )
            return float(model.inertias[parent].mass - lumped)

        left = LEG_SIDES[0]
        wheel = link(f"{left}_wheel_link")
        limits = [(joint(name), _element(joint(name), "limit")) for name in JOINT_NAMES]

        def position_limit(bound: str, infinite: float) -> tuple[float, ...]:
            return tuple(
                infinite if j.get("type") == "continuous" else _number(lim, bound)
                for j, lim in limits
            )

        return cls(
            torso_mass=body_mass("base_link"),
            torso_size=_floats(
                _element(link("base_link"), "collision/geometry/box").get("size")
            ),
            thigh_length=-_origin(joint(f"{left}_knee"))[2],
            shank_length=-_origin(joint(f"{left}_wheel"))[2],
            # The collision shape (sphere or cylinder) carries the rolling radius.
            wheel_radius=_number(_element(wheel, "collision/geometry/*[@radius]"), "radius"),
            hip_offsets=tuple(_origin(joint(f"{side}_hip")) for side in LEG_SIDES),
            thigh_mass=body_mass(f"{left}_thigh"),
            shank_mass=body_mass(f"{left}_shank"),
            wheel_mass=body_mass(f"{left}_wheel_link"),
            # The wheel axle is the wheel link's y axis (all joints are pitch joints).
            wheel_inertia=_number(_element(wheel, "inertial/inertia"), "iyy"),
            total_mass=float(sum(inertia.mass for inertia in model.inertias)),
            effort_limits=tuple(_number(lim, "effort") for _, lim in limits),
            velocity_limits=tuple(_number(lim, "velocity") for _, lim in limits),
            position_lower=position_limit("lower", -math.inf),
            position_upper=position_limit("upper", math.inf),
        )

    def leg_length_for_torso_height(self, torso_height: float, wheel_x: float = 0.0) -> float:
        """Hip-to-axle distance [m] with the torso CoM at ``torso_height`` [m] above flat
        ground, the torso level and the axle ``wheel_x`` [m] ahead of the hip."""
        drop = torso_height + self.hip_offsets[0][2] - self.wheel_radius
        return math.hypot(wheel_x, drop)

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


def _element(parent: ET.Element, path: str) -> ET.Element:
    found = parent.find(path)
    if found is None:
        raise ValueError(f"URDF element '{parent.get('name')}' has no '{path}'")
    return found


def _number(element: ET.Element, attribute: str) -> float:
    text = element.get(attribute)
    if text is None:
        raise ValueError(f"URDF <{element.tag}> has no attribute '{attribute}'")
    return float(text)


def _floats(text: str | None) -> Vec3:
    if text is None:
        raise ValueError("URDF element lacks a numeric attribute")
    values = tuple(float(v) for v in text.split())
    if len(values) != 3:
        raise ValueError(f"expected 3 numbers, got '{text}'")
    return values  # type: ignore[return-value]


def _origin(joint: ET.Element) -> Vec3:
    origin = joint.find("origin")
    return (0.0, 0.0, 0.0) if origin is None else _floats(origin.get("xyz", "0 0 0"))
