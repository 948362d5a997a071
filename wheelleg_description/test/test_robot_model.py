"""wheelleg_description.robot_model.RobotModel.wheel_clearance: the lower wheel's lowest
point above flat ground, from the torso estimate and the joint positions in JOINT_NAMES
order (what wbc/status carries and the jump action measures the apex with)."""

from __future__ import annotations

import numpy as np
import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_description.files import urdf_path
from wheelleg_description.robot_model import RobotModel


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel.from_urdf(urdf_path().read_text())


def joints(**angles: float) -> np.ndarray:
    """Joint positions [rad] in JOINT_NAMES order (0 unless named; wheels spun)."""
    q = np.array([angles.get(name, 0.0) for name in JOINT_NAMES])
    q[JOINT_NAMES.index("left_wheel")] = 3.0  # a wheel's angle changes no height
    q[JOINT_NAMES.index("right_wheel")] = -2.0
    return q


def test_standing_with_straight_legs_is_on_the_ground(robot) -> None:
    """Legs straight below the hips at the height that puts the wheels on the ground:
    clearance 0; 0.3 m higher: 0.3 m."""
    stand = robot.torso_height_for_leg_length(robot.leg_length)
    assert robot.wheel_clearance(stand, 0.0, 0.0, joints()) == pytest.approx(0.0, abs=1e-12)
    assert robot.wheel_clearance(stand + 0.3, 0.0, 0.0, joints()) == pytest.approx(0.3, abs=1e-12)


@pytest.mark.parametrize("side", ["left", "right"])
def test_the_lower_wheel_counts(robot, side) -> None:
    """One leg folded (its wheel higher), the other straight: the straight leg's wheel
    is the clearance, whichever side it is on; roll and pitch go through
    wheel_bottom_height of each side."""
    q = joints(**{f"{side}_hip": 0.8, f"{side}_knee": -1.4})
    height, roll, pitch = 1.2, 0.05, -0.1
    heights = [robot.wheel_bottom_height(height, roll, pitch, q[JOINT_NAMES.index(f"{s}_hip")],
                                         q[JOINT_NAMES.index(f"{s}_knee")], i)
               for i, s in enumerate(("left", "right"))]
    folded = ("left", "right").index(side)
    assert heights[folded] > heights[1 - folded]
    assert robot.wheel_clearance(height, roll, pitch, q) == min(heights)
