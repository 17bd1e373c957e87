"""Solve times of the controller's QP solvers and of other QP solvers on the same dumped QPs, in one run.

    python -m animal_gaits_verify.bench_qp DIR [--every K] [--limit N] [--repeats R] [--out FILE]

For every selected QP of DIR/mpc.jsonl and DIR/wbc.jsonl (QP dumps, schema animal_gaits.qp_dump.v1),
in turn: each of the controller's solvers (every name of MpcSolver / WbcSolver, solved by
`gaits qp-bench`, one Rust process for the whole run), then each peer, R times each; so every
solver sees the same QPs under the same load. Printed per kind and solver: p50 and p99 over the QPs
of the per-QP median of the R solves, the ratios to the controller's default solver, and the
accuracy: max |f - f_ref| / (m|g|) over the QP's forces (MPC: all u_k; WBC: f) against Clarabel
at tight tolerances polished on its active set (qp/reference.py, not timed).

What each time includes:
    rust:NAME   the wall time of the controller's solve call (Mpc::solve / Wbc::solve), measured in
                Rust: formulating the QP from the dumped inputs and solving it; the solver is built
                once, as in the controller; the WBC's rigid-body dynamics are computed outside it
    peers       "total": from the standard form (scipy CSC) to the answer: the peer's
                re-formulation, its setup (fresh per QP) and solve, through its Python binding;
                "solver": the solver call alone, its data already in its shape:
      daqp      dense dual active set. MPC: the states eliminated by the dynamics and the swing
                forces (pinned to 0) substituted out (condensing, in total, not in solver): the
                stance forces alone; WBC: the dense standard form
      hpipm     MPC only: HPIPM through CasADi's conic with the OCP structure (x_0 u_0 x_1 ...);
                total includes the reordering; solver is the conic call
      proxqp    dense (ProxQP), on the same dense QPs as daqp
      piqp      sparse interior point on the standard form
      clarabel  Clarabel's Python binding at the controller's settings (the same Rust core)
      osqp      OSQP at the verification's settings (eps 1e-10; looser misses the force bound)
Settings of every peer: tolerances.BENCH_PEER_SETTINGS.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from . import tolerances
from .qp import load, peers
from .qp.rust_server import RustServer

RUST = "rust:"


def _pct(values) -> dict:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return {"n": 0, "p50": float("nan"), "p99": float("nan"), "max": float("nan")}
    return {"n": int(v.size), "p50": float(np.median(v)), "p99": float(np.quantile(v, 0.99)), "max": float(v.max())}


class _Column:
    """One solver's figures over the QPs of a kind."""

    def __init__(self):
        self.total, self.solver, self.error = [], [], []
        self.failures = 0

    def add(self, solved: bool, total: float, solver: float, forces, reference, weight: float) -> None:
        if not solved:
            self.failures += 1
            total = solver = float("nan")
            error = float("nan")
        else:
            error = float(np.max(np.abs(np.asarray(forces) - reference))) / weight
        self.total.append(total)
        self.solver.append(solver)
        self.error.append(error)

    def summary(self) -> dict:
        return {"total": _pct(self.total), "solver": _pct(self.solver), "accuracy": _pct(self.error),
                "failures": self.failures}


def _peer_runner(name: str, first: load.QpDump):
    if name == "hpipm":
        return peers.HpipmMpc(first)       # built once (CasADi's conic), not timed
    return peers.SIMPLE_PEERS[name]


