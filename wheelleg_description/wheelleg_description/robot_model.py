"""Robot geometry, masses and joint limits read from the wheelleg URDF.

The URDF (``wheelleg_description/urdf/wheelleg.urdf``) is the single source of these numbers;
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

from wheelleg_common.joints import JOINT_NAMES, LEG_JOINTS, LEG_SIDES

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class RobotGeometry:
    """Dimensions [m], masses [kg] and limits of the robot, as the URDF states them.

    torso_mass: torso (``base_link``) mass [kg].
    torso_size: torso collision box (L, w, h) along x, y, z [m] (zeros if not a box).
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
        """Parse a wheeled-biped URDF text.

        ValueError, with the reason, for a robot the planner and the controller cannot
        control: not XML, a joint or link of :data:`JOINT_NAMES` missing (or not the
        chain base_link -> thigh -> shank -> wheel link), a joint type other than
        revolute hip/knee and continuous wheel, an axis other than +y, a knee or wheel
        joint not straight below its parent joint, a wheel without a round collision
        shape, or legs that are not mirror images of each other.
        """
        try:
            root = ET.fromstring(urdf_xml)
        except ET.ParseError as exc:
            raise ValueError(f"the URDF is not XML: {exc}") from exc
        links = {link.get("name"): link for link in root.iter("link")}
        joints = {joint.get("name"): joint for joint in root.iter("joint")}
        _check_structure(links, joints)
        model = pinocchio.buildModelFromXML(urdf_xml, pinocchio.JointModelFreeFlyer())

        def joint(name: str) -> ET.Element:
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

        limits = [(joint(name), _element(joint(name), "limit")) for name in JOINT_NAMES]

        def position_limit(bound: str, infinite: float) -> tuple[float, ...]:
            return tuple(
                infinite if j.get("type") == "continuous" else _number(lim, bound)
                for j, lim in limits
            )

        def wheel_radius(side: str) -> float:
            # The collision shape (sphere or cylinder) carries the rolling radius.
            shape = link(f"{side}_wheel_link").find("collision/geometry/*[@radius]")
            if shape is None:
                raise ValueError(f"wheel link '{side}_wheel_link' has no collision sphere or "
                                 "cylinder (its radius is the rolling radius)")
            return _number(shape, "radius")

        per_side = {
            side: {
                "thigh_length": -_origin(joint(f"{side}_knee"))[2],
                "shank_length": -_origin(joint(f"{side}_wheel"))[2],
                "wheel_radius": wheel_radius(side),
                "thigh_mass": body_mass(f"{side}_thigh"),
                "shank_mass": body_mass(f"{side}_shank"),
                "wheel_mass": body_mass(f"{side}_wheel_link"),
                # The wheel axle is the wheel link's y axis (all joints are pitch joints).
                "wheel_inertia": _number(_element(link(f"{side}_wheel_link"),
                                                  "inertial/inertia"), "iyy"),
            }
            for side in LEG_SIDES
        }
        hip_offsets = tuple(_origin(joint(f"{side}_hip")) for side in LEG_SIDES)
        effort = tuple(_number(lim, "effort") for _, lim in limits)
        velocity = tuple(_number(lim, "velocity") for _, lim in limits)
        lower, upper = position_limit("lower", -math.inf), position_limit("upper", math.inf)
        _check_symmetry(per_side, hip_offsets, (effort, velocity, lower, upper))
        left = per_side[LEG_SIDES[0]]
        for name in ("thigh_length", "shank_length", "wheel_radius"):
            if not left[name] > 0.0:
                raise ValueError(f"{name} must be > 0 m (the joint origins along -z of the "
                                 f"parent link), got {left[name]}")
        if not hip_offsets[0][1] > 0.0:
            raise ValueError(f"the left hip must be on the left (+y) of the torso CoM, got "
                             f"y = {hip_offsets[0][1]} m")
        for name, value in zip(JOINT_NAMES, effort):
            if not value > 0.0:
                raise ValueError(f"joint '{name}': effort limit must be > 0 N m, got {value}")
        return cls(
            torso_mass=body_mass("base_link"),
            torso_size=_torso_box(link("base_link")),
            thigh_length=left["thigh_length"],
            shank_length=left["shank_length"],
            wheel_radius=left["wheel_radius"],
            hip_offsets=hip_offsets,
            thigh_mass=left["thigh_mass"],
            shank_mass=left["shank_mass"],
            wheel_mass=left["wheel_mass"],
            wheel_inertia=left["wheel_inertia"],
            total_mass=float(sum(inertia.mass for inertia in model.inertias)),
            effort_limits=effort,
            velocity_limits=velocity,
            position_lower=lower,
            position_upper=upper,
        )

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

    @property
    def leg_mass(self) -> float:
        """One leg: thigh + shank + wheel [kg]."""
        return self.thigh_mass + self.shank_mass + self.wheel_mass

    def axle_in_torso(self, side: int, hip: float, knee: float) -> Vec3:
        """The wheel axle of leg ``side`` (index in ``LEG_SIDES``) in the torso frame [m]
        at hip and knee angles [rad]: the URDF's hip origin plus the planar chain (every
        joint about +y, thigh and shank along -z at zero angle, as from_urdf checks)."""
        x, y, z = self.hip_offsets[side]
        l1, l2 = self.thigh_length, self.shank_length
        return (x - l1 * math.sin(hip) - l2 * math.sin(hip + knee), y,
                z - l1 * math.cos(hip) - l2 * math.cos(hip + knee))

    def effort_limit(self, joint: str) -> float:
        """The weaker side's |torque| limit of ``joint`` ('hip', 'knee' or 'wheel') [N m]."""
        return min(lim for name, lim in zip(JOINT_NAMES, self.effort_limits)
                   if name.endswith("_" + joint))

    def torso_height_for_leg_length(self, leg_length: float) -> float:
        """Torso CoM height [m] above flat ground with the torso level, the wheel touching
        the ground and the axle ``leg_length`` [m] straight below the hip."""
        return self.hip_drop + leg_length + self.wheel_radius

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


