"""`gaits-sweep GRID.toml --out DIR`: run a grid of co-simulations on Dask workers, then write
DIR/results.csv (+ results.schema.csv, cells.json) and DIR/report.html.

Exit status: 0 every cell ran (falls are results), 1 some cells failed (raised or lost their
worker after the retries), 2 bad arguments or a bad grid, 130 interrupted (run it again to resume).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .grid import GridError, load_grid
from .runner import DEFAULT_ALLOWED_FAILURES, DEFAULT_RETRIES, SweepInterrupted, SweepSettings, run_sweep
from .table import TableError

EXAMPLES = """\
examples:
  gaits-sweep verification/sweeps/smoke.toml --out target/sweeps/smoke
  gaits-sweep verification/sweeps/robustness.toml --out target/sweeps/robustness --workers 2
  gaits-sweep GRID.toml --out DIR --scheduler tcp://10.0.0.5:8786     # a running dask scheduler
  gaits-sweep GRID.toml --out DIR --dry-run                           # list the cells, run nothing
  gaits-sweep GRID.toml --out DIR --report-only                       # rewrite DIR/report.html

Run it again with the same --out to resume: cells already in DIR/results.csv are skipped.
The grid format is in verification/sweeps/README.md."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gaits-sweep", formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EXAMPLES,
        description="Run every cell of a TOML grid (robots x plants x gaits x scenarios x perturbations x seeds,\n"
                    "extra cells, smallest-push bisections) as co-simulations of the FMU on a Dask cluster, append\n"
                    "each finished cell to DIR/results.csv and write DIR/report.html.")
    parser.add_argument("grid", help="the grid TOML file")
    parser.add_argument("--out", required=True, help="output folder (resumed if it holds results.csv)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="address of a running dask scheduler, e.g. tcp://host:8786 (default: start a "
                            "LocalCluster)")
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="worker processes of the LocalCluster, one thread each (default: the CPU count)")
    parser.add_argument("--retries", type=int, default=DEFAULT_RETRIES,
                        help=f"re-runs of a cell that raised before it is recorded as failed (default {DEFAULT_RETRIES})")
    parser.add_argument("--allowed-failures", type=int, default=DEFAULT_ALLOWED_FAILURES,
                        help="worker deaths a cell may cause before it is recorded as failed, LocalCluster only "
                             f"(default {DEFAULT_ALLOWED_FAILURES})")
    parser.add_argument("--fmu", default=None,
                        help="FMU file the workers load (default: each worker's $ANIMAL_GAITS_FMU, else "
                             "target/fmu/AnimalGaits.fmu)")
    parser.add_argument("--dry-run", action="store_true", help="print the cells and their simulated time; run nothing")
    parser.add_argument("--report-only", action="store_true", help="write the report from DIR/results.csv; run nothing")
    parser.add_argument("--no-report", action="store_true", help="do not write report.html")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def error(message: str) -> int:
    print(f"gaits-sweep: error: {message}", file=sys.stderr)
    return 2


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.workers is not None and args.workers < 1:
        return error(f"bad --workers {args.workers}: must be at least 1")
    if args.retries < 0 or args.allowed_failures < 0:
        return error("--retries and --allowed-failures must be >= 0")
    try:
        grid = load_grid(args.grid)
    except GridError as err:
        return error(str(err))
    out = Path(args.out)
    if args.dry_run:
        return dry_run(grid)
    if not args.report_only:
        if args.scheduler is None or args.fmu is not None:
            # Local workers (or every worker, given --fmu) load this file: fail here, not in each cell.
            from ..fmu import MissingFmuError, fmu_path

            try:
                fmu_path(args.fmu)
            except MissingFmuError as err:
                return error(str(err))
        settings = SweepSettings(workers=args.workers, scheduler=args.scheduler, retries=args.retries,
                                 allowed_failures=args.allowed_failures, fmu=args.fmu, progress=not args.quiet)
        try:
            stats = run_sweep(grid, out, settings)
        except TableError as err:
            return error(str(err))
        except SweepInterrupted as err:
            print(f"gaits-sweep: interrupted ({err}); the finished cells are in {out / 'results.csv'}: "
                  f"run the same command again to resume", file=sys.stderr)
            return 130
        except OSError as err:
            # e.g. the scheduler address does not answer
            return error(f"{err}")
        print(f"gaits-sweep: {stats.cells} cells: {stats.skipped} already done, {stats.done} ran, "
              f"{stats.failed} failed; results in {out / 'results.csv'}", file=sys.stderr)
    if not args.no_report:
        from .report import write_report

        try:
            path = write_report(out, grid)
        except TableError as err:
            return error(str(err))
        print(f"gaits-sweep: report {path}", file=sys.stderr)
    from .table import RESULTS_FILE, read_rows_by_id

    rows = read_rows_by_id(out / RESULTS_FILE)
    return 1 if any(rows.get(c.id, {}).get("status") == "failed" for c in grid.cells) else 0


def dry_run(grid) -> int:
    from .runner import estimated_cost

    by_plant: dict[str, float] = {}
    for c in grid.cells:
        cost = estimated_cost(c)
        by_plant[c.plant] = by_plant.get(c.plant, 0.0) + cost
        print(f"{c.id}  {c.kind:6s} {c.group or '-':16s} {c.robot:8s} {c.plant:7s} {c.gait:8s} {c.scenario:16s} "
              f"{c.perturbation:20s} seed {c.seed:<3d} {cost:7.1f} s")
    total = ", ".join(f"{plant} {s:.0f} s" for plant, s in sorted(by_plant.items()))
    print(f"{len(grid.cells)} cells, simulated time (bisections at most): {total}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
