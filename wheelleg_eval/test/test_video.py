"""``bag video``: a run rendered from its bag alone (PyBullet offscreen, TinyRenderer here
for determinism): one frame per 1/fps s of sim time, start included and end excluded
(floor(duration x fps) frames), the robot and the boxes visible, the overlay drawn, the MP4
read back by imageio, a GIF, and the refusals (several robots without --ns, a bag without
ground truth) as one clear line and exit 2."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from robot_bags import Robot, write_robots
from wheelleg_bag.dict_bag import LATCHED, stamp, write_bag
from wheelleg_eval import video
from wheelleg_eval.bag_cli import main as bag_main
from wheelleg_description.robot_model import RobotModel
from wheelleg_common.joints import JOINT_NAMES
from wheelleg_description.files import urdf_path


HEIGHT = 0.85  # torso CoM [m]
SPEED = 0.5  # forward speed [m/s]
TICKS = 501  # 0 .. 1.000 s at 500 Hz: 1 s of ground truth
FLIGHT = (0.4, 0.6)  # the synthetic run's flight phase [s]
WIDTH, HEIGHT_PX = 320, 180


def _bag(folder: Path) -> Path:
    """1 s of a robot driving at SPEED along x, standing at HEIGHT, phase flight in FLIGHT."""
    urdf = urdf_path().read_text()
    hip, knee, _ = RobotModel.from_urdf(urdf).stance_joint_angles(HEIGHT, 0.032)
    angles = {"left_hip": hip, "right_hip": hip, "left_knee": knee, "right_knee": knee}
    rows = [("/robot_description", "std_msgs/msg/String", 1, {"data": urdf})]
    for k in range(TICKS):
        t_ns = k * 2_000_000
        header = {"header": {"stamp": stamp(t_ns)}}
        rows.append(("/ground_truth/odom", "nav_msgs/msg/Odometry", 10 + k, {
            **header, "pose": {"pose": {"position": {"x": SPEED * t_ns * 1e-9, "z": HEIGHT},
                                        "orientation": {"w": 1.0}}},
            "twist": {"twist": {"linear": {"x": SPEED}}}}))
        rows.append(("/joint_states", "sensor_msgs/msg/JointState", 10 + k, {
            **header, "name": list(JOINT_NAMES),
            "position": [angles.get(n, 0.0) for n in JOINT_NAMES],
            "velocity": [0.0] * 6, "effort": [0.0] * 6}))
        if k % 5 == 0:
            phase = 2 if FLIGHT[0] <= t_ns * 1e-9 < FLIGHT[1] else 0
            rows.append(("/body_reference", "wheelleg_msgs/msg/BodyReference", 10 + k, {
                **header, "phase": phase, "torso_height": HEIGHT, "forward_speed": SPEED}))
    write_bag(folder, rows, qos={"/robot_description": LATCHED})
    return folder


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    return _bag(tmp_path_factory.mktemp("video") / "run")


@pytest.fixture
def world(tmp_path: Path) -> Path:
    """A simulator params file with one box 1.2 m ahead (0.3 deep, 1 m wide, 0.3 m high)."""
    path = tmp_path / "sim.yaml"
    path.write_text("/**:\n  ros__parameters:\n    world:\n      obstacle_x: [1.2]\n"
                    "      obstacle_depth: [0.3]\n      obstacle_width: [1.0]\n"
                    "      obstacle_height: [0.3]\n")
    return path


def _blue(frame: np.ndarray) -> int:
    """Pixels of the torso's blue (URDF 0.2 0.3 0.8, shaded)."""
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return int(np.count_nonzero((b > 40) & (b > 1.8 * r) & (b > 1.8 * g)))


def _orange(frame: np.ndarray) -> int:
    """Pixels of the boxes' orange (0.8 0.4 0.2, shaded)."""
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return int(np.count_nonzero((r > g + 40) & (g > b + 20)))


def test_frame_times_start_in_end_out():
    """Frames at start + k / fps, k < floor((end - start) fps): 9 s at 30 fps = 270
    frames, the first at 0, the last at 8.967 s; 1 s at 30 fps = 30 frames."""
    times = video.frame_times(0.0, 9.0, 30.0)
    assert len(times) == 270 and times[0] == 0.0 and times[-1] == pytest.approx(269 / 30)
    assert len(video.frame_times(3.0, 7.5, 15.0)) == 67  # 4.5 s x 15 = 67.5 -> 67
    assert len(video.frame_times(0.0, 1.0, 30.0)) == 30
    with pytest.raises(video.VideoError, match="fps"):
        video.frame_times(0.0, 1.0, 0.0)


def test_mp4_of_a_short_bag_frame_count_size_robot_and_box_visible(bag, world, tmp_path):
    """1 s of ground truth at 30 fps: 30 frames of 320 x 180 that imageio reads back from
    the MP4; the robot's blue torso and the box's orange are in the frames, and the
    camera follows (the box moves across the picture as the robot drives towards it)."""
    import imageio.v2 as imageio

    out = tmp_path / "run.mp4"
    report = video.make_video(bag, out, fps=30.0, width=WIDTH, height=HEIGHT_PX,
                              world=world, renderer="tiny")
    assert report.frames == math.floor(1.0 * 30) == 30
    assert report.written == [out] and out.stat().st_size > 1000
    reader = imageio.get_reader(str(out))
    frames = [frame for frame in reader]
    reader.close()
    assert len(frames) == 30
    assert all(frame.shape == (HEIGHT_PX, WIDTH, 3) for frame in frames)
    assert min(_blue(f) for f in frames) > 30, "the robot's torso is not in every frame"
    assert _orange(frames[0]) > 20, "the box 1.2 m ahead is not in the first frame"
    first, last = frames[0].astype(float), frames[-1].astype(float)
    assert np.abs(first - last).mean() > 2.0, "first and last frame alike: nothing moves"


