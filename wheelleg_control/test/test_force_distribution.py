"""Eq. 11 (the wrench map A) and the Eq. 14 force-distribution QP (force_distribution.py)."""

from __future__ import annotations

import dataclasses
import multiprocessing

import numpy as np
import pytest

from wheelleg_description.robot_model import RobotModel
from wheelleg_control.force_distribution import ForceDistributionQP, wrench_map
from wheelleg_control.controller_parameters import load_controller_config
from wheelleg_control.whole_body_controller import WholeBodyController
from wheelleg_description.files import urdf_path

HIP_RIGHT = np.array([0.0, -0.15, -0.1])  # W1: right leg, REP-103 y = -w/2
HIP_LEFT = np.array([0.0, 0.15, -0.1])  # W2: left leg

#: The paper's Eq. 11 A (w = 0.3, h = 0.2; its leg 1 at +w/2) with the rows that depend on
#: the side of leg 1 (N_x: r_y f_z, N_z: -r_y f_x) negated, since leg 1 = right is at -w/2.
#: Columns f1x f1z n1y f2x f2z n2y; rows F_x F_y F_z N_x N_y N_z.
A_EXPECTED = np.array([
    [1.0, 0.0, 0.0, 1.0, 0.0, 0.0],     # F_x = f1x + f2x
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],     # F_y: the legs cannot push sideways
    [0.0, 1.0, 0.0, 0.0, 1.0, 0.0],     # F_z = f1z + f2z
    [0.0, -0.15, 0.0, 0.0, 0.15, 0.0],  # N_x = r1y f1z + r2y f2z  (paper: +w/2, -w/2)
    [-0.1, 0.0, 1.0, -0.1, 0.0, 1.0],   # N_y = r_z f_x + n_y, r_z = -h/2 = -0.1 (as paper)
    [0.15, 0.0, 0.0, -0.15, 0.0, 0.0],  # N_z = -r1y f1x - r2y f2x  (paper: -w/2, +w/2)
])


@pytest.fixture(scope="module")
def qp_config():
    return load_controller_config().qp


def fresh_qp(config=None, **changes) -> ForceDistributionQP:
    config = config or load_controller_config().qp
    return ForceDistributionQP(dataclasses.replace(config, **changes),
                               wrench_map(HIP_RIGHT, HIP_LEFT),
                               load_controller_config().ground_friction)


def test_wrench_map_is_papers_a_with_rep103_sides():
    """wrench_map(hips at (0, -+0.15, -0.1)) is the hand-written A above (the paper's A with
    the N_x and N_z rows' signs set by the right leg being at -y)."""
    np.testing.assert_allclose(wrench_map(HIP_RIGHT, HIP_LEFT), A_EXPECTED, atol=1e-15)


def test_controller_uses_the_urdf_hips_in_w1_right_w2_left_order():
    """The controller's QP uses that same A, built from the URDF hip offsets."""
    urdf = urdf_path().read_text()
    robot_model = RobotModel.from_urdf(urdf)
    assert robot_model.hip_offsets == ((0.0, 0.15, -0.1), (0.0, -0.15, -0.1))  # left, right
    controller = WholeBodyController(load_controller_config(), RobotModel.from_urdf(urdf))
    np.testing.assert_allclose(controller.qp.a, A_EXPECTED, atol=1e-15)


