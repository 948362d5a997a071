"""Disturbances of the simulated world for robustness runs: an external force on the
torso, a payload the controller is not told about, and the ground's friction.

Checked by the momentum theorem on the whole robot (all links, and the payload body):
in free fall dp/dt = F + M g and dL/dt = (r - c) x F about the whole CoM c."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import pybullet as pb
import pytest

from wheelleg_description.robot_model import RobotModel
from leg_hold import WHEELS, hold_legs
from wheelleg_sim.world import SimConfig, SimWorld

MakeWorld = Callable[..., SimWorld]


def bodies(world: SimWorld) -> list[tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """(mass, CoM, CoM velocity, angular velocity, world inertia) of every link of the
    robot and of the payload body, if any."""
    client, parts = world.client_id, []
    ids = [world.robot_id] + ([world.robot._payload[2][0]] if world.robot._payload and world.robot._payload[2]
                              else [])
    for body in ids:
        for link in range(-1, pb.getNumJoints(body, physicsClientId=client)):
            info = pb.getDynamicsInfo(body, link, physicsClientId=client)
            if link == -1:
                position, orientation = pb.getBasePositionAndOrientation(body,
                                                                         physicsClientId=client)
                velocity, omega = pb.getBaseVelocity(body, physicsClientId=client)
            else:
                s = pb.getLinkState(body, link, computeLinkVelocity=1, physicsClientId=client)
                position, orientation, velocity, omega = s[0], s[1], s[6], s[7]
            rotation = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)
            inertia = rotation @ np.diag(info[2]) @ rotation.T
            parts.append((info[0], np.array(position), np.array(velocity), np.array(omega),
                          inertia))
    return parts


def momenta(world: SimWorld) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """(total mass, whole CoM, linear momentum, angular momentum about the whole CoM)."""
    parts = bodies(world)
    mass = sum(p[0] for p in parts)
    com = sum(p[0] * p[1] for p in parts) / mass
    linear = sum(p[0] * p[2] for p in parts)
    angular = sum(p[0] * np.cross(p[1] - com, p[2]) + p[4] @ p[3] for p in parts)
    return mass, com, linear, angular


def lift(world: SimWorld, height: float = 1.0) -> None:
    """Raise the robot by ``height`` [m], still: in free fall from then on."""
    position, orientation = pb.getBasePositionAndOrientation(world.robot_id,
                                                             physicsClientId=world.client_id)
    pb.resetBasePositionAndOrientation(world.robot_id, [position[0], position[1],
                                                        position[2] + height],
                                       orientation, physicsClientId=world.client_id)


# -- external force ------------------------------------------------------------------------


def test_push_at_the_com_in_free_fall(make_world: MakeWorld, robot_model: RobotModel) -> None:
    """In free fall, a force F at the torso CoM (world frame) changes the robot's momentum
    by (F + M g) t: the whole CoM accelerates by F / M + g (M = 51 kg), per physics step
    (step(10) = 10 steps of it), within 0.1 %. Cleared, only gravity acts again."""
    world = make_world()
    lift(world)
    force = np.array([120.0, -60.0, 300.0])
    world.apply_external_force(force)
    np.testing.assert_array_equal(world.external_force, force)
    mass, _, p0, _ = momenta(world)
    assert mass == pytest.approx(robot_model.total_mass)
    world.step(10)
    _, _, p1, _ = momenta(world)
    gravity = np.array([0.0, 0.0, -world.config.gravity])
    np.testing.assert_allclose(p1 - p0, (force + mass * gravity) * 10 * world.dt, rtol=1e-3,
                               atol=1e-4)
    print(f"whole-CoM acceleration {(p1 - p0) / mass / 0.01 - gravity} m/s^2, "
          f"F / M = {force / mass}")
    world.clear_external_force()
    np.testing.assert_array_equal(world.external_force, np.zeros(3))
    world.step(5)
    _, _, p2, _ = momenta(world)
    np.testing.assert_allclose(p2 - p1, mass * gravity * 5 * world.dt, rtol=1e-3, atol=1e-4)


def test_push_off_the_com_turns_the_robot(make_world: MakeWorld) -> None:
    """A force at a point r of the torso (torso frame, from its CoM) also changes the
    angular momentum about the whole CoM c by (r_world - c) x F per second: 200 N along x
    at 0.1 m above the torso CoM, over 5 ms of free fall, within 1 %."""
    world = make_world()
    lift(world)
    force, point = np.array([200.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.1])
    world.apply_external_force(force, point)
    _, com, _, l0 = momenta(world)
    torso = np.array(pb.getBasePositionAndOrientation(world.robot_id,
                                                      physicsClientId=world.client_id)[0])
    world.step(5)
    _, _, _, l1 = momenta(world)
    expected = np.cross(torso + point - com, force) * 5 * world.dt
    np.testing.assert_allclose(l1 - l0, expected, rtol=0.01, atol=1e-3 * np.abs(expected).max())
    assert abs(expected[1]) > 0.05  # a real moment: ~19 N m about y


@pytest.mark.parametrize("force, point", [(np.zeros(2), np.zeros(3)),
                                          (np.array([np.nan, 0, 0]), np.zeros(3)),
                                          (np.zeros(3), np.array([0, np.inf, 0]))])
def test_bad_push_raises(make_world: MakeWorld, force, point) -> None:
    with pytest.raises(ValueError):
        make_world().apply_external_force(force, point)


def test_reset_clears_the_push(make_world: MakeWorld) -> None:
    world = make_world()
    world.apply_external_force(np.array([10.0, 0.0, 0.0]))
    world.reset()
    np.testing.assert_array_equal(world.external_force, np.zeros(3))


# -- payload -------------------------------------------------------------------------------


def _static_loads(world: SimWorld) -> np.ndarray:
    """Wheel normal forces [N] at rest: the torso on a vertical slider (a prismatic
    constraint to the world: it may sink, not tip or roll, and the slider carries no
    vertical force), the legs held, 3 s to settle."""
    position = pb.getBasePositionAndOrientation(world.robot_id,
                                                physicsClientId=world.client_id)[0]
    pb.createConstraint(world.robot_id, -1, -1, -1, pb.JOINT_PRISMATIC, [0.0, 0.0, 1.0],
                        [0.0, 0.0, 0.0], position, physicsClientId=world.client_id)
    hold_legs(world, world.state().q.copy(), 0.0, 3000)
    assert np.linalg.norm(world.state().base_linear_velocity) < 1e-6  # at rest
    return world.state().wheel_contact_force.copy()


@pytest.mark.parametrize("mass", [8.0, -8.0])
def test_payload_at_the_com_changes_the_wheel_load(make_world: MakeWorld, mass: float,
                                                   robot_model: RobotModel) -> None:
    """+-8 kg (20 % of the 40 kg torso) at the torso CoM: torso mass 48 / 32 kg, inertia
    x 1.2 / 0.8; standing at rest each wheel carries m g / 2 = +-39.24 N more (within
    0.1 %; the nominal load is M g / 2 = 250.2 N). set_payload(0) and reset() give back
    the URDF's torso."""
    nominal = _static_loads(make_world())
    assert nominal.sum() == pytest.approx(robot_model.total_mass * 9.81, rel=1e-3)
    world = make_world()
    world.set_payload(mass)
    info = pb.getDynamicsInfo(world.robot_id, -1, physicsClientId=world.client_id)
    scale = (robot_model.torso_mass + mass) / robot_model.torso_mass
    assert info[0] == pytest.approx(robot_model.torso_mass + mass)
    np.testing.assert_allclose(info[2], np.array([0.433333, 0.266667, 0.433333]) * scale)
    assert world.payload[0] == mass
    loaded = _static_loads(world)
    print(f"payload {mass:+} kg: wheel loads {nominal} -> {loaded} N")
    np.testing.assert_allclose(loaded - nominal, mass * world.config.gravity / 2, rtol=1e-3)
    world.reset()
    world.set_payload(mass)
    world.set_payload(0.0)
    assert pb.getDynamicsInfo(world.robot_id, -1,
                              physicsClientId=world.client_id)[0] == robot_model.torso_mass
    world.set_payload(mass)
    world.reset()
    assert pb.getDynamicsInfo(world.robot_id, -1,
                              physicsClientId=world.client_id)[0] == robot_model.torso_mass
    assert world.payload[0] == 0.0