def test_overlay_drawn_over_the_top_left_only(bag):
    """With the overlay the frame differs from the bare render only in the top-left
    panel, and there in many pixels (text); its lines give the sim time, the planner's
    phase at that time, the forward speed and the wheel clearance."""
    track = video.load_track(bag)
    times = np.array([0.5])
    with video.SceneRenderer(track.urdf, (), WIDTH, HEIGHT_PX, "tiny") as scene:
        bare = next(video.render_frames(track, scene, times, overlay=False))
        drawn = next(video.render_frames(track, scene, times, overlay=True))
    changed = np.any(bare != drawn, axis=2)
    rows, cols = np.nonzero(changed)
    assert len(rows) > 200
    assert rows.max() < HEIGHT_PX * 0.6 and cols.min() == 0 and cols.max() < WIDTH
    assert not changed[-5:, :].any(), "the overlay reached the bottom of the frame"
    lines = video.overlay_lines(track, 0.5, track.end)
    assert lines[0] == "t =  0.50 s / 1.00 s"
    assert lines[1] == "phase: flight" and lines[2] == "speed  0.50 m/s"
    assert lines[3].startswith("wheel clearance 0.0")  # standing on its wheels
    assert video.overlay_lines(track, 0.7, track.end)[1] == "phase: stance"


def test_gif_out_and_its_frame_delays(bag, tmp_path):
    """``--out x.gif`` writes a looping GIF of floor(duration x fps) frames (``--gif``: a
    GIF beside the MP4); the delays
    are whole centiseconds keeping to k / fps (15 fps: 70, 60, 70 ms ... 66.7 on average)."""
    from PIL import Image

    out = tmp_path / "run.gif"
    assert bag_main(["video", str(bag), "--out", str(out), "--fps", "15", "--width", "96",
                     "--height", "54", "--renderer", "tiny", "--world", "none"]) == 0
    with Image.open(out) as gif:
        assert gif.n_frames == 15 and gif.size == (96, 54)
    mp4 = tmp_path / "both.mp4"  # --gif: the MP4 and a GIF of the same frames beside it
    assert bag_main(["video", str(bag), "--out", str(mp4), "--gif", "--fps", "15", "--width",
                     "96", "--height", "54", "--renderer", "tiny", "--world", "none"]) == 0
    with Image.open(mp4.with_suffix(".gif")) as gif:
        assert gif.n_frames == 15 and mp4.stat().st_size > 0
    delays = video.gif_durations(15, 15.0)
    assert sum(delays) == 1000 and set(delays) == {60, 70}


def test_several_robots_need_ns(tmp_path, capsys):
    """A bag of two robots without --ns is refused (exit 2) with the robots named; with
    --ns robot2 that robot's video is made (default name BAG/video_robot2.mp4)."""
    folder = write_robots(tmp_path / "two", [Robot("/robot1"), Robot("/robot2", speed=1.0)])
    assert bag_main(["video", str(folder), "--renderer", "tiny"]) == 2
    err = capsys.readouterr().err
    assert "/robot1, /robot2" in err and "--ns" in err and "Traceback" not in err
    assert bag_main(["video", str(folder), "--ns", "robot2", "--fps", "5", "--width", "64",
                     "--height", "36", "--renderer", "tiny"]) == 0
    assert (folder / "video_robot2.mp4").stat().st_size > 0
    assert "3 frames of 64 x 36 px" in capsys.readouterr().out  # 0.798 s at 5 fps


def test_a_bag_without_ground_truth_is_one_clear_line(tmp_path, capsys):
    """A bag without ground_truth/odom (a controller-only recording) gives exit 2 and one
    line naming what is missing, not a traceback; so does a bad --out suffix."""
    folder = tmp_path / "status_only"
    write_bag(folder, [("/wbc/status", "wheelleg_msgs/msg/WbcStatus", 1,
                        {"header": {"stamp": stamp(0)}})])
    assert bag_main(["video", str(folder)]) == 2
    err = capsys.readouterr().err
    assert "ground_truth/odom" in err and "joint_states" in err and "Traceback" not in err
    assert bag_main(["video", str(folder), "--out", str(tmp_path / "x.avi")]) == 2
    assert ".mp4 or .gif" in capsys.readouterr().err


def test_world_boxes_from_a_params_file(world, tmp_path):
    """The boxes come from world.obstacle_* of a simulator params file; none when left
    out; lists of unequal lengths are refused naming them."""
    assert video.world_boxes(world) == [video.Box(1.2, 0.3, 1.0, 0.3)]
    flat = tmp_path / "flat.yaml"
    flat.write_text("/**:\n  ros__parameters:\n    world:\n      robot_spacing: 2.0\n")
    assert video.world_boxes(flat) == []
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    world:\n      obstacle_x: [1.0, 2.0]\n"
                   "      obstacle_depth: [0.3]\n      obstacle_width: [1.0]\n"
                   "      obstacle_height: [0.3]\n")
    with pytest.raises(video.VideoError, match="obstacle_x: 2, obstacle_depth: 1"):
        video.world_boxes(bad)
