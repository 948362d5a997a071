"""A video of a recorded run, from its bag alone (no rclpy, no display).

The robot is the URDF of the bag's ``robot_description``, posed at each frame's sim time
from the ground truth (``ground_truth/odom``: the torso CoM pose in the robot's start
frame) and the joint positions (``joint_states``), drawn with PyBullet's offscreen
renderer: its EGL plugin (OpenGL, hardware or Mesa) where it loads, else the
TinyRenderer (CPU). The ground has a line every metre (across the lane) so that motion
shows with a camera that follows. The boxes come from the bag's ``/world_description``
(the simulator's latched JSON of its world, :func:`bag_boxes`; each robot's lane has its
own copy, at y = 0 of its start frame), or from a simulator params file
(``world.obstacle_*``, :func:`world_boxes`) for a bag recorded without one.

Frames are at sim times t0 + k / fps, k = 0 .. floor((t1 - t0) fps) - 1: t0 included, t1
excluded, so a 9 s run at 30 fps gives 270 frames, a video exactly as long as the run.
Each frame shows the newest sample at or before its time (no interpolation; the
samples are 2 ms apart). An overlay gives the sim time, the planner phase
(``body_reference``, else the controller's ``wbc/status``), the forward speed and the
wheel clearance (ground truth + leg kinematics, as ``bag plot``'s Fig. 4: the lower
wheel's lowest point above z = 0).
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib.util
import math
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Sequence

import numpy as np
import pybullet as pb
from PIL import Image, ImageDraw, ImageFont

from wheelleg_eval import series
from wheelleg_bag.reader import Bag
from wheelleg_description.robot_model import RobotModel
from wheelleg_common.params import read_params_file

CAMERAS = ("follow", "side", "fixed")
RENDERERS = ("auto", "egl", "tiny")
PHASE_NAMES = {0: "stance", 1: "takeoff", 2: "flight", 3: "buffer"}  # BodyReference.PHASE_*
FOV = 45.0  # vertical field of view of the camera [deg]
GROUND_COLOR = (0.85, 0.85, 0.8, 1.0)  # as the simulator's ground (wheelleg_sim.world)
LINE_COLOR = (0.45, 0.45, 0.42, 1.0)  # the metre lines on the ground
BOX_COLOR = (0.8, 0.4, 0.2, 1.0)  # as the simulator's boxes
LIGHT = (0.6, -1.0, 2.0)  # light direction (towards the light) for the shading


class VideoError(ValueError):
    """The bag or the options cannot make a video (the message says why)."""


@dataclass(frozen=True)
class Box:
    """A box obstacle in the robot's start frame [m]: near edge ``x`` ahead of the start,
    size ``depth`` (x) x ``width`` (y, centred on y = 0) x ``height`` (z, on the ground)."""

    x: float
    depth: float
    width: float
    height: float


@dataclass(frozen=True)
class Track:
    """What a video shows, sampled from the bag. Times in sim time [s].

    t: ground-truth stamps; position (N, 3) [m] and quaternion (N, 4) (x, y, z, w) of the
    torso CoM in the robot's start frame; yaw (N,) [rad]; speed (N,) forward speed [m/s].
    joint_t, joints: joint-state stamps and {joint name: positions (M,) [rad]}.
    clearance_t, clearance: lower wheel's lowest point above the ground [m] (may be empty).
    phase_t, phase: planner phase (BodyReference.PHASE_*; may be empty).
    urdf: the robot_description text.
    """

    t: np.ndarray
    position: np.ndarray
    quaternion: np.ndarray
    yaw: np.ndarray
    speed: np.ndarray
    joint_t: np.ndarray
    joints: dict[str, np.ndarray]
    clearance_t: np.ndarray
    clearance: np.ndarray
    phase_t: np.ndarray
    phase: np.ndarray
    urdf: str

    @property
    def start(self) -> float:
        return float(self.t[0])

    @property
    def end(self) -> float:
        return float(self.t[-1])


def load_track(path: Path, ns: str | None = None) -> Track:
    """The track of the robot in namespace ``ns`` (None: the bag's only robot;
    NamespaceError for a bag of several) of the bag at ``path``."""
    with Bag(path) as bag:
        robot = series.namespace(bag, ns)
        odom = series.odometry(bag, robot)
        joints = series.joint_states(bag, robot)
        urdf = series.robot_description(bag, robot)
        phases = series.body_reference(bag, robot) or series.wbc_status(bag, robot)
    missing = [name for name, value in ((series.ODOM, odom), (series.JOINTS, joints),
                                        (series.DESCRIPTION, urdf)) if value is None]
    if missing:
        raise VideoError(f"{path}: not in the bag (robot {robot}): {', '.join(missing)}; "
                         "a video needs the ground truth, the joint states and the URDF")
    positions = {name[: -len(".position")]: values for name, values in joints.columns.items()
                 if name.endswith(".position")}
    wheels = series.wheel_heights(odom, joints, RobotModel.from_urdf(urdf))
    clearance = (np.minimum(*(wheels[side] for side in wheels.columns))
                 if len(wheels.t) else np.array([]))
    return Track(
        t=odom.t, position=np.column_stack([odom["x"], odom["y"], odom["z"]]),
        quaternion=np.column_stack([odom["qx"], odom["qy"], odom["qz"], odom["qw"]]),
        yaw=odom["yaw"], speed=odom["forward_speed"], joint_t=joints.t, joints=positions,
        clearance_t=wheels.t, clearance=clearance,
        phase_t=phases.t if phases is not None else np.array([]),
        phase=phases["phase"] if phases is not None else np.array([]), urdf=urdf)


def world_boxes(params_file: Path) -> list[Box]:
    """The boxes of the simulator params file ``params_file`` (``world.obstacle_x``,
    ``_depth``, ``_width``, ``_height``; none when they are left out)."""
    try:
        params = read_params_file(params_file, "simulator")
    except Exception as exc:  # ParameterError, OSError: said as such
        raise VideoError(f"--world {params_file}: {exc}") from exc
    keys = ("x", "depth", "width", "height")
    lists = [list(params.get(f"world.obstacle_{key}", []) or []) for key in keys]
    if len({len(values) for values in lists}) != 1:
        sizes = ", ".join(f"obstacle_{k}: {len(v)}" for k, v in zip(keys, lists))
        raise VideoError(f"--world {params_file}: obstacle lists of unequal lengths ({sizes})")
    try:
        return [Box(*(float(v) for v in row)) for row in zip(*lists)]
    except (TypeError, ValueError) as exc:
        raise VideoError(f"--world {params_file}: an obstacle value is not a number ({exc})")


#: The simulator's latched description of the world (JSON), see wheelleg_sim.ros.sim_node.
WORLD_TOPIC = "/world_description"


def bag_boxes(bag: Path) -> list[Box] | None:
    """The boxes of the world the bag recorded (``/world_description``, in each robot's
    start frame); None when the bag has no world description (recorded before it
    existed)."""
    import json

    from wheelleg_bag.reader import Bag

    with Bag(bag) as b:
        if WORLD_TOPIC not in b.topics:
            return None
        texts = [m.data for _, _, m in b.decoded([WORLD_TOPIC])]
    if not texts:
        return None
    try:
        world = json.loads(texts[-1])
        keys = ("x", "depth", "width", "height")
        lists = [list(world.get(f"obstacle_{key}", [])) for key in keys]
        if len({len(values) for values in lists}) != 1:
            raise ValueError("obstacle lists of unequal lengths")
        return [Box(*(float(v) for v in row)) for row in zip(*lists)]
    except (ValueError, TypeError, AttributeError) as exc:
        raise VideoError(f"{bag}: {WORLD_TOPIC} is not a world description ({exc})") from exc


def frame_times(start: float, end: float, fps: float) -> np.ndarray:
    """Sim times of the frames between ``start`` and ``end`` [s] at ``fps`` [1/s]:
    start + k / fps for k = 0 .. floor((end - start) fps) - 1 (start in, end out)."""
    if not (fps > 0 and math.isfinite(fps)):
        raise VideoError(f"--fps must be a positive number, not {fps}")
    count = int(math.floor((end - start) * fps + 1e-9))
    return start + np.arange(max(count, 0)) / fps


def sample(times: np.ndarray, values: np.ndarray, at: float, default=np.nan):
    """The newest value at or before ``at`` (the first one before the first time;
    ``default`` when there are none)."""
    if len(times) == 0:
        return default
    return values[max(int(np.searchsorted(times, at, side="right")) - 1, 0)]


def _flush_c_stdio() -> None:
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence C-level writes to stdout meanwhile (PyBullet's EGL plugin prints its
    vendor and device, which would break the progress line)."""
    sys.stdout.flush()
    _flush_c_stdio()
    try:
        saved = os.dup(1)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            try:
                yield
            finally:
                _flush_c_stdio()
    finally:
        os.dup2(saved, 1)
        os.close(saved)


