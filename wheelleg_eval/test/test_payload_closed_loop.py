"""A payload the controller is not told of, in the in-process loop: the controller's
estimate settles on it from the stance wheel loads, and the planner plans the jumps with
it (its knee-torque rule lowers the highest flyable jump; what it accepts is flown)."""

import numpy as np
import pytest

from wheelleg_common.scenario import Scenario
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig


@pytest.mark.slow
def test_a_25_percent_payload_is_estimated_and_the_jump_planned_with_it_reaches_its_height():
    """+10 kg (25 % of the torso) from t = 0, 5 cm ahead of the torso's CoM: at 3 s of
    standing the estimate is within 2 % of it; the planner then refuses a 0.45 m jump
    (its knee-torque rule, with the estimated mass) and flies its highest flyable one
    with the wheels >= 97 % of it above the ground (measured: 0.403 m asked, 0.404 m)."""
    config = LoopConfig.from_files()
    loop = InProcessLoop(config)
    loop.world.set_payload(10.0, np.array([0.05, 0.0, 0.0]))
    estimates: list[float] = []
    loop.run(Scenario(3.0, (), ()), lambda s, r, out: estimates.append(out.payload_mass))
    try:
        assert estimates[-1] == pytest.approx(10.0, rel=0.02)
        assert loop.planner.payload == pytest.approx(10.0, abs=0.21)
        from wheelleg_planner.planner import JumpRequest
        refused = loop.planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, 0.45), 3.0)
        assert not refused.accepted and "knee" in refused.reason
        height = loop.planner.highest_flyable()
        assert 0.35 < height < 0.45
        lowest: list[float] = []
        loop.planner.request_jump(JumpRequest(0.0, False, 0.0, 0.0, height), 3.0)
        # the world goes on from where the first run left it (run() starts at its tick 0:
        # the planner's clock is given by the samples, so step it by hand)
        r = loop.robot.wheel_radius
        t = 3.0
        from wheelleg_eval.in_process_loop import measurements
        for _ in range(round(1.5 * config.control_rate)):
            state = loop.world.state()
            loop.planner.sample(t)
            out = loop.controller.update(measurements(state, t), loop.planner.reference.sample(t))
            loop.world.apply_torques(out.torques)
            loop.world.step(loop.steps_per_tick)
            lowest.append(float(np.min(state.wheel_centers[:, 2])) - r)
            t += 1.0 / config.control_rate
        assert max(lowest) >= 0.97 * height, (max(lowest), height)
        assert state.base_position[2] > 0.7, "the robot is up after the landing"
    finally:
        loop.close()
