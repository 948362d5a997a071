"""The record of a played battery case: the simulator's ground truth per control tick,
the planner's reference, the planner's answers to the script's commands, the boxes of
the world. Judges read nothing else (nothing is judged from the controller's
estimate)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelleg_eval.metrics import FALL_HEIGHT


@dataclass(frozen=True)
class JumpRecord:
    """A jump command and the planner's answer; plan times [s] (NaN when rejected)."""

    t: float  # when it was commanded [s]
    asked: float  # the H_pt asked [m]; for a box: the box's top [m]
    accepted: bool
    reason: str  # the planner's reason or summary
    h_pt: float = math.nan  # the planned wheel clearance [m]
    takeoff: float = math.nan
    liftoff: float = math.nan
    touchdown: float = math.nan
    end: float = math.nan
    distance: float = math.nan  # to the box's near edge at t [m] (BoxJump)
    label: str = "jump"  # what was asked, for the notes


@dataclass(frozen=True)
class Box:
    """A box of the world: near edge x0 [m] (world x), depth (along x), width (along y,
    centred on y = 0), height [m]."""

    x0: float
    depth: float
    width: float
    height: float


#: A velocity command and the planner's answer: (t [s], speed [m/s], yaw rate [rad/s],
#: accepted, reason ('' if none)).
VelocityRecord = tuple[float, float, float, bool, str]


@dataclass
class Run:
    """Ground truth of one played case, one row per control tick (the state the
    controller was given at t), and what the planner answered."""

    t: np.ndarray  # sim time [s] (N)
    position: np.ndarray  # torso CoM, world [m] (N x 3)
    rpy: np.ndarray  # roll, pitch, yaw [rad] (N x 3)
    quaternion: np.ndarray  # torso orientation (x, y, z, w), world <- torso (N x 4)
    yaw_rate: np.ndarray  # torso angular velocity about world z [rad/s]
    speed: np.ndarray  # torso CoM velocity along the heading [m/s]
    wheel_centers: np.ndarray  # axles (left, right) in the world [m] (N x 2 x 3)
    box_contacts_wheel: np.ndarray  # touching points wheel-box in the step after t [-]
    box_contacts_other: np.ndarray  # ... any other robot link with a box
    ref_speed: np.ndarray  # planner reference [m/s]
    ref_yaw_rate: np.ndarray  # [rad/s]
    ref_height: np.ndarray  # [m]
    ref_phase: np.ndarray  # Phase
    velocity: list[VelocityRecord]
    jumps: list[JumpRecord]
    boxes: tuple[Box, ...]
    wheel_radius: float  # [m]
    duration: float  # scripted [s]
    world_friction: float  # the world's ground friction [-]
    controller_friction: float  # the friction the controller's QP assumes [-]
    stopped: str = ""  # why the run ended before ``duration`` ('' if it did not)
    setup: tuple[str, ...] = ()  # how the loop was set up beyond the case's configs
    fall_height: float = FALL_HEIGHT  # the robot's (metrics.fall_height) [m]

    @property
    def z(self) -> np.ndarray:
        """Torso CoM height [m]."""
        return self.position[:, 2]

    @property
    def roll(self) -> np.ndarray:
        """[rad]"""
        return self.rpy[:, 0]

    @property
    def pitch(self) -> np.ndarray:
        """[rad]"""
        return self.rpy[:, 1]

    @property
    def wheel_bottom(self) -> np.ndarray:
        """The lowest wheel point above the ground: lower axle z - R [m] (flat ground)."""
        return np.min(self.wheel_centers[:, :, 2], axis=1) - self.wheel_radius

    def accepted_jumps(self) -> list[JumpRecord]:
        """The jumps the planner accepted, in command order."""
        return [j for j in self.jumps if j.accepted]
