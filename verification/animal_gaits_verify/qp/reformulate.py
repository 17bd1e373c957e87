"""The dumped standard form rewritten for solvers that want another shape of the same QP.

Rust dumps  min ½xᵀPx + qᵀx  s.t.  A x = b on rows [0, m_eq), A x ≤ b on rows [m_eq, m)  (load.py).
Here it becomes, without changing the optimum:

- `DenseQp`: min ½xᵀHx + gᵀx  s.t.  A_eq x = b_eq,  G x ≤ h,  lb ≤ x ≤ ub (dense arrays). A row
  with one stored entry a on variable j is a bound (x_j ≤ b/a for a > 0, ≥ for a < 0, = for an
  equality row) instead of a general row; a row whose one stored entry is 0 (a stance foot's
  swing pin, kept in the pattern with value 0) is dropped. Which rows are bounds follows from the
  stored sparsity pattern, which the controller keeps fixed, so it is the same for every QP.
- `condense_mpc`: the MPC with its states eliminated by the dynamics (single shooting). The
  variables are [x_1..x_N, u_0..u_{N-1}] and the first 12N rows are the dynamics
  x_{k+1} = A_k x_k + B_k u_k + c_k (x_1 = B_0 u_0 + c_0: Rust moved A_0 x_0 into b). Forward
  recursion over the blocks read from those rows gives x = S u + s, so the cost and the
  inequality rows become dense in the 12N forces; the swing pins and the force bounds are bounds.
- `eliminate_fixed`: variables whose bounds pin them (lb = ub: the swing feet's forces after
  condensing) substituted out, which leaves the stance forces alone as variables (a dense solver
  would otherwise carry every pinned force as an active bound).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .load import QpDump

NX = 12  # the MPC's state size (core/src/mpc/state.rs)


@dataclass
class DenseQp:
    H: np.ndarray
    g: np.ndarray
    A_eq: np.ndarray
    b_eq: np.ndarray
    G: np.ndarray
    h: np.ndarray
    lb: np.ndarray
    ub: np.ndarray

    @property
    def n(self) -> int:
        return self.g.size


@dataclass(frozen=True)
class RowSplit:
    """Which rows of a standard form are bounds: (row, variable) of single-entry rows, and the
    remaining general rows, separately for the equality and inequality blocks."""

    eq_bounds: tuple[np.ndarray, np.ndarray]
    eq_general: np.ndarray
    in_bounds: tuple[np.ndarray, np.ndarray]
    in_general: np.ndarray


def split_rows(A: sp.csr_matrix, m_eq: int, columns: slice | None = None) -> RowSplit:
    """Classify the rows of A (CSR) by their stored pattern. With `columns`, a row is a bound only
    if its single entry lies in those columns and it has no other entry (used by the condensing,
    where only the force columns survive as variables)."""
    counts = np.diff(A.indptr)
    single = counts == 1
    first = np.where(single, A.indices[np.minimum(A.indptr[:-1], A.indices.size - 1)], -1)
    if columns is not None:
        single &= (first >= columns.start) & (first < columns.stop)
    rows = np.arange(A.shape[0])
    is_eq = rows < m_eq
    return RowSplit(
        eq_bounds=(rows[single & is_eq], first[single & is_eq]),
        eq_general=rows[~single & is_eq & (counts > 0)],
        in_bounds=(rows[single & ~is_eq], first[single & ~is_eq]),
        in_general=rows[~single & ~is_eq & (counts > 0)],
    )


def apply_bounds(A: sp.csr_matrix, b: np.ndarray, split: RowSplit, lb: np.ndarray, ub: np.ndarray,
                 offset: int = 0) -> None:
    """Tighten lb, ub (variables numbered from `offset`) by the single-entry rows of `split`."""
    for (rows, cols), equality in ((split.eq_bounds, True), (split.in_bounds, False)):
        if not rows.size:
            continue
        a = A.data[A.indptr[rows]]          # the row's one stored entry
        live = a != 0.0
        rows, cols, a = rows[live], cols[live] - offset, a[live]
        value = b[rows] / a
        if equality:
            np.maximum.at(lb, cols, value)
            np.minimum.at(ub, cols, value)
            continue
        upper = a > 0
        np.minimum.at(ub, cols[upper], value[upper])
        np.maximum.at(lb, cols[~upper], value[~upper])


def dense_qp(d: QpDump, split: RowSplit | None = None) -> DenseQp:
    """The standard form as a DenseQp (no elimination): the WBC's shape for dense solvers."""
    A = d.A.tocsr()
    split = split or split_rows(A, d.m_eq)
    lb, ub = np.full(d.n, -np.inf), np.full(d.n, np.inf)
    apply_bounds(A, d.b, split, lb, ub)
    dense = A.toarray()
    return DenseQp(H=d.P.toarray(), g=d.q.copy(), A_eq=dense[split.eq_general], b_eq=d.b[split.eq_general],
                   G=dense[split.in_general], h=d.b[split.in_general], lb=lb, ub=ub)


