"""The robustness battery (wheelleg_control/robustness.py): its judging functions on
synthetic ground-truth traces, the latency proxy, the case list, and the fast subset
played in the in-process loop (a turn, a push, IMU noise, low friction, one tick of
latency, a box; ~5 s of wall time on 2 cores)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from wheelleg_common.reference import Phase
from wheelleg_common.rotations import rpy_to_quat
from wheelleg_eval import robustness as rb
from wheelleg_eval.metrics import FALL_HEIGHT, FALL_PITCH
from wheelleg_planner.planner import JumpRequest

R = 0.15  # wheel radius [m]
DT = 0.002


def _run(n: int = 1000, **changes) -> rb.Run:
    """A robot cruising along x at 1 m/s, upright at 0.85 m, reference alike."""
    t = np.arange(n) * DT
    position = np.column_stack([t, np.zeros(n), np.full(n, 0.85)])
    centers = np.zeros((n, 2, 3))
    centers[:, 0] = np.column_stack([t, np.full(n, 0.15), np.full(n, R)])
    centers[:, 1] = np.column_stack([t, np.full(n, -0.15), np.full(n, R)])
    values = dict(
        t=t, position=position, rpy=np.zeros((n, 3)),
        quaternion=np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), yaw_rate=np.zeros(n),
        speed=np.ones(n), wheel_centers=centers, box_contacts_wheel=np.zeros(n, int),
        box_contacts_other=np.zeros(n, int), ref_speed=np.ones(n), ref_yaw_rate=np.zeros(n),
        ref_height=np.full(n, 0.85), ref_phase=np.full(n, int(Phase.STANCE)),
        velocity=[(0.0, 1.0, 0.0, True, "")], jumps=[], boxes=(), wheel_radius=R,
        duration=n * DT, world_friction=1.0, controller_friction=1.0)
    values.update(changes)
    return rb.Run(**values)


def _ok(figures, name: str) -> bool | None:
    return next(f.ok for f in figures if f.name.startswith(name))


# -- judging functions ---------------------------------------------------------------------


def test_fall_is_the_metrics_definition_with_roll():
    """A fall: |pitch| or |roll| > metrics.FALL_PITCH, or z < metrics.FALL_HEIGHT; the
    first such sample's time."""
    t = np.arange(5) * 0.1
    ok = np.zeros(5)
    z = np.full(5, 0.85)
    assert rb.fall_time(t, z, ok, ok) is None
    tilted = np.array([0.0, 0.0, FALL_PITCH + 0.01, 0.0, 0.0])
    assert rb.fall_time(t, z, tilted, ok) == pytest.approx(0.2)
    assert rb.fall_time(t, z, ok, -tilted) == pytest.approx(0.2)
    low = z.copy()
    low[3:] = FALL_HEIGHT - 0.01
    assert rb.fall_time(t, low, ok, ok) == pytest.approx(0.3)


def test_axle_split_is_in_the_torso_frame():
    """Torso yawed by 90 deg (its x = world y): the right axle 3 cm further along world y
    than the left is 3 cm ahead in the torso frame, whatever their world x."""
    q = rpy_to_quat(0.0, 0.0, math.pi / 2)
    centers = np.array([[[-0.15, 0.0, R], [0.15, 0.03, R]]])
    assert rb.axle_split(centers, q[None, :])[0] == pytest.approx(0.03)
    upright = np.array([[0.0, 0.0, 0.0, 1.0]])
    assert rb.axle_split(np.array([[[0.0, 0.15, R], [-0.02, -0.15, R]]]), upright)[0] == \
        pytest.approx(-0.02)


def test_box_gap_over_the_top_at_the_edges_and_beside():
    """Over the box: axle z - R - top. Within R outside an edge: the disc's lowest point
    over the edge, axle z - sqrt(R^2 - dx^2) - top. Farther, or beside its width: NaN."""
    box = rb.Box(x0=1.0, depth=0.2, width=1.0, height=0.3)
    z = 0.3 + R + 0.05
    centers = np.array([
        [[1.1, 0.15, z], [1.1, -0.15, z]],  # over the middle: 5 cm
        [[0.91, 0.15, z], [1.29, -0.15, z]],  # 9 cm before / after the edges
        [[0.80, 0.15, z], [1.1, 0.6, z]],  # 20 cm before; beside the 1 m width
    ])
    gaps = rb.box_gaps(centers, R, box)
    assert gaps[0] == pytest.approx([0.05, 0.05])
    expected = z - math.sqrt(R ** 2 - 0.09 ** 2) - 0.3  # 0.08 m
    assert gaps[1] == pytest.approx([expected, expected])
    assert np.isnan(gaps[2]).all()
    inside = rb.box_gaps(np.array([[[1.1, 0.0, 0.3 + R - 0.01]] * 2]), R, box)
    assert inside[0, 0] == pytest.approx(-0.01), "an overlap is a negative gap"


