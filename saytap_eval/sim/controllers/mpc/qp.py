"""Thin wrapper around proxsuite's dense ProxQP (BSD-2), with warm start.

The number of variables changes with the schedule (only stance legs get force variables), so a
QP object is kept per problem size (variables, inequality rows) and re-initialized with the new
matrices; the previous solution, shifted one horizon step by the caller, is the warm start.

Solutions are rounded to the solver's absolute tolerance. ProxQP's dense solve is not bit-for-bit
repeatable: the same QP (same matrices, same warm start) solved twice in one process can differ by
1e-13 to 1e-11 (measured 2026-12-21 on proxsuite 0.8.0, with one OpenMP thread and without a warm
start too; a process's first solve differs from its later ones), and the closed loop amplifies
that into different falls between runs of the same templates and seed. Below the tolerance the
digits mean nothing; rounded, repeat rollouts are identical (tests/sim/controllers/test_mpc.py).
"""

from __future__ import annotations

import numpy as np


class QPSolver:
    """min 1/2 x'Hx + g'x  s.t.  l <= C x <= u, lb <= x <= ub.

    Args:
        eps_abs: absolute tolerance; solutions are rounded to it (to its power of ten).
        max_iter: iteration cap.
    """

    def __init__(self, eps_abs: float = 1e-4, max_iter: int = 200):
        self.eps_abs, self.max_iter = eps_abs, max_iter
        self.decimals = max(0, int(round(-np.log10(eps_abs))))
        self._qps: dict[tuple[int, int], object] = {}
        self.last_status = ""
        self.last_iter = 0

    def _get(self, n: int, m: int):
        import proxsuite

        key = (n, m)
        if key not in self._qps:
            qp = proxsuite.proxqp.dense.QP(n, 0, m, True)
            qp.settings.eps_abs = self.eps_abs
            qp.settings.eps_rel = 0.0
            qp.settings.max_iter = self.max_iter
            qp.settings.verbose = False
            qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START
            self._qps[key] = (qp, False)
        return key

    def solve(self, H, g, C, l, u, lb, ub, x0: np.ndarray | None = None) -> np.ndarray:  # noqa: E741 (QP notation)
        """Solve; returns x (the warm start x0 is a guess of the solution, or None)."""
        n, m = H.shape[0], C.shape[0]
        if n == 0:
            return np.zeros(0)
        key = self._get(n, m)
        qp, ready = self._qps[key]
        if not ready:
            qp.init(H, g, None, None, C, l, u, lb, ub)
            self._qps[key] = (qp, True)
        else:
            qp.update(H=H, g=g, C=C, l=l, u=u, l_box=lb, u_box=ub)
        if x0 is None:
            x0 = np.clip(np.zeros(n), lb, ub)
        qp.solve(x0, None, None)
        self.last_status = str(qp.results.info.status)
        self.last_iter = int(qp.results.info.iter)
        x = np.round(np.asarray(qp.results.x, dtype=float), self.decimals)  # the noise below it is not repeatable
        if not np.all(np.isfinite(x)):
            x = np.clip(x0, lb, ub)
        return x
