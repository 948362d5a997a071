"""The PyBullet world of wheelleg: flat ground, box obstacles and the torque-driven robot.

Plain Python (no rclpy): the simulator node, the in-process harness, tests and benchmarks
all step this class. World frame: z up, origin on the ground below the torso CoM at the
start, x the initial heading (REP-103). Joint arrays follow ``JOINT_NAMES``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pybullet as pb

from wheelleg_common.description import RobotGeometry
from wheelleg_common.joints import JOINT_NAMES, LEG_SIDES
from wheelleg_common.params import config_dir, dataclass_from_params, read_params_file

#: Prefix of the world's keys in the simulator's parameters (``world:`` in sim.yaml).
PARAM_PREFIX = "world."
#: Half extent [m] of the ground's visual slab (its collision plane is infinite).
_GROUND_HALF_EXTENT = 100.0


@dataclass(frozen=True)
class SimConfig:
    """Parameters of the simulated world (``world.*`` of config/sim.yaml)."""

    physics_rate: float  # physics steps per second [Hz]
    gravity: float  # magnitude of gravity, along -z of the world [m/s^2]
    ground_friction: float  # Coulomb friction coefficient of the ground and obstacles [-]
    initial_torso_height: float  # torso CoM height at the start, H0 [m]
    initial_wheel_x: float  # axle ahead of the hip at the start, torso frame [m]
    imu_gyro_noise: float  # std dev of the IMU angular velocity noise [rad/s]
    imu_accel_noise: float  # std dev of the IMU specific force noise [m/s^2]
    imu_orientation_noise: float  # std dev of the IMU orientation noise per axis [rad]
    noise_seed: int  # seed of the IMU noise generator [-]
    # Box obstacles, parallel lists. The one exception to "no defaults": ROS 2 cannot
    # type an empty list parameter, so "no obstacles" is written by leaving them out.
    obstacle_x: tuple[float, ...] = ()  # near edge of each box ahead of the start [m]
    obstacle_depth: tuple[float, ...] = ()  # box size along x [m]
    obstacle_width: tuple[float, ...] = ()  # box size along y, centred on y = 0 [m]
    obstacle_height: tuple[float, ...] = ()  # box size along z, standing on the ground [m]

    def __post_init__(self) -> None:
        _check(self.physics_rate > 0.0, "physics_rate must be > 0 Hz", self.physics_rate)
        _check(self.gravity >= 0.0, "gravity must be >= 0 m/s^2", self.gravity)
        _check(self.ground_friction >= 0.0, "ground_friction must be >= 0", self.ground_friction)
        _check(self.initial_torso_height > 0.0, "initial_torso_height must be > 0 m",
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
        for name in ("imu_gyro_noise", "imu_accel_noise", "imu_orientation_noise"):
            _check(getattr(self, name) >= 0.0, f"{name} must be >= 0", getattr(self, name))
        if self.noise_seed < 0:
            raise ValueError(f"noise_seed must be >= 0, got {self.noise_seed}")

    @classmethod
    def from_params(cls, params: Mapping[str, Any], source: str = "parameters") -> SimConfig:
        """From flat dotted parameters, reading the keys under ``world.``."""
        return dataclass_from_params(cls, params, prefix=PARAM_PREFIX, source=source)

    @classmethod
    def from_file(cls, path: str | os.PathLike | None = None) -> SimConfig:
        """From a params file (default ``config_dir()/sim.yaml``), node ``simulator``."""
        path = Path(path) if path is not None else config_dir() / "sim.yaml"
        return cls.from_params(read_params_file(path, "simulator"), source=str(path))


@dataclass(frozen=True)
class SimState:
    """One sample of the world (read-only numpy arrays).

    Joint arrays in ``JOINT_NAMES`` order; per-side arrays in ``LEG_SIDES`` order.
    """

    time: float  # simulated time [s]
    q: np.ndarray  # joint positions [rad]
    dq: np.ndarray  # joint velocities [rad/s]
    tau: np.ndarray  # joint torques applied during the step that ended at `time` [N m]
    base_position: np.ndarray  # torso CoM in the world [m]
    base_orientation: np.ndarray  # quaternion (x, y, z, w), world <- base
    base_linear_velocity: np.ndarray  # torso CoM velocity in the world frame [m/s]
    base_angular_velocity: np.ndarray  # torso angular velocity in the world frame [rad/s]
    imu_orientation: np.ndarray  # IMU quaternion (x, y, z, w), world <- base, noisy
    imu_angular_velocity: np.ndarray  # in the base frame [rad/s], noisy
    imu_linear_acceleration: np.ndarray  # specific force in the base frame [m/s^2], noisy
    wheel_contact_force: np.ndarray  # total normal contact force on each wheel [N]
    wheel_centers: np.ndarray  # axle (wheel centre) of each wheel in the world, 2 x 3 [m]


class SimWorld:
    """A PyBullet world with its own physics client, stepped at ``config.physics_rate``.

    The robot is purely torque controlled (no joint motors, no damping); torques given
    to :meth:`apply_torques` act on every following step until changed.
    """

    def __init__(self, config: SimConfig, urdf_path: str | os.PathLike, gui: bool = False):
        self.config = config
        self.geometry = RobotGeometry.from_urdf(Path(urdf_path).read_text())
        hip, knee, wheel = self.geometry.stance_joint_angles(
            config.initial_torso_height, config.initial_wheel_x
        )
        self._initial_q = (hip, knee, wheel) * len(LEG_SIDES)
        self._effort_limits = np.array(self.geometry.effort_limits)
        self._dt = 1.0 / config.physics_rate
        self._client = pb.connect(pb.GUI if gui else pb.DIRECT)
        try:
            self._build(Path(urdf_path))
        except Exception:
            pb.disconnect(physicsClientId=self._client)
            raise
        self._snapshot = pb.saveState(physicsClientId=self._client)
        self.reset()

    # -- construction -------------------------------------------------------------------

    def _build(self, urdf_path: Path) -> None:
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
        self.obstacle_ids = tuple(
            self._add_box(x + depth / 2.0, depth, width, height)
            for x, depth, width, height in zip(
                cfg.obstacle_x, cfg.obstacle_depth, cfg.obstacle_width, cfg.obstacle_height
            )
        )
        for body in (self.ground_id, *self.obstacle_ids):
            pb.changeDynamics(body, -1, lateralFriction=cfg.ground_friction,
                              physicsClientId=client)

        self.robot_id = pb.loadURDF(
            str(urdf_path),
            basePosition=[0.0, 0.0, cfg.initial_torso_height],
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=client,
        )
        index = {
            pb.getJointInfo(self.robot_id, j, physicsClientId=client)[1].decode(): j
            for j in range(pb.getNumJoints(self.robot_id, physicsClientId=client))
        }
        missing = [name for name in JOINT_NAMES if name not in index]
        if missing:
            raise ValueError(f"{urdf_path}: no joint(s) {', '.join(missing)}")
        self._joint_ids = [index[name] for name in JOINT_NAMES]
        self._wheel_ids = [index[f"{side}_wheel"] for side in LEG_SIDES]
        for link in (-1, *index.values()):
            # Bullet multiplies the two bodies' coefficients: 1 here makes the contact
            # friction the ground's. Bullet's default link damping (0.04) is removed.
            pb.changeDynamics(
                self.robot_id, link, lateralFriction=1.0, linearDamping=0.0,
                angularDamping=0.0, jointDamping=0.0, physicsClientId=client,
            )
        # Bullet clamps every joint speed at 100 rad/s unless told otherwise: enforce the
        # URDF's velocity limits instead (the actuators' no-load speeds).
        for joint, limit in zip(self._joint_ids, self.geometry.velocity_limits):
            pb.changeDynamics(self.robot_id, joint, maxJointVelocity=limit,
                              physicsClientId=client)
        pb.setJointMotorControlArray(
            self.robot_id, list(index.values()), pb.VELOCITY_CONTROL,
            forces=[0.0] * len(index), physicsClientId=client,
        )
        for joint, angle in zip(self._joint_ids, self._initial_q):
            pb.resetJointState(self.robot_id, joint, angle, 0.0, physicsClientId=client)

    def _add_box(self, centre_x: float, depth: float, width: float, height: float) -> int:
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
            basePosition=[centre_x, 0.0, height / 2.0],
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

    def reset(self) -> None:
        """Back to the initial standing state at time 0: zero torques, noise re-seeded."""
        pb.restoreState(stateId=self._snapshot, physicsClientId=self._client)
        self._steps = 0
        self._tau = np.zeros(len(JOINT_NAMES))
        self._tau_list = self._tau.tolist()
        self._tau_last_step = self._tau
        self._previous_velocity = np.zeros(3)
        self._interval = self._dt
        self._rng = np.random.default_rng(self.config.noise_seed)
        self._state: SimState | None = None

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

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps with the current torques.

        The IMU's acceleration is the mean over these n steps (the base velocity's change
        divided by n dt), as an IMU integrates over its sample interval: the last step
        alone aliases Bullet's step-to-step contact oscillation into a bias.
        """
        if n < 1:
            raise ValueError(f"step count must be >= 1, got {n}")
        client, robot, joints, tau = self._client, self.robot_id, self._joint_ids, self._tau_list
        self._previous_velocity = pb.getBaseVelocity(robot, physicsClientId=client)[0]
        self._interval = n * self._dt
        # Bullet keeps a torque for one step only: give it again before every step.
        for _ in range(n - 1):
            pb.setJointMotorControlArray(
                robot, joints, pb.TORQUE_CONTROL, forces=tau, physicsClientId=client
            )
            pb.stepSimulation(physicsClientId=client)
        pb.setJointMotorControlArray(
            robot, joints, pb.TORQUE_CONTROL, forces=tau, physicsClientId=client
        )
        pb.stepSimulation(physicsClientId=client)
        self._steps += n
        self._tau_last_step = self._tau
        self._state = None

    def state(self) -> SimState:
        """The state after the last step (computed once per step, on demand)."""
        if self._state is None:
            self._state = self._read_state()
        return self._state

    def close(self) -> None:
        """Disconnect the physics client (the world is unusable afterwards)."""
        if pb.isConnected(physicsClientId=self._client):
            pb.disconnect(physicsClientId=self._client)

    def __enter__(self) -> SimWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- state --------------------------------------------------------------------------

    def _read_state(self) -> SimState:
        client, robot, cfg = self._client, self.robot_id, self.config
        joints = pb.getJointStates(robot, self._joint_ids, physicsClientId=client)
        position, orientation = pb.getBasePositionAndOrientation(robot, physicsClientId=client)
        linear, angular = pb.getBaseVelocity(robot, physicsClientId=client)
        world_from_base = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        linear_acceleration = (np.array(linear) - self._previous_velocity) / self._interval
        specific_force = world_from_base.T @ (linear_acceleration + (0.0, 0.0, cfg.gravity))
        gyro = world_from_base.T @ np.array(angular)
        imu_orientation = orientation
        rng = self._rng
        if cfg.imu_gyro_noise > 0.0:
            gyro = gyro + rng.normal(0.0, cfg.imu_gyro_noise, 3)
        if cfg.imu_accel_noise > 0.0:
            specific_force = specific_force + rng.normal(0.0, cfg.imu_accel_noise, 3)
        if cfg.imu_orientation_noise > 0.0:
            rotation = rng.normal(0.0, cfg.imu_orientation_noise, 3)
            angle = float(np.linalg.norm(rotation))
            if angle > 0.0:
                error = pb.getQuaternionFromAxisAngle((rotation / angle).tolist(), angle)
                imu_orientation = pb.multiplyTransforms(
                    (0.0, 0.0, 0.0), orientation, (0.0, 0.0, 0.0), error
                )[1]
        # Bullet reports the contacts of the last step; before the first step after a
        # reset it would still list the previous run's (restoreState keeps them).
        contact = [
            sum(point[9] for point in pb.getContactPoints(
                bodyA=robot, linkIndexA=wheel, physicsClientId=client))
            if self._steps else 0.0
            for wheel in self._wheel_ids
        ]
        centers = [state[0] for state in pb.getLinkStates(
            robot, list(self._wheel_ids), physicsClientId=client)]
        return SimState(
            time=self.time,
            q=_frozen([j[0] for j in joints]),
            dq=_frozen([j[1] for j in joints]),
            tau=_frozen(self._tau_last_step),
            base_position=_frozen(position),
            base_orientation=_frozen(orientation),
            base_linear_velocity=_frozen(linear),
            base_angular_velocity=_frozen(angular),
            imu_orientation=_frozen(imu_orientation),
            imu_angular_velocity=_frozen(gyro),
            imu_linear_acceleration=_frozen(specific_force),
            wheel_contact_force=_frozen(contact),
            wheel_centers=_frozen(centers),
        )


def _frozen(values: Any) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array


def _check(ok: bool, message: str, value: float) -> None:
    """ValueError naming ``message`` unless ``ok`` and ``value`` is finite."""
    if not (ok and math.isfinite(value)):
        raise ValueError(f"{message} (and finite), got {value}")
