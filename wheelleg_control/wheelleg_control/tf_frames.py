"""The transforms of the controller's /tf and /tf_static, from its estimate (no rclpy).

What robot_state_publisher computes from joint_states, plus REP-105's ``odom ->
base_link`` from the robot's own estimate (never the simulator's ground truth): for /tf,
odom -> base_link (the pose of robot_odometry.py, which the odom topic carries too: x, y
and heading dead-reckoned, z the estimated torso height, roll and pitch estimated) and
each moving joint's parent link -> child link;
for /tf_static the fixed joints' (base_link -> imu_link). Transforms from
wheelleg_description.tf_tree; the node puts them on tf2_msgs/TFMessage.

Every control tick goes to :meth:`TfFrames.update`; on the first tick at or after each
multiple of 1 / tf_rate of sim time it returns the transforms for that tick's pose (else
None at once: ~1 us of the tick).
"""

from __future__ import annotations

import math
from typing import Sequence

from wheelleg_control.robot_odometry import Pose
from wheelleg_control.tick_schedule import TickSchedule
from wheelleg_description.tf_tree import TfTree, Transform


class TfFrames:
    """The /tf and /tf_static transforms of one robot.

    tree: the URDF's transforms (with the frame prefix); odom_frame: REP-105's odom
    frame name, unprefixed; rate: /tf rate [Hz of sim time], > 0; joint_names: the
    order of the joint positions given to :meth:`update` (every moving joint of the
    tree must be among them: ValueError otherwise).
    """

    def __init__(self, tree: TfTree, odom_frame: str, rate: float,
                 joint_names: Sequence[str]) -> None:
        if not rate > 0.0:
            raise ValueError(f"tf_rate must be > 0 Hz, got {rate}")
        missing = [name for name in tree.moving_joints if name not in joint_names]
        if missing:
            raise ValueError(f"URDF joints {missing} are not in the joint states "
                             f"{list(joint_names)}")
        self.tree = tree
        self.odom_frame = odom_frame
        self.rate = rate
        self.schedule = TickSchedule(rate)
        self.joint_names = tuple(joint_names)

    def reset(self) -> None:
        """A new timeline (a restarted simulator): the schedule starts again."""
        self.schedule.reset()

    def static_transforms(self) -> list[Transform]:
        """/tf_static: the fixed joints' transforms (tf2 reads them at any time)."""
        return self.tree.fixed_transforms()

    def update(self, pose: Pose, positions: Sequence[float],
               stamp_ns: int) -> list[Transform] | None:
        """The /tf transforms of this tick if one is due (odom -> base_link first at
        ``pose`` = (x, y, z [m], roll, pitch, yaw [rad]), then the moving joints';
        positions [rad] in ``joint_names`` order), else None. ValueError (nothing to
        send) for a non-finite pose or joint position."""
        if not self.schedule.due(stamp_ns):
            return None
        if not all(map(math.isfinite, pose)):  # tf2 would drop it: none, and say why
            raise ValueError("non-finite estimate (x, y, height, roll, pitch, yaw) = "
                             f"{pose}: no /tf at {stamp_ns * 1e-9:.3f} s")
        odom = self.tree.odom_transform(self.odom_frame, pose[:3], *pose[3:])
        return [odom] + self.tree.moving_transforms(dict(zip(self.joint_names, positions)))

    def describe(self, static: list[Transform]) -> str:
        """The log line of what /tf and /tf_static carry."""
        tree = self.tree
        names = [t.child for t in static]
        return (f"/tf: {tree.frame(self.odom_frame)} -> {tree.frame(tree.root_link)} "
                f"(estimate) and {len(tree.moving_joints)} joints' links at {self.rate:g} Hz "
                f"of sim time; /tf_static: {', '.join(names) or 'none'}")
