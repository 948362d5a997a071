"""The per-tick ground truth of a battery run, taken from the simulator's state (not the
controller's estimate): :class:`TickRecorder` keeps the rows, :class:`BoxContacts`
counts the robot's contact points with the world's boxes."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pybullet as pb  # the world's own module; only for contacts with the boxes

from wheelleg_common.reference import BodyReferenceSample
from wheelleg_common.rotations import quat_to_rpy
from wheelleg_sim.world import SimState, SimWorld


class BoxContacts:
    """Counts the contact points of the robot with the world's boxes in the step just
    done, split into the wheel links and the other links."""

    def __init__(self, world: SimWorld) -> None:
        self._world = world
        client, robot = world.client_id, world.robot_id
        names = {pb.getJointInfo(robot, j, physicsClientId=client)[1].decode(): j
                 for j in range(pb.getNumJoints(robot, physicsClientId=client))}
        self._wheel_links = {j for name, j in names.items() if "wheel" in name}

    def count(self) -> tuple[int, int]:
        """(wheel links, other links) touching a box: a contact point within Bullet's
        contact threshold that has no normal force and no penetration does not count."""
        world = self._world
        client, robot = world.client_id, world.robot_id
        wheel = other = 0
        for box in world.obstacle_ids:
            for point in pb.getContactPoints(bodyA=robot, bodyB=box, physicsClientId=client):
                if point[8] > 0.0 and point[9] <= 0.0:
                    continue  # within Bullet's contact threshold, not touching
                if point[3] in self._wheel_links:
                    wheel += 1
                else:
                    other += 1
        return wheel, other


class TickRecorder:
    """One row per control tick, the columns of :class:`~.record.Run`'s series: torso
    pose and velocity (world frame; speed along the heading), axles, box contacts, the
    planner's reference."""

    def __init__(self) -> None:
        self._rows: dict[str, list[Any]] = {}

    def add(self, t: float, state: SimState, reference: BodyReferenceSample,
            contacts: tuple[int, int]) -> None:
        """The tick at sim time ``t`` [s]: the state the controller was given, the
        reference sampled at t, the box contacts (wheels, others) of the step after."""
        roll, pitch, yaw = quat_to_rpy(state.base_orientation)
        heading = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        wheel, other = contacts
        self._add(t=t, position=np.array(state.base_position),
                  rpy=(roll, pitch, yaw), quaternion=np.array(state.base_orientation),
                  yaw_rate=float(state.base_angular_velocity[2]),
                  speed=float(heading @ state.base_linear_velocity),
                  wheel_centers=np.array(state.wheel_centers),
                  box_contacts_wheel=wheel, box_contacts_other=other,
                  ref_speed=reference.forward_speed, ref_yaw_rate=reference.yaw_rate,
                  ref_height=reference.torso_height, ref_phase=int(reference.phase))

    def _add(self, **values: Any) -> None:
        for key, value in values.items():
            self._rows.setdefault(key, []).append(value)

    def arrays(self) -> dict[str, np.ndarray]:
        """Every column as a numpy array (rows = ticks), keyed by the Run field."""
        return {key: np.asarray(values) for key, values in self._rows.items()}