def test_offset_payload_moves_the_com_and_loads_the_wheels(make_world: MakeWorld,
                                                           robot_model: RobotModel) -> None:
    """8 kg at (0.05, 0.1, 0) m from the torso CoM p: the whole CoM c moves by
    m (p + offset - c) / (M + m) (1.36 cm to the left), and at rest the wheels carry
    m g = 78.5 N more in all (within 0.1 %)."""
    nominal = _static_loads(make_world())
    world = make_world()
    _, com0, _, _ = momenta(world)
    offset = np.array([0.05, 0.1, 0.0])
    world.set_payload(8.0, offset)
    np.testing.assert_array_equal(world.payload[1], offset)
    mass, com, _, _ = momenta(world)
    assert mass == pytest.approx(robot_model.total_mass + 8.0)
    torso = np.array(pb.getBasePositionAndOrientation(world.robot_id,
                                                      physicsClientId=world.client_id)[0])
    np.testing.assert_allclose(com - com0, 8.0 * (torso + offset - com0) / mass, atol=1e-6)
    loaded = _static_loads(world)
    print(f"offset payload: wheel loads {nominal} -> {loaded} N")
    assert (loaded - nominal).sum() == pytest.approx(8.0 * world.config.gravity, rel=1e-3)


def test_offset_payload_makes_no_moment_in_free_fall(make_world: MakeWorld) -> None:
    """In free fall gravity acts at the whole CoM: with 8 kg fixed 0.1 m to the left the
    robot does not start turning (|omega| < 1e-3 rad/s after 0.2 s; a weight applied as a
    torque, 7.8 N m, would roll it at ~3 rad/s), and the payload stays where it was put
    (within 1 mm of the torso point, the fixed constraint's stiffness)."""
    world = make_world()
    lift(world)
    world.set_payload(8.0, np.array([0.0, 0.1, 0.0]))
    world.step(200)
    omega = pb.getBaseVelocity(world.robot_id, physicsClientId=world.client_id)[1]
    assert np.linalg.norm(omega) < 1e-3
    position, orientation = pb.getBasePositionAndOrientation(world.robot_id,
                                                             physicsClientId=world.client_id)
    rotation = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    payload = pb.getBasePositionAndOrientation(world.robot._payload[2][0],
                                               physicsClientId=world.client_id)[0]
    assert np.linalg.norm(np.array(payload) - position - rotation @ [0.0, 0.1, 0.0]) < 1e-3


