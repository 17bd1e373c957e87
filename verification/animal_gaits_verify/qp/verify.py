"""`gaits-verify qp DIR`: every dumped QP checked three ways.

(a) OSQP re-solves the exported standard form (osqp_check.py);
(b) CasADi rebuilds the MPC or WBC from the raw inputs alone and solves it with qpOASES
    (casadi_mpc.py, casadi_wbc.py; WBC dynamics from Pinocchio);
(c) numpy checks the KKT conditions of Rust's (x, z) (kkt.py).

Rust's variable layout (needed to compare; documented in core/src/mpc/qp.rs and core/src/wbc/qp.rs):
    MPC  x = [x_1, …, x_N (12 each), u_0, …, u_{N−1} (12 each: FR, FL, RR, RL × xyz)]
    WBC  x = [q̈ (18), f (12: FR, FL, RR, RL × xyz)]
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import tolerances
from . import kkt, load, osqp_check
from .casadi_common import DEFAULT_PLUGINS
from .casadi_mpc import MpcCasadi, horizon_of
from .casadi_wbc import STANDARD_GRAVITY, PinocchioDynamics, WbcCasadi
from .report import Measurement, Row, aggregate, format_table, report_dict, write_json

STAGES = ("osqp", "casadi", "kkt")
TOL = tolerances.QP_TOLERANCES


def rust_mpc_split(d: load.QpDump) -> tuple[np.ndarray, np.ndarray]:
    """(states x_1..x_N as (N, 12), forces u_0..u_{N−1} as (N, 12)) from Rust's x."""
    N = horizon_of(d)
    if d.n != 24 * N:
        raise load.DumpFormatError(f"{d.source}: MPC with N = {N} must have 24N = {24 * N} variables, has {d.n}")
    return d.x[:12 * N].reshape(N, 12), d.x[12 * N:].reshape(N, 12)


def rust_wbc_split(d: load.QpDump) -> tuple[np.ndarray, np.ndarray]:
    """(q̈ (18), f (12)) from Rust's x."""
    if d.n != 30:
        raise load.DumpFormatError(f"{d.source}: WBC must have 30 variables, has {d.n}")
    return d.x[:18], d.x[18:]


def qp_label(d: load.QpDump) -> str:
    """How a QP is named in the report: robot/id (the dump's ids restart per robot)."""
    return f"{d.robot}/{d.id}"


def objective_error(candidate: float, rust: float) -> float:
    """|J − J_rust| / max(1, |J_rust|, |J|) (tolerances.py, QP section)."""
    if not (np.isfinite(candidate) and np.isfinite(rust)):
        return float("inf")
    return abs(candidate - rust) / max(1.0, abs(rust), abs(candidate))


def _max_abs(a) -> float:
    a = np.asarray(a, dtype=float)
    if not a.size:
        return 0.0
    return float(np.max(np.abs(a))) if np.all(np.isfinite(a)) else float("inf")


@dataclass
class QpOutcome:
    kind: str
    qp_id: str
    measurements: list[Measurement]
    timings: dict[str, float] = field(default_factory=dict)   # s, per stage (our wall time)
    solver_times: dict[str, float] = field(default_factory=dict)  # s, solver-only: rust, osqp, casadi


