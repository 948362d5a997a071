"""The depth camera (wheelleg_sim.depth_camera) against geometry: a pixel's z-depth on the
flat ground and on a box's face from the pinhole model and the mount, the intrinsics,
the noise model's spread, ranges, the frame schedule."""

import dataclasses
import math

import numpy as np
import pytest

from wheelleg_common.params import dataclass_from_params, read_project_params
from wheelleg_sim.depth_camera import OPTICAL_IN_BODY, DepthCamera, DepthCameraConfig, link_pose
from wheelleg_sim.world import SimConfig, SimWorld

CONFIG = dataclass_from_params(DepthCameraConfig, read_project_params("simulator"),
                               prefix="camera.", source="config/sim.yaml")
IDEAL = dataclasses.replace(CONFIG, enabled=True, noise=False)


@pytest.fixture
def world(sim_config: SimConfig, make_world) -> SimWorld:
    """The default world with a 0.3 m high, 0.2 m deep box 2 m ahead."""
    return make_world(dataclasses.replace(sim_config, obstacle_x=(2.0,), obstacle_depth=(0.2,),
                                          obstacle_width=(1.0,), obstacle_height=(0.3,)))


def pixel_ray(config: DepthCameraConfig, u: float, v: float, world: SimWorld):
    """The eye [m] and the ray of pixel (u, v) (column, row; ROS's CameraInfo convention)
    whose optical z component is 1 (so t = z-depth), world frame."""
    fx, fy, cx, cy = config.intrinsics()
    pos, rot = link_pose(world.client_id, world.robots[0].robot_id)
    eye = pos + rot @ np.asarray(config.mount_xyz)
    optical = rot @ config.mount_rotation() @ OPTICAL_IN_BODY
    return eye, optical @ np.array([(u - cx) / fx, (v - cy) / fy, 1.0])


def test_ground_pixels_read_the_pinhole_models_z_depth(world):
    """Below the box (the lower rows, centre column, and the image's corners): where the
    ray meets z = 0, within 0.5 % (the depth buffer's resolution)."""
    camera = DepthCamera(IDEAL, world.client_id, world.robots[0].robot_id)
    depth = camera.render_metres()
    h, w = depth.shape
    for row, col in ((h - 1, w // 2), (h - 5, w // 2), (h - 1, 0), (h - 1, w - 1)):
        eye, ray = pixel_ray(IDEAL, col, row, world)
        expected = -eye[2] / ray[2]
        assert depth[row, col] == pytest.approx(expected, rel=5e-3), (row, col)


def test_the_box_face_reads_its_distance(world):
    """A centre-column pixel that sees the box's near face (x = 2.0 m) reads the z-depth
    where its ray meets that plane, and the box hides the ground behind it."""
    camera = DepthCamera(IDEAL, world.client_id, world.robots[0].robot_id)
    depth = camera.render_metres()
    col = depth.shape[1] // 2
    hits = []
    for row in range(depth.shape[0]):
        eye, ray = pixel_ray(IDEAL, col, row, world)
        t = (2.0 - eye[0]) / ray[0]
        z = eye[2] + t * ray[2]
        if 0.02 < z < 0.28 and t > 0:  # on the face, away from its edges
            hits.append(row)
            assert depth[row, col] == pytest.approx(t, rel=5e-3), row
    assert len(hits) >= 3, "the box's face is in view"


def test_the_principal_point_is_where_the_box_is_symmetric(world):
    """The 1 m wide box centred on the optical axis's vertical plane: on a row that sees
    its face, its first and last columns are symmetric about cx (within a pixel)."""
    camera = DepthCamera(IDEAL, world.client_id, world.robots[0].robot_id)
    depth = camera.render_metres()
    _, _, cx, _ = IDEAL.intrinsics()
    for row in range(depth.shape[0]):
        on_box = np.flatnonzero(np.abs(depth[row] - depth[row, depth.shape[1] // 2]) < 0.02)
        if 10 < len(on_box) < depth.shape[1] - 10:
            assert 0.5 * (on_box[0] + on_box[-1]) == pytest.approx(cx, abs=1.0), row


def test_intrinsics_follow_the_field_of_view():
    fx, fy, cx, cy = CONFIG.intrinsics()
    assert fx == fy == pytest.approx(0.5 * CONFIG.height / math.tan(0.5 * CONFIG.vertical_fov))
    assert (cx, cy) == (CONFIG.width / 2, CONFIG.height / 2 - 1)
    assert math.degrees(CONFIG.horizontal_fov) == pytest.approx(88.8, abs=0.1)


def test_noise_spreads_as_the_square_of_depth_with_dropouts(world):
    """Over 20 frames of a still scene: per pixel, the spread of the depth is
    Z^2 subpixel / (focal baseline) within 15 %, about `dropout` of the pixels read 0,
    and nothing outside [min_range, max_range] is reported."""
    noisy = dataclasses.replace(CONFIG, enabled=True, noise=True, dropout=0.05)
    camera = DepthCamera(noisy, world.client_id, world.robots[0].robot_id, seed=3)
    truth = camera.render_metres()
    frames = np.array([camera.render() for _ in range(20)], dtype=float) * 1e-3
    valid = np.isfinite(truth) & (truth > noisy.min_range) & (truth < noisy.max_range * 0.9)
    zero = frames == 0.0
    assert np.mean(zero[:, valid]) == pytest.approx(0.05, abs=0.01)
    far = valid & (truth > 2.0)
    spread = np.array([np.std(frames[~zero[:, i, j], i, j]) for i, j in zip(*np.nonzero(far))])
    expected = noisy.depth_sigma(truth[far])
    assert np.median(spread / expected) == pytest.approx(1.0, abs=0.15)
    assert np.all(frames[~zero] >= noisy.min_range) and np.all(frames[~zero] <= noisy.max_range)
    assert np.all(zero[:, ~np.isfinite(truth)]), "no return from the sky"


def test_a_frame_is_due_once_per_period_of_sim_time():
    camera = DepthCamera.__new__(DepthCamera)
    camera.period_ns, camera._next_ns = round(1e9 / 30.0), 0
    due = [t for t in range(0, 1_000_000_000, 2_000_000) if camera.due(t)]
    assert len(due) == 30 and due[0] == 0
    assert all(b - a >= 32_000_000 for a, b in zip(due, due[1:]))


def test_bad_camera_parameters_are_refused():
    with pytest.raises(ValueError, match="mount_xyz"):
        dataclasses.replace(CONFIG, mount_xyz=(0.0, 0.0))
    with pytest.raises(ValueError, match="min_range"):
        dataclasses.replace(CONFIG, min_range=20.0)


def test_the_exact_ground_matches_the_rendered_one(world):
    """With ground_body the ground is intersected ray by ray instead of rendered: the same
    image within the depth buffer's 0.5 % (the box and the robot still rendered), and
    the sky still empty."""
    rendered = DepthCamera(IDEAL, world.client_id, world.robots[0].robot_id).render_metres()
    exact = DepthCamera(IDEAL, world.client_id, world.robots[0].robot_id,
                        ground_body=world.ground_id).render_metres()
    finite = np.isfinite(rendered)
    assert np.array_equal(finite, np.isfinite(exact))
    assert np.allclose(exact[finite], rendered[finite], rtol=5e-3)
