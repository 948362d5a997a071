"""The controller's /tf and /tf_static messages (tf2_msgs/TFMessage), from its estimate.

What robot_state_publisher does from joint_states, plus REP-105's ``odom -> base_link``
from the robot's own estimate (never the simulator's ground truth): ``/tf`` carries
odom -> base_link (x, y dead-reckoned by wheelleg_control.odometry, z the estimated
torso height, roll, pitch, yaw estimated) and each moving joint's parent link -> child
link; ``/tf_static`` the fixed joints' (base_link -> imu_link). Transforms from
wheelleg_description.tf_tree; this module only fills the messages (the node publishes them).

Every control tick goes to :meth:`TfMessages.update`; on the first tick at or after
each multiple of 1 / tf_rate of sim time it integrates the odometry with that tick's
estimate and returns the message, stamped with the tick's state stamp (else it returns
None at once: ~1 us of the tick). Integrating at the /tf rate is as good as every tick:
in the in-process loop the odometry is off ground truth by 1.0 mm over the paper
scenario at 50 Hz, 1.2 mm at 500 Hz and at 20 Hz (80.8 / 80.7 / 80.9 mm turning).
"""

from __future__ import annotations

import math
from typing import Sequence

from geometry_msgs.msg import TransformStamped
from tf2_msgs.msg import TFMessage

from wheelleg_description.tf_tree import TfTree, Transform
from wheelleg_control.estimator import EstimatedState
from wheelleg_control.odometry import PlanarOdometry


class TfMessages:
    """The /tf and /tf_static messages of one robot.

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
        self.period_ns = round(1e9 / rate)
        self.joint_names = tuple(joint_names)
        self.odometry = PlanarOdometry()
        self._last_ns = -1  # stamp of the last /tf
        # one message filled again each time (building 7 TransformStamped costs ~60 us)
        odom = tree.odom_transform(odom_frame, (0.0, 0.0, 0.0), 0.0, 0.0, 0.0)
        links = tree.moving_transforms(dict.fromkeys(tree.moving_joints, 0.0))
        self._message = TFMessage(transforms=[_stamped(t, 0) for t in [odom] + links])

    def reset(self) -> None:
        """A new timeline (a restarted simulator): odometry from (0, 0) again."""
        self.odometry.reset()
        self._last_ns = -1

    def static_message(self, stamp_ns: int) -> TFMessage:
        """/tf_static: the fixed joints' transforms (tf2 reads them at any time)."""
        return TFMessage(transforms=[_stamped(t, stamp_ns)
                                     for t in self.tree.fixed_transforms()])

    def update(self, estimate: EstimatedState, positions: Sequence[float],
               stamp_ns: int) -> TFMessage | None:
        """The /tf message of this tick if one is due (positions [rad] in ``joint_names``
        order; the odometry integrated with this estimate), else None.
        ValueError (nothing sent) for a non-finite pose or joint position."""
        period = self.period_ns
        if self._last_ns >= 0 and stamp_ns // period == self._last_ns // period:
            return None
        self._last_ns = stamp_ns
        x, y = self.odometry.update(estimate.time, estimate.forward_speed, estimate.yaw)
        pose = (x, y, estimate.height, estimate.roll, estimate.pitch, estimate.yaw)
        if not all(map(math.isfinite, pose)):  # tf2 would drop it: none, and say why
            raise ValueError("non-finite estimate (x, y, height, roll, pitch, yaw) = "
                             f"{pose}: no /tf at {stamp_ns * 1e-9:.3f} s")
        odom = self.tree.odom_transform(self.odom_frame, pose[:3], *pose[3:])
        links = self.tree.moving_transforms(dict(zip(self.joint_names, positions)))
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        for msg, t in zip(self._message.transforms, [odom] + links):
            stamp = msg.header.stamp
            stamp.sec, stamp.nanosec = sec, nanosec
            v, r = msg.transform.translation, msg.transform.rotation
            v.x, v.y, v.z = t.translation
            r.x, r.y, r.z, r.w = t.rotation
        return self._message


def _stamped(t: Transform, stamp_ns: int) -> TransformStamped:
    msg = TransformStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg.header.frame_id, msg.child_frame_id = t.parent, t.child
    v, r = msg.transform.translation, msg.transform.rotation
    v.x, v.y, v.z = t.translation
    r.x, r.y, r.z, r.w = t.rotation
    return msg