class SceneRenderer:
    """A PyBullet client (DIRECT, no physics stepped) holding the robot, the ground with
    its metre lines over ``ground_x`` (min, max) [m] and ``boxes``; renders width x
    height RGB images. ``renderer``: auto (EGL if its plugin loads, else tiny), egl, tiny."""

    def __init__(self, urdf: str, boxes: Sequence[Box] = (), width: int = 640,
                 height: int = 360, renderer: str = "auto",
                 ground_x: tuple[float, float] = (-5.0, 25.0)) -> None:
        if renderer not in RENDERERS:
            raise VideoError(f"renderer must be one of {', '.join(RENDERERS)}, not {renderer}")
        if width < 16 or height < 16 or width % 2 or height % 2:
            raise VideoError(f"the size must be even and at least 16 x 16 px, "
                             f"not {width} x {height}")
        self.width, self.height = width, height
        self.client = pb.connect(pb.DIRECT)
        self.renderer_name = "tiny"
        self._plugin = -1
        try:
            if renderer in ("auto", "egl"):
                self._plugin = self._load_egl()
                if self._plugin >= 0:
                    self.renderer_name = "egl"
                elif renderer == "egl":
                    raise VideoError("the EGL renderer plugin of PyBullet did not load here "
                                     "(no EGL); use --renderer tiny or auto")
            self._build(urdf, boxes, ground_x)
        except Exception:
            self.close()
            raise
        self._projection = pb.computeProjectionMatrixFOV(FOV, width / height, 0.05, 500.0)

    def _load_egl(self) -> int:
        spec = importlib.util.find_spec("eglRenderer")
        if spec is None or not spec.origin:
            return -1
        with _quiet_stdout():
            return pb.loadPlugin(spec.origin, "_eglRendererPlugin", physicsClientId=self.client)

    def _build(self, urdf: str, boxes: Sequence[Box], ground_x: tuple[float, float]) -> None:
        c = self.client
        with tempfile.TemporaryDirectory(prefix="wheelleg-video-") as folder:
            path = Path(folder) / "robot.urdf"
            path.write_text(urdf)
            try:
                self.robot = pb.loadURDF(str(path), useFixedBase=True, physicsClientId=c)
            except pb.error as exc:
                raise VideoError(f"PyBullet cannot load the bag's robot_description ({exc})")
        self.joint_index = {
            pb.getJointInfo(self.robot, j, physicsClientId=c)[1].decode(): j
            for j in range(pb.getNumJoints(self.robot, physicsClientId=c))}
        x0, x1 = ground_x
        length, width = x1 - x0, 8.0
        self._visual_box([(x0 + x1) / 2, 0.0, -1e-3], [length / 2, width / 2, 1e-3], GROUND_COLOR)
        for x in range(math.ceil(x0), math.floor(x1) + 1):  # a line every metre
            self._visual_box([x, 0.0, 1e-4], [0.01, width / 2, 1e-4], LINE_COLOR)
        for box in boxes:
            half = [box.depth / 2, box.width / 2, box.height / 2]
            self._visual_box([box.x + box.depth / 2, 0.0, box.height / 2], half, BOX_COLOR)

    def _visual_box(self, centre: list[float], half: list[float], rgba) -> int:
        shape = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=list(rgba),
                                     physicsClientId=self.client)
        body = pb.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=-1,
                                  baseVisualShapeIndex=shape, basePosition=centre,
                                  physicsClientId=self.client)
        # matte: the OpenGL (EGL) renderer's default specular glints move with the camera
        pb.changeVisualShape(body, -1, specularColor=[0.0, 0.0, 0.0],
                             physicsClientId=self.client)
        return body

    def pose(self, position: Sequence[float], quaternion: Sequence[float],
             joints: dict[str, float]) -> None:
        """Put the torso CoM at ``position`` [m] with ``quaternion`` (x, y, z, w) and the
        joints at ``joints`` [rad] (joints not in the URDF are ignored)."""
        c = self.client
        pb.resetBasePositionAndOrientation(self.robot, list(position), list(quaternion),
                                           physicsClientId=c)
        for name, angle in joints.items():
            index = self.joint_index.get(name)
            if index is not None and math.isfinite(angle):
                pb.resetJointState(self.robot, index, angle, physicsClientId=c)

    def render(self, eye: Sequence[float], target: Sequence[float]) -> np.ndarray:
        """The scene seen from ``eye`` looking at ``target`` (z up): height x width x 3 uint8."""
        view = pb.computeViewMatrix(list(eye), list(target), [0.0, 0.0, 1.0])
        renderer = (pb.ER_BULLET_HARDWARE_OPENGL if self.renderer_name == "egl"
                    else pb.ER_TINY_RENDERER)
        quiet = _quiet_stdout() if self.renderer_name == "egl" else contextlib.nullcontext()
        with quiet:  # the EGL context, made at the first image, prints its vendor
            _, _, rgba, _, _ = pb.getCameraImage(
                self.width, self.height, view, self._projection, renderer=renderer,
                lightDirection=list(LIGHT), shadow=0, flags=pb.ER_NO_SEGMENTATION_MASK,
                physicsClientId=self.client)
        return np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[..., :3].copy()

    def close(self) -> None:
        if self.client is None:
            return
        with _quiet_stdout():
            if self._plugin >= 0:
                pb.unloadPlugin(self._plugin, physicsClientId=self.client)
            pb.disconnect(physicsClientId=self.client)
        self.client = None

    def __enter__(self) -> SceneRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def camera(mode: str, position: np.ndarray, yaw: float, track: Track,
           aspect: float) -> tuple[np.ndarray, np.ndarray]:
    """(eye, target) [m] of camera ``mode`` for the torso at ``position`` heading ``yaw``:
    follow: 1.3 m ahead and 2.7 m to the right of the torso, turning with its heading;
    side: 4.5 m to the right (-y), moving with x and y; fixed: one place in the world
    that sees the whole track."""
    if mode == "follow":
        target = np.array([position[0], position[1], 0.6])
        c, s = math.cos(yaw), math.sin(yaw)
        ahead, right = 1.3, -2.7
        eye = target + np.array([c * ahead - s * right, s * ahead + c * right, 0.35])
        return eye, target
    if mode == "side":
        target = np.array([position[0], position[1], 0.6])
        return target + np.array([0.0, -4.5, 0.2]), target
    if mode == "fixed":
        low, high = track.position[:, :2].min(axis=0), track.position[:, :2].max(axis=0)
        centre = (low + high) / 2
        half_span = (high[0] - low[0]) / 2 + 1.5  # the track along x and 1.5 m each side
        horizontal = 2 * math.atan(math.tan(math.radians(FOV) / 2) * aspect)
        distance = max(half_span / math.tan(horizontal / 2), 4.0)
        target = np.array([centre[0], centre[1], 0.6])
        return target + np.array([0.0, -distance, 0.25 * distance]), target
    raise VideoError(f"--camera must be one of {', '.join(CAMERAS)}, not {mode}")


