"""A depth camera on the torso, as an Intel RealSense D435 publishes its depth stream,
rendered by PyBullet (no rclpy).

The image is the z-depth along the optical axis (what a stereo camera measures, not the
range along the ray), 16-bit millimetres with 0 = no data, as realsense2_camera's
``depth/image_rect_raw`` (Z16). The boxes and the robot are rendered with PyBullet's
TinyRenderer; at this size (the 424 x 240 depth stream decimated by 4, the RealSense
SDK's decimation filter) a frame measured ~1.6 ms, against ~12 ms for the same pixels as
one ``rayTestBatch``. Of those 1.6 ms, 1.3 ms were the ground, which fills most of the
image (TinyRenderer's cost is per covered pixel): with ``ground_body`` given, the ground's
visual is hidden from the renderer and the flat ground (the world's z = 0) is intersected
exactly, ray by ray, where the renderer saw nothing (~0.3 ms a frame).

Frames: the camera's body frame ``camera_link`` (x forward, z up, REP-103) sits at
``mount_xyz`` in the torso frame (``base_link``), pitched down by ``mount_pitch``; the
image is in ``camera_depth_optical_frame`` (z forward, x right, y down, REP-103's
optical convention).

Noise (a stereo camera's): the depth error's standard deviation grows with the square
of the depth, sigma(Z) = Z^2 subpixel / (focal_px baseline) with the native stream's
focal length in pixels (the matching happens at that resolution), plus dropouts: a
pixel returns 0 with probability ``dropout``, and depths outside [min_range, max_range]
are 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as pb

from wheelleg_common.params import spec

#: The rotation camera_link -> camera_depth_optical_frame (x right, y down, z forward):
#: the columns are the optical axes in the body frame.
OPTICAL_IN_BODY = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class DepthCameraConfig:
    """The simulator's ``camera.*`` (config/sim.yaml)."""

    enabled: bool = spec("render and publish the depth camera (off: no cost)")
    rate: float = spec("frames per second of sim time", "Hz", low=0.0)
    width: int = spec("image width", "px", low=1)
    height: int = spec("image height", "px", low=1)
    vertical_fov: float = spec("vertical field of view (the horizontal follows from the "
                               "aspect ratio, square pixels)", "rad", low=0.01, high=3.0)
    min_range: float = spec("nearer depths read 0 (no data)", "m", low=0.0)
    max_range: float = spec("farther depths read 0 (no data)", "m", low=0.0)
    mount_xyz: tuple[float, ...] = spec("camera_link in base_link (x, y, z)", "m")
    mount_pitch: float = spec("camera_link pitched down by this about base_link's y",
                              "rad")
    noise: bool = spec("add the stereo depth noise and the dropouts")
    baseline: float = spec("stereo baseline (noise model)", "m", low=0.0)
    native_focal: float = spec("focal length of the native stream (noise model)", "px",
                               low=0.0)
    subpixel: float = spec("stereo matching's subpixel error (noise model)", "px", low=0.0)
    dropout: float = spec("probability that a pixel reads 0", "", low=0.0, high=1.0)

    def __post_init__(self) -> None:
        if len(self.mount_xyz) != 3:
            raise ValueError(f"camera.mount_xyz needs 3 values, got {len(self.mount_xyz)}")
        if not 0.0 < self.min_range < self.max_range:
            raise ValueError(f"camera ranges need 0 < min_range < max_range, got "
                             f"{self.min_range}, {self.max_range}")
        if self.enabled and self.rate <= 0.0:
            raise ValueError(f"camera.rate must be > 0 Hz when enabled, got {self.rate}")

    @property
    def focal(self) -> float:
        """fx = fy of the rendered image [px]."""
        return 0.5 * self.height / math.tan(0.5 * self.vertical_fov)

    @property
    def horizontal_fov(self) -> float:
        """[rad]."""
        return 2.0 * math.atan(0.5 * self.width / self.focal)

    def intrinsics(self) -> tuple[float, float, float, float]:
        """(fx, fy, cx, cy) [px] of the rendered image in ROS's convention (CameraInfo:
        pixel (u, v) = (column, row) index, its ray along ((u - cx) / fx, (v - cy) / fy,
        1) in the optical frame; no distortion). TinyRenderer samples column c at c and
        row r at r + 1 of the symmetric viewport's pixel grid (measured against the
        geometry: wheelleg_sim/test/test_depth_camera.py), so cx = W / 2, cy = H / 2 - 1."""
        return self.focal, self.focal, 0.5 * self.width, 0.5 * self.height - 1.0

    def mount_rotation(self) -> np.ndarray:
        """camera_link in base_link: a pitch down by mount_pitch (about +y)."""
        c, s = math.cos(self.mount_pitch), math.sin(self.mount_pitch)
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])

    def depth_sigma(self, depth: np.ndarray) -> np.ndarray:
        """The noise model's standard deviation at ``depth`` [m] -> [m]."""
        return depth * depth * self.subpixel / (self.native_focal * self.baseline)


