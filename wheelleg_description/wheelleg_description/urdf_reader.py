"""Read a wheeled biped's URDF: its structure checked, its numbers taken (no rclpy).

:func:`read_urdf` checks that the URDF is the robot the planner and the controller model
(the chain base_link -> thigh -> shank -> wheel link per side, revolute hip and knee,
continuous wheel, every joint about +y, knee and wheel straight below their parent
joint, a round wheel, mirror-image legs) and returns its dimensions, masses, inertias
and limits: shape sizes, joint origins and limits with ``xml.etree``, the link masses
and the torso's inertia through Pinocchio. :class:`~wheelleg_description.robot_model.
RobotModel` is built from them.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any

import pinocchio

from wheelleg_common.joints import JOINT_NAMES, LEG_JOINTS, LEG_SIDES

Vec3 = tuple[float, float, float]


def read_urdf(urdf_xml: str) -> dict[str, Any]:
    """The RobotModel fields of the URDF text ``urdf_xml`` (see the module docstring).

    ValueError, with the reason, for a robot the planner and the controller cannot
    control: not XML, a joint or link of :data:`JOINT_NAMES` missing (or not the chain
    base_link -> thigh -> shank -> wheel link), a joint type other than revolute
    hip/knee and continuous wheel, an axis other than +y, a knee or wheel joint not
    straight below its parent joint, a wheel without a round collision shape, or legs
    that are not mirror images of each other.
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
    # joint 1: the free flyer, the torso's body (with what is fixed to it), about its CoM
    inertia = model.inertias[1].inertia
    return dict(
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
        torso_inertia=(float(inertia[0, 0]), float(inertia[1, 1]), float(inertia[2, 2])),
        effort_limits=effort,
        velocity_limits=velocity,
        position_lower=lower,
        position_upper=upper,
    )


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
