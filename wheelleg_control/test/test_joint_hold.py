"""The joint-hold bring-up controller (no DDS)."""

import numpy as np
import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.settings import load_node_config
from wheelleg_control.joint_hold import JointHold, JointHoldConfig


def test_pd_on_legs_damping_on_wheels():
    """Hips/knees get kp*(q_ref - q) - kd*dq; wheels only -wheel_kd*dq."""
    hold = JointHold(JointHoldConfig(kp=10.0, kd=2.0, wheel_kd=0.5), q_ref=np.ones(6))
    tau = hold.torques(np.zeros(6), np.full(6, 2.0))
    for i, name in enumerate(JOINT_NAMES):
        expected = -1.0 if name.endswith("wheel") else 10.0 - 4.0
        assert tau[i] == pytest.approx(expected)


def test_config_file_loads():
    """config/joint_hold.yaml holds exactly the JointHoldConfig parameters."""
    config = load_node_config(JointHoldConfig, "joint_hold")
    assert config.kp > 0 and config.kd > 0
