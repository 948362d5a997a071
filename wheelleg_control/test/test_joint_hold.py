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


def test_session_holds_the_first_state_and_skips_an_incomplete_one():
    """The first state's angles are held (said once); a state without every joint gets no
    command and an error line; joints are picked by name."""
    from wheelleg_common.levels import ERROR

    from wheelleg_control.joint_hold import JointHoldSession

    session = JointHoldSession(JointHoldConfig(kp=10.0, kd=0.0, wheel_kd=0.0))
    names = list(reversed(JOINT_NAMES))
    first = session.answer(names, [0.5] * 6, [0.0] * 6)
    assert first.text == "holding joints at [0.5, 0.5, 0.5, 0.5, 0.5, 0.5] rad"
    assert first.torques.tolist() == [0.0] * 6
    position = [0.4] * 6
    position[names.index("left_hip")] = 0.3
    later = session.answer(names, position, [0.0] * 6)
    assert later.text == "" and later.torques[JOINT_NAMES.index("left_hip")] == pytest.approx(2.0)
    missing = session.answer(names[:5], [0.5] * 5, [0.0] * 5)
    assert missing.torques is None and missing.level == ERROR
    assert missing.text.startswith("joint_states lacks one of")