def condense_mpc(d: QpDump, horizon: int) -> DenseQp:
    """The MPC in the forces only (see the module docstring); variables u_0..u_{N-1}."""
    ns = NX * horizon
    nu = d.n - ns
    A = d.A.tocsr()
    dyn = A[:ns].toarray()
    Ex, Eu = dyn[:, :ns], dyn[:, ns:]
    c = d.b[:ns]
    S = np.zeros((ns, nu))
    s = np.zeros(ns)
    for k in range(horizon):
        r = slice(NX * k, NX * k + NX)
        S[r, NX * k:NX * k + NX] = -Eu[r, NX * k:NX * k + NX]          # B_k
        s[r] = c[r]
        if k:
            prev = slice(NX * (k - 1), NX * k)
            Ak = -Ex[r, prev]
            S[r, :NX * k] += Ak @ S[prev, :NX * k]
            s[r] += Ak @ s[prev]
    P = d.P
    Pxx, Pxu, Puu = P[:ns, :ns], P[:ns, ns:], P[ns:, ns:]
    PS = Pxx @ S
    cross = np.asarray(Pxu.T @ S).T
    H = S.T @ PS + Puu.toarray() + cross + cross.T
    g = S.T @ (Pxx @ s + d.q[:ns]) + d.q[ns:] + Pxu.T @ s
    rest = A[ns:]
    split = split_rows(rest, d.m_eq - ns, slice(ns, d.n))
    lb, ub = np.full(nu, -np.inf), np.full(nu, np.inf)
    apply_bounds(rest, d.b[ns:], split, lb, ub, offset=ns)

    def rows_of(index):
        block = rest[index]
        return block[:, :ns] @ S + block[:, ns:].toarray(), d.b[ns:][index] - block[:, :ns] @ s

    A_eq, b_eq = rows_of(split.eq_general)
    G, h = rows_of(split.in_general)
    return DenseQp(H=0.5 * (H + H.T), g=np.asarray(g).ravel(), A_eq=A_eq, b_eq=b_eq, G=G, h=h, lb=lb, ub=ub)


@dataclass
class Reduced:
    """A DenseQp in its free variables, and how to put a solution back into the full ones."""

    qp: DenseQp
    free: np.ndarray        # bool mask over the full variables
    fixed_values: np.ndarray  # the full vector with the pinned values (free entries 0)

    def expand(self, x: np.ndarray) -> np.ndarray:
        full = self.fixed_values.copy()
        full[self.free] = x
        return full


def eliminate_fixed(qp: DenseQp) -> Reduced:
    """Substitute the variables with lb = ub (see the module docstring)."""
    fixed = qp.lb == qp.ub
    free = ~fixed
    values = np.where(fixed, qp.lb, 0.0)
    xf = values[fixed]
    g = qp.g[free] + qp.H[np.ix_(free, fixed)] @ xf
    reduced = DenseQp(H=qp.H[np.ix_(free, free)], g=g,
                      A_eq=qp.A_eq[:, free], b_eq=qp.b_eq - qp.A_eq[:, fixed] @ xf,
                      G=qp.G[:, free], h=qp.h - qp.G[:, fixed] @ xf,
                      lb=qp.lb[free], ub=qp.ub[free])
    return Reduced(qp=reduced, free=free, fixed_values=values)
