"""Check (c): the KKT conditions of Rust's (x, z) on the dumped standard form, in numpy.

For  min ½xᵀPx + qᵀx  s.t.  A x + s = b,  s ∈ {0}^m_eq × R₊^m_ineq  (Clarabel's form), a primal-dual
pair (x, z) is optimal iff

    primal feasibility   A_eq x = b_eq,  A_in x ≤ b_in                 (s = b − A x ∈ cone)
    dual feasibility     P x + q + Aᵀ z = 0,  z_in ≥ 0                 (z ∈ dual cone; z_eq free)
    complementarity      s_inᵀ z_in = 0

Each residual is normalized by the magnitude of the terms it is the difference of (so that it is
a relative accuracy, comparable across QPs whose rows are in N, N·m, rad or m/s), with a floor of
1 in the units of the rows / the objective, below which it is judged absolutely:

    primal   = max(‖A_eq x − b_eq‖∞, max(A_in x − b_in)₊) / max(1, ‖b‖∞, ‖A x‖∞)
    dual     = ‖P x + q + Aᵀz‖∞ / max(1, ‖P x‖∞, ‖q‖∞, ‖Aᵀz‖∞)
    compl.   = Σ_in max(s_i, 0) z_i / max(1, |½xᵀPx + qᵀx|)        (the duality gap, as Clarabel's gap_rel)
    sign     = max(−z_in)₊ / max(1, ‖z_in‖∞)

The normalizations deliberately leave ‖z‖ out of the dual one (Clarabel's own criterion divides by
‖q‖ + ‖x‖ + ‖z‖): on degenerate swing-foot rows (the WBC's zero force bounds) z grows to 1e6–1e7, which would
make Clarabel's normalization, and any check using it, meaninglessly loose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .load import QpDump


@dataclass
class KktResiduals:
    primal: float
    dual: float
    complementarity: float
    dual_sign: float
    # unnormalized values, for the report's detail
    eq_residual: float
    ineq_violation: float
    dual_residual: float
    gap: float              # s_inᵀ z_in
    max_product: float      # max_i s_i z_i
    min_z_ineq: float


def _inf(v) -> float:
    return float(np.max(np.abs(v))) if np.size(v) else 0.0


def residuals(d: QpDump, x=None, z=None) -> KktResiduals:
    """KKT residuals of (x, z) (default: Rust's) on d's standard form."""
    x = d.x if x is None else np.asarray(x, dtype=float)
    z = d.z if z is None else np.asarray(z, dtype=float)
    me = d.m_eq
    Ax = d.A @ x
    s = d.b - Ax
    eq = _inf(s[:me])
    viol = float(max(0.0, -np.min(s[me:]))) if d.m_ineq else 0.0
    primal = max(eq, viol) / max(1.0, _inf(d.b), _inf(Ax))

    Px = d.P @ x
    Atz = d.A.T @ z
    r_dual = Px + d.q + Atz
    dual = _inf(r_dual) / max(1.0, _inf(Px), _inf(d.q), _inf(Atz))

    z_in = z[me:]
    s_in = np.maximum(s[me:], 0.0)
    products = s_in * z_in
    gap = float(np.sum(products))
    objective = float(0.5 * x @ Px + d.q @ x)
    complementarity = abs(gap) / max(1.0, abs(objective))
    min_z = float(np.min(z_in)) if d.m_ineq else 0.0
    sign = max(0.0, -min_z) / max(1.0, _inf(z_in))
    return KktResiduals(primal=primal, dual=dual, complementarity=complementarity, dual_sign=sign,
                        eq_residual=eq, ineq_violation=viol, dual_residual=_inf(r_dual), gap=gap,
                        max_product=float(np.max(np.abs(products))) if d.m_ineq else 0.0, min_z_ineq=min_z)