def test_tilt_recovery_against_the_value_before():
    """Baseline = median before; the peak during the disturbance and its settling time,
    and the worst deviation after it."""
    t = np.arange(0, 4.0, DT)
    roll = np.full(t.size, 0.01)
    bump = (t >= 1.0) & (t < 2.5)
    roll[bump] += 0.2 * np.exp(-(t[bump] - 1.0) / 0.2)
    base, peak, after = rb.tilt_recovery(t, roll, (0.5, 1.0), (1.0, 1.2), settle=1.0)
    assert base == pytest.approx(0.01)
    assert peak == pytest.approx(0.2, rel=1e-3)
    assert after == pytest.approx(0.2 * math.exp(-1.2 / 0.2), rel=0.05)


def test_not_growing():
    """Last third's mean <= ratio x first third's + floor."""
    assert rb.not_growing([0.01] * 10, 1.5, 0.0)[2]
    growing = np.linspace(0.01, 0.1, 10)
    first, last, ok = rb.not_growing(growing, 1.5, 0.001)
    assert not ok and first == pytest.approx(0.02) and last == pytest.approx(0.09)
    assert rb.not_growing(growing, 1.5, 0.1)[2], "within the floor"
    assert not rb.not_growing([0.0, 0.0], 1.5, 1.0)[2], "too few jumps to tell"


def test_lateral_drift_in_the_heading_frame():
    """Heading +y (yaw 90 deg): its left is world -x; moving 0.099 m along -x is drifting
    0.099 m to the left (positive), the motion along the heading does not count."""
    run = _run(100)
    run.rpy[:, 2] = math.pi / 2
    run.position[:, 0] = -np.arange(100) * 1e-3
    run.position[:, 1] = np.arange(100) * 1e-2
    assert rb.lateral_drift(run, 0.0, run.t[-1]) == pytest.approx(0.099)


def test_clearance_over_the_planned_flight():
    """The highest lowest-wheel point between the planned liftoff and touchdown."""
    run = _run(500)
    flight = (run.t >= 0.4) & (run.t < 0.8)
    run.wheel_centers[flight, 0, 2] += 0.30
    run.wheel_centers[flight, 1, 2] += 0.32
    jump = rb.JumpRecord(0.3, 0.3, True, "", 0.3, 0.3, 0.4, 0.8, 1.0)
    assert rb.flight_clearance(run, jump) == pytest.approx(0.30)


def test_turning_judge_uses_the_reference_and_wants_a_reason_for_a_clamp():
    """The steady yaw rate is judged against the planner's reference; a reference that
    differs from the command passes only with the planner's reason."""
    n = 1500
    run = _run(n, yaw_rate=np.full(n, 0.46), ref_yaw_rate=np.full(n, 0.5),
               velocity=[(0.0, 1.0, 0.5, True, "")])
    figures = rb.judge_turning(run, speed=1.0, yaw_rate=0.5, steady=1.5, tolerance=0.1,
                               floor=0.02, scissor=0.05)
    assert _ok(figures, "steady yaw rate") and _ok(figures, "max |axle")
    assert not any(f.name.startswith("planner clamp") for f in figures)
    run.yaw_rate[:] = 0.44
    assert not _ok(rb.judge_turning(run, 1.0, 0.5, 1.5, 0.1, 0.02, 0.05), "steady yaw rate")
    # the planner held the yaw rate at 0.4: judged against 0.4, and it must say why
    run = _run(n, yaw_rate=np.full(n, 0.41), ref_yaw_rate=np.full(n, 0.4),
               velocity=[(0.0, 1.0, 0.5, True, "")])
    figures = rb.judge_turning(run, 1.0, 0.5, 1.5, 0.1, 0.02, 0.05)
    assert _ok(figures, "steady yaw rate") and _ok(figures, "planner clamp") is False
    run.velocity[0] = (0.0, 1.0, 0.5, True, "yaw rate 0.5 clamped to 0.4 rad/s")
    assert _ok(rb.judge_turning(run, 1.0, 0.5, 1.5, 0.1, 0.02, 0.05), "planner clamp")
    # scissoring legs
    run.wheel_centers[700, 1, 0] += 0.06
    assert not _ok(rb.judge_turning(run, 1.0, 0.5, 1.5, 0.1, 0.02, 0.05), "max |axle")


def test_box_judge_and_status():
    """Clearance >= 3 cm and no contact pass; a touch fails; a rejected jump is
    'rejected', not a failure."""
    box = rb.Box(1.0, 0.2, 1.0, 0.3)
    run = _run(1000, boxes=(box,), jumps=[rb.JumpRecord(0.2, 0.3, True, "", 0.35, 0.5, 0.6,
                                                        1.1, 1.5, 0.8)])
    over = (run.wheel_centers[:, :, 0] > 0.8) & (run.wheel_centers[:, :, 0] < 1.4)
    run.wheel_centers[:, :, 2][over] = 0.3 + R + 0.04
    case = dataclasses.replace(rb.all_cases()[0], judge=lambda r: rb.judge_box(r, 0.03))
    status, figures, _ = rb.judge(case, run)
    assert status == rb.PASS, figures
    run.box_contacts_wheel[600] = 1
    assert rb.judge(case, run)[0] == rb.FAIL
    rejected = _run(100, boxes=(box,), jumps=[rb.JumpRecord(0.2, 0.3, False, "too deep")])
    status, _, notes = rb.judge(case, rejected)
    assert status == rb.REJECTED and any("too deep" in n for n in notes)