#: What each joint of JOINT_NAMES must be: (type, parent link, child link) per side.
def _expected_chain(side: str) -> dict[str, tuple[str, str, str]]:
    return {
        f"{side}_hip": ("revolute", "base_link", f"{side}_thigh"),
        f"{side}_knee": ("revolute", f"{side}_thigh", f"{side}_shank"),
        f"{side}_wheel": ("continuous", f"{side}_shank", f"{side}_wheel_link"),
    }


def _check_structure(links: dict, joints: dict) -> None:
    """ValueError with the reason if the URDF is not the wheeled biped the cores model."""
    if "base_link" not in links:
        raise ValueError("URDF has no link 'base_link' (the torso, its frame at the torso CoM)")
    missing = [name for name in JOINT_NAMES if name not in joints]
    if missing:
        wheels = [name for name in missing if name.endswith("_wheel")]
        what = "no wheel joint" if wheels and len(wheels) == len(missing) else "missing joints"
        raise ValueError(
            f"URDF has {what}: {', '.join(missing)} (a wheeled biped needs the joints "
            f"{', '.join(JOINT_NAMES)})")
    for side in LEG_SIDES:
        for name, (kind, parent, child) in _expected_chain(side).items():
            j = joints[name]
            got_parent = j.find("parent").get("link") if j.find("parent") is not None else None
            got_child = j.find("child").get("link") if j.find("child") is not None else None
            if (got_parent, got_child) != (parent, child):
                raise ValueError(f"joint '{name}' must join '{parent}' to '{child}', joins "
                                 f"'{got_parent}' to '{got_child}'")
            if child not in links:
                raise ValueError(f"URDF has no link '{child}' (child of joint '{name}')")
            if j.get("type") != kind:
                raise ValueError(f"joint '{name}' must be {kind}, is {j.get('type')}")
            axis_element = j.find("axis")
            axis = (1.0, 0.0, 0.0) if axis_element is None else _floats(
                axis_element.get("xyz", "1 0 0"))
            if max(abs(a - b) for a, b in zip(axis, (0.0, 1.0, 0.0))) > 1e-9:
                raise ValueError(f"joint '{name}' must turn about +y (axis 0 1 0: every joint "
                                 f"is a pitch joint), has axis {axis}")
            origin_element = j.find("origin")
            rpy = (0.0, 0.0, 0.0) if origin_element is None else _floats(
                origin_element.get("rpy", "0 0 0"))
            if max(abs(a) for a in rpy) > 1e-9:
                raise ValueError(f"joint '{name}' must not rotate its child's frame (rpy 0 0 "
                                 f"0), has rpy {rpy}")
            if name.endswith(("_knee", "_wheel")):
                x, y, z = _origin(j)
                if abs(x) > 1e-9 or abs(y) > 1e-9 or not z < 0.0:
                    raise ValueError(f"joint '{name}' must sit straight below its parent joint "
                                     f"(origin 0 0 -L), has origin {(x, y, z)}")
            if j.find("limit") is None:
                raise ValueError(f"joint '{name}' has no <limit> (effort and velocity needed)")


def _check_symmetry(per_side: dict[str, dict[str, float]], hips: tuple[Vec3, ...],
                    limits: tuple[tuple[float, ...], ...]) -> None:
    """ValueError naming the first difference between the left and the right leg."""
    left, right = (per_side[side] for side in LEG_SIDES)

    def same(a: float, b: float) -> bool:
        return a == b or abs(a - b) <= 1e-6 * max(abs(a), abs(b), 1e-3)

    for name in left:
        if not same(left[name], right[name]):
            raise ValueError(f"asymmetric legs: {name} is {left[name]} (left) and "
                             f"{right[name]} (right); the controller needs mirror-image legs")
    (lx, ly, lz), (rx, ry, rz) = hips
    if not (same(lx, rx) and same(lz, rz) and same(ly, -ry)):
        raise ValueError(f"asymmetric legs: the hips at {hips[0]} (left) and {hips[1]} "
                         "(right) are not mirror images about the torso's x-z plane")
    n = len(LEG_JOINTS)
    for values, what in zip(limits, ("effort", "velocity", "lower", "upper")):
        for i in range(n):
            a, b = values[i], values[n + i]
            if not (same(a, b) or (math.isinf(a) and a == b)):
                raise ValueError(f"asymmetric legs: {LEG_JOINTS[i]} {what} limit is {a} "
                                 f"(left) and {b} (right)")


def _torso_box(base: ET.Element) -> Vec3:
    """The torso's collision box (L, w, h) [m]; zeros if its collision shape is not a box
    (only drawings use it)."""
    box = base.find("collision/geometry/box")
    return (0.0, 0.0, 0.0) if box is None else _floats(box.get("size"))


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
