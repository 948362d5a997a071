"""Closed loop: simulator + planner + estimator + whole-body controller in one process
(in_process_loop.py). Each run is played once per test session (shared_runs.py) and
shared by the tests that need it; the printed numbers are the measured ones quoted in the docstrings."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wheelleg_description.robot_model import RobotModel
from wheelleg_common.reference import Phase
from wheelleg_common.scenario import Scenario
from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig, load_scenario
from wheelleg_description.files import urdf_path
from shared_runs import shared


H0 = 0.85  # stand height [m]
FLIGHT = int(Phase.FLIGHT)


def _controller(lean: bool = True, flywheel: bool = True):
    base = LoopConfig.from_files()
    c = base.controller
    c = dataclasses.replace(c, lean=dataclasses.replace(c.lean, enabled=lean),
                            flight=dataclasses.replace(c.flight, flywheel=flywheel))
    return dataclasses.replace(base, controller=c)


RUNS = {
    "stand": (Scenario(5.0, (), (), (), ()), {}),
    "ramp": (Scenario(6.0, (0.0,), (2.0,), (), ()), {}),
    "ramp_lean_off": (Scenario(6.0, (0.0,), (2.0,), (), ()), {"lean": False}),
    "jump035": (Scenario(6.4, (0.0,), (2.0,), (3.35,), (0.35,)), {}),
    "jump035_flywheel_off": (Scenario(4.5, (0.0,), (2.0,), (3.35,), (0.35,)),
                             {"flywheel": False}),
    "default": (None, {}),
    "default_lean_off": (None, {"lean": False}),
}
_cache: dict[str, tuple[dict[str, np.ndarray], list]] = {}


def _play(name: str):
    scenario, changes = RUNS[name]
    loop = InProcessLoop(_controller(**changes))
    try:
        trace = loop.run(scenario if scenario is not None else load_scenario())
    finally:
        loop.close()
    return trace.arrays(), trace.events


def run(name: str):
    """(arrays, events) of run ``name``, played once per session (shared_runs)."""
    if name not in _cache:
        _cache[name] = shared(f"test_closed_loop {name}", lambda: _play(name))
    return _cache[name]


def phase_time(events, phase: str, nth: int = 0) -> float:
    return [t for t, kind, text in events if kind == "phase" and text == phase][nth]


def test_balances_standing():
    """5 s standing still: torso height within 1 cm of 0.85 m, |pitch| < 0.02 rad, drift
    |x| < 0.05 m (measured: 1.4e-5 m, 2.0e-5 rad, 2.5e-5 m), no QP failure."""
    a, _ = run("stand")
    dz, pitch, drift = (np.max(np.abs(a["z"] - H0)), np.max(np.abs(a["pitch"])),
                        np.max(np.abs(a["x"])))
    print(f"standing: max |z - 0.85| {dz:.2e} m, max |pitch| {pitch:.2e} rad, "
          f"max |x| {drift:.2e} m")
    assert dz < 0.01 and pitch < 0.02 and drift < 0.05
    assert np.all(a["qp_ok"])


def _ramp_errors(a):
    t, err = a["t"], a["speed"] - a["ref_speed"]
    ramp = t < 3.0  # the planner ramps 0 -> 2 m/s in 3 s
    steady = t >= 4.0
    return np.max(np.abs(err[ramp])), t[ramp][np.argmax(np.abs(err[ramp]))], \
        np.max(np.abs(a["speed"][steady] - 2.0))


def test_tracks_speed_ramp():
    """0 -> 2 m/s (planner ramp, 0.8 m/s^2, 3 s): from 1 s after the ramp on, |v - 2| < 0.02 m/s
    (measured 5e-4); during the ramp the torso lags the reference by less than the paper's
    0.06 m/s (measured 0.048 m/s at t = 0.56 s with k_s lambda = 500 N per m/s); torso height
    within 3 mm (measured 2.0 mm), |pitch| < 0.015 rad (measured 0.0101)."""
    a, _ = run("ramp")
    during, when, steady = _ramp_errors(a)
    print(f"ramp: max |v - v_ref| during the ramp {during:.4f} m/s at t = {when:.3f} s; "
          f"after t = 4 s max |v - 2| {steady:.2e} m/s; max |z - 0.85| "
          f"{np.max(np.abs(a['z'] - H0)):.4f} m; max |pitch| {np.max(np.abs(a['pitch'])):.4f}")
    assert steady < 0.02
    assert during < 0.06
    assert np.max(np.abs(a["z"] - H0)) < 0.003
    assert np.max(np.abs(a["pitch"])) < 0.015
    assert np.all(a["qp_ok"])


def _flight_pitch(a):
    in_flight = a["mode"] == FLIGHT
    return in_flight, np.max(np.abs(a["pitch"][in_flight]))


def test_jump_lands_and_recovers():
    """One 0.35 m jump at 2 m/s (takeoff 3.35 s): the torso never drops below 0.5 m (measured
    min 0.665 m), the wheels clear > 0.25 m (measured 0.318 m: lowest axle 0.468 m - R), and
    from 1.5 s after the planner's stance phase (4.347 s) on the torso is back at 0.85 +- 0.01 m
    and 2 +- 0.05 m/s (measured from 0.5 s after: 3.6e-4 m, 8.4e-3 m/s). The estimator sees the
    wheels off the ground for most of the planned flight, and no QP solve fails."""
    a, events = run("jump035")
    t = a["t"]
    stance = phase_time(events, "stance")
    after = t >= stance + 1.5
    axle_z = a["axle_z_min"] if "axle_z_min" in a else a["wheel_bottom"]  # lowest axle [m]
    clearance = np.max(axle_z) - 0.15
    print(f"jump 0.35 m: min z {np.min(a['z']):.3f} m, wheel clearance {clearance:.3f} m, "
          f"stance at {stance:.3f} s; from +1.5 s: max |z - 0.85| "
          f"{np.max(np.abs(a['z'][after] - H0)):.2e} m, max |v - 2| "
          f"{np.max(np.abs(a['speed'][after] - 2.0)):.2e} m/s")
    assert np.min(a["z"]) > 0.5
    assert clearance > 0.25
    assert t[-1] > stance + 1.8
    assert np.max(np.abs(a["z"][after] - H0)) < 0.01
    assert np.max(np.abs(a["speed"][after] - 2.0)) < 0.05
    planned_flight = a["ref_phase"] == FLIGHT
    airborne = ~np.any(a["est_contact"], axis=1)
    assert np.mean(airborne[planned_flight]) > 0.8
    assert np.all(a["qp_ok"])


def test_flywheel_bounds_flight_pitch():
    """Eq. 19 on (tau_w = -N_y in flight): |pitch| < 0.15 rad while in flight mode (measured
    0.074 rad); with the flywheel off (tau_w = 0, paper Fig. 12) the pitch exceeds it
    (measured 0.316 rad, growing through the flight)."""
    on, _ = run("jump035")
    off, _ = run("jump035_flywheel_off")
    in_flight_on, pitch_on = _flight_pitch(on)
    in_flight_off, pitch_off = _flight_pitch(off)
    p = off["pitch"][in_flight_off]
    print(f"flight |pitch| max: flywheel on {pitch_on:.3f} rad, off {pitch_off:.3f} rad "
          f"(off: {p[0]:+.3f} at liftoff -> {p[-1]:+.3f} at touchdown)")
    assert in_flight_on.sum() > 150 and in_flight_off.sum() > 150  # > 0.3 s at 500 Hz
    assert pitch_on < 0.15
    assert pitch_off > 0.15
    assert p[-1] - p[0] > 0.2  # one-way drift, as the paper's Fig. 12


def _lean_oscillation(a, start=4.5):
    """Peak-to-peak lean [m] after ``start`` and its frequency [Hz] from zero crossings."""
    t = a["t"]
    keep = t >= start
    lean = a["lean"][keep] - np.mean(a["lean"][keep])
    crossings = np.count_nonzero(np.diff(np.signbit(lean)))
    return np.ptp(lean), crossings / 2.0 / (t[keep][-1] - t[keep][0])


def test_lean_balance_off_while_driving():
    """The paper's structure alone (lean.enabled false) while driving 0 -> 2 m/s: it stays up
    and still tracks the speed (|v - 2| < 0.02 m/s after 4 s, measured 2.7e-4), but the lean
    (whole CoM ahead of the axles) keeps ringing at ~2.7 Hz, lightly damped (it decays over
    ~10 s): peak-to-peak after 4.5 s measured 2.46 mm with the term off against 0.03 mm with it
    on (asserted: > 1 mm and > 10x). Not the +-7 cm limit cycle lean_balance.py's docstring
    describes."""
    on, _ = run("ramp")
    off, _ = run("ramp_lean_off")
    ptp_on, _ = _lean_oscillation(on)
    ptp_off, freq_off = _lean_oscillation(off)
    steady = off["t"] >= 4.0
    print(f"lean p-p after 4.5 s: on {ptp_on * 1e3:.3f} mm, off {ptp_off * 1e3:.3f} mm at "
          f"{freq_off:.2f} Hz; lean off: max |v - 2| after 4 s "
          f"{np.max(np.abs(off['speed'][steady] - 2.0)):.2e} m/s, max |pitch| "
          f"{np.max(np.abs(off['pitch'])):.4f} rad, min z {np.min(off['z']):.4f} m")
    assert np.min(off["z"]) > 0.84
    assert np.max(np.abs(off["speed"][steady] - 2.0)) < 0.02
    assert ptp_off > 1e-3
    assert ptp_off > 10.0 * ptp_on
    assert 2.0 < freq_off < 4.0


def test_lean_balance_off_falls_in_the_default_jumps():
    """The default scenario (2 m/s, two 0.45 m jumps) with lean.enabled false: the robot falls
    (torso below 0.5 m; measured 0.137 m, after the second jump) while with the term on it
    never drops below 0.6 m (measured 0.638 m, in the landing buffers) and ends at 0.85 m,
    2 m/s. After the first landing (4-5 s) the lean swings 0.253 m peak-to-peak with the term
    off against 0.064 m with it on (asserted: > 2x)."""
    on, _ = run("default")
    off, _ = run("default_lean_off")
    t = off["t"]
    fallen = t[off["z"] < 0.5]
    print(f"default scenario: lean on min z {np.min(on['z']):.3f} m, final z {on['z'][-1]:.3f} m,"
          f" final v {on['speed'][-1]:.3f} m/s; lean off min z {np.min(off['z']):.3f} m, below"
          f" 0.5 m from t = {fallen[0] if fallen.size else float('nan'):.2f} s; lean range"
          f" 4-5 s: on {np.ptp(on['lean'][(t >= 4) & (t < 5)]):.3f} m, off"
          f" {np.ptp(off['lean'][(t >= 4) & (t < 5)]):.3f} m")
    assert np.min(on["z"]) > 0.6
    assert abs(on["z"][-1] - H0) < 0.01 and abs(on["speed"][-1] - 2.0) < 0.05
    assert np.min(off["z"]) < 0.5
    window = (t >= 4.0) & (t < 5.0)
    assert np.ptp(off["lean"][window]) > 2.0 * np.ptp(on["lean"][window])


@pytest.mark.parametrize("name", list(RUNS))
def test_torques_within_urdf_limits(name):
    """No commanded torque ever exceeds the URDF effort limits (hip 250, knee 400, wheel
    60 N m), and the simulator applies exactly the commanded torques."""
    a, _ = run(name)
    limits = np.asarray(RobotModel.from_urdf(urdf_path().read_text()).effort_limits)
    assert np.all(np.abs(a["torques"]) <= limits + 1e-9)
    np.testing.assert_allclose(a["applied"][1:], a["torques"][:-1], atol=1e-12)


def test_default_scenario_peak_torques():
    """The 0.45 m default scenario (9 s): peak |torque| per joint (measured hip 126.2, knee
    400.0, wheel 60.0 N m: the knees reach their limit for 24 ms at the first landing's
    buffer, the wheels for 2-4 ms at the touchdowns). The knee peak stays at the limit, not
    above; the hips keep a margin of > 100 N m; saturated ticks < 1 % (measured 0.33 %)."""
    a, _ = run("default")
    peak = np.max(np.abs(a["torques"]), axis=0)
    names = ("left_hip", "left_knee", "left_wheel", "right_hip", "right_knee", "right_wheel")
    print("default peak |torque| [N m]: "
          + ", ".join(f"{n} {p:.1f}" for n, p in zip(names, peak))
          + f"; saturated ticks {100 * np.mean(a['saturated']):.2f} %")
    assert peak[0] < 150.0 and peak[3] < 150.0
    assert peak[1] <= 400.0 and peak[4] <= 400.0
    assert peak[2] <= 60.0 and peak[5] <= 60.0
    assert np.mean(a["saturated"]) < 0.01
    assert np.all(a["qp_ok"])


def test_obstacle_timed_jump_clears_a_box():
    """Driving at 2 m/s toward a 0.30 m high, 0.10 m deep box 7.5 m ahead, a jump command
    with the distance (H_pt = 0.35 m: the box plus a 5 cm margin) is timed by the planner
    (takeoff ~1.4 s later); the robot then passes over the box without touching it and
    drives on upright: the whole chain planner timing -> controller -> physics."""
    import pybullet as pb

    from wheelleg_common.scenario import Scenario
    from wheelleg_eval.in_process_loop import InProcessLoop, LoopConfig
    from wheelleg_planner.planner import JumpRequest

    box_x, depth = 7.5, 0.10
    cfg = LoopConfig.from_files()
    cfg = dataclasses.replace(cfg, sim=dataclasses.replace(
        cfg.sim, obstacle_x=(box_x,), obstacle_depth=(depth,), obstacle_width=(1.0,),
        obstacle_height=(0.30,)))
    loop = InProcessLoop(cfg)
    decisions, touches = [], []

    def on_tick(state, reference, out):
        if not decisions and state.time >= 3.5:
            wheel_x = float(np.mean(state.wheel_centers[:, 0]))
            decisions.append(loop.planner.request_jump(
                JumpRequest(0.35, True, box_x - wheel_x, depth), state.time))
        if pb.getContactPoints(bodyA=loop.world.robot_id, bodyB=loop.world.obstacle_ids[0],
                               physicsClientId=loop.world.client_id):
            touches.append(state.time)

    try:
        a = loop.run(Scenario(7.0, (0.0,), (2.0,)), on_tick=on_tick).arrays()
    finally:
        loop.close()
    assert decisions and decisions[0].accepted, decisions[0].reason
    print(f"obstacle jump: {decisions[0].reason}; box contacts {len(touches)}; "
          f"final x {a['x'][-1]:.2f} m, min z {a['z'].min():.3f} m")
    assert not touches, f"the robot touched the box at t = {touches[:3]}"
    assert a["x"][-1] > box_x + 2.0, "drove on past the box"
    assert np.all(a["z"] > 0.5) and abs(a["z"][-1] - H0) < 0.01


def test_landings_keep_the_wheels_loaded():
    """In the default scenario each wheel keeps >= 30 % of its static load through the
    second after each touchdown (the buffer ends at the planner's grip limit, z'' = -8.0
    m/s^2; a single buffer cubic would end at -14.1 and leave 29 of 250 N). Measured:
    81.7 N of 248.9 N (33 %). Ground-truth contact forces; the touchdown tick itself (the
    wheel just touching) is left out."""
    a, events = run("default")
    t, force = a["t"], a["contact_force"]
    static = float(np.mean(force[(t > 0.2) & (t < 0.5)]))
    for nth in range(2):
        touchdown = phase_time(events, "buffer", nth)
        window = (t >= touchdown + 0.01) & (t < touchdown + 1.0)
        lowest = float(force[window].min())
        print(f"landing {nth + 1}: lowest wheel load {lowest:.1f} N of {static:.1f} N static")
        assert lowest >= 0.3 * static
