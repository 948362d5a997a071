"""The state estimator against the simulator's ground truth in the in-process loop (the
project's configuration, sensor filters on): driving, and through a jump."""

from __future__ import annotations

import numpy as np
import pytest

from wheelleg_common.scenario import Scenario
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig



@pytest.fixture(scope="module")
def drive_trace():
    """2 s of the in-process loop, driving from rest toward 1 m/s."""
    loop = InProcessLoop(LoopConfig.from_files())
    try:
        trace = loop.run(Scenario(2.0, (0.0,), (1.0,), (), ()))
    finally:
        loop.close()
    return trace.arrays()


def test_estimate_matches_ground_truth_while_driving(drive_trace):
    """Over 2 s of driving to 1 m/s (ideal IMU, the default): |est - true| of the torso height
    < 1e-4 m, forward speed < 1e-3 m/s, pitch < 1e-3 rad (measured: 3.8e-5 m, 2.2e-4 m/s,
    5.7e-4 rad: the pitch-from-balance correction moves the IMU's exact pitch while the
    robot accelerates, its angular momentum changing; with the sensor filters off the
    pitch is the IMU's own, 1.0e-5 m, 7.4e-6 m/s and 0), and both wheels in contact."""
    a = drive_trace
    errors = {
        "height": np.max(np.abs(a["est_height"] - a["z"])),
        "speed": np.max(np.abs(a["est_speed"] - a["speed"])),
        "pitch": np.max(np.abs(a["est_pitch"] - a["pitch"])),
    }
    print(f"estimator max errors: height {errors['height']:.2e} m, speed "
          f"{errors['speed']:.2e} m/s, pitch {errors['pitch']:.2e} rad; final speed "
          f"{a['speed'][-1]:.3f} m/s")
    assert a["speed"][-1] > 0.9  # it did drive
    assert errors["height"] < 1e-4
    assert errors["speed"] < 1e-3
    assert errors["pitch"] < 1e-3
    assert np.all(a["est_contact"])


def test_wheel_load_matches_bullet_contact_force(drive_trace):
    """From the third tick on (tick 0: no step yet; tick 1: Bullet's first-step contact
    transient, 281 N vs 250 N), the estimated wheel load is within 2 N of Bullet's normal
    contact force on each wheel (measured 0.44 N, on ~250 N)."""
    error = np.max(np.abs(drive_trace["wheel_load"][2:] - drive_trace["contact_force"][2:]))
    print(f"wheel load max error vs Bullet: {error:.3f} N")
    assert error < 2.0
    assert np.all(drive_trace["contact_force"][2:] > 200.0)


@pytest.fixture(scope="module")
def jump_trace():
    """A 0.35 m jump from standing (command at 0.1 s; planned flight 0.276-0.696 s)."""
    loop = InProcessLoop(LoopConfig.from_files())
    try:
        trace = loop.run(Scenario(1.6, (), (), (0.1,), (0.35,)))
    finally:
        loop.close()
    return trace.arrays()


def _touchdowns(a):
    """(estimated, Bullet's) touchdown time [s]: first tick with a wheel in contact after
    the last tick with both wheels off."""
    t = a["t"]
    dt = t[1] - t[0]
    est_air = ~np.any(a["est_contact"], axis=1)
    true_air = np.all(a["contact_force"] == 0.0, axis=1) & (t > 0.0)
    return t[est_air][-1] + dt, t[true_air][-1] + dt


def test_estimate_through_a_jump(jump_trace):
    """Through a 0.35 m jump: in flight the height and vertical speed come from integrating the
    IMU, yet stay within 3 mm and 0.01 m/s of the truth (measured 0.5 mm, 4e-3 m/s), the
    forward speed within 0.01 m/s except in the 10 ms after touchdown and within 0.02 m/s
    then (measured 9.5e-3 m/s: the wheels slip in the ~5 kN impact, their odometry is left
    out beyond slip_threshold, the last 0.1 m/s of it is not; with all of it, 0.05 m/s for
    one tick). Both
    wheels are seen off the ground only inside the planned flight and for > 80 % of it
    (measured 0.278-0.666 s of 0.276-0.696 s); the liftoff is seen within 10 ms of Bullet's."""
    a = jump_trace
    t = a["t"]
    in_air = ~np.any(a["est_contact"], axis=1)
    planned = a["ref_phase"] == 2  # Phase.FLIGHT
    errors = {key: np.max(np.abs(a[f"est_{est}"] - a[true])[in_air])
              for key, est, true in (("height", "height", "z"), ("vz", "vz", "vz"))}
    true_air = np.all(a["contact_force"] == 0.0, axis=1) & (t > 0.0)
    touchdown = t[true_air][-1]
    impact = (t > touchdown) & (t <= touchdown + 0.01)
    speed_errors = np.abs(a["est_speed"] - a["speed"])
    speed_error = np.max(speed_errors[~impact])
    print(f"jump: in flight |height err| {errors['height']:.2e} m, |vz err| {errors['vz']:.2e} "
          f"m/s; |speed err| {speed_error:.2e} m/s; airborne (est) {t[in_air][0]:.3f}-"
          f"{t[in_air][-1]:.3f} s, Bullet {t[true_air][0]:.3f}-{t[true_air][-1]:.3f} s, planned "
          f"{t[planned][0]:.3f}-{t[planned][-1]:.3f} s")
    assert in_air.sum() > 150
    assert errors["height"] < 3e-3 and errors["vz"] < 0.01
    assert speed_error < 0.01
    assert np.max(speed_errors) < 0.02
    assert t[in_air][0] >= t[planned][0] and t[in_air][-1] <= t[planned][-1] + 0.05
    assert np.mean(in_air[planned]) > 0.8
    assert abs(t[in_air][0] - t[true_air][0]) < 0.01


def test_touchdown_detected_within_10_ms(jump_trace):
    """The estimated touchdown is within 10 ms (5 ticks) of Bullet's first wheel contact."""
    est, true = _touchdowns(jump_trace)
    print(f"touchdown: estimated {est:.3f} s, Bullet {true:.3f} s")
    assert abs(est - true) < 0.01
