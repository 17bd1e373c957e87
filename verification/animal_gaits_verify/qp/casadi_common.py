"""What the two CasADi re-formulations (casadi_mpc.py, casadi_wbc.py) share: the solver plugin
choice, quieting qpOASES's banner, and the result record."""

from __future__ import annotations

import contextlib
import os
import sys
import time
from dataclasses import dataclass

import numpy as np

# qpOASES (online active set, Ferreau et al.) through CasADi's qpsol: an active-set method gives
# the exact solution of the identified active set (to linear-algebra round-off), shares no code
# with Clarabel (interior point) or OSQP (ADMM), and is fast enough on these sizes (measured in
# bench_qp). Other conic plugins of the casadi wheel can be chosen with --casadi-solver.
DEFAULT_PLUGIN = "qpoases"
PLUGIN_OPTIONS = {
    # hessian_type posdef: both QPs are strictly convex (R > 0 on every force; WBC regularization
    # > 0 on every acceleration), which lets qpOASES use its Cholesky path. nWSR: active-set changes
    # allowed per solve; the MPC needs a few hundred from a cold start.
    "qpoases": {"printLevel": "none", "sparse": False, "hessian_type": "posdef", "nWSR": 100000,
                "error_on_fail": False},
    "daqp": {"error_on_fail": False},
    "proxqp": {"error_on_fail": False},
    "piqp": {"error_on_fail": False},
    "osqp": {"error_on_fail": False},  # not independent of check (a); only for experiments
}
# Python clarabel is the same Rust core Rust uses: never an independent check.
FORBIDDEN_PLUGINS = ("clarabel",)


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
