"""Where the depth camera looks from: the optical frame in the heading frame at an image's
stamp, from the camera's mount (``/tf_static``: base_link -> ... -> the image's frame) and
the robot's odometry (``odom``: odom -> base_link), with no rclpy.

The heading frame (the detector's, see obstacle_detector): on the ground (odom z = 0, the
odometry's z is the torso's height above it) under base_link, x along base_link's
heading, z up.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.rotations import quat_to_matrix


@dataclass(frozen=True)
class Transform:
    """parent <- child: p_parent = rotation @ p_child + translation [m]."""

    translation: np.ndarray
    rotation: np.ndarray

    @classmethod
    def from_xyz_quat(cls, xyz, q_xyzw) -> Transform:
        return cls(np.asarray(xyz, dtype=float), quat_to_matrix(np.asarray(q_xyzw, dtype=float)))

    def __matmul__(self, other: Transform) -> Transform:
        return Transform(self.rotation @ other.translation + self.translation,
                         self.rotation @ other.rotation)


class CameraPose:
    """The static chain to the camera and the odometry's recent poses."""

    def __init__(self, base_frame: str, history: int = 100, max_age: float = 0.05) -> None:
        """``history``: odometry poses kept; ``max_age`` [s]: the nearest pose may be this
        far from the image's stamp."""
        self.base_frame = base_frame
        self.history, self.max_age_ns = history, round(max_age * 1e9)
        self._static: dict[str, tuple[str, Transform]] = {}  # child -> (parent, transform)
        self._stamps: list[int] = []
        self._poses: list[Transform] = []

    def add_static(self, parent: str, child: str, transform: Transform) -> None:
        self._static[child] = (parent, transform)

    def add_odometry(self, stamp_ns: int, odom_from_base: Transform) -> None:
        """An odometry pose (in time order; an older one is dropped)."""
        if self._stamps and stamp_ns <= self._stamps[-1]:
            return
        self._stamps.append(stamp_ns)
        self._poses.append(odom_from_base)
        if len(self._stamps) > self.history:
            del self._stamps[0], self._poses[0]

    def mount(self, frame: str) -> Transform | None:
        """base_link <- ``frame`` through the static transforms, None if not (yet) known."""
        chain = Transform(np.zeros(3), np.eye(3))
        for _ in range(16):
            if frame == self.base_frame:
                return chain
            if frame not in self._static:
                return None
            frame, step = self._static[frame]
            chain = step @ chain
        return None

    def heading_from(self, frame: str, stamp_ns: int) -> tuple[Transform, Transform] | str:
        """(heading <- ``frame``, odom <- heading) at ``stamp_ns``, or why not."""
        mount = self.mount(frame)
        if mount is None:
            return f"no /tf_static chain from {frame} to {self.base_frame} yet"
        if not self._stamps:
            return "no odom yet"
        i = bisect.bisect_left(self._stamps, stamp_ns)
        near = min((j for j in (i - 1, i) if 0 <= j < len(self._stamps)),
                   key=lambda j: abs(self._stamps[j] - stamp_ns))
        if abs(self._stamps[near] - stamp_ns) > self.max_age_ns:
            return (f"no odom within {self.max_age_ns * 1e-9:g} s of the image "
                    f"({(self._stamps[near] - stamp_ns) * 1e-9:+.3f} s)")
        base = self._poses[near]
        yaw = math.atan2(base.rotation[1, 0], base.rotation[0, 0])
        c, s = math.cos(yaw), math.sin(yaw)
        odom_from_heading = Transform(np.array([base.translation[0], base.translation[1], 0.0]),
                                      np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]))
        heading_from_odom = Transform(-odom_from_heading.rotation.T @ odom_from_heading.translation,
                                      odom_from_heading.rotation.T)
        return heading_from_odom @ base @ mount, odom_from_heading
