"""`make bench-sweep`: what a sweep costs, measured in one run of a small fixed grid
(verification/sweeps/bench.toml) with one and then two LocalCluster workers.

    python -m animal_gaits_verify.sweep.bench [--grid GRID] [--estimate verification/sweeps/robustness.toml]

Per worker count: the cluster's start, the sweep's wall time from the first submit to the last
row, cells per minute, and the overhead per cell: the worker-slot time spent outside the cells,
(workers x sweep wall time - sum of the cells' own wall times) / cells: scheduling, result
transfer, table writes and the idle slot at the end. Per plant and worker count: the
wall time of one simulated second (cell wall time / simulated time, the per-worker FMU
archive's extraction included in each worker's first cell). With --estimate, the wall time of
that grid's simulated seconds (bisections at their most runs) at the per-plant cost measured with
each worker count (so contention between the workers is in it), divided by the worker count. Writes target/sweeps/bench/bench.json.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from .. import paths
from .grid import load_grid
from .runner import SweepSettings, estimated_cost, run_sweep

DEFAULT_GRID = paths.REPO_ROOT / "verification" / "sweeps" / "bench.toml"
DEFAULT_OUT = paths.REPO_ROOT / "target" / "sweeps" / "bench"
WORKER_COUNTS = (1, 2)


def measure(grid_path: Path, workers: int) -> dict:
    grid = load_grid(grid_path)
    with tempfile.TemporaryDirectory(prefix="gaits-sweep-bench-") as tmp:
        stats = run_sweep(grid, Path(tmp), SweepSettings(workers=workers, progress=False))
    ok = [r for r in stats.rows if r["status"] == "ok"]
    if len(ok) != len(grid.cells):
        raise RuntimeError(f"bench: {len(grid.cells) - len(ok)} cells failed: {[r['error'] for r in stats.rows]}")
    cell_wall = sum(r["wall_time_s"] for r in ok)
    per_plant = {}
    for plant in sorted({r["plant"] for r in ok}):
        rows = [r for r in ok if r["plant"] == plant]
        per_plant[plant] = sum(r["wall_time_s"] for r in rows) / sum(r["simulated_s"] for r in rows)
    return {
        "workers": workers, "cells": len(ok), "cluster_start_s": stats.cluster_start_s, "sweep_s": stats.run_s,
        "cells_per_minute": 60.0 * len(ok) / stats.run_s, "cell_wall_sum_s": cell_wall,
        "simulated_s": sum(r["simulated_s"] for r in ok),
        "overhead_per_cell_s": (workers * stats.run_s - cell_wall) / len(ok),
        "wall_per_simulated_s": per_plant,
    }


def estimate(grid_path: Path, wall_per_simulated_s: dict[str, float], workers: int) -> dict:
    grid = load_grid(grid_path)
    simulated = {}
    for c in grid.cells:
        simulated[c.plant] = simulated.get(c.plant, 0.0) + estimated_cost(c)
    core_s = sum(s * wall_per_simulated_s[p] for p, s in simulated.items())
    return {"grid": str(grid_path), "cells": len(grid.cells), "simulated_s": simulated, "core_s": core_s,
            "workers": workers, "wall_s": core_s / workers}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m animal_gaits_verify.sweep.bench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grid", default=str(DEFAULT_GRID), help="the fixed grid (default verification/sweeps/bench.toml)")
    parser.add_argument("--estimate", default=None, metavar="GRID", help="estimate this grid's wall time too")
    parser.add_argument("--out", default=str(DEFAULT_OUT), help="where bench.json goes (default target/sweeps/bench)")
    args = parser.parse_args(argv)
    results = [measure(Path(args.grid), n) for n in WORKER_COUNTS]
    report = {"grid": args.grid, "runs": results}
    for r in results:
        print(f"{r['workers']} worker(s): {r['cells']} cells in {r['sweep_s']:.1f} s ({r['cells_per_minute']:.1f} "
              f"cells/min), cluster start {r['cluster_start_s']:.1f} s, overhead per cell "
              f"{r['overhead_per_cell_s']:.2f} s, wall per simulated s: "
              + ", ".join(f"{p} {v:.3f}" for p, v in r["wall_per_simulated_s"].items()))
    if args.estimate:
        report["estimate"] = [estimate(Path(args.estimate), r["wall_per_simulated_s"], r["workers"]) for r in results]
        for e in report["estimate"]:
            print(f"{e['grid']}: {e['cells']} cells, simulated " + ", ".join(f"{p} {s:.0f} s" for p, s in
                  e["simulated_s"].items()) + f": {e['wall_s'] / 3600:.1f} h with {e['workers']} worker(s)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps(report, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