class Verifier:
    """Holds what is built once (CasADi solvers per kind, Pinocchio models per robot) and checks
    one QP at a time."""

    def __init__(self, plugins: dict | str | None = None, gravity=STANDARD_GRAVITY, stages=STAGES):
        """plugins: the CasADi conic plugin per kind ({"mpc": ..., "wbc": ...}), one name for both,
        or None for DEFAULT_PLUGINS."""
        unknown = set(stages) - set(STAGES)
        if unknown:
            raise ValueError(f"unknown stages {sorted(unknown)}; choose from {STAGES}")
        if isinstance(plugins, str):
            plugins = {k: plugins for k in load.KINDS}
        self.plugins = {**DEFAULT_PLUGINS, **(plugins or {})}
        self.stages = tuple(stages)
        self.gravity = np.asarray(gravity, dtype=float)
        self.dynamics = PinocchioDynamics(gravity)
        self._mpc: dict[int, MpcCasadi] = {}
        self._wbc: WbcCasadi | None = None
        self.build_times: dict[str, float] = {}

    def mpc_solver(self, horizon: int) -> MpcCasadi:
        if horizon not in self._mpc:
            t0 = time.perf_counter()
            self._mpc[horizon] = MpcCasadi(horizon, self.plugins["mpc"])
            self.build_times[f"casadi-mpc-N{horizon}"] = time.perf_counter() - t0
        return self._mpc[horizon]

    def wbc_solver(self) -> WbcCasadi:
        if self._wbc is None:
            t0 = time.perf_counter()
            self._wbc = WbcCasadi(self.plugins["wbc"])
            self.build_times["casadi-wbc"] = time.perf_counter() - t0
        return self._wbc

    # ----------------------------------------------------------------------------------------
    def check(self, d: load.QpDump) -> QpOutcome:
        out = QpOutcome(d.kind, qp_label(d), [])
        add = self._adder(d, out)
        ok = d.status in load.OK_STATUSES
        add("rust-status", 0.0 if ok else 1.0, {"status": d.status, "iterations": d.iterations})
        out.solver_times["rust"] = d.solve_time
        if not ok:
            # x and z are the previous solve's (QpSolver::solve copies them only on success), and a
            # Rejected MPC did not even update the standard form: nothing else is meaningful.
            return out

        if d.kind == "mpc":
            rust_states, rust_forces = rust_mpc_split(d)
            rust_qdd = None
            weight = d.inputs["body"]["mass"] * float(np.linalg.norm(d.inputs["gravity"]))
            dyn = None
        else:
            rust_qdd, rust_forces = rust_wbc_split(d)
            t0 = time.perf_counter()
            dyn = self.dynamics.evaluate(d.robot, d.inputs["q"], d.inputs["v"])
            out.timings["dynamics"] = time.perf_counter() - t0
            weight = dyn.total_mass * float(np.linalg.norm(self.gravity))

        def qdd_error(qdd_a, qdd_b):
            return _max_abs(dyn.M @ (np.asarray(qdd_a) - np.asarray(qdd_b))) / weight

        osqp_res = None
        if "osqp" in self.stages:
            t0 = time.perf_counter()
            osqp_res = osqp_check.solve(d)
            out.timings["osqp"] = time.perf_counter() - t0
            out.solver_times["osqp"] = osqp_res.run_time
            add("osqp-status", 0.0 if osqp_res.solved else 1.0,
                {"status": osqp_res.status, "iterations": osqp_res.iterations, "polish": osqp_res.polish_status})
            if osqp_res.solved:
                # OSQP solved the same standard form: its x has Rust's layout.
                osqp_first, osqp_forces = _split_like_rust(d, osqp_res.x)
                add("osqp-solution", _max_abs(osqp_forces - rust_forces) / weight,
                    {"max_abs_N": _max_abs(osqp_forces - rust_forces)})
                if d.kind == "wbc":
                    add("osqp-qdd", qdd_error(osqp_first, rust_qdd), {"max_abs_qdd": _max_abs(osqp_first - rust_qdd)})
                add("osqp-objective", objective_error(osqp_res.objective, d.objective),
                    {"osqp": osqp_res.objective, "rust": d.objective})

        if "casadi" in self.stages:
            solver = self.mpc_solver(horizon_of(d)) if d.kind == "mpc" else self.wbc_solver()  # built once, not timed
            t0 = time.perf_counter()
            cas = solver.solve(d) if d.kind == "mpc" else solver.solve(d, dyn)
            out.timings["casadi"] = time.perf_counter() - t0
            out.solver_times["casadi"] = cas.solver_time
            add("casadi-status", 0.0 if cas.solved else 1.0, {"status": cas.status, "iterations": cas.iterations})
            if cas.solved:
                detail = {"max_abs_N": _max_abs(cas.forces - rust_forces)}
                if d.kind == "mpc":
                    detail["max_abs_state"] = _max_abs(cas.states - rust_states)
                add("casadi-solution", _max_abs(cas.forces - rust_forces) / weight, detail)
                if d.kind == "wbc":
                    add("casadi-qdd", qdd_error(cas.qdd, rust_qdd), {"max_abs_qdd": _max_abs(cas.qdd - rust_qdd)})
                add("casadi-objective", objective_error(cas.objective, d.objective),
                    {"casadi": cas.objective, "rust": d.objective, "constant": cas.constant})
                if osqp_res is not None and osqp_res.solved:
                    _, osqp_forces = _split_like_rust(d, osqp_res.x)
                    add("casadi-vs-osqp", _max_abs(cas.forces - osqp_forces) / weight,
                        {"max_abs_N": _max_abs(cas.forces - osqp_forces)})

        if "kkt" in self.stages:
            t0 = time.perf_counter()
            r = kkt.residuals(d)
            out.timings["kkt"] = time.perf_counter() - t0
            add("kkt-primal", r.primal, {"eq_residual": r.eq_residual, "ineq_violation": r.ineq_violation})
            add("kkt-dual", r.dual, {"dual_residual": r.dual_residual})
            add("kkt-complementarity", r.complementarity, {"gap": r.gap, "max_product": r.max_product})
            add("kkt-dual-sign", r.dual_sign, {"min_z_ineq": r.min_z_ineq})
        return out

    @staticmethod
    def _adder(d: load.QpDump, out: QpOutcome):
        def add(check: str, error: float, detail: dict | None = None):
            tol = TOL[check]
            out.measurements.append(Measurement(check, d.kind, qp_label(d), float(error), tol.value, tol.unit,
                                                detail or {}, d.source))
        return add


