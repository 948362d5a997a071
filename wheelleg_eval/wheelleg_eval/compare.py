"""Compare two runs of the same scenario (e.g. a recorded session and its re-simulation):
ground-truth torso trajectory and joint torques at the sim-time stamps both bags have.
No rclpy."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wheelleg_eval import series
from wheelleg_bag.reader import Bag, BagError

ODOM_COLUMNS = ("x", "y", "z", "roll", "pitch", "yaw", "forward_speed")


@dataclass(frozen=True)
class Comparison:
    """Largest absolute differences over the common stamps: positions [m], angles [rad],
    speed [m/s], torques [N m]."""

    common_steps: int
    only_in_a: int
    only_in_b: int
    max_abs: dict[str, float]

    def format(self) -> str:
        """A small table, one quantity per line."""
        lines = [f"common stamps: {self.common_steps} (only in A: {self.only_in_a}, "
                 f"only in B: {self.only_in_b})"]
        lines += [f"  max |A - B| {name:<22} {value:.6g}" for name, value in self.max_abs.items()]
        return "\n".join(lines)


def compare_runs(a: Path, b: Path, ns_a: str | None = None, ns_b: str | None = None
                 ) -> Comparison:
    """Differences of ground_truth/odom and joint_states effort between the robot in
    namespace ``ns_a`` of bag a and the one in ``ns_b`` of bag b (None: the bag's only
    robot; a and b may be one bag of two robots)."""
    with Bag(a) as bag_a, Bag(b) as bag_b:
        odom_a, odom_b = series.odometry(bag_a, ns_a), series.odometry(bag_b, ns_b)
        joints_a, joints_b = series.joint_states(bag_a, ns_a), series.joint_states(bag_b, ns_b)
    if odom_a is None or odom_b is None:
        raise BagError(f"both bags need {series.ODOM} to be compared")
    ia, ib = _common(odom_a.t, odom_b.t)
    max_abs = {name: _max_diff(odom_a[name][ia], odom_b[name][ib]) for name in ODOM_COLUMNS}
    if joints_a is not None and joints_b is not None:
        ja, jb = _common(joints_a.t, joints_b.t)
        for name in sorted(set(joints_a.columns) & set(joints_b.columns)):
            if name.endswith(".effort"):
                max_abs[name] = _max_diff(joints_a[name][ja], joints_b[name][jb])
    return Comparison(len(ia), len(odom_a.t) - len(ia), len(odom_b.t) - len(ib), max_abs)


def _common(ta: np.ndarray, tb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the stamps both series have (first occurrence of each stamp) [ns]."""
    ka, kb = np.round(ta * 1e9).astype(np.int64), np.round(tb * 1e9).astype(np.int64)
    _, ia, ib = np.intersect1d(ka, kb, assume_unique=False, return_indices=True)
    return ia, ib


def _max_diff(x: np.ndarray, y: np.ndarray) -> float:
    return float(np.max(np.abs(x - y))) if len(x) else float("nan")
