"""Boxes ahead of the robot in a depth image (no rclpy).

The image's pixels are back-projected with the pinhole intrinsics and put in the heading
frame: on the ground under ``base_link`` (the flat ground at z = 0), x along the robot's
heading, z up (REP-103; the planner's natural frame). What stands above the ground by
more than ``min_height`` inside the corridor the robot drives through (|y| <=
``corridor_half_width``) is an obstacle point; the points are binned along x, and each
run of occupied bins is one obstacle:

- near edge: a low percentile of its points' x (the face the camera sees first), moved
  back by that percentile's share of the depth noise along x (the noisy face's points
  spread in front of and behind it);
- top: a high percentile of its points' z;
- depth: far edge - near edge, known only once the view goes on past it (ground points in
  the corridor beyond its far edge, however far: the box shadows the ground right
  behind it); before, the depth is the part seen so far, reported unknown;
- uncertainty: the camera's depth noise at that distance (sigma = Z^2 subpixel /
  (focal baseline), the stereo model the simulator uses) propagated along the ray, with
  the bin's quantisation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.params import spec


@dataclass(frozen=True)
class DetectorConfig:
    """``detector.*`` of config/perception.yaml."""

    min_height: float = spec("a point this far above the ground is an obstacle's", "m",
                             low=0.0)
    ground_band: float = spec("a point within this of the ground is the ground's", "m",
                              low=0.0)
    corridor_half_width: float = spec("obstacles count within this of the heading line",
                                      "m", low=0.0)
    max_distance: float = spec("points farther ahead are not used", "m", low=0.0)
    bin_size: float = spec("bins along the heading", "m", low=1e-3)
    min_points: int = spec("a bin holds an obstacle with at least this many points", "",
                           low=1)
    merge_gap: int = spec("occupied bins this many empty bins apart are one obstacle", "",
                          low=0)
    edge_percentile: float = spec("near edge: this percentile of the points' x", "%",
                                  low=0.0, high=50.0)
    top_percentile: float = spec("top: this percentile of the points' z", "%", low=50.0,
                                 high=100.0)
    noise_coefficient: float = spec(
        "the camera's depth noise sigma(Z) = this x Z^2 (subpixel / (focal baseline))",
        "1/m", low=0.0)


@dataclass(frozen=True)
class Obstacle:
    """One obstacle ahead, heading frame."""

    distance: float  # near edge, along the heading from base_link's ground point [m]
    height: float  # its top above the ground [m]
    depth: float  # far edge - near edge [m]; the part seen so far if not depth_known
    depth_known: bool  # the ground behind it is seen
    sigma_distance: float  # 1-sigma of distance [m]
    sigma_height: float  # 1-sigma of height [m]
    points: int  # obstacle points it was found from


def heading_frame_points(depth_mm: np.ndarray, intrinsics: tuple[float, float, float, float],
                         rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """(N, 3) points [m] of the valid pixels (depth > 0) of ``depth_mm`` (uint16 [mm]),
    in the frame where the optical frame sits at ``translation`` [m] with ``rotation``
    (frame <- optical)."""
    fx, fy, cx, cy = intrinsics
    rows, cols = np.nonzero(depth_mm)
    z = depth_mm[rows, cols].astype(float) * 1e-3
    optical = np.stack([(cols - cx) / fx * z, (rows - cy) / fy * z, z], axis=1)
    return optical @ np.asarray(rotation).T + np.asarray(translation)


def detect(points: np.ndarray, camera_position: np.ndarray, config: DetectorConfig
           ) -> list[Obstacle]:
    """The obstacles in ``points`` (heading frame [m], from heading_frame_points), nearest
    first; ``camera_position``: the optical centre in that frame [m] (for the noise)."""
    c = config
    x, y, z = points.T
    ahead = (x > 0.0) & (x < c.max_distance) & (np.abs(y) <= c.corridor_half_width)
    high = ahead & (z > c.min_height)
    ground = ahead & (np.abs(z) <= c.ground_band)
    if not np.any(high):
        return []
    edges = np.arange(0.0, c.max_distance + c.bin_size, c.bin_size)
    counts, _ = np.histogram(x[high], bins=edges)
    occupied = counts >= c.min_points
    gaps = np.flatnonzero(np.diff(np.concatenate([[1], occupied.astype(int), [1]])))
    for start, stop in zip(gaps[::2], gaps[1::2]):  # runs of empty bins
        if 0 < start and stop < len(occupied) and stop - start <= c.merge_gap:
            occupied[start:stop] = True
    obstacles = []
    runs = np.flatnonzero(np.diff(np.concatenate([[0], occupied.astype(int), [0]])))
    for start, stop in zip(runs[::2], runs[1::2]):
        lo, hi = edges[start], edges[stop]
        mine = high & (x >= lo) & (x < hi)
        xs, zs = x[mine], z[mine]
        near = float(np.percentile(xs, c.edge_percentile))
        far = float(np.percentile(xs, 100.0 - c.edge_percentile))
        top = float(np.percentile(zs, c.top_percentile))
        behind = ground & (x > far + c.bin_size)  # the view goes on past it
        ray = np.array([near, 0.0, top]) - camera_position
        range_ = float(np.linalg.norm(ray))
        sigma = c.noise_coefficient * range_ ** 2
        # the percentile of the face's noisy points lies z_p sigma_x in front of the face
        shift = _z_score(c.edge_percentile) * sigma * abs(ray[0]) / max(range_, 1e-6)
        near += shift  # (the far edge: the top's last points, seen at a grazing angle)
        quantum = c.bin_size / math.sqrt(12.0)
        obstacles.append(Obstacle(
            distance=near, height=top, depth=far - near,
            depth_known=bool(np.count_nonzero(behind) >= c.min_points),
            sigma_distance=math.hypot(sigma, quantum),
            sigma_height=math.hypot(sigma * abs(top - camera_position[2]) / max(range_, 1e-6),
                                    float(np.std(zs[zs >= np.percentile(zs, 75)]))),
            points=int(np.count_nonzero(mine))))
    return obstacles


def _z_score(percentile: float) -> float:
    """How many sigmas a Gaussian's ``percentile`` [%] lies below its mean (>= 0)."""
    from statistics import NormalDist

    return -NormalDist().inv_cdf(min(max(percentile, 1e-6), 50.0) / 100.0)
