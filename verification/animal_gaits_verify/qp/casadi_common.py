"""What the two CasADi re-formulations (casadi_mpc.py, casadi_wbc.py) share: the solver plugin
choice, quieting qpOASES's banner, and the result record."""

from __future__ import annotations

import contextlib
import os
import sys
import time
from dataclasses import dataclass

import numpy as np

# The CasADi solvers are active-set methods: they return the exact minimizer of the identified
# active set (to linear-algebra round-off) and share no code with Clarabel (interior point) or
# OSQP (ADMM). Per kind, measured on 1,485 dumped QPs of three robots (README, "QP checks"):
#   WBC  qpOASES (online active set, Ferreau et al.): ~1.5 ms per QP; it hot-starts from the
#        previous QP's active set, which suits the WBC's small, slowly changing problem.
#   MPC  DAQP (dual active set, Arnström et al. 2022): ~20 ms per condensed MPC (252 variables,
#        378 rows, cold start). qpOASES works too (same solutions to 1e-6 N) but costs 0.2-1 s per
#        MPC: its hot start from a QP one MPC period (or, subsampled, many periods) away needs
#        500-900 working-set changes, and a run of 300 MPCs would take minutes.
# Any other conic plugin of the casadi wheel can be chosen with --casadi-solver.
# WBC: DAQP as well. qpOASES failed its initialisation on every Aliengo WBC QP of the walking
# dumps ("Initialisation failed"), on the swing feet's degenerate rows (0 <= f_z <= 0 plus the
# pyramid); DAQP (an independent C implementation) solves them all, to 1e-13 of OSQP.
DEFAULT_PLUGINS = {"mpc": "daqp", "wbc": "daqp"}
PLUGIN_OPTIONS = {
    # hessian_type posdef: both QPs are strictly convex (R > 0 on every force; WBC regularization
    # > 0 on every acceleration), which lets qpOASES use its Cholesky path. nWSR: active-set changes
    # allowed per solve; the MPC needs a few hundred from a cold start.
    "qpoases": {"printLevel": "none", "sparse": False, "hessian_type": "posdef", "nWSR": 100000,
                "error_on_fail": False},
    # primal_tol: the allowed constraint violation of DAQP's termination (default 1e-6, in row
    # units: N, rad); 1e-10 costs nothing measurable.
    "daqp": {"error_on_fail": False, "daqp": {"primal_tol": 1e-10}},
    "proxqp": {"error_on_fail": False},
    "piqp": {"error_on_fail": False},
    "osqp": {"error_on_fail": False},  # not independent of check (a); only for experiments
}
# Python clarabel is the same Rust core Rust uses: never an independent check.
FORBIDDEN_PLUGINS = ("clarabel",)


def friction_rows(f, mu) -> list:
    """The four friction rows of the force f = (f_x, f_y, f_z), each ≤ 0: ±f_x ± f_y ≤ μ f_z, the
    square pyramid inscribed in the Coulomb cone with its vertices on the world axes (as the
    controller's core/src/qp/contact_force.rs states it; written here from that statement alone)."""
    return [sx * f[0] + sy * f[1] - mu * f[2] for sx in (1, -1) for sy in (1, -1)]


def plugin_options(plugin: str) -> dict:
    if plugin in FORBIDDEN_PLUGINS:
        raise ValueError(f"{plugin} is the solver under test (same Rust core), not an independent check")
    return dict(PLUGIN_OPTIONS.get(plugin, {"error_on_fail": False}))


@contextlib.contextmanager
def quiet_stdout():
    """Silence C-level stdout (qpOASES prints its licence banner when a solver is instantiated)."""
    sys.stdout.flush()
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # e.g. pytest capture without a real fd
        yield
        return
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), fd)
            yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, fd)
        os.close(saved)


@dataclass
class CasadiResult:
    """One QP solved by the CasADi re-formulation, mapped to the quantities compared with Rust."""

    forces: np.ndarray          # MPC: (N, 12) u_k; WBC: (12,) f
    qdd: np.ndarray | None      # WBC: (18,) q̈; MPC: None
    states: np.ndarray | None   # MPC: (N, 12) x_1..x_N; WBC: None
    full_cost: float            # the documented cost at the solution (constant included)
    constant: float             # the part of full_cost that the standard form drops
    status: str
    solved: bool
    iterations: int
    solver_time: float          # s, the conic solver alone (CasADi's t_wall_solver)
    wall_time: float            # s, the whole qpsol call (evaluating H, A from the parameters too)

    @property
    def objective(self) -> float:
        """Comparable with Rust's objective (½xᵀPx + qᵀx, no constant)."""
        return self.full_cost - self.constant


def run_qpsol(solver, args: dict) -> tuple[np.ndarray, dict, float]:
    """Call a qpsol Function; returns (x, stats, wall time). qpOASES prints its banner on the first
    solve of each instance, so stdout is silenced around the call (an fd swap: microseconds)."""
    with quiet_stdout():
        t0 = time.perf_counter()
        out = solver(**args)
        wall = time.perf_counter() - t0
    return np.asarray(out["x"], dtype=float).ravel(), solver.stats(), wall


def solver_succeeded(plugin: str, stats: dict) -> bool:
    if "success" in stats:
        return bool(stats["success"])
    return str(stats.get("return_status", "")).lower() in ("successful return.", "solved", "success")
