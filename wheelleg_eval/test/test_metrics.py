"""Tests of the run metrics (wheelleg_eval/metrics.py): what a fallen run reports."""

from __future__ import annotations

import numpy as np
import pytest

from wheelleg_common.joints import JOINT_NAMES
from wheelleg_common.reference import Phase
from wheelleg_eval.metrics import FALL_HEIGHT, RunSeries, compute_metrics, format_table


def _series(n: int = 1000, dt: float = 0.002) -> RunSeries:
    """A robot standing at 0.85 m at 1 m/s (reference too), no jump."""
    t = np.arange(n) * dt
    return RunSeries(
        t=t, z=np.full(n, 0.85), speed=np.full(n, 1.0), pitch=np.zeros(n),
        ref_phase=np.full(n, int(Phase.STANCE)), ref_height=np.full(n, 0.85),
        ref_speed=np.full(n, 1.0), mode=np.full(n, int(Phase.STANCE)),
        wheel_bottom=np.zeros(n), efforts=np.zeros((n, len(JOINT_NAMES))),
        fz=np.full(n, 392.4), qp_time=np.full(n, 40e-6), qp_ok=np.ones(n, dtype=bool))


def test_a_fallen_run_says_when_and_is_scored_up_to_the_fall():
    """The torso drops below FALL_HEIGHT at t = 1.2 s and the robot then tumbles (speed
    error 5 m/s, F_z -1e5 N, a "flight" 9.9 m high): the metrics say fell at 1.2 s and
    none of the tumbling shows in them; the table's first row names the time."""
    s = _series()
    fall = 600  # t = 1.2 s
    z = s.z.copy()
    z[fall:] = FALL_HEIGHT - 0.2
    speed, fz, mode, wheel = s.speed.copy(), s.fz.copy(), s.mode.copy(), s.wheel_bottom.copy()
    speed[fall:] += 5.0
    fz[fall:] = -1e5
    mode[fall + 50:fall + 100] = int(Phase.FLIGHT)
    wheel[fall + 50:fall + 100] = 9.9
    fallen = RunSeries(**{**s.__dict__, "z": z, "speed": speed, "fz": fz, "mode": mode,
                          "wheel_bottom": wheel})
    m = compute_metrics(fallen, [], np.full(len(JOINT_NAMES), 100.0))
    assert m.fell and m.fall_time == fallen.t[fall]
    assert m.speed_error_stance < 1e-9, "the tumbling's speed is not scored"
    assert m.jump_clearance == [], "the tumbling's 'flight' is not scored"
    assert m.fz_stance_range == [392.4, 392.4]
    assert "yes, at t = 1.20 s" in format_table(m).splitlines()[2]


def test_a_run_that_stands_did_not_fall():
    """The same run without the drop: fell no, no fall time, everything scored."""
    m = compute_metrics(_series(), [], np.full(len(JOINT_NAMES), 100.0))
    assert not m.fell and m.fall_time is None
    assert format_table(m).splitlines()[2].split()[1] == "no"


def test_flight_speed_error_is_against_the_speed_at_liftoff():
    """The paper's flight figure compares the torso's speed with the desired speed held
    for the jump: here 2 m/s before liftoff, the torso at 1.9 m/s in flight while the
    (whole-body) reference says 1.85: 0.10 m/s against liftoff, 0.05 against the model."""
    s = _series()
    mode = np.zeros(len(s.t), dtype=int)
    mode[400:600] = int(Phase.FLIGHT)
    ref_speed = np.full(len(s.t), 2.0)
    ref_speed[400:600] = 1.85
    speed = np.full(len(s.t), 2.0)
    speed[400:600] = 1.9
    m = compute_metrics(RunSeries(**{**s.__dict__, "mode": mode, "ref_speed": ref_speed,
                                     "speed": speed}), [], np.ones(6))
    assert m.speed_error_flight == pytest.approx(0.10)
    assert m.speed_error_flight_model == pytest.approx(0.05)