def bench(directory: Path, every: int = 1, limit: int | None = None, repeats: int = 3, progress: bool = True,
          binary: str | None = None) -> dict:
    results = {}
    with RustServer(directory, binary) as server:
        for kind in load.available_kinds(directory):
            if not server.records(kind):
                continue
            path = load.dump_path(directory, kind)
            rust = [RUST + s for s in server.solvers(kind)]
            names = peers.peers_for(kind)
            columns = {label: _Column() for label in rust + names}
            runners: dict = {}
            skipped = {"rust-status": 0, "reference": 0}
            bar = None
            if progress:
                from tqdm import tqdm
                bar = tqdm(total=load.selected_count(path, every, limit), desc=f"bench {kind}", unit="QP")
            qps = unpolished = 0
            for i, d in enumerate(load.iter_dump(path, every, limit)):
                if bar is not None:
                    bar.update(1)
                if d.status not in load.OK_STATUSES:
                    skipped["rust-status"] += 1
                    continue
                found = peers.reference_forces(d)
                if found is None:
                    skipped["reference"] += 1
                    continue
                reference, polished = found
                unpolished += not polished
                qps += 1
                forces = peers.force_slice(d)
                weight = None
                for label in rust:
                    r = server.solve(kind, i * every, label[len(RUST):], repeats)
                    weight = r["mass"] * r["gravity"]
                    x = np.asarray(r["x"], dtype=float)
                    columns[label].add(r["status"] in load.OK_STATUSES, r["median"], r["median"], x[forces],
                                       reference, weight)
                for name in names:
                    if name not in runners:
                        runners[name] = _peer_runner(name, d)
                    runs = [runners[name](d) for _ in range(repeats)]
                    last = runs[-1]
                    columns[name].add(all(p.solved for p in runs), float(np.median([p.total for p in runs])),
                                      float(np.median([p.solver for p in runs])), last.forces, reference, weight)
            if bar is not None:
                bar.close()
            default = RUST + server.default(kind)
            table = {label: c.summary() for label, c in columns.items()}
            base = table[default]["total"]
            for row in table.values():
                row["ratio"] = {p: row["total"][p] / base[p] for p in ("p50", "p99")}
            results[kind] = {"qps": qps, "skipped": skipped, "unpolished_references": unpolished, "default": default,
                             "repeats": repeats, "solvers": table}
    return results


def format_results(results: dict) -> str:
    ms = lambda v: f"{1e3 * v:9.3f}"  # noqa: E731
    lines = []
    for kind, r in results.items():
        header = (f"{kind.upper():4} {'solver':14} {'total p50':>9} {'total p99':>9} {'solver p50':>10} "
                  f"{'solver p99':>10} {'x default p50':>13} {'p99':>6} {'accuracy max':>12}  failures")
        lines += [f"{kind}: {r['qps']} QPs, each solver {r['repeats']}x per QP (median); times in ms; "
                  f"accuracy = max|f - f_ref| / (m|g|); ratios to {r['default']}", header, "-" * len(header)]
        for label, row in r["solvers"].items():
            t, s = row["total"], row["solver"]
            solver_cols = f"{'':>10} {'':>10}" if label.startswith(RUST) else f"{ms(s['p50']):>10} {ms(s['p99']):>10}"
            lines.append(f"{'':4} {label:14} {ms(t['p50'])} {ms(t['p99'])} {solver_cols} "
                         f"{row['ratio']['p50']:13.2f} {row['ratio']['p99']:6.2f} {row['accuracy']['max']:12.1e}  "
                         f"{row['failures']}")
        if r["unpolished_references"]:
            lines.append(f"     {r['unpolished_references']} references not polished (tight Clarabel as it stopped)")
        if any(r["skipped"].values()):
            lines.append(f"     not benchmarked: {r['skipped']} (Rust's dumped status not ok / reference not solved)")
        lines.append("")
    lines.append(f"accuracy bound of the verification: {tolerances.BENCH_ACCURACY.value:g} m|g|")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m animal_gaits_verify.bench_qp",
                                     description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n", 2)[2],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dir", metavar="DIR", help="directory with mpc.jsonl and/or wbc.jsonl")
    parser.add_argument("--every", type=int, default=1, metavar="K", help="every K-th QP of each kind (default 1)")
    parser.add_argument("--limit", type=int, default=None, metavar="N", help="at most N QPs per kind")
    parser.add_argument("--repeats", type=int, default=3, metavar="R",
                        help="solves per QP and solver; the QP's time is their median (default 3)")
    parser.add_argument("--bin", default=None, help="the gaits binary (default: $GAITS_BIN or target/release/gaits)")
    parser.add_argument("--out", default=None, help="also write the numbers as JSON here")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    directory = Path(args.dir)
    if not load.available_kinds(directory):
        print(f"error: no mpc.jsonl or wbc.jsonl in {directory}", file=sys.stderr)
        return 2
    if args.every < 1 or args.repeats < 1:
        print("error: --every and --repeats must be >= 1", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    results = bench(directory, args.every, args.limit, args.repeats, progress=not args.quiet, binary=args.bin)
    print(format_results(results))
    print(f"({time.perf_counter() - t0:.1f} s)")
    if args.out:
        Path(args.out).write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