def test_wrench_map_equals_sum_of_cross_products():
    """A x = (sum f_i, sum r_i x f_i + n_i) for random x and random hip positions, with the
    cross products from numpy.cross (f_i = (f_ix, 0, f_iz), n_i = (0, n_iy, 0))."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        r1, r2 = rng.normal(0.0, 0.3, 3), rng.normal(0.0, 0.3, 3)
        x = rng.normal(0.0, 100.0, 6)
        total_f, total_n = np.zeros(3), np.zeros(3)
        for r, (fx, fz, ny) in ((r1, x[0:3]), (r2, x[3:6])):
            f = np.array([fx, 0.0, fz])
            total_f += f
            total_n += np.cross(r, f) + np.array([0.0, ny, 0.0])
        np.testing.assert_allclose(wrench_map(r1, r2) @ x, np.concatenate([total_f, total_n]),
                                   rtol=1e-12, atol=1e-9)


def test_feasible_b_is_reproduced(qp_config):
    """b = 392.4 N support (40 kg * 9.81) + 20 N forward + small moments, well inside the
    cones (|f_x| = 10 N << 0.8 * 196 N): A x = b within 1e-3 of |b| on the first solve (the
    regularisation P + J = 1.1e-3 against Q = 1 shrinks F_z by ~1.1e-3 / 2 = 5.5e-4) and within
    1e-4 once warm (J then pulls toward the previous, right, answer: 1e-4 / 2 = 5e-5)."""
    qp = fresh_qp(qp_config)
    b = np.array([20.0, 0.0, 392.4, 1.0, -2.0, 0.5])
    result = qp.solve(b)
    assert result.ok and result.status == 0
    np.testing.assert_allclose(result.achieved, qp.a @ result.x, atol=1e-9)
    assert np.linalg.norm(result.achieved - b) < 1e-3 * np.linalg.norm(b)
    for _ in range(5):
        result = qp.solve(b)
    assert np.linalg.norm(result.achieved - b) < 1e-4 * np.linalg.norm(b)
    # symmetric load: each leg carries about half the weight
    assert result.x[1] + result.x[4] == pytest.approx(392.4, rel=1e-4)
    print(f"feasible b error: {np.linalg.norm(result.achieved - b) / np.linalg.norm(b):.2e}")


def _check_constraints(x, mu, f_z_max, tol=1e-6):
    for fx, fz in ((x[0], x[1]), (x[3], x[4])):
        assert abs(fx) <= mu * fz + tol
        assert -tol <= fz <= f_z_max + tol


def test_friction_cone_holds_when_b_asks_too_much(qp_config):
    """F_x = 500 N on 392.4 N of support needs mu >= 1.27 > 0.8: the solution keeps
    |f_ix| <= mu f_iz (+1e-6) and 0 <= f_iz <= f_z_max, and so misses F_x."""
    qp = fresh_qp(qp_config)
    mu = qp.mu
    for b in (np.array([500.0, 0.0, 392.4, 0.0, 0.0, 0.0]),
              np.array([-500.0, 0.0, 392.4, 0.0, 0.0, 30.0]),
              np.array([0.0, 0.0, 5000.0, 0.0, 0.0, 0.0]),   # > 2 f_z_max = 3000 N
              np.array([50.0, 0.0, -100.0, 0.0, 0.0, 0.0]),  # pull: f_z >= 0 stops it
              np.array([0.0, 0.0, 392.4, 200.0, 0.0, 0.0])):  # roll: one leg would pull
        result = qp.solve(b)
        assert result.ok
        _check_constraints(result.x, mu, qp_config.f_z_max)
    r = fresh_qp(qp_config).solve(np.array([500.0, 0.0, 392.4, 0.0, 0.0, 0.0]))
    assert r.achieved[0] <= mu * r.achieved[2] + 1e-5 < 500.0
    r = fresh_qp(qp_config).solve(np.array([0.0, 0.0, 5000.0, 0.0, 0.0, 0.0]))
    np.testing.assert_allclose([r.x[1], r.x[4]], [1500.0, 1500.0], atol=1e-4)


def test_random_b_always_within_constraints(qp_config):
    """500 random b around standing (F_z 392.4 +- 100 N, F_x +- 100 N, moments +- 20 N m;
    a warm-started sequence): every solve succeeds and is in the cones and bounds."""
    qp = fresh_qp(qp_config)
    rng = np.random.default_rng(5)
    for _ in range(500):
        b = rng.normal([0.0, 0.0, 392.4, 0.0, 0.0, 0.0], [100.0, 0.0, 100.0, 20.0, 20.0, 20.0])
        result = qp.solve(b)
        assert result.ok
        _check_constraints(result.x, qp.mu, qp_config.f_z_max)


def _wide_sequence():
    rng = np.random.default_rng(3)
    return [rng.normal([0.0, 0.0, 392.4, 0.0, 0.0, 0.0], [300.0, 0.0, 500.0, 50.0, 50.0, 50.0])
            for _ in range(300)]


def test_wide_random_b_stays_within_constraints(qp_config):
    """300 wide random b (F_z 392.4 +- 500 N, F_x +- 300 N, moments +- 50 N m, warm-started):
    whatever the solver reports, the returned x is in the cones and bounds."""
    qp = fresh_qp(qp_config)
    for b in _wide_sequence():
        _check_constraints(qp.solve(b).x, qp.mu, qp_config.f_z_max)


def test_wide_random_b_always_solved(qp_config):
    """The QP is feasible for every b (x = 0 always is), so every solve of the wide random
    sequence must succeed (ok=True, status 0)."""
    qp = fresh_qp(qp_config)
    failed = [i for i, b in enumerate(_wide_sequence()) if not qp.solve(b).ok]
    assert failed == [], f"solves reported failed: {failed}"


def test_smoothness_pulls_toward_previous_solution(qp_config):
    """After settling on b1, a solve for b2 moves x less with a larger J (1e3 vs 1e-3)."""
    b1 = np.array([0.0, 0.0, 392.4, 0.0, 0.0, 0.0])
    b2 = np.array([40.0, 0.0, 450.0, 10.0, -5.0, 3.0])
    moves = {}
    for j in (1e-3, 1e3):
        qp = fresh_qp(qp_config, smoothness=(j,) * 6)
        for _ in range(200):  # settle (with a large J each solve only moves part way)
            x1 = qp.solve(b1).x
        x2 = qp.solve(b2).x
        moves[j] = np.linalg.norm(x2 - x1)
    print(f"step moves: J=1e-3 {moves[1e-3]:.2f}, J=1e3 {moves[1e3]:.2f}")
    assert moves[1e3] < 0.5 * moves[1e-3]
    assert moves[1e-3] > 10.0  # the small J goes most of the way (|b2 - b1| ~ 63)


def test_nan_b_gives_last_good_solution_and_counts_failure(qp_config):
    """A NaN in b: ok=False, x = the last good solution, failures counted. (max_iter is cut
    to 50 so that a regression of the non-finite check, which made the solve iterate to the
    default 10000, ~27 s, fails fast here; a normal solve takes < 10 iterations.)"""
    qp = fresh_qp(qp_config)
    qp.qp.settings.max_iter = 50
    good = qp.solve(np.array([10.0, 0.0, 392.4, 0.0, 0.0, 0.0]))
    assert good.ok and qp.failures == 0 and good.iterations < 50
    bad = qp.solve(np.array([np.nan, 0.0, 392.4, 0.0, 0.0, 0.0]))
    assert not bad.ok
    np.testing.assert_array_equal(bad.x, good.x)
    assert qp.failures == 1


def test_qp_recovers_after_a_nan_b(qp_config):
    """After a NaN b (and reset()), the next finite b is solved again (ok=True, A x ~ b).
    max_iter 50 as above; the control solve shows 50 is plenty for a finite b."""
    qp = fresh_qp(qp_config)
    qp.qp.settings.max_iter = 50
    assert qp.solve(np.array([10.0, 0.0, 392.4, 0.0, 0.0, 0.0])).ok
    qp.solve(np.array([np.nan, 0.0, 392.4, 0.0, 0.0, 0.0]))
    qp.reset()
    b = np.array([-15.0, 0.0, 400.0, 0.0, 0.0, 0.0])
    result = qp.solve(b)
    assert result.ok
    assert np.linalg.norm(result.achieved - b) < 1e-3 * np.linalg.norm(b)


def _solve_nan(qp):
    qp.solve(np.array([np.nan, 0.0, 392.4, 0.0, 0.0, 0.0]))


def test_nan_b_is_rejected_quickly(qp_config):
    """With the configured settings, a solve with a NaN b returns within 2 s (a normal solve
    takes ~20 us). Run in a forked child so that the test itself stops after 2 s."""
    qp = fresh_qp(qp_config)
    child = multiprocessing.get_context("fork").Process(target=_solve_nan, args=(qp,))
    child.start()
    child.join(timeout=2.0)
    still_running = child.is_alive()
    if still_running:
        child.kill()
        child.join()
    assert not still_running, "the NaN solve was still running after 2 s"
    assert child.exitcode == 0


def test_config_validation():
    """QPConfig refuses a friction margin outside (0, 1], f_z_max <= 0 and weights of the
    wrong length; the QP refuses a ground friction <= 0."""
    config = load_controller_config().qp
    for margin in (0.0, 1.5):
        with pytest.raises(ValueError):
            dataclasses.replace(config, friction_margin=margin)
    with pytest.raises(ValueError):
        ForceDistributionQP(config, wrench_map(HIP_RIGHT, HIP_LEFT), 0.0)
    with pytest.raises(ValueError):
        dataclasses.replace(config, f_z_max=0.0)
    with pytest.raises(ValueError):
        dataclasses.replace(config, smoothness=(1.0,) * 5)
