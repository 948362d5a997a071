"""The robot's transform tree from its URDF, as robot_state_publisher computes it.

From the URDF text (the ``robot_description`` the simulator latches) and joint
positions, :class:`TfTree` gives each URDF joint's transform from its parent link's frame
to its child link's frame: the fixed joints' once (for ``/tf_static``), the moving ones'
(revolute, continuous, prismatic) for given joint positions (for ``/tf``). The kinematics
is Pinocchio's (the joint origins and the motion about each joint's axis); the URDF text
gives only which link is each joint's parent and child. Every frame name gets the
optional ``frame_prefix`` (e.g. "robot1/"), as robot_state_publisher's parameter of
that name. :meth:`TfTree.odom_transform` adds REP-105's ``odom -> base_link`` (the
URDF's root link) from a pose estimate.

A transform (parent, child, translation, rotation) maps child-frame coordinates to the
parent frame: p_parent = R(rotation) p_child + translation [m]; rotation is a unit
quaternion (x, y, z, w). No rclpy here: the nodes put these on tf2_msgs/TFMessage.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Mapping, NamedTuple

import numpy as np
import pinocchio

from wheelleg_common.rotations import rpy_to_quat_xyzw

#: URDF joint types whose transform changes with the joint position.
MOVING_TYPES = frozenset({"revolute", "continuous", "prismatic"})


class Transform(NamedTuple):
    """One parent -> child transform: translation [m] and rotation (x, y, z, w) of the
    child frame in the parent frame."""

    parent: str
    child: str
    translation: tuple[float, float, float]
    rotation: tuple[float, float, float, float]


class TfTree:
    """The link transforms of one URDF (see the module docstring).

    ``moving_joints``: names of the revolute, continuous and prismatic joints, URDF
    order; ``root_link``: the link no joint has as child (``base_link`` here).
    ValueError if the URDF cannot be parsed, is not one tree, or has a floating or
    planar joint (robot_state_publisher publishes no transform for those either: it
    cannot know their pose from joint_states).
    """

    def __init__(self, urdf_xml: str, frame_prefix: str = "") -> None:
        try:
            root = ET.fromstring(urdf_xml)
        except ET.ParseError as exc:
            raise ValueError(f"robot_description is not XML: {exc}") from exc
        joints = []  # (name, type, parent link, child link)
        for joint in root.iter("joint"):
            parent, child = joint.find("parent"), joint.find("child")
            if parent is None or child is None:
                raise ValueError(f"URDF joint '{joint.get('name')}' lacks <parent> or <child>")
            joints.append((joint.get("name"), joint.get("type"), parent.get("link"),
                           child.get("link")))
        links = [link.get("name") for link in root.iter("link")]
        children = {child for *_, child in joints}
        roots = [name for name in links if name not in children]
        if len(roots) != 1:
            raise ValueError(f"URDF links {links} do not form one tree (roots: {roots})")
        self.root_link: str = roots[0]
        self.prefix = frame_prefix
        try:
            self.model = pinocchio.buildModelFromXML(urdf_xml)
        except Exception as exc:  # Pinocchio's parser raises ValueError / RuntimeError
            raise ValueError(f"Pinocchio cannot read the URDF: {exc}") from exc
        self.data = self.model.createData()
        model = self.model
        # ("universe" is Pinocchio's name of joint 0: the root link's frame)
        static: list[Transform] = []
        moving: list[tuple[str, str, str, int, pinocchio.SE3 | None, pinocchio.SE3 | None]] = []
        for name, kind, parent, child in joints:
            if kind == "fixed":
                p, c = self._body(parent), self._body(child)
                if p.parentJoint != c.parentJoint:  # Pinocchio merges fixed links
                    raise ValueError(f"fixed joint '{name}': links on different bodies")
                static.append(self._transform(parent, child, p.placement.actInv(c.placement)))
            elif kind in MOVING_TYPES:
                joint_id = model.getJointId(name)
                if joint_id >= model.njoints:
                    raise ValueError(f"Pinocchio model has no joint '{name}'")
                p, c = self._body(parent), self._body(child)
                if c.parentJoint != joint_id or p.parentJoint != model.parents[joint_id]:
                    raise ValueError(f"joint '{name}' does not join '{parent}' to '{child}'")
                # None: an identity placement (the usual URDF case), not multiplied
                moving.append((name, parent, child, joint_id,
                               None if p.placement.isIdentity() else p.placement.inverse(),
                               None if c.placement.isIdentity() else c.placement))
            else:
                raise ValueError(
                    f"URDF joint '{name}' is of type '{kind}': only fixed, revolute, "
                    "continuous and prismatic joints have a transform from joint positions")
        self._static = tuple(static)
        self._moving = tuple(moving)
        self.moving_joints: tuple[str, ...] = tuple(m[0] for m in moving)
        self._prefixed = tuple((self.frame(m[1]), self.frame(m[2])) for m in moving)
        # where each joint's position goes in Pinocchio's q: (index, 1) a revolute or
        # prismatic joint's angle / offset, (index, 2) a continuous joint's (cos, sin)
        self._q_slots = tuple((model.idx_qs[m[3]], model.nqs[m[3]]) for m in moving)
        self._q = pinocchio.neutral(model)

    def frame(self, link: str) -> str:
        """The published name of a frame: ``frame_prefix`` + ``link``."""
        return self.prefix + link

    def fixed_transforms(self) -> list[Transform]:
        """The fixed joints' transforms, parent link -> child link (for /tf_static)."""
        return list(self._static)

    def moving_transforms(self, positions: Mapping[str, float]) -> list[Transform]:
        """The moving joints' transforms at ``positions`` (joint name -> angle [rad] or
        offset [m]; every name of ``moving_joints`` is needed, others are ignored).
        KeyError names a missing joint; ValueError a non-finite position."""
        q = self._q
        for name, (index, size) in zip(self.moving_joints, self._q_slots):
            value = float(positions[name])
            if not math.isfinite(value):
                raise ValueError(f"joint '{name}' position is {value}")
            if size == 1:
                q[index] = value
            else:  # continuous: (cos, sin) in Pinocchio's configuration
                q[index], q[index + 1] = math.cos(value), math.sin(value)
        pinocchio.forwardKinematics(self.model, self.data, q)
        lim = self.data.liMi  # each joint's frame in its parent joint's frame
        out = []
        for (_, _, _, joint_id, parent_inv, child), (parent, child_name) in zip(
                self._moving, self._prefixed):
            placement = lim[joint_id]
            if parent_inv is not None:
                placement = parent_inv * placement
            if child is not None:
                placement = placement * child
            xyzq = pinocchio.SE3ToXYZQUAT(placement).tolist()
            out.append(Transform(parent, child_name, (xyzq[0], xyzq[1], xyzq[2]),
                                 (xyzq[3], xyzq[4], xyzq[5], xyzq[6])))
        return out

    def odom_transform(self, odom_frame: str, position: tuple[float, float, float],
                       roll: float, pitch: float, yaw: float) -> Transform:
        """REP-105 ``odom -> base_link`` (the root link): the root link's origin at
        ``position`` (x, y, z) [m] in ``odom_frame`` and its attitude R = Rz(yaw)
        Ry(pitch) Rx(roll) [rad]; both frame names prefixed."""
        rotation = rpy_to_quat_xyzw(roll, pitch, yaw)
        x, y, z = position
        return Transform(self.frame(odom_frame), self.frame(self.root_link),
                         (float(x), float(y), float(z)), rotation)

    def _body(self, link: str) -> pinocchio.Frame:
        """Pinocchio's BODY frame of a link (a joint of the same name is another frame)."""
        frame_id = self.model.getFrameId(link, pinocchio.FrameType.BODY)
        if frame_id >= len(self.model.frames):
            raise ValueError(f"Pinocchio model has no link '{link}'")
        return self.model.frames[frame_id]

    def _transform(self, parent: str, child: str, placement: pinocchio.SE3) -> Transform:
        xyzq = np.asarray(pinocchio.SE3ToXYZQUAT(placement), dtype=float).tolist()
        return Transform(self.frame(parent), self.frame(child), tuple(xyzq[:3]),
                         tuple(xyzq[3:]))
