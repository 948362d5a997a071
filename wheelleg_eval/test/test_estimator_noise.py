"""The whole loop with real sensors and on slippery ground (in-process, paper scenario:
0 -> 2 m/s, two 0.45 m jumps, 9 s): the estimator's filters against the simulator's
ground truth. Each run is played once per test session and shared (shared_runs.py)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig, load_scenario
from wheelleg_eval.metrics import compute_metrics, series_from_trace
from shared_runs import shared


SEEDS = range(5)
_cache: dict[tuple, dict] = {}


def run(model: str = "ideal", seed: int = 0, friction: float | None = None) -> dict:
    """The paper scenario with the IMU ``model``, noise ``seed`` and ground ``friction``:
    metrics and per-tick (estimate, truth) of slip and speed; played once per test
    session (shared_runs)."""
    key = (model, seed, friction)
    if key not in _cache:
        _cache[key] = shared(f"test_estimator_noise {key}", lambda: _play(*key))
    return _cache[key]


def _play(model: str, seed: int, friction: float | None) -> dict:
    base = LoopConfig.from_files()
    sim = dataclasses.replace(base.sim, imu_noise_model=model, noise_seed=seed,
                              **({} if friction is None else {"ground_friction": friction}))
    loop = InProcessLoop(dataclasses.replace(base, sim=sim))
    rows = []
    scenario = load_scenario()
    try:
        trace = loop.run(scenario, on_tick=lambda s, ref, out: rows.append((
            out.estimate.slip, out.estimate.slip_speed.copy(), out.estimate.contact,
            s.wheel_slip.copy(), s.wheel_contact_force.copy(), out.estimate.forward_speed)))
    finally:
        loop.close()
    a = trace.arrays()
    g = loop.robot
    metrics = compute_metrics(series_from_trace(a, g.torso_mass, 9.81, g.wheel_radius),
                              list(scenario.jump_clearances), np.array(g.effort_limits))
    return dict(
        metrics=metrics, t=a["t"], pitch=a["pitch"], speed=a["speed"],
        flag=np.array([r[0] for r in rows]), slip_est=np.array([r[1] for r in rows]),
        contact=np.array([r[2] for r in rows]), slip_true=np.array([r[3] for r in rows]),
        load=np.array([r[4] for r in rows]), est_speed=np.array([r[5] for r in rows]),
        config=base.controller.estimator)


@pytest.mark.slow
def test_paper_scenario_survives_the_bmi088_imu():
    """With the BMI088 preset (config/sim.yaml: white noise, per-run turn-on biases of 1 deg/s
    and 20 mg, AHRS orientation) the paper scenario does not fall for seeds 0-4: both
    jumps clear more than 0.44 m, |pitch| stays below 0.12 rad (ideal: 0.46 m, 0.075 rad).
    Measured, seeds 0-19: no fall, 0.450-0.460 m, 0.073-0.078 rad."""
    print("| seed | fell | clearance [m] | max |pitch| [rad] |")
    for seed in SEEDS:
        r = run("bmi088", seed)
        m = r["metrics"]
        print(f"| {seed} | {'yes' if m.fell else 'no'} | "
              f"{', '.join(f'{c:.3f}' for c in m.jump_clearance)} | "
              f"{np.max(np.abs(r['pitch'])):.3f} |")
        assert not m.fell
        assert len(m.jump_clearance) == 2 and min(m.jump_clearance) > 0.44
        assert np.max(np.abs(r["pitch"])) < 0.12


def _onsets(flags: np.ndarray) -> np.ndarray:
    return np.flatnonzero(flags & ~np.concatenate(([False], flags[:-1])))


def _check_flags(r: dict) -> tuple[int, list[float]]:
    """Every slip declared follows a true slip beyond the threshold within slip_time and
    the tick before; every true slip lasting slip_time on the ground as the estimator
    sees it (at a landing its contact comes up to 2 ticks after Bullet's) is declared
    within slip_time of its start there. Returns (declared onsets, delays from the true
    slip's start [s])."""
    cfg = r["config"]
    dt = r["t"][1] - r["t"][0]
    window = int(round(cfg.slip_time / dt)) + 1
    true = (np.abs(r["slip_true"]) > cfg.slip_threshold) & (r["load"] > 0.0)
    delays, count = [], 0
    for side in (0, 1):
        flag, beyond, contact = r["flag"][:, side], true[:, side], r["contact"][:, side]
        for k in _onsets(flag):
            count += 1
            assert beyond[max(0, k - window):k + 1].any(), f"false slip at {r['t'][k]:.3f} s"
        for k in _onsets(beyond):
            seen = k + int(np.argmax(contact[k:]))  # the estimator's contact from here
            judged = beyond[seen:] & contact[seen:]
            run_length = np.argmin(judged) if not judged.all() else len(judged)
            if run_length * dt < cfg.slip_time - 1e-9:  # too short to be declared
                continue
            assert flag[seen:seen + window].any(), f"slip at {r['t'][k]:.3f} s not declared"
            delays.append((seen + np.argmax(flag[seen:]) - k) * dt)
    return count, delays


def test_no_slip_is_declared_in_the_nominal_run():
    """Friction 1, ideal sensors: the wheels slip at each touchdown for 4-6 ms only (the
    flywheel spin meeting the ground speed, up to 0.6 m/s), shorter than slip_time: no
    slip declared. With the BMI088, seeds 0-4: every slip declared is a true one (the
    lightly loaded wheel after a landing), none from the sensor noise."""
    r = run()
    assert not r["flag"].any()
    loaded = r["load"] > 0.0
    print(f"ideal: true slip beyond the threshold on "
          f"{np.sum((np.abs(r['slip_true']) > 0.1) & loaded)} loaded wheel-ticks, none declared")
    for seed in SEEDS:
        count, delays = _check_flags(run("bmi088", seed))
        print(f"bmi088 seed {seed}: {count} slips declared, all true ones")


@pytest.mark.parametrize("model", ["ideal", "bmi088"])
def test_slip_on_slippery_ground(model):
    """Ground friction 0.3: the robot does not fall; each wheel slips after every landing
    (0.5-1.5 m/s), declared 8-12 ms after the slip first exceeds 0.1 m/s (slip_time, 10
    ms, of the estimator's contact, which sees the touchdown 0-4 ms late), and only
    then; the estimated slip speed follows the true one within 0.05 m/s (ideal
    0.018, BMI088 0.034 m/s measured, its noise 4.8e-3 m/s), and
    while a wheel is declared slipping the forward speed estimate is within 0.05 m/s of
    the truth (the wheel's odometry is off by its slip speed)."""
    r = run(model, 0, friction=0.3)
    assert not r["metrics"].fell
    count, delays = _check_flags(r)
    flagged = r["flag"].any(axis=1)
    speed_error = np.max(np.abs(r["est_speed"] - r["speed"])[flagged])
    odometry_error = np.max(np.abs(r["slip_true"])[flagged])
    tracking = np.max(np.abs(r["slip_est"] - r["slip_true"])[r["contact"]])
    print(f"{model}, friction 0.3: {count} slips declared, delay after 0.1 m/s (Bullet) "
          f"{min(delays) * 1e3:.0f}-{max(delays) * 1e3:.0f} ms; slip speed error "
          f"{tracking:.3f} m/s; while slipping, speed error {speed_error:.3f} m/s "
          f"(odometry off by up to {odometry_error:.2f} m/s)")
    # slip_time after the estimator sees the touchdown (within 10 ms of Bullet's)
    assert count >= 4 and delays and max(delays) <= r["config"].slip_time + 0.01 + 1e-9
    assert tracking < 0.05
    assert speed_error < 0.05 < odometry_error
