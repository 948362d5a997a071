"""The PyBullet world of wheelleg: flat ground, box obstacles and the torque-driven robot.

Plain Python (no rclpy): the simulator node, the in-process harness, tests and benchmarks
all step this class. World frame: z up, origin on the ground below the torso CoM at the
start, x the initial heading (REP-103). Joint arrays follow ``JOINT_NAMES``.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pybullet as pb

from wheelleg_common.joints import JOINT_NAMES, LEG_SIDES
from wheelleg_common.params import dataclass_from_params, read_project_params, spec
from wheelleg_common.settings import shared_field, shared_settings
from wheelleg_description.files import urdf_path as default_urdf_path
from wheelleg_description.robot_model import RobotModel

#: Prefix of the world's keys in the simulator's parameters (``world:`` in sim.yaml).
PARAM_PREFIX = "world."
#: SimConfig fields that are the shared settings' (config/robot.yaml, top level).
SHARED_FIELDS = ("gravity", "ground_friction")
#: Half extent [m] of the ground's visual slab (its collision plane is infinite).
_GROUND_HALF_EXTENT = 100.0
#: Names of the IMU error models: "ideal" (no error) or a ``SimConfig.imu_<name>`` block.
IMU_NOISE_MODELS = ("ideal", "bmi088")


@dataclass(frozen=True)
class ImuNoise:
    """Error model of a MEMS IMU and of the AHRS filter that gives its orientation.

    The three axes alike, independent. Rate gyro and accelerometer, each (torso frame):
        measured = true + b_on + b_walk(t) + white, clipped at the full scale,
    b_on drawn once per run (at each reset) from N(0, bias^2), b_walk a random walk from 0
    (increments N(0, bias_walk^2 T) per sample), white of std dev density / sqrt(T) for a
    sample integrating over the interval T (sigma_d = density sqrt(f_s): 500 Hz samples
    of a 0.014 deg/s/sqrt(Hz) gyro have 0.31 deg/s).

    Orientation (sensor_msgs/Imu orientation, as a 6-axis AHRS gives it, e.g. a Mahony
    or imu_complementary_filter on this gyro and accelerometer): world <- torso as
    exp(delta) * true, delta a small world-frame rotation driven by the sensors' errors:
    the AHRS integrates the gyro (minus its bias estimate) and pulls roll and pitch with
    a second-order loop (natural frequency 1/ahrs_time_constant, damping 1; integral =
    gyro bias estimate) toward the tilt its accelerometer implies, so that roll/pitch err
    by the accelerometer's error / g (20 mg: 0.02 rad) plus the gyro's low-passed noise,
    and yaw (no magnetometer) drifts with the gyro's unestimated z bias. It starts
    converged (the robot stood still before t = 0): delta = the accelerometer bias tilt,
    yaw 0, horizontal gyro bias known. The AHRS is taken to reject the robot's own
    acceleration (an acceleration-gated or kinematics-aided filter); its tilt error under
    sustained acceleration (a / g) is not modelled."""

    gyro_noise_density: float = spec("gyro white noise density", "rad/s/sqrt(Hz)", low=0.0)
    gyro_bias: float = spec("std dev of the gyro's turn-on bias, per axis", "rad/s", low=0.0)
    gyro_bias_walk: float = spec("gyro in-run bias random walk", "rad/s/sqrt(s)", low=0.0)
    gyro_range: float = spec("gyro full scale: readings clip at +-range", "rad/s", low=0.0)
    accel_noise_density: float = spec("accelerometer white noise density",
                                      "m/s^2/sqrt(Hz)", low=0.0)
    accel_bias: float = spec("std dev of the accelerometer's turn-on bias, per axis",
                             "m/s^2", low=0.0)
    accel_bias_walk: float = spec("accelerometer in-run bias random walk", "m/s^2/sqrt(s)",
                                  low=0.0)
    accel_range: float = spec("accelerometer full scale: readings clip at +-range", "m/s^2",
                              low=0.0)
    ahrs_time_constant: float = spec(
        "AHRS tilt correction: 1 / natural frequency of its gravity loop", "s", low=0.0)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            _check(value >= 0.0, f"{f.name} must be >= 0", value)
        for name in ("gyro_range", "accel_range", "ahrs_time_constant"):
            _check(getattr(self, name) > 0.0, f"{name} must be > 0", getattr(self, name))


@dataclass(frozen=True)
class SimConfig:
    """Parameters of the simulated world: ``world.*`` of config/sim.yaml, and gravity and
    the ground friction of the shared settings (config/robot.yaml)."""

    physics_rate: float = spec("physics steps per second; a whole multiple of the control "
                               "rate", "Hz", low=0.0)
    gravity: float = shared_field("gravity")  # along -z of the world [m/s^2]
    ground_friction: float = shared_field("ground_friction")  # ground and obstacles [-]
    initial_torso_height: float = spec(
        "torso CoM height at the start, H0; 0 = derived from the URDF (the envelope's "
        "stand height, the axles under the robot's CoM)", "m", low=0.0)
    initial_wheel_x: float = spec(
        "axle ahead of the hip at the start, torso frame; used as given only with an "
        "initial_torso_height > 0, else derived", "m")
    imu_noise_model: str = spec('IMU error model: "ideal" (none) or "bmi088" (the '
                                "imu_bmi088 block)")
    imu_bmi088: ImuNoise  # Bosch BMI088 (config/sim.yaml: its data sheet values)
    encoder_bits: int = spec("joint encoder resolution 2 pi / 2^bits; 0 = exact", "",
                             low=0, high=32)
    noise_seed: int = spec("seed of the sensor noise generators", "", low=0)
    robot_spacing: float = spec("lateral distance between the lanes of several robots", "m",
                                low=0.0)
    # Box obstacles, parallel lists. The one exception to "no defaults": ROS 2 cannot
    # type an empty list parameter, so "no obstacles" is written by leaving them out.
    obstacle_x: tuple[float, ...] = spec(
        "near edge of each box ahead of the start", "m", low=0.0, default=())
    obstacle_depth: tuple[float, ...] = spec("box size along x", "m", low=0.0, default=())
    obstacle_width: tuple[float, ...] = spec("box size along y, centred on y = 0", "m",
                                             low=0.0, default=())
    obstacle_height: tuple[float, ...] = spec("box size along z, standing on the ground",
                                              "m", low=0.0, default=())

    def __post_init__(self) -> None:
        _check(self.physics_rate > 0.0, "physics_rate must be > 0 Hz", self.physics_rate)
        _check(self.gravity >= 0.0, "gravity must be >= 0 m/s^2", self.gravity)
        _check(self.ground_friction >= 0.0, "ground_friction must be >= 0", self.ground_friction)
        _check(self.initial_torso_height >= 0.0,
               "initial_torso_height must be > 0 m (or 0: derived from the URDF)",
               self.initial_torso_height)
        _check(True, "initial_wheel_x must be a distance [m]", self.initial_wheel_x)
        obstacles = {
            "obstacle_x": self.obstacle_x,
            "obstacle_depth": self.obstacle_depth,
            "obstacle_width": self.obstacle_width,
            "obstacle_height": self.obstacle_height,
        }
        if len({len(values) for values in obstacles.values()}) != 1:
            lengths = ", ".join(f"{k}: {len(v)}" for k, v in obstacles.items())
            raise ValueError(f"obstacle lists must have equal lengths ({lengths})")
        for name, values in obstacles.items():
            for i, value in enumerate(values):
                _check(value > 0.0, f"{name}[{i}] must be > 0 m", value)
        if self.imu_noise_model not in IMU_NOISE_MODELS:
            raise ValueError(f"imu_noise_model must be one of {', '.join(IMU_NOISE_MODELS)}, "
                             f"got {self.imu_noise_model!r}")
        if not 0 <= self.encoder_bits <= 32:
            raise ValueError(f"encoder_bits must be 0 (exact) to 32, got {self.encoder_bits}")
        _check(self.robot_spacing > 0.0, "robot_spacing must be > 0 m", self.robot_spacing)
        if self.noise_seed < 0:
            raise ValueError(f"noise_seed must be >= 0, got {self.noise_seed}")

    @property
    def imu_noise(self) -> ImuNoise | None:
        """The IMU error model in use; None for the ideal sensor."""
        if self.imu_noise_model == "ideal":
            return None
        return getattr(self, f"imu_{self.imu_noise_model}")

    @classmethod
    def from_params(cls, params: Mapping[str, Any], source: str = "parameters") -> SimConfig:
        """From flat dotted parameters: the keys under ``world.``, and ``gravity`` and
        ``ground_friction`` (the shared settings) unless ``world.`` gives them (a world
        that differs from what the robot's settings, and so its controller, assume)."""
        world = {k: v for k, v in params.items() if k.startswith(PARAM_PREFIX)}
        for name in SHARED_FIELDS:
            if name in params and PARAM_PREFIX + name not in world:
                world[PARAM_PREFIX + name] = params[name]
        return dataclass_from_params(cls, world, prefix=PARAM_PREFIX, source=source)

    @classmethod
    def from_files(cls, urdf: str | os.PathLike | None = None) -> SimConfig:
        """The project's world (config/robot.yaml, sim.yaml) with the start pose of the
        robot of the URDF file ``urdf`` (default: the package's) derived where the files
        give 0 (:meth:`with_start_pose` at the envelope's stand height)."""
        params = read_project_params("simulator")
        config = cls.from_params(params, source="config/sim.yaml")
        settings = shared_settings(params, source="config/robot.yaml")
        model = RobotModel.from_file(urdf if urdf is not None else default_urdf_path())
        envelope = model.envelope(settings.envelope, settings.gravity)
        return config.with_start_pose(model, envelope.stand_height)

    def with_start_pose(self, model: RobotModel, stand_height: float) -> SimConfig:
        """This config with the start pose derived for ``model`` if initial_torso_height is
        0: the torso CoM at ``stand_height`` (H0) [m] and the axles where the whole robot's
        CoM is over them (RobotModel.balanced_wheel_x), so that the robot starts balanced;
        unchanged if the file gives a start pose."""
        if self.initial_torso_height != 0.0:
            return self
        return dataclasses.replace(self, initial_torso_height=stand_height,
                                   initial_wheel_x=model.balanced_wheel_x(stand_height))


@dataclass(frozen=True)
class SimState:
    """One sample of the world (read-only numpy arrays).

    Joint arrays in ``JOINT_NAMES`` order; per-side arrays in ``LEG_SIDES`` order.
    """

    time: float  # simulated time [s]
    q: np.ndarray  # joint positions [rad], as the encoders read them (encoder_bits)
    dq: np.ndarray  # joint velocities [rad/s], as the drives compute them
    tau: np.ndarray  # joint torques applied during the step that ended at `time` [N m]
    base_position: np.ndarray  # torso CoM in the world [m]
    base_orientation: np.ndarray  # quaternion (x, y, z, w), world <- base
    base_linear_velocity: np.ndarray  # torso CoM velocity in the world frame [m/s]
    base_angular_velocity: np.ndarray  # torso angular velocity in the world frame [rad/s]
    imu_orientation: np.ndarray  # IMU (AHRS) quaternion (x, y, z, w), world <- base
    imu_angular_velocity: np.ndarray  # gyro, base frame [rad/s] (imu_noise_model)
    imu_linear_acceleration: np.ndarray  # accelerometer: specific force, base frame [m/s^2]
    wheel_contact_force: np.ndarray  # total normal contact force on each wheel [N]
    wheel_centers: np.ndarray  # axle (wheel centre) of each wheel in the world, 2 x 3 [m]
    # per wheel: rolling speed (R x spin rate about the heading's lateral axis) minus the
    # axle's speed along the heading, i.e. the contact point sliding backwards [m/s];
    # ground truth, for evaluation (meaningful while the wheel touches the ground)
    wheel_slip: np.ndarray


class SimWorld:
    """A PyBullet world with its own physics client, stepped at ``config.physics_rate``:
    the ground, the boxes and ``robots`` robots side by side (:class:`SimRobot`).

    Robot k (0-based) starts at y = k ``config.robot_spacing`` (to its left, +y), facing
    +x, with its own copy of the boxes in its lane; each robot's :class:`SimState` is
    given in the frame of its own start (the world frame shifted by that robot's
    ``origin``), so that every robot reads like the only one.

    The robots are purely torque controlled (no joint motors, no damping); torques given
    to :meth:`SimRobot.apply_torques` act on every following step until changed. The
    single-robot methods of this class (``apply_torques``, ``state``, ``set_payload``,
    ...) act on the first robot.
    """

    def __init__(self, config: SimConfig, urdf_path: str | os.PathLike, gui: bool = False,
                 robots: int = 1):
        if robots < 1:
            raise ValueError(f"a world needs at least one robot, got {robots}")
        self.model = RobotModel.from_file(urdf_path)
        if config.initial_torso_height == 0.0:
            raise ValueError("the world needs a start pose: initial_torso_height 0 means "
                             "derived, see SimConfig.with_start_pose")
        self.config = config
        self._dt = 1.0 / config.physics_rate
        self._client = pb.connect(pb.GUI if gui else pb.DIRECT)
        try:
            self._build(Path(urdf_path), robots)
        except Exception:
            pb.disconnect(physicsClientId=self._client)
            raise
        self._snapshot = pb.saveState(physicsClientId=self._client)
        self.reset()

    # -- construction -------------------------------------------------------------------

    def _build(self, urdf_path: Path, robots: int) -> None:
        client, cfg = self._client, self.config
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self._dt,
            numSubSteps=0,
            deterministicOverlappingPairs=1,
            physicsClientId=client,
        )
        pb.setGravity(0.0, 0.0, -cfg.gravity, physicsClientId=client)
        self.ground_id = pb.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=pb.createCollisionShape(
                pb.GEOM_PLANE, physicsClientId=client
            ),
            baseVisualShapeIndex=pb.createVisualShape(
                pb.GEOM_BOX,
                halfExtents=[_GROUND_HALF_EXTENT, _GROUND_HALF_EXTENT, 1e-3],
                visualFramePosition=[0.0, 0.0, -1e-3],
                rgbaColor=[0.85, 0.85, 0.8, 1.0],
                physicsClientId=client,
            ),
            physicsClientId=client,
        )
        lanes = [k * cfg.robot_spacing for k in range(robots)]
        self.obstacle_ids = tuple(
            self._add_box(x + depth / 2.0, lane, depth, width, height)
            for lane in lanes
            for x, depth, width, height in zip(
                cfg.obstacle_x, cfg.obstacle_depth, cfg.obstacle_width, cfg.obstacle_height
            )
        )
        for body in (self.ground_id, *self.obstacle_ids):
            pb.changeDynamics(body, -1, lateralFriction=cfg.ground_friction,
                              physicsClientId=client)
        self.robots: tuple[SimRobot, ...] = tuple(
            SimRobot(self, urdf_path, np.array([0.0, lane, 0.0]), k)
            for k, lane in enumerate(lanes))

    def _add_box(self, centre_x: float, centre_y: float, depth: float, width: float,
                 height: float) -> int:
        half = [depth / 2.0, width / 2.0, height / 2.0]
        return pb.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=pb.createCollisionShape(
                pb.GEOM_BOX, halfExtents=half, physicsClientId=self._client
            ),
            baseVisualShapeIndex=pb.createVisualShape(
                pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.8, 0.4, 0.2, 1.0],
                physicsClientId=self._client,
            ),
            basePosition=[centre_x, centre_y, height / 2.0],
            physicsClientId=self._client,
        )

    # -- public API ---------------------------------------------------------------------

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint order of every joint array (``JOINT_NAMES``)."""
        return JOINT_NAMES

    @property
    def client_id(self) -> int:
        """The PyBullet physics client of this world."""
        return self._client

    @property
    def dt(self) -> float:
        """Physics step [s]."""
        return self._dt

    @property
    def time(self) -> float:
        """Simulated time since the last reset [s]."""
        return self._steps * self._dt

    @property
    def robot(self) -> SimRobot:
        """The first robot (the only one of a single-robot world)."""
        return self.robots[0]

    @property
    def robot_id(self) -> int:
        """PyBullet body id of the first robot."""
        return self.robots[0].robot_id

    def reset(self) -> None:
        """Back to the initial standing state at time 0: zero torques, no external force,
        no payload, sensor noise re-seeded (new turn-on biases of the same seed)."""
        for robot in self.robots:
            robot.remove_payload()  # restoreState wants the bodies it saved
        pb.restoreState(stateId=self._snapshot, physicsClientId=self._client)
        self._steps = 0
        for robot in self.robots:
            robot.reset()

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps with each robot's current torques (and external
        force).

        The IMU's acceleration is the mean over these n steps (the base velocity's change
        divided by n dt), as an IMU integrates over its sample interval: the last step
        alone aliases Bullet's step-to-step contact oscillation into a bias. Likewise the
        sensors' noise is one sample per call, over its n dt.
        """
        if n < 1:
            raise ValueError(f"step count must be >= 1, got {n}")
        client, robots = self._client, self.robots
        for robot in robots:
            robot.before_steps(n * self._dt)
        # Bullet keeps a torque (and an external force) for one step only: give them
        # again before every step.
        for _ in range(n):
            for robot in robots:
                robot.drive()
            pb.stepSimulation(physicsClientId=client)
        self._steps += n
        for robot in robots:
            robot.after_steps()

    # The first robot's interface (a single-robot world's).

    def apply_torques(self, tau: np.ndarray) -> np.ndarray:
        """:meth:`SimRobot.apply_torques` of the first robot."""
        return self.robots[0].apply_torques(tau)

    def apply_external_force(self, force_world: np.ndarray,
                             point_in_base: np.ndarray = np.zeros(3)) -> None:
        """:meth:`SimRobot.apply_external_force` of the first robot."""
        self.robots[0].apply_external_force(force_world, point_in_base)

    def clear_external_force(self) -> None:
        """No external force on the first robot from the next step on."""
        self.robots[0].clear_external_force()

    @property
    def external_force(self) -> np.ndarray:
        """The external force on the first robot's torso [N], world frame."""
        return self.robots[0].external_force

    def set_payload(self, mass: float, offset_in_base: np.ndarray = np.zeros(3)) -> None:
        """:meth:`SimRobot.set_payload` of the first robot."""
        self.robots[0].set_payload(mass, offset_in_base)

    @property
    def payload(self) -> tuple[float, np.ndarray]:
        """The first robot's payload (mass [kg], offset in the torso frame [m])."""
        return self.robots[0].payload

    @property
    def imu_bias(self) -> tuple[np.ndarray, np.ndarray]:
        """The first robot's IMU biases, see :attr:`SimRobot.imu_bias`."""
        return self.robots[0].imu_bias

    @property
    def imu_orientation_error(self) -> np.ndarray:
        """The first robot's AHRS error, see :attr:`SimRobot.imu_orientation_error`."""
        return self.robots[0].imu_orientation_error

    def imu_noise_std(self, sample_interval: float) -> tuple[float, float, float]:
        """Std devs (gyro [rad/s], accelerometer [m/s^2], roll/pitch [rad]) of one IMU
        sample taken every ``sample_interval`` [s]: white noise and turn-on bias
        together (what a consumer of the sample cannot tell apart), for the covariances
        of sensor_msgs/Imu. Zeros for the ideal IMU."""
        noise = self.config.imu_noise
        if noise is None:
            return 0.0, 0.0, 0.0
        gyro = math.hypot(noise.gyro_noise_density / math.sqrt(sample_interval), noise.gyro_bias)
        accel = math.hypot(noise.accel_noise_density / math.sqrt(sample_interval),
                           noise.accel_bias)
        return gyro, accel, noise.accel_bias / self.config.gravity

    def state(self) -> SimState:
        """The first robot's state after the last step, see :meth:`SimRobot.state`."""
        return self.robots[0].state()

    def close(self) -> None:
        """Disconnect the physics client (the world is unusable afterwards)."""
        if pb.isConnected(physicsClientId=self._client):
            pb.disconnect(physicsClientId=self._client)

    def __enter__(self) -> SimWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class SimRobot:
    """One robot of a :class:`SimWorld`: its body, joint torques, external force,
    payload and sensors.

    ``origin``: where it starts in the world frame [m] (the torso CoM's ground
    projection); its :class:`SimState` positions are relative to it. ``index``: its
    place in the world (0-based), which also seeds its sensor noise.
    """

    def __init__(self, world: SimWorld, urdf_path: Path, origin: np.ndarray,
                 index: int) -> None:
        self.world = world
        self.index = index
        self.origin = _frozen(origin)
        self.model = world.model
        cfg = world.config
        client = self._client = world.client_id
        hip, knee, wheel = self.model.stance_joint_angles(
            cfg.initial_torso_height, cfg.initial_wheel_x
        )
        self._initial_q = (hip, knee, wheel) * len(LEG_SIDES)
        self._effort_limits = np.array(self.model.effort_limits)
        self.robot_id = pb.loadURDF(
            str(urdf_path),
            basePosition=(self.origin + (0.0, 0.0, cfg.initial_torso_height)).tolist(),
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=client,
        )
        index_of = {
            pb.getJointInfo(self.robot_id, j, physicsClientId=client)[1].decode(): j
            for j in range(pb.getNumJoints(self.robot_id, physicsClientId=client))
        }
        missing = [name for name in JOINT_NAMES if name not in index_of]
        if missing:
            raise ValueError(f"{urdf_path}: no joint(s) {', '.join(missing)}")
        self._joint_ids = [index_of[name] for name in JOINT_NAMES]
        self._torso_inertia = pb.getDynamicsInfo(self.robot_id, -1, physicsClientId=client)[2]
        self._wheel_ids = [index_of[f"{side}_wheel"] for side in LEG_SIDES]
        for link in (-1, *index_of.values()):
            # Bullet multiplies the two bodies' coefficients: 1 here makes the contact
            # friction the ground's. Bullet's default link damping (0.04) is removed.
            pb.changeDynamics(
                self.robot_id, link, lateralFriction=1.0, linearDamping=0.0,
                angularDamping=0.0, jointDamping=0.0, physicsClientId=client,
            )
        # Bullet clamps every joint speed at 100 rad/s unless told otherwise: enforce the
        # URDF's velocity limits instead (the actuators' no-load speeds).
        for joint, limit in zip(self._joint_ids, self.model.velocity_limits):
            pb.changeDynamics(self.robot_id, joint, maxJointVelocity=limit,
                              physicsClientId=client)
        pb.setJointMotorControlArray(
            self.robot_id, list(index_of.values()), pb.VELOCITY_CONTROL,
            forces=[0.0] * len(index_of), physicsClientId=client,
        )
        for joint, angle in zip(self._joint_ids, self._initial_q):
            pb.resetJointState(self.robot_id, joint, angle, 0.0, physicsClientId=client)
        self._payload: tuple | None = None

    def reset(self) -> None:
        """After the world's restoreState: zero torques, no external force, sensor noise
        re-seeded (new turn-on biases of the same seed)."""
        cfg = self.world.config
        self._tau = np.zeros(len(JOINT_NAMES))
        self._tau_list = self._tau.tolist()
        self._tau_last_step = self._tau
        self._previous_velocity = np.zeros(3)
        self._interval = self.world.dt
        self._push: tuple[list[float], np.ndarray] | None = None
        # the first robot keeps the seeding of a single-robot world
        entropy = cfg.noise_seed if self.index == 0 else [cfg.noise_seed, self.index]
        seeds = np.random.SeedSequence(entropy).spawn(2)
        noise = cfg.imu_noise
        self._imu = None if noise is None else _ImuErrors(
            noise, seeds[0], cfg.gravity, self._world_from_base(), self._interval)
        self._encoder_step = (2.0 * math.pi / 2 ** cfg.encoder_bits
                              if cfg.encoder_bits else 0.0)
        # the first reading has no earlier one to differ from: no velocity error
        self._encoder_error = (self._quantization_error(self._joint_positions())
                               if self._encoder_step else np.zeros(len(JOINT_NAMES)))
        self._state: SimState | None = None

    # -- what acts on the robot ---------------------------------------------------------

    def apply_torques(self, tau: np.ndarray) -> np.ndarray:
        """Set the joint torques [N m] (``JOINT_NAMES`` order) for the following steps.

        Clamped to the URDF effort limits; returns the torques that will be applied.
        ValueError if ``tau`` is not a finite array of shape (6,).
        """
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (len(JOINT_NAMES),):
            raise ValueError(f"torques must have shape ({len(JOINT_NAMES)},), got {tau.shape}")
        if not np.all(np.isfinite(tau)):
            raise ValueError(f"torques must be finite, got {tau}")
        self._tau = np.clip(tau, -self._effort_limits, self._effort_limits)
        self._tau_list = self._tau.tolist()
        return self._tau.copy()

    def apply_external_force(self, force_world: np.ndarray,
                             point_in_base: np.ndarray = np.zeros(3)) -> None:
        """Push the torso with ``force_world`` [N] (world frame) at ``point_in_base`` [m]
        (torso frame, from the torso CoM; default the CoM: no moment) on every following
        physics step until changed or cleared. ValueError unless both are finite (3,)."""
        force, point = _vector3(force_world, "force_world"), _vector3(point_in_base,
                                                                     "point_in_base")
        self._push = (force.tolist(), point)

    def clear_external_force(self) -> None:
        """No external force from the next step on."""
        self._push = None

    @property
    def external_force(self) -> np.ndarray:
        """The external force on the torso [N], world frame (zeros when none)."""
        return np.zeros(3) if self._push is None else np.array(self._push[0])

    def set_payload(self, mass: float, offset_in_base: np.ndarray = np.zeros(3)) -> None:
        """Carry a payload of ``mass`` [kg] at ``offset_in_base`` [m] (torso frame, from
        the torso CoM), replacing any previous one; 0 removes it. The controller is not
        told (it keeps the URDF's masses).

        At the CoM (offset 0) the torso's own mass becomes m0 + mass and its inertia
        scales by (m0 + mass) / m0 (pybullet changeDynamics); ``mass`` may be negative
        (a lighter torso than the URDF says) down to -0.9 m0. Off the CoM the payload is
        a rigid point-like body of its own fixed to the torso (so that the whole CoM
        moves and the payload's weight acts where it sits, also in flight): then
        ``mass`` must be > 0. ValueError otherwise."""
        mass = float(mass)
        offset = _vector3(offset_in_base, "offset_in_base")
        torso_mass = self.model.torso_mass
        if not math.isfinite(mass) or mass <= -0.9 * torso_mass:
            raise ValueError(f"payload mass must be finite and > -0.9 x {torso_mass} kg, "
                             f"got {mass}")
        if mass < 0.0 and np.any(offset != 0.0):
            raise ValueError("a negative payload can only be at the torso CoM (offset 0)")
        self.remove_payload()
        if mass == 0.0:
            return
        client = self._client
        if not np.any(offset != 0.0):
            scale = (torso_mass + mass) / torso_mass
            pb.changeDynamics(self.robot_id, -1, mass=torso_mass + mass,
                              localInertiaDiagonal=(np.array(self._torso_inertia) * scale).tolist(),
                              physicsClientId=client)
            self._payload = (mass, offset, None)
            return
        position, orientation = pb.getBasePositionAndOrientation(self.robot_id,
                                                                 physicsClientId=client)
        world_offset = self._world_from_base() @ offset
        # a 5 cm cube's inertia: the payload is (nearly) a point mass at the offset
        body = pb.createMultiBody(
            baseMass=mass, baseCollisionShapeIndex=-1,
            baseInertialFramePosition=[0.0, 0.0, 0.0],
            basePosition=(np.array(position) + world_offset).tolist(),
            baseOrientation=orientation, physicsClientId=client)
        pb.changeDynamics(body, -1, localInertiaDiagonal=[mass * 0.05 ** 2 / 6.0] * 3,
                          linearDamping=0.0, angularDamping=0.0, physicsClientId=client)
        linear, angular = pb.getBaseVelocity(self.robot_id, physicsClientId=client)
        pb.resetBaseVelocity(body, (np.array(linear) + np.cross(angular, world_offset)).tolist(),
                             angular, physicsClientId=client)
        constraint = pb.createConstraint(
            self.robot_id, -1, body, -1, pb.JOINT_FIXED, [0.0, 0.0, 0.0],
            parentFramePosition=offset.tolist(), childFramePosition=[0.0, 0.0, 0.0],
            physicsClientId=client)
        pb.changeConstraint(constraint, maxForce=1e6, physicsClientId=client)
        self._payload = (mass, offset, (body, constraint))

    @property
    def payload(self) -> tuple[float, np.ndarray]:
        """(mass [kg], offset in the torso frame [m]) of the payload; (0, zeros) if none."""
        if self._payload is None:
            return 0.0, np.zeros(3)
        return self._payload[0], self._payload[1].copy()

    def remove_payload(self) -> None:
        """Back to the URDF's torso (no payload)."""
        payload = self._payload
        if payload is not None:
            if payload[2] is None:
                pb.changeDynamics(self.robot_id, -1, mass=self.model.torso_mass,
                                  localInertiaDiagonal=list(self._torso_inertia),
                                  physicsClientId=self._client)
            else:
                body, constraint = payload[2]
                pb.removeConstraint(constraint, physicsClientId=self._client)
                pb.removeBody(body, physicsClientId=self._client)
        self._payload = None

    # -- sensors ------------------------------------------------------------------------

    @property
    def imu_bias(self) -> tuple[np.ndarray, np.ndarray]:
        """The IMU's present biases, turn-on plus walk (gyro [rad/s], accelerometer
        [m/s^2], torso frame): the sensor's ground truth, for tests and evaluation (the
        controller never sees it). Zeros for the ideal IMU."""
        if self._imu is None:
            return np.zeros(3), np.zeros(3)
        return self._imu.gyro_bias_now, self._imu.accel_bias_now

    @property
    def imu_orientation_error(self) -> np.ndarray:
        """The AHRS orientation error, a world-frame rotation vector [rad] (the reading
        is exp(error) * true attitude); zeros for the ideal IMU."""
        return np.zeros(3) if self._imu is None else self._imu.ahrs_error.copy()

    # -- stepping (called by SimWorld.step) ---------------------------------------------

    def before_steps(self, interval: float) -> None:
        """Before a world step of ``interval`` [s]: remember what the sensors difference."""
        self._previous_velocity = pb.getBaseVelocity(self.robot_id,
                                                     physicsClientId=self._client)[0]
        self._interval = interval
        if self._encoder_step:
            self._encoder_error = self._quantization_error(self._joint_positions())

    def drive(self) -> None:
        """Give Bullet this robot's torques (and push) for one physics step."""
        pb.setJointMotorControlArray(
            self.robot_id, self._joint_ids, pb.TORQUE_CONTROL, forces=self._tau_list,
            physicsClientId=self._client)
        if self._push is not None:
            self._apply_push(*self._push)

    def after_steps(self) -> None:
        """After a world step: the sensors sample it."""
        self._tau_last_step = self._tau
        if self._imu is not None:
            self._imu.sample(self._interval, self._world_from_base())
        self._state = None

    def _apply_push(self, force: list[float], point: np.ndarray) -> None:
        client, robot = self._client, self.robot_id
        position, orientation = pb.getBasePositionAndOrientation(robot, physicsClientId=client)
        if np.any(point != 0.0):
            rotation = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)
            position = (np.array(position) + rotation @ point).tolist()
        pb.applyExternalForce(robot, -1, force, position, pb.WORLD_FRAME, physicsClientId=client)

    def _world_from_base(self) -> np.ndarray:
        orientation = pb.getBasePositionAndOrientation(self.robot_id,
                                                       physicsClientId=self._client)[1]
        return np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)

    def _joint_positions(self) -> np.ndarray:
        return np.array([j[0] for j in pb.getJointStates(
            self.robot_id, self._joint_ids, physicsClientId=self._client)])

    def _quantization_error(self, q: np.ndarray) -> np.ndarray:
        """Encoder reading minus the true angle [rad] (rounding to the encoder's step)."""
        step = self._encoder_step
        return np.round(q / step) * step - q

    def state(self) -> SimState:
        """The state after the last step (computed once per step, on demand); positions
        relative to this robot's ``origin``."""
        if self._state is None:
            self._state = self._read_state()
        return self._state

    # -- state --------------------------------------------------------------------------

    def _read_state(self) -> SimState:
        client, robot, cfg = self._client, self.robot_id, self.world.config
        joints = pb.getJointStates(robot, self._joint_ids, physicsClientId=client)
        position, orientation = pb.getBasePositionAndOrientation(robot, physicsClientId=client)
        linear, angular = pb.getBaseVelocity(robot, physicsClientId=client)
        world_from_base = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        linear_acceleration = (np.array(linear) - self._previous_velocity) / self._interval
        specific_force = world_from_base.T @ (linear_acceleration + (0.0, 0.0, cfg.gravity))
        gyro = world_from_base.T @ np.array(angular)
        imu_orientation = orientation
        imu = self._imu
        if imu is not None:
            gyro = np.clip(gyro + imu.gyro_error, -imu.model.gyro_range, imu.model.gyro_range)
            specific_force = np.clip(specific_force + imu.accel_error, -imu.model.accel_range,
                                     imu.model.accel_range)
            imu_orientation = _quat_multiply(_quat_from_rotation_vector(imu.ahrs_error),
                                             orientation)
        q = [j[0] for j in joints]
        dq = [j[1] for j in joints]
        if self._encoder_step:
            error = self._quantization_error(np.array(q))
            q = np.array(q) + error
            # a drive's velocity = difference of two encoder readings over the sample
            # interval: the true rate plus the change of the rounding error
            dq = np.array(dq) + (error - self._encoder_error) / self._interval
        # Bullet reports the contacts of the last step; before the first step after a
        # reset it would still list the previous run's (restoreState keeps them).
        contact = [
            sum(point[9] for point in pb.getContactPoints(
                bodyA=robot, linkIndexA=wheel, physicsClientId=client))
            if self.world._steps else 0.0
            for wheel in self._wheel_ids
        ]
        wheels = pb.getLinkStates(robot, list(self._wheel_ids), computeLinkVelocity=1,
                                  physicsClientId=client)
        origin = self.origin
        centers = [np.array(state[0]) - origin for state in wheels]
        # ground truth slip: rolling speed R w (w about the heading's lateral axis) minus
        # the axle's speed along the heading = the contact point's speed, backwards
        cos_yaw, sin_yaw = world_from_base[0, 0], world_from_base[1, 0]
        norm = math.hypot(cos_yaw, sin_yaw) or 1.0
        cos_yaw, sin_yaw = cos_yaw / norm, sin_yaw / norm
        radius = self.model.wheel_radius
        slip = [radius * (-sin_yaw * w[7][0] + cos_yaw * w[7][1])
                - (cos_yaw * w[6][0] + sin_yaw * w[6][1]) for w in wheels]
        return SimState(
            time=self.world.time,
            q=_frozen(q),
            dq=_frozen(dq),
            tau=_frozen(self._tau_last_step),
            base_position=_frozen(np.array(position) - origin),
            base_orientation=_frozen(orientation),
            base_linear_velocity=_frozen(linear),
            base_angular_velocity=_frozen(angular),
            imu_orientation=_frozen(imu_orientation),
            imu_angular_velocity=_frozen(gyro),
            imu_linear_acceleration=_frozen(specific_force),
            wheel_contact_force=_frozen(contact),
            wheel_centers=_frozen(centers),
            wheel_slip=_frozen(slip),
        )