def link_pose(client: int, body: int) -> tuple[np.ndarray, np.ndarray]:
    """(position [m], rotation matrix) of ``body``'s base link frame in the world
    (PyBullet gives the base's inertial frame: its local inertial offset is undone)."""
    com_pos, com_orn = pb.getBasePositionAndOrientation(body, physicsClientId=client)
    info = pb.getDynamicsInfo(body, -1, physicsClientId=client)
    inv_pos, inv_orn = pb.invertTransform(info[3], info[4])
    pos, orn = pb.multiplyTransforms(com_pos, com_orn, inv_pos, inv_orn)
    return np.asarray(pos), np.asarray(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)


class DepthCamera:
    """The camera of robot ``body`` in PyBullet ``client``; ``seed`` seeds the noise."""

    def __init__(self, config: DepthCameraConfig, client: int, body: int, seed: int = 0,
                 ground_body: int | None = None) -> None:
        """``ground_body``: the world's flat ground (its top at z = 0), intersected exactly
        instead of rendered (its visual is made transparent: not with a GUI); None: it is
        rendered as any body."""
        self.config = config
        self.client, self.body = client, body
        self.analytic_ground = ground_body is not None
        if ground_body is not None:
            pb.changeVisualShape(ground_body, -1, rgbaColor=[0.0, 0.0, 0.0, 0.0],
                                 physicsClientId=client)
        self.rng = np.random.default_rng(seed)
        c = config
        self._projection = pb.computeProjectionMatrixFOV(
            math.degrees(c.vertical_fov), c.width / c.height, c.min_range * 0.5,
            c.max_range * 1.5)
        self._near, self._far = c.min_range * 0.5, c.max_range * 1.5
        self._mount = c.mount_rotation()
        fx, fy, cx, cy = c.intrinsics()  # each pixel's ray, optical frame, z component 1
        u, v = np.meshgrid(np.arange(c.width, dtype=float), np.arange(c.height, dtype=float))
        self._rays = np.stack([(u - cx) / fx, (v - cy) / fy, np.ones_like(u)], axis=-1)
        self.period_ns = round(1e9 / c.rate) if c.rate > 0.0 else 0
        self._next_ns = 0

    def due(self, now_ns: int) -> bool:
        """True once per period of sim time (at 0, 1/rate, ...): a frame is due at
        ``now_ns`` [ns]."""
        if now_ns < self._next_ns:
            return False
        self._next_ns = (now_ns // self.period_ns + 1) * self.period_ns
        return True

    def restart(self) -> None:
        """Sim time starts again: the first frame at the next state."""
        self._next_ns = 0

    def render(self) -> np.ndarray:
        """The depth image now, (height, width) uint16 [mm], 0 = no data."""
        c = self.config
        depth = self.render_metres()
        depth[~np.isfinite(depth)] = 0.0  # nothing in range: no return
        if c.noise:
            depth = depth + self.rng.standard_normal(depth.shape) * c.depth_sigma(depth)
            depth[self.rng.random(depth.shape) < c.dropout] = 0.0
        depth[(depth < c.min_range) | (depth > c.max_range)] = 0.0
        return np.round(depth * 1000.0).astype(np.uint16)

    def render_metres(self) -> np.ndarray:
        """The noiseless z-depth now, (height, width) [m] (beyond the far plane: inf)."""
        c = self.config
        pos, rot = link_pose(self.client, self.body)
        body = rot @ self._mount
        eye = pos + rot @ np.asarray(c.mount_xyz)
        forward, up = body[:, 0], body[:, 2]
        view = pb.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist())
        _, _, _, buffer, _ = pb.getCameraImage(
            c.width, c.height, view, self._projection, renderer=pb.ER_TINY_RENDERER,
            flags=pb.ER_NO_SEGMENTATION_MASK, physicsClientId=self.client)
        zbuf = np.asarray(buffer, dtype=float).reshape(c.height, c.width)
        near, far = self._near, self._far
        depth = far * near / (far - (far - near) * zbuf)  # OpenGL depth -> metric z
        empty = zbuf >= 1.0
        depth[empty] = np.inf
        if self.analytic_ground:  # the ground z = 0 where nothing was rendered
            down = self._rays @ (body @ OPTICAL_IN_BODY)[2]  # world z of each ray
            with np.errstate(divide="ignore"):
                t = np.where(down < 0.0, -eye[2] / down, np.inf)
            t[t > far] = np.inf  # beyond the far plane, as the renderer clips
            depth[empty] = t[empty]
        return depth

    def optical_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """camera_depth_optical_frame in base_link: (position [m], rotation matrix)."""
        return np.asarray(self.config.mount_xyz, dtype=float), self._mount @ OPTICAL_IN_BODY
