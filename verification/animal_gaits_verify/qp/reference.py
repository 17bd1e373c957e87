"""The QP bench's accuracy reference: Clarabel at tight tolerances, then polished on its active set.

An interior point stops at a small duality gap, not at the optimum: along the forces the cost is
flat (MPC R = 1e-5), so a gap of 1e-11 still leaves forces ~sqrt(2·1e-11/1e-5) ≈ 1e-3 N off
(measured up to 1.5e-5 m|g| on the default gait's MPCs, where DAQP, OSQP and Rust agree to 4e-8).
The polish (as OSQP's): take the rows Clarabel ends on as active (z_i > s_i), solve the equality
QP  min ½xᵀPx + qᵀx  s.t.  A_act x = b_act  by its KKT system (sparse LU of the regularized,
quasi-definite matrix, then iterative refinement against the unregularized one), and keep the
result only if it is feasible and its inequality multipliers are non-negative, both to
tolerances.BENCH_POLISH; a violated row joins the set and a row with a negative multiplier leaves
it, for a few rounds. Otherwise the unpolished answer is the reference (the bench counts them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .. import tolerances
from .load import QpDump


@dataclass
class Reference:
    x: np.ndarray
    polished: bool


def _clarabel(d: QpDump):
    import clarabel
    s = clarabel.DefaultSettings()
    for key, value in tolerances.BENCH_REFERENCE_CLARABEL.items():
        setattr(s, key, value)
    cones = [clarabel.ZeroConeT(d.m_eq), clarabel.NonnegativeConeT(d.m_ineq)]
    sol = clarabel.DefaultSolver(d.P_upper, d.q, d.A, d.b, cones, s).solve()
    return str(sol.status), np.asarray(sol.x), np.asarray(sol.z), np.asarray(sol.s)


def _equality_qp(d: QpDump, A: sp.csr_matrix, active: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Minimizer and multipliers of the QP with the `active` rows as equalities, and the KKT
    residual relative to max(1, |rhs|)."""
    settings = tolerances.BENCH_POLISH
    Aa, ba = A[active], d.b[active]
    k = Aa.shape[0]
    delta = settings["regularization"]
    K = sp.bmat([[d.P, Aa.T], [Aa, None]]).tocsc()
    K_reg = (K + sp.block_diag([delta * sp.eye(d.n), -delta * sp.eye(k)])).tocsc()
    rhs = np.concatenate([-d.q, ba])
    lu = spla.splu(K_reg)
    sol = lu.solve(rhs)
    for _ in range(settings["refinement_steps"]):
        sol += lu.solve(rhs - K @ sol)
    residual = float(np.max(np.abs(K @ sol - rhs))) / max(1.0, float(np.max(np.abs(rhs))))
    return sol[:d.n], sol[d.n:], residual


def polish(d: QpDump, z: np.ndarray, s: np.ndarray) -> np.ndarray | None:
    """The exact minimizer on the active set that Clarabel's (z, s) indicate, corrected over a few
    rounds (a violated row joins the set, an active row with a negative multiplier leaves it), or
    None if no round passes the checks."""
    settings = tolerances.BENCH_POLISH
    A = d.A.tocsr()
    rows = np.arange(d.m)
    stored = np.diff(A.indptr) > 0                     # rows with no stored entry say 0 = 0
    is_eq = rows < d.m_eq
    active = (is_eq | (z > s)) & stored
    scale = max(1.0, float(np.max(np.abs(d.b))))
    for _ in range(settings["rounds"]):
        x, y, residual = _equality_qp(d, A, active)
        violation = A @ x - d.b
        violated = ~is_eq & stored & ~active & (violation > settings["feasibility"] * scale)
        multiplier = np.zeros(d.m)
        multiplier[active] = y
        wrong_sign = ~is_eq & active & (multiplier < -settings["dual_sign"] * max(1.0, float(np.max(np.abs(y)))))
        if residual <= settings["residual"] and not violated.any() and not wrong_sign.any():
            return x
        active = (active | violated) & ~wrong_sign
    return None


def reference(d: QpDump) -> Reference | None:
    """The reference solution of d, or None if Clarabel does not end Solved."""
    status, x, z, s = _clarabel(d)
    if status != "Solved":
        return None
    polished = polish(d, z, s)
    return Reference(x=polished, polished=True) if polished is not None else Reference(x=x, polished=False)