def _split_like_rust(d: load.QpDump, x: np.ndarray):
    """Split a standard-form solution (OSQP's, same variables as Rust's) as rust_*_split does."""
    if d.kind == "mpc":
        N = horizon_of(d)
        return x[:12 * N].reshape(N, 12), x[12 * N:].reshape(N, 12)
    return x[:18], x[18:]


# --------------------------------------------------------------------------------------------
@dataclass
class QpRun:
    directory: Path
    outcomes: list[QpOutcome]
    rows: list[Row]
    meta: dict

    @property
    def passed(self) -> bool:
        return all(r.ok for r in self.rows) and bool(self.outcomes)

    @property
    def measurements(self) -> list[Measurement]:
        return [m for o in self.outcomes for m in o.measurements]


_worker_verifier: Verifier | None = None


def _init_worker(plugins, gravity, stages):
    global _worker_verifier
    _worker_verifier = Verifier(plugins=plugins, gravity=gravity, stages=stages)


def _check_line(item: tuple[str, str]) -> QpOutcome:
    where, line = item
    return _worker_verifier.check(load.parse_line(where, line))


def gravity_from_dumps(directory: Path) -> tuple[np.ndarray, str]:
    """The WBC inputs carry no gravity; take the MPC's (same controller) if there is an MPC dump."""
    path = load.dump_path(directory, "mpc")
    if path.is_file():
        for d in load.iter_dump(path, limit=1):
            return np.asarray(d.inputs["gravity"], dtype=float), f"{path.name} (first MPC record)"
    return np.asarray(STANDARD_GRAVITY, dtype=float), "standard gravity (no MPC dump)"


def _percentiles(values) -> dict:
    v = np.asarray([x for x in values if np.isfinite(x)], dtype=float)
    if not v.size:
        return {}
    return {"n": int(v.size), "mean": float(v.mean()), "p50": float(np.median(v)),
            "p99": float(np.quantile(v, 0.99)), "max": float(v.max())}


def timing_summary(outcomes: list[QpOutcome]) -> dict:
    summary = {}
    for kind in load.KINDS:
        os_ = [o for o in outcomes if o.kind == kind]
        if not os_:
            continue
        stages = sorted({s for o in os_ for s in o.timings})
        summary[kind] = {
            "per_qp_total_s": _percentiles([sum(o.timings.values()) for o in os_]),
            **{f"{s}_s": _percentiles([o.timings[s] for o in os_ if s in o.timings]) for s in stages},
            **{f"solver_{s}_s": _percentiles([o.solver_times[s] for o in os_ if s in o.solver_times])
               for s in ("rust", "osqp", "casadi")},
        }
    return summary


