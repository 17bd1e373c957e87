"""Check (a): OSQP re-solves the exported standard form.

OSQP (ADMM, its own LDLᵀ on a quasi-definite system) shares no code with Clarabel (interior point),
so agreement is evidence that Rust handed Clarabel the problem it meant to and read back the
answer correctly. The standard form maps to OSQP's l ≤ A x ≤ u as

    equality rows  [0, m_eq):  l = u = b
    inequality rows [m_eq, m): l = -inf, u = b

and OSQP's multiplier y has Clarabel's sign (Px + q + Aᵀy = 0, y ≥ 0 on an active upper bound),
so y is directly comparable with Rust's z.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import osqp

from .. import tolerances
from .load import QpDump


@dataclass
class OsqpResult:
    x: np.ndarray
    y: np.ndarray
    objective: float
    status: str
    solved: bool
    iterations: int
    polish_status: int      # 1 polished, 0 not attempted, -1 unsuccessful (OSQP's codes)
    run_time: float         # s, OSQP's own setup + solve + polish time
    wall_time: float        # s, around setup() and solve() from Python


def osqp_bounds(d: QpDump) -> tuple[np.ndarray, np.ndarray]:
    lower = np.full(d.m, -np.inf)
    lower[:d.m_eq] = d.b[:d.m_eq]
    return lower, d.b.copy()


def solve(d: QpDump, settings: dict | None = None) -> OsqpResult:
    """Solve one dumped standard form with OSQP (a fresh setup, i.e. a fresh factorisation, per QP,
    which is also what makes the timing comparable with Clarabel's per-solve factorisation)."""
    settings = dict(tolerances.OSQP_SETTINGS if settings is None else settings)
    lower, upper = osqp_bounds(d)
    t0 = time.perf_counter()
    solver = osqp.OSQP()
    # OSQP takes P as its upper triangle, which is how the dump stores it.
    solver.setup(P=d.P_upper, q=d.q, A=d.A, l=lower, u=upper, **settings)
    res = solver.solve(raise_error=False)
    wall = time.perf_counter() - t0
    info = res.info
    status = str(info.status)
    solved = status == "solved"
    x = np.asarray(res.x, dtype=float) if res.x is not None else np.full(d.n, np.nan)
    y = np.asarray(res.y, dtype=float) if res.y is not None else np.full(d.m, np.nan)
    objective = d.standard_objective(x) if solved else float("nan")
    return OsqpResult(x=x, y=y, objective=objective, status=status, solved=solved,
                      iterations=int(info.iter), polish_status=int(getattr(info, "status_polish", 0)),
                      run_time=float(info.run_time), wall_time=wall)
