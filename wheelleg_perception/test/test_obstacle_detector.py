"""The obstacle detector against the simulator's own depth camera (wheelleg_sim: the
noisy D435-like image of a box in front of the standing robot), with the camera's true
pose: near-edge distance and top height within their errors at 1, 2 and 4 m; no obstacle
on a flat floor; depth known once the view goes past the box."""

import dataclasses
import math

import numpy as np
import pytest

from wheelleg_common.params import dataclass_from_params, read_params_file, read_project_params
from wheelleg_common.params import config_dir
from wheelleg_description.files import urdf_path
from wheelleg_perception.obstacle_detector import DetectorConfig, detect, heading_frame_points
from wheelleg_sim.depth_camera import OPTICAL_IN_BODY, DepthCamera, DepthCameraConfig, link_pose
from wheelleg_sim.world import SimConfig, SimWorld

CAMERA = dataclasses.replace(dataclass_from_params(
    DepthCameraConfig, read_project_params("simulator"), prefix="camera.",
    source="config/sim.yaml"), enabled=True)
DETECTOR = dataclass_from_params(
    DetectorConfig, read_params_file(config_dir() / "perception.yaml", "obstacle_detector"),
    prefix="detector.", source="config/perception.yaml")


def frames(box: tuple[float, float, float] | None, n: int = 10, seed: int = 0):
    """``n`` noisy frames of a box (near-edge x from the torso [m], top, depth) ahead of
    the standing robot; (points of each frame, optical centre) in the heading frame."""
    config = SimConfig.from_files()
    if box is not None:
        x, top, depth = box
        config = dataclasses.replace(config, obstacle_x=(x,), obstacle_depth=(depth,),
                                     obstacle_width=(1.0,), obstacle_height=(top,))
    world = SimWorld(config, urdf_path())
    try:
        body = world.robots[0].robot_id
        camera = DepthCamera(CAMERA, world.client_id, body, seed=seed,
                             ground_body=world.ground_id)
        pos, rot = link_pose(world.client_id, body)
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        heading = np.array([[math.cos(yaw), math.sin(yaw), 0.0],
                            [-math.sin(yaw), math.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
        optical = heading @ rot @ CAMERA.mount_rotation() @ OPTICAL_IN_BODY
        centre = heading @ (pos + rot @ np.asarray(CAMERA.mount_xyz) - [pos[0], pos[1], 0.0])
        out = [heading_frame_points(camera.render(), CAMERA.intrinsics(), optical, centre)
               for _ in range(n)]
    finally:
        world.close()
    return out, centre


@pytest.mark.parametrize("distance", [1.0, 2.0, 4.0])
def test_a_box_is_found_at_its_distance_and_height(distance):
    """A 0.3 m high, 0.2 m deep box with its near edge 1, 2, 4 m ahead: over 10 noisy
    frames the median errors of distance and height are within 3 % of the distance +
    2 cm, and within 3 sigma of what the detector says; measured errors printed."""
    points, centre = frames((distance, 0.3, 0.2))
    found = [detect(p, centre, DETECTOR) for p in points]
    assert all(len(f) == 1 for f in found), [len(f) for f in found]
    d_err = np.array([f[0].distance - distance for f in found])
    h_err = np.array([f[0].height - 0.3 for f in found])
    print(f"{distance:g} m: distance error median {np.median(d_err) * 100:+.1f} cm "
          f"(p95 |.| {np.percentile(np.abs(d_err), 95) * 100:.1f}), height "
          f"{np.median(h_err) * 100:+.1f} cm (p95 {np.percentile(np.abs(h_err), 95) * 100:.1f})"
          f", sigma {found[0][0].sigma_distance * 100:.1f} / {found[0][0].sigma_height * 100:.1f} cm")
    tolerance = 0.03 * distance + 0.02
    assert abs(np.median(d_err)) < tolerance and abs(np.median(h_err)) < tolerance
    assert abs(np.median(d_err)) < 3 * found[0][0].sigma_distance + 0.01


def test_no_obstacle_on_a_flat_floor():
    points, centre = frames(None, n=20, seed=1)
    assert all(detect(p, centre, DETECTOR) == [] for p in points)


def test_the_depth_is_known_once_the_view_goes_past_the_box():
    """At 2 m the camera sees the top of a 0.25 m deep, 0.2 m high box and the ground
    beyond it: depth known, within 5 cm."""
    points, centre = frames((2.0, 0.2, 0.25), n=5)
    for p in points:
        (obstacle,) = detect(p, centre, DETECTOR)
        assert obstacle.depth_known
        assert obstacle.depth == pytest.approx(0.25, abs=0.05)