def _frozen(values: Any) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array


def _check(ok: bool, message: str, value: float) -> None:
    """ValueError naming ``message`` unless ``ok`` and ``value`` is finite."""
    if not (ok and math.isfinite(value)):
        raise ValueError(f"{message} (and finite), got {value}")


class _ImuErrors:
    """The running errors of an :class:`ImuNoise` model; one sample per :meth:`sample`.

    Independent generators (from one seed): the turn-on biases, the gyro's and the
    accelerometer's per-sample draws, so that one sensor's settings leave the other's
    noise sequence alone."""

    def __init__(self, model: ImuNoise, seed: np.random.SeedSequence, gravity: float,
                 world_from_base: np.ndarray, interval: float) -> None:
        self.model = model
        self.gravity = gravity
        turn_on, gyro, accel = (np.random.default_rng(s) for s in seed.spawn(3))
        self._gyro_rng, self._accel_rng = gyro, accel
        self.gyro_bias = turn_on.normal(0.0, model.gyro_bias, 3)
        self.accel_bias = turn_on.normal(0.0, model.accel_bias, 3)
        self._gyro_walk = np.zeros(3)
        self._accel_walk = np.zeros(3)
        tau = model.ahrs_time_constant
        self._kp, self._ki = 2.0 / tau, 1.0 / (tau * tau)
        # converged AHRS: its gyro bias estimate has the bias's horizontal (world) part,
        # its tilt error is the accelerometer bias's
        rotation = world_from_base
        horizontal = rotation @ self.gyro_bias
        horizontal[2] = 0.0
        self._ahrs_bias = rotation.T @ horizontal
        self.ahrs_error = np.zeros(3)  # world-frame rotation vector [rad]
        self.ahrs_error[:2] = self._accel_tilt(rotation, self.accel_bias)
        self.gyro_error = np.zeros(3)
        self.accel_error = np.zeros(3)
        self._draw(interval)

    @property
    def gyro_bias_now(self) -> np.ndarray:
        return self.gyro_bias + self._gyro_walk

    @property
    def accel_bias_now(self) -> np.ndarray:
        return self.accel_bias + self._accel_walk

    def _draw(self, interval: float) -> None:
        m, root = self.model, math.sqrt(interval)
        self._gyro_walk += m.gyro_bias_walk * root * self._gyro_rng.standard_normal(3)
        self._accel_walk += m.accel_bias_walk * root * self._accel_rng.standard_normal(3)
        self.gyro_error = (self.gyro_bias + self._gyro_walk
                           + m.gyro_noise_density / root * self._gyro_rng.standard_normal(3))
        self.accel_error = (self.accel_bias + self._accel_walk
                            + m.accel_noise_density / root * self._accel_rng.standard_normal(3))

    def _accel_tilt(self, rotation: np.ndarray, accel_error: np.ndarray) -> np.ndarray:
        """(roll, pitch) world-frame tilt [rad] an accelerometer error makes the AHRS see."""
        world = rotation @ accel_error
        return np.array([world[1], -world[0]]) / self.gravity

    def sample(self, interval: float, world_from_base: np.ndarray) -> None:
        """Draw the sample that integrates over the last ``interval`` [s] and advance the
        AHRS by it (``world_from_base``: the true attitude at its end)."""
        self._draw(interval)
        rotation = world_from_base
        error = self.ahrs_error
        error += interval * (rotation @ (self.gyro_error - self._ahrs_bias))
        residual = error[:2] - self._accel_tilt(rotation, self.accel_error)
        error[:2] -= interval * self._kp * residual
        self._ahrs_bias += interval * self._ki * (rotation.T @ (residual[0], residual[1], 0.0))


def _quat_from_rotation_vector(v: np.ndarray) -> list[float]:
    angle = float(np.linalg.norm(v))
    if angle == 0.0:
        return [0.0, 0.0, 0.0, 1.0]
    s = math.sin(angle / 2.0) / angle
    return [v[0] * s, v[1] * s, v[2] * s, math.cos(angle / 2.0)]


def _quat_multiply(a, b) -> list[float]:
    """a * b of quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz]


def _vector3(value: Any, name: str) -> np.ndarray:
    array = np.array(value, dtype=float)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be a finite 3-vector, got {value!r}")
    return array