def test_a_fall_fails_every_case():
    run = _run(500)
    run.position[300:, 2] = 0.3
    status, figures, _ = rb.judge(rb.all_cases()[0], run)
    assert status == rb.FAIL and _ok(figures, "fall") is False


def test_delayed_controller_applies_the_previous_ticks_torques():
    """Tick k applies the torques computed at k - 1 (tick 0: its own, nothing is older);
    everything else is the controller's."""

    @dataclasses.dataclass(frozen=True)
    class Out:
        torques: np.ndarray
        mode: int

    class Fake:
        config = "the config"

        def __init__(self):
            self.k = 0

        def update(self, m, ref):
            self.k += 1
            return Out(np.full(6, float(self.k - 1)), self.k - 1)

    proxy = rb.DelayedController(Fake(), 1)
    outs = [proxy.update(None, None) for _ in range(4)]
    assert [o.torques[0] for o in outs] == [0.0, 0.0, 1.0, 2.0]
    assert [o.mode for o in outs] == [0, 1, 2, 3]
    assert proxy.config == "the config"


def test_jump_requests_for_the_planner_api_in_place():
    """A box: timed, its top and depth, H_pt the planner's (before wheel_clearance: the
    top + the planner's margin); a plain jump: its H_pt at once, no obstacle."""
    config = rb.LoopConfig.from_files().planner
    box = rb.jump_request(config, top=0.3, distance=1.5, depth=0.2)
    plain = rb.jump_request(config, h_pt=0.35)
    assert box.has_distance and box.distance_to_obstacle == 1.5 and box.obstacle_depth == 0.2
    assert not plain.has_distance
    if "wheel_clearance" in {f.name for f in dataclasses.fields(JumpRequest)}:
        assert box.obstacle_height == 0.3 and box.wheel_clearance == 0.0
        assert plain.obstacle_height == 0.0 and plain.wheel_clearance == 0.35
    else:
        assert box.obstacle_height == pytest.approx(0.3 + config.obstacle_margin)
        assert plain.obstacle_height == 0.35


def test_case_list():
    """Unique names; every description says what passes; the fast subset covers a turn,
    a push, IMU noise, low friction, latency (one tick, and late commands as free-running
    on a slow machine) and a box; the payload cases carry 20 % of the torso."""
    cases = rb.all_cases()
    assert len({c.name for c in cases}) == len(cases)
    assert all("Pass" in c.description for c in cases)
    groups = {c.group for c in rb.fast_cases()}
    assert groups == {"turning", "pushes", "IMU noise", "low friction", "latency", "boxes"}
    assert len(rb.fast_cases()) == 7
    assert {c.name for c in rb.fast_cases() if c.group == "latency"} == {"latency_1tick",
                                                                          "late_commands"}
    payloads = [e.mass for c in cases for e in c.script
                if isinstance(e, rb.Payload) and c.group == "payload"]
    assert sorted(set(payloads)) == [-8.0, 8.0]
    assert [c.name for c in rb.select(["turn_v1_*"])] == ["turn_v1_w0", "turn_v1_w0.5",
                                                          "turn_v1_w1"]
    with pytest.raises(ValueError):
        rb.select(["no_such_case"])


def test_format_table_has_units_and_marks_failures():
    ok = rb.CaseResult("a", rb.PASS, (rb.Figure("steady yaw rate", 0.49, "rad/s",
                                                "0.5 +- 0.05 rad/s", True),), (), 1.0, 0.1)
    bad = rb.CaseResult("b", rb.FAIL, (rb.Figure("fall", "at 1.20", "s", "none", False),),
                        ("stopped: fell at 1.20 s",), 1.7, 0.2)
    table = rb.format_table([ok, bad])
    assert "0.490 rad/s" in table and "at 1.20 s" in table and "<-- FAIL" in table
    assert "2 cases: 1 pass, 1 fail" in table and "failed: b" in table


# -- the fast subset in the loop ----------------------------------------------------------

FAST = [c.name for c in rb.fast_cases()]


@pytest.fixture(scope="module")
def fast_results() -> dict[str, rb.CaseResult]:
    results = rb.run_battery(rb.fast_cases(), jobs=2)
    print("\n" + rb.format_table(results))
    return {r.name: r for r in results}


@pytest.mark.parametrize("name", FAST)
def test_fast_case(fast_results, name):
    """Each case of the fast subset passes (a box the planner rejects may be reported as
    rejected); the figures are printed."""
    result = fast_results[name]
    text = "\n".join(rb.format_result(result))
    print(text)
    assert not result.failed, text
