"""Solve times on the dumped QPs: OSQP and CasADi's solver next to Rust's recorded Clarabel time.

    python -m animal_gaits_verify.bench_qp DIR [--every K] [--limit N] [--casadi-mpc-solver daqp] [--casadi-wbc-solver qpoases] [--out FILE]

In one run, for every selected QP of DIR/{mpc,wbc}.jsonl: OSQP on the exported standard form (the
settings of the verification, tolerances.OSQP_SETTINGS, i.e. eps 1e-10: far tighter than Rust's
1e-7, so this is the cost of a reference solution, not a like-for-like race) and the CasADi
re-formulation (casadi_mpc / casadi_wbc; the WBC's Pinocchio dynamics are evaluated outside the
timed region). Printed per kind: p50 and p99 of each, Rust's recorded `solve_time` p50 and p99,
and the ratios OSQP/Rust and CasADi/Rust (of the p50s and of the p99s).

What each time includes:
    Rust    the dumped solve_time, on the machine and load of the run that dumped it: Clarabel's own
            timer (numeric factorisation + iterations; built once, so no symbolic analysis) for the MPC;
            for the WBC the wall time of the dense active-set solve (or Clarabel's, if selected)
    OSQP    OSQP's run_time: setup (scaling + factorisation) + ADMM + polish attempt, fresh per QP
    CasADi  the conic solver alone (CasADi's t_wall_solver: DAQP for the MPC, cold start; qpOASES for
            the WBC, hot-started from the previous QP's active set) and, as "CasADi call", the whole
            qpsol call including the evaluation of H, g, A from the parameters
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from .qp import load, osqp_check
from .qp.casadi_common import DEFAULT_PLUGINS
from .qp.casadi_mpc import MpcCasadi, horizon_of
from .qp.casadi_wbc import PinocchioDynamics, WbcCasadi
from .qp.verify import gravity_from_dumps


def _pct(values) -> dict:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return {"n": 0, "p50": float("nan"), "p99": float("nan")}
    return {"n": int(v.size), "p50": float(np.median(v)), "p99": float(np.quantile(v, 0.99)),
            "mean": float(v.mean()), "max": float(v.max())}


def bench(directory: Path, every: int = 1, limit: int | None = None, plugins: dict | None = None,
          progress: bool = True) -> dict:
    plugins = {**DEFAULT_PLUGINS, **(plugins or {})}
    gravity, _ = gravity_from_dumps(directory)
    dynamics = PinocchioDynamics(gravity)
    mpc_solvers: dict[int, MpcCasadi] = {}
    wbc_solver = None
    results = {}
    for kind in load.available_kinds(directory):
        path = load.dump_path(directory, kind)
        rust, osqp_t, cas_t, cas_call = [], [], [], []
        failures = {"rust": 0, "osqp": 0, "casadi": 0}
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=load.selected_count(path, every, limit), desc=f"bench {kind}", unit="QP")
        for d in load.iter_dump(path, every, limit):
            if bar is not None:
                bar.update(1)
            if d.status not in load.OK_STATUSES:
                failures["rust"] += 1
                continue
            rust.append(d.solve_time)
            o = osqp_check.solve(d)
            osqp_t.append(o.run_time if o.solved else np.nan)
            failures["osqp"] += not o.solved
            if kind == "mpc":
                N = horizon_of(d)
                if N not in mpc_solvers:
                    mpc_solvers[N] = MpcCasadi(N, plugins["mpc"])
                c = mpc_solvers[N].solve(d)
            else:
                if wbc_solver is None:
                    wbc_solver = WbcCasadi(plugins["wbc"])
                dyn = dynamics.evaluate(d.robot, d.inputs["q"], d.inputs["v"])   # not timed
                c = wbc_solver.solve(d, dyn)
            cas_t.append(c.solver_time if c.solved else np.nan)
            cas_call.append(c.wall_time if c.solved else np.nan)
            failures["casadi"] += not c.solved
        if bar is not None:
            bar.close()
        r, o, c, cc = _pct(rust), _pct(osqp_t), _pct(cas_t), _pct(cas_call)
        results[kind] = {
            "qps": len(rust), "failures": failures, "casadi_solver": plugins[kind], "rust": r, "osqp": o, "casadi": c,
            "casadi_call": cc,
            "ratio_osqp_rust": {"p50": o["p50"] / r["p50"], "p99": o["p99"] / r["p99"]},
            "ratio_casadi_rust": {"p50": c["p50"] / r["p50"], "p99": c["p99"] / r["p99"]},
        }
    return results


def format_results(results: dict) -> str:
    ms = lambda v: f"{1e3 * v:9.3f}"  # noqa: E731
    header = (f"{'kind':4}  {'QPs':>5}  {'Rust p50':>9}  {'Rust p99':>9}  {'OSQP p50':>9}  {'OSQP p99':>9}  "
              f"{'CasADi p50':>10}  {'CasADi p99':>10}  {'OSQP/Rust p50,p99':>18}  {'CasADi/Rust p50,p99':>20}   (ms)")
    lines = [header, "-" * len(header)]
    for kind, r in results.items():
        c = r["casadi"]
        lines.append(
            f"{kind:4}  {r['qps']:5d}  {ms(r['rust']['p50'])}  {ms(r['rust']['p99'])}  {ms(r['osqp']['p50'])}  "
            f"{ms(r['osqp']['p99'])}  {ms(c['p50']):>10}  {ms(c['p99']):>10}  "
            f"{r['ratio_osqp_rust']['p50']:8.1f},{r['ratio_osqp_rust']['p99']:8.1f}  "
            f"{r['ratio_casadi_rust']['p50']:9.2f},{r['ratio_casadi_rust']['p99']:9.2f}")
    lines.append("CasADi = the conic solver inside qpsol (" + ", ".join(f"{k}: {r['casadi_solver']}" for k, r in results.items())
                 + "); the whole qpsol call (evaluating H, A from the parameters too) p50: "
                 + ", ".join(f"{k} {1e3 * r['casadi_call']['p50']:.3f} ms" for k, r in results.items()))
    fails = {k: r["failures"] for k, r in results.items() if any(r["failures"].values())}
    if fails:
        lines.append(f"not timed (failed solves): {fails}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m animal_gaits_verify.bench_qp", description=__doc__.split("\n\n")[0])
    parser.add_argument("dir", metavar="DIR", help="directory with mpc.jsonl and/or wbc.jsonl")
    parser.add_argument("--every", type=int, default=1, metavar="K")
    parser.add_argument("--limit", type=int, default=None, metavar="N", help="at most N QPs per kind")
    parser.add_argument("--casadi-mpc-solver", default=DEFAULT_PLUGINS["mpc"], metavar="PLUGIN")
    parser.add_argument("--casadi-wbc-solver", default=DEFAULT_PLUGINS["wbc"], metavar="PLUGIN")
    parser.add_argument("--out", default=None, help="also write the numbers as JSON here")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    directory = Path(args.dir)
    if not load.available_kinds(directory):
        print(f"error: no mpc.jsonl or wbc.jsonl in {directory}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    plugins = {"mpc": args.casadi_mpc_solver, "wbc": args.casadi_wbc_solver}
    results = bench(directory, args.every, args.limit, plugins, progress=not args.quiet)
    print(format_results(results))
    print(f"({time.perf_counter() - t0:.1f} s)")
    if args.out:
        Path(args.out).write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
