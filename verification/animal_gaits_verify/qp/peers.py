"""Other QP solvers on the dumped QPs, for the QP bench (bench_qp.py): each gets the dumped standard
form (load.QpDump) and returns the forces it found and what its solve cost.

Every peer starts from the same data, the standard form as scipy CSC matrices, and is timed with
`time.perf_counter` from there to its answer:

    total    the peer's re-formulation of the standard form (the MPC's condensing for the dense
             solvers, the OCP reordering for HPIPM, the dense copy for the WBC's dense solvers),
             its setup (factorisations, workspaces: built fresh per QP, as Rust re-formulates each
             QP) and its solve, each through its Python binding
    solver   the solver's call alone (setup and solve), its data already in its shape

Settings (tolerances.BENCH_PEER_SETTINGS) ask each solver for an answer within the verification's
force bound; the accuracy column of the bench checks that they got one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .. import tolerances
from . import reference
from .load import QpDump
from .reformulate import NX, DenseQp, apply_bounds, condense_mpc, dense_qp, eliminate_fixed, split_rows


@dataclass
class PeerResult:
    forces: np.ndarray      # the solution's force entries (MPC: all u_k, WBC: f), N
    solved: bool
    total: float            # s, see the module docstring
    solver: float           # s
    status: str = ""
    extra: dict = field(default_factory=dict)


def force_slice(d: QpDump) -> slice:
    """Where the forces are in the standard-form x: MPC [x_1..x_N, u_0..u_{N-1}], WBC [q̈ (18), f (12)]."""
    if d.kind == "mpc":
        return slice(NX * len(d.inputs["yaw"]), d.n)
    return slice(18, d.n)


def settings(name: str) -> dict:
    return dict(tolerances.BENCH_PEER_SETTINGS[name])


# ---------------------------------------------------------------- dense: DAQP, ProxQP

def _to_dense(d: QpDump):
    """The dense shape of d and the map from that shape's solution to the forces: for the MPC
    the condensed QP in the stance forces alone (the swing forces, pinned to 0, substituted out)."""
    if d.kind == "mpc":
        reduced = eliminate_fixed(condense_mpc(d, len(d.inputs["yaw"])))
        return reduced.qp, reduced.expand
    forces = force_slice(d)
    return dense_qp(d), lambda x: x[forces]


def _daqp(qp: DenseQp):
    import daqp
    A = np.vstack([qp.A_eq, qp.G])
    fixed = qp.lb == qp.ub
    upper = np.concatenate([qp.ub, qp.b_eq, qp.h])
    lower = np.concatenate([qp.lb, qp.b_eq, np.full(qp.h.size, -np.inf)])
    sense = np.concatenate([np.where(fixed, 5, 0), np.full(qp.b_eq.size, 5), np.zeros(qp.h.size)]).astype(np.int32)
    x, _, flag, _ = daqp.solve(qp.H, qp.g, A, upper, lower, sense, **settings("daqp"))
    return np.asarray(x), flag == 1, f"exitflag {flag}"


def _proxqp(qp: DenseQp):
    from proxsuite import proxqp
    solver = proxqp.dense.QP(qp.n, qp.b_eq.size, qp.h.size, True)
    for key, value in settings("proxqp").items():
        setattr(solver.settings, key, value)
    solver.init(qp.H, qp.g, qp.A_eq if qp.b_eq.size else None, qp.b_eq if qp.b_eq.size else None,
                qp.G, np.full(qp.h.size, -1e20), qp.h, qp.lb, qp.ub)
    solver.solve()
    status = solver.results.info.status
    return np.asarray(solver.results.x), status == proxqp.QPSolverOutput.PROXQP_SOLVED, str(status)


def dense_peer(solve):
    def run(d: QpDump) -> PeerResult:
        t0 = time.perf_counter()
        qp, forces = _to_dense(d)
        t1 = time.perf_counter()
        x, ok, status = solve(qp)
        t2 = time.perf_counter()
        return PeerResult(forces=forces(x), solved=bool(ok and np.all(np.isfinite(x))), total=t2 - t0,
                          solver=t2 - t1, status=status, extra={"reformulate": t1 - t0})
    return run


# ---------------------------------------------------------------- sparse: PIQP, Clarabel, OSQP

def piqp_peer(d: QpDump) -> PeerResult:
    import piqp
    t0 = time.perf_counter()
    A_eq, A_in = d.A[:d.m_eq].tocsc(), d.A[d.m_eq:].tocsc()
    P = d.P
    t1 = time.perf_counter()
    solver = piqp.SparseSolver()
    for key, value in settings("piqp").items():
        setattr(solver.settings, key, value)
    solver.setup(P, d.q, A_eq, d.b[:d.m_eq], A_in, None, d.b[d.m_eq:])
    status = solver.solve()
    t2 = time.perf_counter()
    x = np.asarray(solver.result.x)
    return PeerResult(forces=x[force_slice(d)], solved=status == piqp.PIQP_SOLVED, total=t2 - t0, solver=t2 - t1,
                      status=str(status))


def clarabel_solve(d: QpDump, options: dict):
    import clarabel
    s = clarabel.DefaultSettings()
    for key, value in options.items():
        setattr(s, key, value)
    cones = [clarabel.ZeroConeT(d.m_eq), clarabel.NonnegativeConeT(d.m_ineq)]
    solver = clarabel.DefaultSolver(d.P_upper, d.q, d.A, d.b, cones, s)
    sol = solver.solve()
    return np.asarray(sol.x), str(sol.status)


def clarabel_peer(d: QpDump) -> PeerResult:
    t0 = time.perf_counter()
    x, status = clarabel_solve(d, settings("clarabel"))
    t1 = time.perf_counter()
    return PeerResult(forces=x[force_slice(d)], solved=status in ("Solved", "AlmostSolved"), total=t1 - t0,
                      solver=t1 - t0, status=status)


def osqp_peer(d: QpDump) -> PeerResult:
    import osqp
    t0 = time.perf_counter()
    lower = np.concatenate([d.b[:d.m_eq], np.full(d.m_ineq, -np.inf)])
    t1 = time.perf_counter()
    solver = osqp.OSQP()
    solver.setup(P=d.P_upper, q=d.q, A=d.A, l=lower, u=d.b, **settings("osqp"))
    res = solver.solve(raise_error=False)
    t2 = time.perf_counter()
    status = str(res.info.status)
    x = np.asarray(res.x, dtype=float) if res.x is not None else np.full(d.n, np.nan)
    return PeerResult(forces=x[force_slice(d)], solved=status == "solved", total=t2 - t0, solver=t2 - t1,
                      status=status)


def reference_forces(d: QpDump) -> tuple[np.ndarray, bool] | None:
    """The accuracy reference's forces (qp/reference.py: tight Clarabel, polished) and whether the
    polish was kept; None if Clarabel did not end Solved."""
    ref = reference.reference(d)
    return None if ref is None else (ref.x[force_slice(d)], ref.polished)


# ---------------------------------------------------------------- HPIPM (CasADi), MPC only

HPIPM_ANSWERED = (0, 1)


class HpipmMpc:
    """The MPC in HPIPM's OCP shape through CasADi's conic 'hpipm': variables [x_0 u_0 x_1 u_1 …
    x_N], rows [gap_0 lincon_0 gap_1 lincon_1 … lincon_N] with gap_k = A_k x_k + B_k u_k − x_{k+1}.
    x_0 is a variable fixed by its bounds (its A_0 block is zero: Rust moved A_0 x_0 into the
    dynamics' right-hand side, which is the gap's constant here). The single-entry rows (force
    bounds, swing pins, roll and pitch limits) are variable bounds; the friction rows are
    stage k's lincon. Built once per dump shape: the controller keeps the pattern fixed."""

    def __init__(self, d: QpDump):
        import casadi as ca
        N = self.N = len(d.inputs["yaw"])
        ns = NX * N
        nu = (d.n - ns) // N
        self.ns = ns
        # Standard-form column of each OCP variable; x_0 (12 columns) has none (-1).
        order = [-1] * NX
        for k in range(N):
            order += list(range(ns + nu * k, ns + nu * (k + 1)))
            order += list(range(NX * k, NX * (k + 1)))
        self.order = np.array(order)
        std_cols = self.order >= 0
        self.new_of_std = np.empty(d.n, dtype=int)
        self.new_of_std[self.order[std_cols]] = np.nonzero(std_cols)[0]
        A = d.A.tocsr()
        self.split = split_rows(A[ns:], d.m_eq - ns)
        general = self.split.in_general + ns          # rows of A; each touches one stage's u_k
        coo = A[general].tocoo()
        if np.any(coo.col < ns):
            raise ValueError(f"{d.source}: a general inequality row on the states; HPIPM's shape expects bounds there")
        row_stage = np.zeros(general.size, dtype=int)
        row_stage[coo.row] = (coo.col - ns) // nu
        self.general = general[np.argsort(row_stage, kind="stable")]
        ng = np.bincount(row_stage, minlength=N + 1).tolist()
        # The OCP rows: per stage k the 12 dynamics rows (negated), then its general rows.
        rows, signs = [], []
        at = 0
        for k in range(N):
            rows += list(range(NX * k, NX * (k + 1)))
            signs += [-1.0] * NX
            rows += list(self.general[at:at + ng[k]])
            signs += [1.0] * ng[k]
            at += ng[k]
        self.rows, self.signs = np.array(rows), np.array(signs)
        nw = self.order.size
        self.nw = nw
        A_ocp = self._a_ocp(d)
        H_ocp = self._h_ocp(d)
        opts = {"N": N, "nx": [NX] * (N + 1), "nu": [nu] * N + [0], "ng": ng,
                "hpipm": dict(tolerances.BENCH_PEER_SETTINGS["hpipm"]), "error_on_fail": False}
        self._ca = ca
        self.h_sp = ca.Sparsity(nw, nw, H_ocp.indptr.tolist(), H_ocp.indices.tolist())
        self.a_sp = ca.Sparsity(A_ocp.shape[0], nw, A_ocp.indptr.tolist(), A_ocp.indices.tolist())
        self.solver = ca.conic("mpc_hpipm", "hpipm", {"h": self.h_sp, "a": self.a_sp}, opts)

    def _a_ocp(self, d: QpDump) -> sp.csc_matrix:
        A = d.A.tocsr()[self.rows].multiply(self.signs[:, None]).tocsr()
        coo = A.tocoo()
        M = sp.csc_matrix((coo.data, (coo.row, self.new_of_std[coo.col])), shape=(self.rows.size, self.nw))
        M.sort_indices()
        return M

    def _h_ocp(self, d: QpDump) -> sp.csc_matrix:
        coo = d.P.tocoo()
        M = sp.csc_matrix((coo.data, (self.new_of_std[coo.row], self.new_of_std[coo.col])), shape=(self.nw, self.nw))
        M.sort_indices()
        return M

    def __call__(self, d: QpDump) -> PeerResult:
        ca = self._ca
        t0 = time.perf_counter()
        H, A = self._h_ocp(d), self._a_ocp(d)
        g = np.zeros(self.nw)
        g[self.new_of_std] = d.q
        b = d.b[self.rows] * self.signs               # gap rows: -b (= A_k x_k + B_k u_k - x_{k+1}); lincon: b
        lba = np.where(self.signs < 0, b, -np.inf)
        uba = b
        bounds_lb, bounds_ub = np.full(d.n, -np.inf), np.full(d.n, np.inf)
        apply_bounds(d.A.tocsr()[self.ns:], d.b[self.ns:], self.split, bounds_lb, bounds_ub)
        lbx, ubx = np.empty(self.nw), np.empty(self.nw)
        lbx[self.new_of_std], ubx[self.new_of_std] = bounds_lb, bounds_ub
        lbx[:NX] = ubx[:NX] = d.inputs["x0"]
        args = dict(h=ca.DM(self.h_sp, H.data), g=g, a=ca.DM(self.a_sp, A.data), lba=lba, uba=uba, lbx=lbx, ubx=ubx)
        t1 = time.perf_counter()
        out = self.solver(**args)
        t2 = time.perf_counter()
        w = np.asarray(out["x"], dtype=float).ravel()
        stats = self.solver.stats()
        x = w[self.new_of_std]
        # 0 converged, 1 the iteration limit (its budget, see tolerances.BENCH_PEER_SETTINGS["hpipm"]).
        solved = stats.get("return_status") in HPIPM_ANSWERED and bool(np.all(np.isfinite(w)))
        return PeerResult(forces=x[force_slice(d)], solved=solved, total=t2 - t0,
                          solver=t2 - t1, status=str(stats.get("return_status", "")),
                          extra={"t_wall_solver": float(stats.get("t_wall_solver", np.nan))})


def peers_for(kind: str) -> list[str]:
    """The peer names the bench runs for a kind, in the order it runs them."""
    names = ["daqp", "proxqp", "piqp", "clarabel", "osqp"]
    return (["daqp", "hpipm"] + names[1:]) if kind == "mpc" else names


SIMPLE_PEERS = {
    "daqp": dense_peer(_daqp),
    "proxqp": dense_peer(_proxqp),
    "piqp": piqp_peer,
    "clarabel": clarabel_peer,
    "osqp": osqp_peer,
}
