"""Run the cells of a grid on Dask workers and append each finished one to DIR/results.csv.

Without a scheduler address the runner starts a `distributed.LocalCluster` of
`workers` processes with one thread each (pydrake and the FMU are not thread-safe, so a worker
runs one cell at a time); with one it connects `distributed.Client(address)` to a running cluster
(`dask scheduler` + `dask worker`, or dask-jobqueue). Every cell is one task (`cell.run_cell`);
the longest cells are submitted with the highest priority so the last minutes are not one long
cell on one worker. As each task finishes its row is appended and flushed (table.py):

- a cell already in the table (by cell id) is skipped, so an interrupted sweep resumes;
- a cell that raises is retried `retries` times (Dask `retries=`), then recorded as failed with
  its exception; a cell whose worker dies is rescheduled, and after `allowed_failures` worker
  deaths it fails with KilledWorker and is recorded (LocalCluster only: an external scheduler
  uses its own distributed.scheduler.allowed-failures, default 3);
- SIGINT or SIGTERM stops the sweep: pending tasks are cancelled, the cluster is closed, and what
  finished is in the table.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import signal
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from .grid import Cell, Grid
from .table import ResultsTable

CELLS_FILE = "cells.json"
GRID_COPY = "grid.toml"
DEFAULT_RETRIES = 1
DEFAULT_ALLOWED_FAILURES = 1
# How long closing the client and the local cluster may take before the runner gives up on them.
CLOSE_TIMEOUT = 30.0  # s
# The package directory the workers must import (the same code as this client).
PACKAGE_PARENT = Path(__file__).resolve().parents[2]


@dataclass
class SweepSettings:
    workers: int | None = None          # local cluster size; default os.cpu_count()
    scheduler: str | None = None        # tcp://host:port of a running scheduler; None: a local cluster
    retries: int = DEFAULT_RETRIES      # re-runs of a cell that raised
    allowed_failures: int = DEFAULT_ALLOWED_FAILURES  # worker deaths a cell may cause (local cluster)
    fmu: str | None = None              # FMU file for the workers; None: each worker's $ANIMAL_GAITS_FMU
    progress: bool = True


@dataclass
class SweepStats:
    cells: int = 0
    skipped: int = 0                    # already in the table
    done: int = 0                       # finished now, status ok
    failed: int = 0                     # finished now, status failed
    workers: int = 0
    cluster_start_s: float = 0.0        # starting the local cluster (or connecting), s
    run_s: float = 0.0                  # first submit to last row, s
    rows: list[dict] = field(default_factory=list)   # the rows appended now


class SweepInterrupted(Exception):
    """SIGINT or SIGTERM during the sweep (the table holds every finished cell)."""


def write_cells(out_dir: Path, grid: Grid) -> Path:
    """DIR/cells.json: the full description of every cell of this grid and of earlier runs into DIR."""
    path = out_dir / CELLS_FILE
    known = json.loads(path.read_text()) if path.is_file() else {}
    known.update({c.id: c.to_json() for c in grid.cells})
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(known, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)
    return path


def read_cells(out_dir: Path) -> dict[str, Cell]:
    path = out_dir / CELLS_FILE
    return {k: Cell.from_json(v) for k, v in json.loads(path.read_text()).items()} if path.is_file() else {}


def estimated_cost(cell: Cell) -> float:
    """Simulated seconds the cell will run at most (its priority)."""
    runs = cell.bisection.max_runs() if cell.bisection is not None else 1
    return cell.run_duration() * runs


@contextmanager
def _signals_raise():
    """SIGTERM raises SweepInterrupted like SIGINT does, in the main thread."""
    def handler(signum, _frame):
        raise SweepInterrupted(signal.Signals(signum).name)

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


@contextmanager
def _client(settings: SweepSettings):
    import dask
    from distributed import Client, LocalCluster

    if settings.scheduler:
        client = Client(settings.scheduler, timeout="30s")
        try:
            yield client
        finally:
            client.close(timeout=CLOSE_TIMEOUT)
        return
    n = settings.workers or os.cpu_count() or 1
    # Worker processes are spawned: they import this checkout's package whatever the installed one.
    current = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    if current[:1] != [str(PACKAGE_PARENT)]:
        os.environ["PYTHONPATH"] = os.pathsep.join([str(PACKAGE_PARENT), *current])
    with dask.config.set({"distributed.scheduler.allowed-failures": settings.allowed_failures}):
        cluster = LocalCluster(n_workers=n, processes=True, threads_per_worker=1, dashboard_address=None,
                               silence_logs=logging.CRITICAL)
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close(timeout=CLOSE_TIMEOUT)
    finally:
        cluster.close(timeout=CLOSE_TIMEOUT)


def _describe(error: BaseException) -> str:
    text = f"{type(error).__name__}: {error}".replace("\n", " ").strip()
    return text[:2000]


def run_sweep(grid: Grid, out_dir: Path, settings: SweepSettings = SweepSettings()) -> SweepStats:
    """Run the grid's cells that DIR/results.csv does not have; raises SweepInterrupted on a signal."""
    from distributed import KilledWorker, as_completed
    from tqdm import tqdm

    out_dir.mkdir(parents=True, exist_ok=True)
    write_cells(out_dir, grid)
    shutil.copyfile(grid.path, out_dir / GRID_COPY)
    stats = SweepStats(cells=len(grid.cells))
    with ResultsTable(out_dir) as table, _signals_raise():
        done_ids = table.done_ids
        pending = [c for c in grid.cells if c.id not in done_ids]
        stats.skipped = stats.cells - len(pending)
        if not pending:
            return stats
        bar = tqdm(total=stats.cells, initial=stats.skipped, unit="cell", desc="gaits-sweep", disable=not settings.progress,
                   dynamic_ncols=True)
        t0 = time.perf_counter()
        try:
            with _client(settings) as client:
                stats.cluster_start_s = time.perf_counter() - t0
                stats.workers = len(client.scheduler_info(n_workers=-1)["workers"])
                t1 = time.perf_counter()
                futures = {}
                for c in sorted(pending, key=estimated_cost, reverse=True):
                    f = client.submit(_run_cell_task, c, settings.fmu, key=f"cell-{c.id}", pure=False,
                                      retries=settings.retries, priority=int(estimated_cost(c)))
                    futures[f.key] = (f, c)
                try:
                    for future in as_completed([f for f, _ in futures.values()]):
                        cell = futures[future.key][1]
                        try:
                            row = future.result()
                        except KilledWorker as err:
                            row = _failed(cell, f"KilledWorker: the worker running it died ({err})")
                        except Exception as err:  # the cell's own exception, after the retries
                            row = _failed(cell, _describe(err))
                        table.append(row)
                        stats.rows.append(row)
                        if row["status"] == "ok":
                            stats.done += 1
                        else:
                            stats.failed += 1
                        bar.set_postfix(done=stats.done, failed=stats.failed, refresh=False)
                        bar.update(1)
                        future.release()
                    stats.run_s = time.perf_counter() - t1
                except BaseException:
                    client.cancel([f for f, _ in futures.values()], force=True)
                    raise
        finally:
            bar.close()
    return stats


def _failed(cell: Cell, error: str) -> dict:
    from .cell import failed_row

    return failed_row(cell, error)


def _run_cell_task(cell: Cell, fmu: str | None) -> dict:
    from .cell import run_cell

    return run_cell(cell, fmu)