def verify_dir(directory, every: int = 1, limit: int | None = None, kinds=load.KINDS, plugins: dict | str | None = None,
               stages=STAGES, progress: bool = True, verifier: Verifier | None = None, jobs: int = 1) -> QpRun:
    """Check every selected QP of directory/{mpc,wbc}.jsonl. `verifier` lets callers (the tests)
    reuse the CasADi solvers already built; its plugins, stages and gravity are then used. `jobs` > 1
    checks QPs in that many worker processes (each builds its own solvers once)."""
    directory = Path(directory)
    present = [k for k in kinds if load.dump_path(directory, k).is_file()]
    if not present:
        raise FileNotFoundError(f"no {' or '.join(f'{k}.jsonl' for k in kinds)} in {directory}")
    gravity, gravity_source = gravity_from_dumps(directory)
    if verifier is None:
        verifier = Verifier(plugins=plugins, gravity=gravity, stages=stages)
    elif not np.allclose(verifier.gravity, gravity):
        raise ValueError(f"verifier gravity {verifier.gravity} differs from the dumps' {gravity}")
    stages = verifier.stages
    outcomes: list[QpOutcome] = []
    t_start = time.perf_counter()
    pool = None
    if jobs > 1:
        import multiprocessing
        # Each worker builds its own Verifier (CasADi solvers, Pinocchio models) once, after the fork.
        pool = multiprocessing.get_context("fork").Pool(
            jobs, initializer=_init_worker, initargs=(verifier.plugins, verifier.gravity.tolist(), verifier.stages))
    try:
        for kind in present:
            path = load.dump_path(directory, kind)
            total = load.selected_count(path, every, limit)
            lines = load.iter_lines(path, every, limit)
            if pool is None:
                results = (verifier.check(load.parse_line(where, line)) for where, line in lines)
            else:
                results = pool.imap(_check_line, lines, chunksize=2)
            bar = None
            if progress:
                from tqdm import tqdm
                bar = tqdm(total=total, desc=f"qp {kind}", unit="QP", leave=True)
            try:
                for outcome in results:
                    outcomes.append(outcome)
                    if bar is not None:
                        bar.update(1)
            finally:
                if bar is not None:
                    bar.close()
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    elapsed = time.perf_counter() - t_start
    rows = aggregate([m for o in outcomes for m in o.measurements])
    meta = {
        "directory": str(directory),
        "selection": {"every": every, "limit_per_kind": limit, "kinds": present},
        "jobs": jobs,
        "qps": {k: sum(o.kind == k for o in outcomes) for k in present},
        "casadi_solvers": verifier.plugins,
        "osqp_settings": tolerances.OSQP_SETTINGS,
        "wbc_gravity": gravity.tolist(),
        "wbc_gravity_source": gravity_source,
        "elapsed_s": elapsed,
        "build_s": verifier.build_times,
        "timing": timing_summary(outcomes),
        "tolerances": {name: {"kind": t.kind, "value": t.value, "floor": t.floor, "unit": t.unit, "why": t.why}
                       for name, t in TOL.items()},
    }
    return QpRun(directory, outcomes, rows, meta)


def write_report(run: QpRun, out: Path | None = None) -> Path:
    path = Path(out) if out is not None else run.directory / "qp_report.json"
    return write_json(path, report_dict(run.rows, run.meta, run.measurements))


def summary_text(run: QpRun) -> str:
    lines = [format_table(run.rows), ""]
    for kind, t in run.meta["timing"].items():
        tot = t.get("per_qp_total_s", {})
        parts = [f"{s[:-2]} {1e3 * t[s]['p50']:.2f}" for s in sorted(t) if s.endswith("_s") and not s.startswith(("per_qp", "solver_")) and t[s]]
        if tot:
            lines.append(f"{kind}: {run.meta['qps'][kind]} QPs, per-QP verification cost p50 {1e3 * tot['p50']:.1f} ms "
                         f"(mean {1e3 * tot['mean']:.1f}, max {1e3 * tot['max']:.1f}); stages p50 ms: " + ", ".join(parts))
    build = json.dumps({k: round(v, 2) for k, v in run.meta["build_s"].items()}) if run.meta["build_s"] else "(in the worker processes)"
    lines.append(f"elapsed {run.meta['elapsed_s']:.1f} s with {run.meta['jobs']} process(es); CasADi build {build}")
    lines.append("PASS" if run.passed else "FAIL")
    return "\n".join(lines)
