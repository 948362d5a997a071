"""Optimal distribution of the torso wrench onto the two legs (paper Eqs. 11, 13, 14).

Decision variable x = W = [f1x, f1z, n1y, f2x, f2z, n2y]: the wrenches the right leg
(i = 1) and the left leg (i = 2) apply on the torso at their hips, in the torso frame
(x forward, z up of the torso). A maps them to the total wrench at the torso CoM
(Eq. 11, derived from the hip positions r_i as N = sum r_i x f_i + n_i); with the hips
at (0, -+w/2, -h/2) it is the paper's A, up to the sign of the rows that depend on
which leg is at +y (the paper's printed A has leg 1 at +w/2; REP-103 puts the right leg
at -w/2).

    min (A x - b)^T Q (A x - b) + x^T P x + (x - x_prev)^T J (x - x_prev)
    s.t. |f_ix| <= mu f_iz,  0 <= f_iz <= f_z_max

solved by ProxSuite's dense proxqp, set up once (A, Q, P, J are constant so the Hessian
is too) and warm-started from the previous solution each tick.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import proxsuite

from wheelleg_common.params import spec


@dataclass(frozen=True)
class QPConfig:
    """Weights and limits of the force-distribution QP.

    friction_margin: share of the ground's friction coefficient used in the cone
    |f_x| <= mu f_z, mu = friction_margin x ground friction [-] (in (0, 1]).
    f_z_max: upper bound on each leg's f_z [N].
    wrench_weight: diagonal of Q, on (F_x, F_y, F_z, N_x, N_y, N_z) errors [1/N^2, 1/(N m)^2].
    regularization: diagonal of P, on x [per unit^2].
    smoothness: diagonal of J, on x - x_prev [per unit^2].
    """

    friction_margin: float = spec("the cone uses mu = friction_margin x ground_friction", "",
                                  low=0.0, high=1.0)
    f_z_max: float = spec("upper bound on each leg's f_z; 0 = derived from the URDF", "N", low=0.0)
    wrench_weight: tuple[float, ...] = spec(
        "diagonal of Q, on the (F_x, F_y, F_z, N_x, N_y, N_z) errors", "1/N^2, 1/(N m)^2",
        low=0.0)
    regularization: tuple[float, ...] = spec("diagonal of P, on the leg wrenches x",
                                             "per unit^2", low=0.0)
    smoothness: tuple[float, ...] = spec("diagonal of J, on x - x_prev", "per unit^2",
                                         low=0.0)

    def __post_init__(self) -> None:
        if not 0.0 < self.friction_margin <= 1.0:
            raise ValueError(f"friction_margin must be in (0, 1], got {self.friction_margin}")
        if not self.f_z_max > 0.0:
            raise ValueError(f"f_z_max must be > 0 N, got {self.f_z_max}")
        for name in ("wrench_weight", "regularization", "smoothness"):
            values = getattr(self, name)
            if len(values) != 6 or min(values) < 0.0:
                raise ValueError(f"{name} needs 6 values >= 0, got {values}")
        if min(self.wrench_weight) <= 0.0 and min(self.regularization) <= 0.0:
            raise ValueError("wrench_weight or regularization must be positive definite")


@dataclass(frozen=True)
class QPResult:
    """A solution: x, the wrench it achieves (A x), and solver figures."""

    x: np.ndarray
    achieved: np.ndarray
    status: int  # proxsuite QPSolverOutput value; 0 = solved
    iterations: int
    solve_time: float  # [s], wall time of the solve call
    ok: bool  # False: the solver failed and x is the last good solution


def wrench_map(hip_right: np.ndarray, hip_left: np.ndarray) -> np.ndarray:
    """A of Eq. 11: total torso wrench (F, N) at the CoM from [W1, W2] at the hips.

    hip_right, hip_left: hip positions (x, y, z) from the torso CoM, torso frame [m].
    Each W_i = (f_ix, f_iz, n_iy) acts at r_i: F = sum f_i, N = sum r_i x f_i + n_i.
    """
    a = np.zeros((6, 6))
    for col, r in ((0, np.asarray(hip_right)), (3, np.asarray(hip_left))):
        rx, ry, rz = r
        # force (fx, 0, fz): r x f = (ry fz, rz fx - rx fz, -ry fx)
        a[0, col] = 1.0
        a[2, col + 1] = 1.0
        a[3, col + 1] = ry
        a[4, col] = rz
        a[4, col + 1] = -rx
        a[5, col] = -ry
        a[4, col + 2] = 1.0
    return a


_SOLVED = proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED


def _all_finite(v: np.ndarray) -> bool:
    """All entries finite (math on a short list beats np.all(np.isfinite(...)) here)."""
    return all(map(math.isfinite, v.tolist()))


class ForceDistributionQP:
    """Eq. 14 with ProxSuite; one QP object for the whole run."""

    def __init__(self, config: QPConfig, a_matrix: np.ndarray, ground_friction: float) -> None:
        """ground_friction: the ground's Coulomb coefficient [-]; the cone uses
        config.friction_margin of it (:attr:`mu`)."""
        if not ground_friction > 0.0:
            raise ValueError(f"ground friction must be > 0, got {ground_friction}")
        self.config = config
        self.mu = config.friction_margin * ground_friction
        self.a = np.asarray(a_matrix, dtype=float)
        q = np.diag(config.wrench_weight)
        self._p = np.diag(config.regularization)
        self._j = np.diag(config.smoothness)
        self._atq = self.a.T @ q
        self._m2_atq = -2.0 * self._atq  # the linear term's factors, see solve
        self._m2_j = -2.0 * np.diag(self._j)
        hessian = 2.0 * (self._atq @ self.a + self._p + self._j)
        mu = self.mu
        c = np.zeros((6, 6))
        for leg, col in enumerate((0, 3)):
            c[2 * leg, col], c[2 * leg, col + 1] = 1.0, -mu  # f_x - mu f_z <= 0
            c[2 * leg + 1, col], c[2 * leg + 1, col + 1] = -1.0, -mu  # -f_x - mu f_z <= 0
        c[4, 1] = 1.0  # 0 <= f_1z <= f_z_max
        c[5, 4] = 1.0  # 0 <= f_2z <= f_z_max
        self._l = np.array([-1e20, -1e20, -1e20, -1e20, 0.0, 0.0])
        self._u = np.array([0.0, 0.0, 0.0, 0.0, config.f_z_max, config.f_z_max])
        self.qp = proxsuite.proxqp.dense.QP(6, 0, 6)
        self.qp.settings.eps_abs = 1e-6
        self.qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        self.qp.settings.compute_timings = False
        self.qp.init(hessian, np.zeros(6), None, None, c, self._l, self._u)
        # proxsuite 0.8.0 segfaults when WARM_START_WITH_PREVIOUS_RESULT finds no
        # previous result: solve once here so there is one.
        self.qp.solve()
        self.x_prev = np.zeros(6)
        self.failures = 0

    def solve(self, b: np.ndarray) -> QPResult:
        """The leg wrenches that best realize the torso wrench b = (F, N) + G_b.

        A non-finite b is refused without calling the solver (proxqp would iterate to
        its limit: ~27 s, and poison its warm start). A failed warm-started solve is
        retried once from a cold start: proxqp 0.8.0 warm-started sometimes reports
        these always-feasible QPs (x = 0 is feasible) primal infeasible."""
        b = np.asarray(b, dtype=float)
        start = time.perf_counter()
        if not _all_finite(b):
            self.failures += 1
            return QPResult(x=self.x_prev.copy(), achieved=self.a @ self.x_prev, status=-1,
                            iterations=0, solve_time=time.perf_counter() - start, ok=False)
        # -2 (A^T Q b + J x_prev); J is diagonal; the factor -2 is exact in floating point
        g = self._m2_atq @ b + self._m2_j * self.x_prev
        qp = self.qp
        qp.update(g=g)
        qp.solve()
        info = qp.results.info
        iterations = info.iter
        ok, x = self._solution()
        if not ok:
            qp.solve(self.x_prev, None, None)  # cold for the multipliers
            info = qp.results.info
            iterations += info.iter
            ok, x = self._solution()
        elapsed = time.perf_counter() - start
        status = int(info.status.value)
        if ok:
            self.x_prev = x
        else:
            self.failures += 1
            x = self.x_prev.copy()
        return QPResult(x=x, achieved=self.a @ x, status=status, iterations=int(iterations),
                        solve_time=elapsed, ok=ok)

    def _solution(self) -> tuple[bool, np.ndarray]:
        """(solved, x) of the last solve: solved = proxqp says so and x is all finite."""
        results = self.qp.results
        x = np.array(results.x)
        return results.info.status == _SOLVED and _all_finite(x), x

    def reset(self, x: np.ndarray | None = None) -> None:
        """Forget the previous solution (e.g. at touchdown): x_prev = x or 0."""
        self.x_prev = np.zeros(6) if x is None else np.asarray(x, dtype=float).copy()
