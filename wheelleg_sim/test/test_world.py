"""The PyBullet world: spawn, passive physics, torque interface, IMU, reset, obstacles."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import pybullet as pb
import pytest

from wheelleg_description.robot_model import RobotModel
from wheelleg_common.joints import JOINT_NAMES, LEG_SIDES
from wheelleg_common.params import ParameterError, read_project_params
from leg_hold import WHEELS, hold_legs
from wheelleg_sim.world import SimConfig, SimState, SimWorld

MakeWorld = Callable[..., SimWorld]
# Joint-space PD that holds hip and knee; stable with Bullet's explicit joint torques at 1 kHz.


def axle_positions(world: SimWorld) -> np.ndarray:
    """World positions [m] of the two wheel axles (LEG_SIDES order)."""
    ids = {pb.getJointInfo(world.robot_id, j, physicsClientId=world.client_id)[1].decode(): j
           for j in range(pb.getNumJoints(world.robot_id, physicsClientId=world.client_id))}
    return np.array([
        pb.getLinkState(world.robot_id, ids[f"{side}_wheel"], physicsClientId=world.client_id)[4]
        for side in LEG_SIDES
    ])


def vertical_momentum(world: SimWorld) -> float:
    """Vertical linear momentum [kg m/s] of the whole robot (all link CoMs)."""
    client, robot = world.client_id, world.robot_id
    links = range(pb.getNumJoints(robot, physicsClientId=client))
    states = pb.getLinkStates(robot, links, computeLinkVelocity=1, physicsClientId=client)
    masses = [pb.getDynamicsInfo(robot, j, physicsClientId=client)[0] for j in (-1, *links)]
    velocities = [pb.getBaseVelocity(robot, physicsClientId=client)[0][2]]
    velocities += [state[6][2] for state in states]
    return float(np.dot(masses, velocities))


def wheel_pitch(state: SimState, side: int) -> float:
    """Absolute pitch angle [rad] of a wheel: torso pitch + hip + knee + wheel angles."""
    x, y, z, w = state.base_orientation
    torso_pitch = np.arctan2(2 * (w * y - z * x), 1 - 2 * (x * x + y * y))
    return float(torso_pitch + state.q[3 * side : 3 * side + 3].sum())


def world_from_base(state: SimState) -> np.ndarray:
    """Rotation matrix world <- base of a state."""
    return np.array(pb.getMatrixFromQuaternion(state.base_orientation.tolist())).reshape(3, 3)


# -- configuration ---------------------------------------------------------------------


def test_config_file_has_the_design_values(sim_config: SimConfig) -> None:
    """config/sim.yaml with config/robot.yaml: 1 kHz physics, g 9.81, mu 1, the start pose
    derived for the package URDF (H0 0.85 m, axles 0.032 m ahead), no obstacle, no
    noise."""
    assert sim_config.physics_rate == 1000.0
    assert sim_config.gravity == pytest.approx(9.81)
    assert sim_config.ground_friction == 1.0
    assert (sim_config.initial_torso_height, sim_config.initial_wheel_x) == (0.85, 0.032)
    assert sim_config.obstacle_x == ()
    assert sim_config.imu_noise_model == "ideal" and sim_config.imu_noise is None
    assert sim_config.encoder_bits == 0


def test_config_keys_live_under_world(sim_config: SimConfig) -> None:
    """The file's keys sit under world. (gravity and the ground friction are the shared
    settings'); an unknown world.* key is an error; the file's start pose is 0 =
    derived."""
    params = read_project_params("simulator")
    raw = SimConfig.from_params(params)
    assert raw.initial_torso_height == 0.0
    assert dataclasses.replace(raw, initial_torso_height=sim_config.initial_torso_height,
                               initial_wheel_x=sim_config.initial_wheel_x) == sim_config
    with pytest.raises(ParameterError, match="world.typo"):
        SimConfig.from_params({**params, "world.typo": 1.0})


@pytest.mark.parametrize(
    "change, message",
    [
        ({"physics_rate": 0.0}, "physics_rate"),
        ({"gravity": float("nan")}, "gravity"),
        ({"ground_friction": -0.1}, "ground_friction"),
        ({"initial_torso_height": float("inf")}, "initial_torso_height"),
        ({"obstacle_x": (1.0,)}, "equal lengths"),
        (
            {"obstacle_x": (1.0,), "obstacle_depth": (0.3,), "obstacle_width": (0.0,),
             "obstacle_height": (0.2,)},
            r"obstacle_width\[0\]",
        ),
        ({"imu_noise_model": "mpu6050"}, "imu_noise_model"),
        ({"encoder_bits": 40}, "encoder_bits"),
        ({"noise_seed": -1}, "noise_seed"),
    ],
)
def test_config_validation(sim_config: SimConfig, change: dict, message: str) -> None:
    """Out-of-range config values raise a ValueError that names the field."""
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(sim_config, **change)


# -- spawn and passive physics -----------------------------------------------------------


def test_spawns_standing(make_world: MakeWorld, robot_model: RobotModel,
                         sim_config: SimConfig) -> None:
    """At time 0 the torso is level at H0, the legs in the stance IK, the wheels touch."""
    world = make_world()
    sim_config = world.config  # the start pose derived for the URDF: H0 0.85 m
    assert sim_config.initial_torso_height == 0.85 and sim_config.initial_wheel_x == 0.032
    state = world.state()
    assert world.joint_names == JOINT_NAMES
    assert world.dt == pytest.approx(1e-3) and state.time == 0.0
    assert state.base_position == pytest.approx([0.0, 0.0, sim_config.initial_torso_height])
    assert state.base_orientation == pytest.approx([0.0, 0.0, 0.0, 1.0])
    stance = robot_model.stance_joint_angles(
        sim_config.initial_torso_height, sim_config.initial_wheel_x
    )
    assert state.q == pytest.approx(stance * 2)
    assert np.all(state.dq == 0.0) and np.all(state.tau == 0.0)
    axles = axle_positions(world)
    assert axles[:, 2] == pytest.approx([robot_model.wheel_radius] * 2, abs=1e-6)
    assert axles[:, 0] == pytest.approx([sim_config.initial_wheel_x] * 2, abs=1e-6)


def test_passive_robot_falls_and_respects_joint_limits(
    make_world: MakeWorld, robot_model: RobotModel
) -> None:
    """With zero torques the legs fold: the torso drops well below H0 within 3 s, and the
    hip/knee angles stay inside the URDF limits (Bullet enforces them)."""
    world = make_world()
    lowest, worst = np.inf, 0.0
    lower, upper = np.array(robot_model.position_lower), np.array(robot_model.position_upper)
    for _ in range(300):
        world.step(10)
        state = world.state()
        lowest = min(lowest, state.base_position[2])
        worst = max(worst, np.max(lower - state.q), np.max(state.q - upper))
    assert world.time == pytest.approx(3.0)
    assert lowest < 0.5
    assert worst < 0.02  # [rad]: a soft stop, a few mrad deep at impact


def test_contact_forces_carry_the_weight(make_world: MakeWorld, robot_model: RobotModel) -> None:
    """Standing on PD-held legs, the wheel normal forces obey the vertical momentum balance
    sum_k (F_k - m g) dt = p_z(end) - p_z(start) of the whole robot."""
    world = make_world()
    q_ref = world.state().q.copy()
    weight = robot_model.total_mass * world.config.gravity
    momentum_start = vertical_momentum(world)
    impulse = 0.0
    for _ in range(300):
        hold_legs(world, q_ref, 0.0, 1)
        forces = world.state().wheel_contact_force
        impulse += (forces.sum() - weight) * world.dt
        assert forces[0] == pytest.approx(forces[1], rel=1e-3, abs=1e-6)  # symmetric
    assert forces.sum() > 0.5 * weight  # still standing on the wheels
    assert impulse == pytest.approx(vertical_momentum(world) - momentum_start,
                                    abs=0.01 * weight * world.time)


def test_positive_wheel_torque_rolls_forward(make_world: MakeWorld,
                                             robot_model: RobotModel) -> None:
    """+2 N m on both wheels for 0.3 s (legs PD-held) rolls the wheels to +x.

    REP-103: a positive wheel joint rotation about +y moves the robot forward. The torso
    tips backwards meanwhile (an inverted pendulum driven at its base), so the check is
    on the axles. The sphere wheels roll without slipping: the axle travel equals
    R times the wheel's absolute pitch change (within the contact's compliance), and the
    state's ground-truth wheel_slip is below 1 cm/s.
    """
    travel = {}
    for torque in (0.0, 2.0, -2.0):
        world = make_world()
        q_ref = world.state().q.copy()
        start_axles, start = axle_positions(world), world.state()
        hold_legs(world, q_ref, torque, 300)
        end = world.state()
        travel[torque] = axle_positions(world)[:, 0] - start_axles[:, 0]
        if torque:
            assert np.sign(end.dq[WHEELS]) == pytest.approx([np.sign(torque)] * 2)
            for side in range(2):
                rolled = robot_model.wheel_radius * (wheel_pitch(end, side) - wheel_pitch(start, side))
                assert travel[torque][side] == pytest.approx(rolled, rel=0.03)
            assert np.all(end.wheel_contact_force > 10.0)  # still on the ground
            assert np.all(np.abs(end.wheel_slip) < 0.01)  # ground truth: rolling
    assert np.all(travel[2.0] > travel[0.0] + 0.1)
    assert np.all(travel[-2.0] < travel[0.0] - 0.1)


def test_no_damping_a_spun_wheel_keeps_its_speed(make_world: MakeWorld,
                                                  sim_config: SimConfig) -> None:
    """Without gravity (so without wheel load and friction) a wheel kicked by a torque
    pulse keeps spinning: no joint damping and not Bullet's default angular link damping
    (0.04 would slow it by ~5 % in this second; what remains is the legs' coupling)."""
    world = make_world(dataclasses.replace(sim_config, gravity=0.0))
    world.apply_torques(np.array([0.0, 0.0, 1.0, 0.0, 0.0, 1.0]))
    world.step(10)
    world.apply_torques(np.zeros(6))
    world.step()
    spin = world.state().dq[WHEELS]
    world.step(1000)
    assert spin[0] > 0.2 and spin[1] == pytest.approx(spin[0])
    assert world.state().dq[WHEELS] == pytest.approx(spin, rel=5e-3)


# -- torque interface --------------------------------------------------------------------


def test_torques_clamped_to_the_urdf_limits(make_world: MakeWorld,
                                            robot_model: RobotModel) -> None:
    """A 1e4 N m request comes back (and is applied) as the joint's effort limit."""
    world = make_world()
    limits = np.array(robot_model.effort_limits)
    assert world.apply_torques(np.full(6, 1e4)) == pytest.approx(limits)
    world.step()
    assert world.state().tau == pytest.approx(limits)
    assert world.apply_torques(np.full(6, -1e4)) == pytest.approx(-limits)
    assert world.apply_torques(np.arange(6.0)) == pytest.approx(np.arange(6.0))


@pytest.mark.parametrize(
    "tau", [np.full(6, np.nan), np.array([0, 0, np.inf, 0, 0, 0]), np.zeros(5), np.zeros((6, 1))]
)
def test_bad_torques_raise(make_world: MakeWorld, tau: np.ndarray) -> None:
    """NaN, infinite or wrongly shaped torques are a ValueError and change nothing."""
    world = make_world()
    world.apply_torques(np.ones(6))
    with pytest.raises(ValueError):
        world.apply_torques(tau)
    world.step()
    assert world.state().tau == pytest.approx(np.ones(6))


def test_torques_persist_and_step_n_equals_n_steps(make_world: MakeWorld) -> None:
    """Torques act on every step until changed (Bullet itself keeps them for one step
    only); step(n) is n times step()."""
    kept, once, many = make_world(), make_world(), make_world()
    tau = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    for world in (kept, once, many):
        world.apply_torques(tau)
    once.step()
    once.apply_torques(np.zeros(6))
    gain = []
    for _ in range(20):
        kept.step()
        if kept.time > once.time:
            once.step()
        gain.append(kept.state().dq[WHEELS[0]] - once.state().dq[WHEELS[0]])
    before = many.state().base_linear_velocity.copy()
    many.step(20)
    assert np.all(np.diff(gain[1:]) > 0.0)  # the kept torque keeps accelerating the wheel
    k, m = kept.state(), many.state()
    for field in dataclasses.fields(SimState):
        if field.name != "imu_linear_acceleration":  # averaged over each step() call
            assert np.array_equal(getattr(k, field.name), getattr(m, field.name)), field.name
    assert kept.time == many.time == pytest.approx(0.02)
    # the IMU measures the mean acceleration over the n steps of the call
    rotation = np.array(pb.getMatrixFromQuaternion(m.base_orientation)).reshape(3, 3)
    mean_accel = (m.base_linear_velocity - before) / 0.02 + [0.0, 0.0, 9.81]
    np.testing.assert_allclose(m.imu_linear_acceleration, rotation.T @ mean_accel, atol=1e-9)


def test_invalid_step_count_raises(make_world: MakeWorld) -> None:
    """step(0) is a ValueError."""
    with pytest.raises(ValueError):
        make_world().step(0)


# -- reset, determinism, independent worlds ------------------------------------------------


def _run(world: SimWorld, steps: int) -> list[SimState]:
    q_ref = world.state().q.copy()
    states = []
    for k in range(steps):
        hold_legs(world, q_ref, 3.0 if k < steps // 2 else -3.0, 1)
        states.append(world.state())
    return states


def _assert_identical(a: list[SimState], b: list[SimState]) -> None:
    for sa, sb in zip(a, b, strict=True):
        for field in dataclasses.fields(SimState):
            assert np.array_equal(getattr(sa, field.name), getattr(sb, field.name)), field.name


def test_reset_restores_the_start_and_runs_repeat_bit_identically(
    make_world: MakeWorld, sim_config: SimConfig
) -> None:
    """reset() gives back the initial state exactly; two runs (with the BMI088 IMU and
    14-bit encoders, re-seeded) from reset, and a run of a fresh world, are bit-identical;
    another seed gives other readings."""
    noisy = dataclasses.replace(sim_config, imu_noise_model="bmi088", encoder_bits=14)
    world = make_world(noisy)
    initial = world.state()
    first = _run(world, 400)
    world.reset()
    assert world.time == 0.0
    _assert_identical([world.state()], [initial])
    second = _run(world, 400)
    _assert_identical(first, second)
    _assert_identical(first, _run(make_world(noisy), 400))
    other = _run(make_world(dataclasses.replace(noisy, noise_seed=1)), 1)[0]
    assert not np.array_equal(other.imu_angular_velocity, first[0].imu_angular_velocity)


def test_worlds_do_not_interfere(make_world: MakeWorld) -> None:
    """Two worlds in one process: stepping one leaves the other alone."""
    a, b = make_world(), make_world()
    assert a.client_id != b.client_id
    before = b.state()
    a.step(500)
    _assert_identical([b.state()], [before])
    b.step(500)
    _assert_identical([a.state()], [b.state()])


# -- IMU -------------------------------------------------------------------------------------


def test_imu_reads_gravity_at_rest(make_world: MakeWorld) -> None:
    """At rest the IMU's specific force is +g along the world's up axis, in the base frame:
    (0, 0, 9.81) standing level at the start, R^T (0, 0, 9.81) once the fallen robot lies
    still; the gyro reads zero."""
    world = make_world()
    assert world.state().imu_linear_acceleration == pytest.approx([0.0, 0.0, 9.81])
    world.step(3500)
    state = world.state()
    assert np.linalg.norm(state.base_linear_velocity) < 1e-3  # it does lie still
    expected = world_from_base(state).T @ np.array([0.0, 0.0, 9.81])
    assert state.imu_linear_acceleration == pytest.approx(expected, abs=0.05)
    assert state.imu_angular_velocity == pytest.approx(np.zeros(3), abs=1e-3)
    assert state.imu_orientation == pytest.approx(state.base_orientation)


def test_imu_is_the_base_motion_in_the_base_frame(make_world: MakeWorld) -> None:
    """While falling: gyro = R^T omega_world, specific force = R^T (dv/dt + g z)."""
    world = make_world()
    world.step(150)
    previous = world.state()
    world.step()
    state = world.state()
    rotation = world_from_base(state)
    assert np.linalg.norm(state.base_angular_velocity) > 0.1  # really moving
    assert state.imu_angular_velocity == pytest.approx(rotation.T @ state.base_angular_velocity)
    acceleration = (state.base_linear_velocity - previous.base_linear_velocity) / world.dt
    assert state.imu_linear_acceleration == pytest.approx(
        rotation.T @ (acceleration + [0.0, 0.0, world.config.gravity])
    )


# -- obstacles ------------------------------------------------------------------------------


def test_obstacles_are_boxes_where_configured(make_world: MakeWorld,
                                              sim_config: SimConfig) -> None:
    """Each configured obstacle is a static box from x to x + depth, |y| <= width/2,
    0 <= z <= height; a ray from above hits its top."""
    config = dataclasses.replace(
        sim_config, obstacle_x=(1.0, 3.0), obstacle_depth=(0.3, 0.5),
        obstacle_width=(2.0, 1.0), obstacle_height=(0.2, 0.45),
    )
    world = make_world(config)
    assert len(world.obstacle_ids) == 2
    for body, x, d, w, h in zip(world.obstacle_ids, config.obstacle_x, config.obstacle_depth,
                                config.obstacle_width, config.obstacle_height):
        low, high = pb.getAABB(body, physicsClientId=world.client_id)
        assert low == pytest.approx([x, -w / 2, 0.0], abs=0.03)  # Bullet adds a margin
        assert high == pytest.approx([x + d, w / 2, h], abs=0.03)
        hit = pb.rayTest([x + d / 2, 0.0, 2.0], [x + d / 2, 0.0, -1.0],
                         physicsClientId=world.client_id)[0]
        assert hit[0] == body and hit[3][2] == pytest.approx(h, abs=1e-6)
        miss = pb.rayTest([x - 0.01, 0.0, 2.0], [x - 0.01, 0.0, -1.0],
                          physicsClientId=world.client_id)[0]
        assert miss[0] == world.ground_id and miss[3][2] == pytest.approx(0.0, abs=1e-6)