def test_payload_limits(make_world: MakeWorld) -> None:
    """A negative payload must sit at the CoM and leave the torso > 10 % of its mass; a
    payload body is gone after set_payload(0) and after reset()."""
    world = make_world()
    with pytest.raises(ValueError):
        world.set_payload(-5.0, np.array([0.1, 0.0, 0.0]))
    with pytest.raises(ValueError):
        world.set_payload(-36.0)
    count = pb.getNumBodies(physicsClientId=world.client_id)
    world.set_payload(5.0, np.array([0.1, 0.0, 0.0]))
    assert pb.getNumBodies(physicsClientId=world.client_id) == count + 1
    world.set_payload(0.0)
    assert pb.getNumBodies(physicsClientId=world.client_id) == count
    world.set_payload(5.0, np.array([0.1, 0.0, 0.0]))
    world.reset()
    assert pb.getNumBodies(physicsClientId=world.client_id) == count
    world.step(10)  # the world still steps after restoreState


# -- friction ------------------------------------------------------------------------------


def _slip_ratio(world: SimWorld, other: int) -> float:
    """|friction| / normal force of the wheels' contacts with body ``other`` while the
    wheels spin under 60 N m (far beyond what mu F_z / R allows) for 30 ms."""
    q_ref = world.state().q.copy()
    hold_legs(world, q_ref, 60.0, 30)
    assert np.all(world.state().wheel_slip > 0.3)  # ground truth: spinning, not rolling
    ratios = []
    for link in world.robot._wheel_ids:
        for c in pb.getContactPoints(bodyA=world.robot_id, bodyB=other, linkIndexA=link,
                                     physicsClientId=world.client_id):
            if c[9] > 1.0:
                ratios.append(np.hypot(c[10], c[12]) / c[9])
    assert ratios, "no wheel contact"
    return float(np.mean(ratios))


def test_ground_friction_applies_to_the_ground_and_the_obstacles(
        make_world: MakeWorld, sim_config: SimConfig) -> None:
    """world.ground_friction = 0.5 is the friction of the wheels on the ground and on an
    obstacle's top (Bullet multiplies the two bodies' coefficients; the robot's are 1): a
    spinning wheel's friction force is 0.5 of its normal force on each (and the state's
    ground-truth wheel_slip says it spins: > 0.3 m/s after 30 ms)."""
    config = dataclasses.replace(sim_config, ground_friction=0.5, obstacle_x=(2.0,),
                                 obstacle_depth=(2.0,), obstacle_width=(2.0,),
                                 obstacle_height=(0.2,))
    world = make_world(config)
    for body in (world.ground_id, *world.obstacle_ids):
        assert pb.getDynamicsInfo(body, -1, physicsClientId=world.client_id)[1] == 0.5
    on_ground = _slip_ratio(world, world.ground_id)
    world.reset()
    position, orientation = pb.getBasePositionAndOrientation(world.robot_id,
                                                             physicsClientId=world.client_id)
    pb.resetBasePositionAndOrientation(world.robot_id, [3.0, 0.0, position[2] + 0.2],
                                       orientation, physicsClientId=world.client_id)
    on_box = _slip_ratio(world, world.obstacle_ids[0])
    print(f"friction / normal force of a spinning wheel: ground {on_ground:.3f}, "
          f"obstacle {on_box:.3f}")
    assert on_ground == pytest.approx(0.5, rel=0.03)
    assert on_box == pytest.approx(0.5, rel=0.03)
