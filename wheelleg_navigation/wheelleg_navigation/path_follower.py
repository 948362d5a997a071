"""The path follower's policy: regulated pure pursuit along a path in odom, a jump asked
for at each pass of a marked obstacle, and a stop at the goal. Pure: the node
(wheelleg_navigation.ros.path_follower_node) and the in-process runs
(wheelleg_eval.path_run) feed it the odometry's poses and send what it answers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheelleg_navigation.jump_marks import JumpMarks, JumpPass, due, in_straight, jump_passes
from wheelleg_navigation.path import PlanarPath, Projection
from wheelleg_navigation.pure_pursuit import PursuitParams, RegulatedPurePursuit


@dataclass(frozen=True)
class FollowerStep:
    """What to command after one pose."""

    forward_speed: float  # cmd_vel linear.x [m/s]
    yaw_rate: float  # cmd_vel angular.z [rad/s]
    jump: JumpPass | None  # a jump to ask for now (JumpCommand), else None
    distance_to_obstacle: float  # along the path, from the robot to the jump's near edge,
    #                              less jumps.position_margin [m]
    obstacle_depth: float  # the jump's depth plus 2 x jumps.position_margin [m]
    projection: Projection  # where the robot is on the path (odom)
    progress: float  # arc length reached [m]
    done: bool  # the goal is reached: the command is zero from now on
    stopped: str | None  # stopped short of the goal (a refused jump): why


class PathFollower:
    """Follows ``path`` (odom) from its start; ``laps``: a closed path driven that many
    times, which numbers the laps (1: an open path)."""

    def __init__(self, path: PlanarPath, pursuit: PursuitParams, marks: JumpMarks,
                 laps: int = 1) -> None:
        self.path = path
        self.marks = marks
        self.lap_length = path.length / max(laps, 1)  # [m]
        self._pursuit = RegulatedPurePursuit(path, pursuit)
        self.passes = jump_passes(path, marks)
        self.jumps_asked = 0
        self.done = False
        self.stopped: str | None = None  # why the follower stopped short of the goal
        self._yaw_bound = 0.0  # bound on the planner's |yaw-rate reference| [rad/s]
        self._yaw_zero_since = 0.0  # [s] since when the bound is 0 (inf: not 0)
        self._last_time: float | None = None

    @property
    def progress(self) -> float:
        """Arc length reached [m]."""
        return self._pursuit.progress

    @property
    def lap(self) -> int:
        """Laps completed."""
        return int((self.progress + 1e-6) // self.lap_length)

    def jump_refused(self, reason: str) -> None:
        """The planner refused a jump asked for: the obstacle cannot be cleared, so the
        robot stops (the command is zero from now on) and says ``reason``."""
        self.stopped = reason

    def step(self, t: float, x: float, y: float, heading: float, speed: float
             ) -> FollowerStep:
        """The command at sim time ``t`` [s] for the odometry's pose (x, y [m], heading
        [rad]) and forward speed [m/s]."""
        command = self._pursuit.step(x, y, heading, speed)
        self.done = self.done or command.goal_reached
        halt = self.done or self.stopped is not None
        v, w = (0.0, 0.0) if halt else (command.forward_speed, command.yaw_rate)
        if in_straight(self.passes, self.progress, self.marks):
            w = 0.0
        straight = self._track_yaw(t, w)
        jump, distance, depth = None, 0.0, 0.0
        margin = self.marks.position_margin
        pending = None if halt else due(self.passes, self.jumps_asked, self.progress,
                                        self.marks)
        if pending is not None:
            distance = max(pending.s - self.progress - margin, 0.0)
            depth = pending.obstacle_depth + 2.0 * margin
            if straight:
                jump = pending
                self.jumps_asked += 1
            elif distance < self.marks.last_call_distance:
                self.stopped = (f"still turning {distance:.2f} m before the jump at s = "
                                f"{pending.s:.2f} m (the planner's yaw rate may be up to "
                                f"{self._yaw_bound:.3f} rad/s): stopped")
                v, w = 0.0, 0.0
        return FollowerStep(v, w, jump, distance, depth, command.projection, self.progress,
                            self.done, self.stopped)

    def _track_yaw(self, t: float, w: float) -> bool:
        """Updates the bound on the planner's yaw-rate reference after asking ``w`` at
        ``t``; True if it has surely been 0 for ``settle_margin`` (a timed jump needs a
        straight approach). The reference ramps towards what is asked at most at
        ``yaw_acceleration``, so |reference| <= max(|w|, the last bound - a dt)."""
        dt = max(t - self._last_time, 0.0) if self._last_time is not None else 0.0
        self._last_time = t
        self._yaw_bound = max(abs(w), self._yaw_bound - self.marks.yaw_acceleration * dt)
        if self._yaw_bound > 0.0 or w != 0.0:
            self._yaw_zero_since = math.inf
            return False
        if math.isinf(self._yaw_zero_since):
            # it reached 0 within the last step: at the earliest, the bound's own end
            self._yaw_zero_since = t
        return t - self._yaw_zero_since >= self.marks.settle_margin