def _font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    try:
        return ImageFont.load_default(size=size)  # Pillow's own FreeType font
    except (TypeError, OSError):  # Pillow without FreeType: its bitmap font
        return ImageFont.load_default()


def overlay_lines(track: Track, t: float, duration: float) -> list[str]:
    """The overlay's text at sim time ``t`` [s]."""
    phase = sample(track.phase_t, track.phase, t, default=None)
    clearance = sample(track.clearance_t, track.clearance, t)
    speed = sample(track.t, track.speed, t)
    lines = [f"t = {t:5.2f} s / {duration:.2f} s",
             f"phase: {PHASE_NAMES.get(int(phase), str(phase)) if phase is not None else '-'}",
             f"speed {speed:5.2f} m/s"]
    if math.isfinite(clearance):
        lines.append(f"wheel clearance {max(clearance, 0.0):.3f} m")
    return lines


def draw_overlay(image: np.ndarray, lines: Sequence[str]) -> np.ndarray:
    """``image`` with ``lines`` of white text on a dark panel at the top left."""
    picture = Image.fromarray(image)
    size = max(8, image.shape[0] // 22)
    font = _font(size)
    draw = ImageDraw.Draw(picture, "RGBA")
    pad, step = size // 2, int(size * 1.25)
    width = max(draw.textlength(line, font=font) for line in lines)
    draw.rectangle([0, 0, width + 2 * pad, 2 * pad + step * len(lines)], fill=(0, 0, 0, 150))
    for k, line in enumerate(lines):
        draw.text((pad, pad + k * step), line, fill=(255, 255, 255, 255), font=font)
    return np.asarray(picture)


def render_frames(track: Track, scene: SceneRenderer, times: np.ndarray,
                  mode: str = "follow", overlay: bool = True,
                  on_frame: Callable[[int, float], None] | None = None) -> Iterator[np.ndarray]:
    """The frames (height x width x 3 uint8) at sim ``times`` [s], one by one;
    ``on_frame(k, t)`` after each (progress)."""
    if mode not in CAMERAS:
        raise VideoError(f"--camera must be one of {', '.join(CAMERAS)}, not {mode}")
    aspect = scene.width / scene.height
    for k, t in enumerate(times):
        i = max(int(np.searchsorted(track.t, t, side="right")) - 1, 0)
        joints = {name: float(sample(track.joint_t, values, t))
                  for name, values in track.joints.items()}
        scene.pose(track.position[i], track.quaternion[i], joints)
        eye, target = camera(mode, track.position[i], float(track.yaw[i]), track, aspect)
        image = scene.render(eye, target)
        if overlay:
            image = draw_overlay(image, overlay_lines(track, float(t), track.end))
        yield image
        if on_frame is not None:
            on_frame(k, float(t))


def write_mp4(frames: Iterator[np.ndarray], path: Path, fps: float) -> int:
    """Encode ``frames`` as H.264 MP4 at ``fps`` (imageio + its bundled ffmpeg); the count."""
    import imageio.v2 as imageio

    count = 0
    writer = imageio.get_writer(str(path), format="FFMPEG", fps=fps, codec="libx264",
                                quality=7, pixelformat="yuv420p", macro_block_size=2,
                                ffmpeg_log_level="error")
    try:
        for frame in frames:
            writer.append_data(frame)
            count += 1
    finally:
        writer.close()
    return count


def gif_durations(count: int, fps: float) -> list[int]:
    """Per-frame GIF delays [ms] in whole centiseconds (GIF's unit) whose running sum
    keeps to k / fps: 15 fps gives 70, 60, 70, 70, 60, ... (66.7 ms on average)."""
    edges = [round(100 * k / fps) * 10 for k in range(count + 1)]
    return [b - a for a, b in zip(edges, edges[1:])]


def gif_frame(frame: np.ndarray) -> Image.Image:
    """``frame`` as a GIF frame: 256 colours, the frame's own (adaptive) palette; one byte
    a pixel, so that a long run's frames fit in memory until the GIF is written."""
    return Image.fromarray(frame).convert("P", palette=Image.Palette.ADAPTIVE)


def write_gif(frames: Sequence[np.ndarray | Image.Image], path: Path, fps: float) -> int:
    """Write ``frames`` as a looping GIF (Pillow; one adaptive palette per frame)."""
    images = [f if isinstance(f, Image.Image) else gif_frame(f) for f in frames]
    if not images:
        raise VideoError("no frame to write")
    images[0].save(path, save_all=True, append_images=images[1:], loop=0,
                   duration=gif_durations(len(images), fps), optimize=True, disposal=1)
    return len(images)


@dataclass(frozen=True)
class VideoReport:
    """What :func:`make_video` wrote: files, frames, size, renderer, wall time [s]."""

    written: list[Path]
    frames: int
    width: int
    height: int
    renderer: str
    seconds: float
    start: float
    end: float


def make_video(bag: Path, out: Path, fps: float = 30.0, mode: str = "follow",
               ns: str | None = None, width: int = 640, height: int = 360,
               start: float | None = None, end: float | None = None,
               world: Path | None = None, gif: bool = False, renderer: str = "auto",
               boxes: list[Box] | None = None,
               on_frame: Callable[[int, int, float], None] | None = None) -> VideoReport:
    """Render the run of the bag at ``bag`` into ``out`` (.mp4, or .gif), plus a GIF
    beside it with ``gif``; ``start`` / ``end``: the sim-time span [s] (default the whole
    ground truth); ``boxes``: the boxes to draw (e.g. :func:`bag_boxes`), else those of
    ``world``, a simulator params file (None: none);
    ``on_frame(k, count, t)`` after each frame."""
    import time

    began = time.monotonic()
    if out.suffix.lower() not in (".mp4", ".gif"):
        raise VideoError(f"--out must end in .mp4 or .gif, not {out.name}")
    track = load_track(bag, ns)
    t0 = track.start if start is None else max(start, track.start)
    t1 = track.end if end is None else min(end, track.end)
    times = frame_times(t0, t1, fps)
    if len(times) == 0:
        raise VideoError(f"no frame between {t0:.3f} and {t1:.3f} s of sim time at {fps:g} fps "
                         f"(the bag's ground truth spans {track.start:.3f}-{track.end:.3f} s)")
    if boxes is None:
        boxes = world_boxes(world) if world is not None else []
    reach = track.position[:, 0]
    ground = (min(-5.0, float(reach.min()) - 10.0), float(reach.max()) + 10.0)
    out.parent.mkdir(parents=True, exist_ok=True)
    written = []
    with SceneRenderer(track.urdf, boxes, width, height, renderer, ground) as scene:
        progress = (lambda k, t: on_frame(k, len(times), t)) if on_frame else None
        frames = render_frames(track, scene, times, mode, on_frame=progress)
        if out.suffix.lower() == ".gif":
            count = write_gif([gif_frame(frame) for frame in frames], out, fps)
        elif gif:
            kept: list[Image.Image] = []

            def keep(stream: Iterator[np.ndarray]) -> Iterator[np.ndarray]:
                for frame in stream:
                    kept.append(gif_frame(frame))
                    yield frame

            count = write_mp4(keep(frames), out, fps)
            write_gif(kept, out.with_suffix(".gif"), fps)
            written.append(out.with_suffix(".gif"))
        else:
            count = write_mp4(frames, out, fps)
        name = scene.renderer_name
    written.insert(0, out)
    return VideoReport(written, count, width, height, name, time.monotonic() - began, t0, t1)
