"""What the gaits-sweep tests share: the command line as a subprocess with this checkout's package
and the FMU, a dask scheduler with workers on localhost, the process-tree check."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import psutil

from animal_gaits_verify import fmu as fmu_mod
from animal_gaits_verify.sweep.table import read_rows

REPO = Path(__file__).resolve().parents[1]
VERIFICATION = REPO / "verification"
# Columns that say where and when a cell ran, not what it gave.
RUN_PLACE_COLUMNS = ("wall_time_s", "worker", "started_at")
# Every bounded wait of these tests (s).
PROCESS_TIMEOUT = 240.0


def sweep_env() -> dict[str, str]:
    """This checkout's package first on the path, and the FMU the tests use (skips if missing)."""
    from conftest import missing_prerequisite

    try:
        fmu = fmu_mod.fmu_path()
    except fmu_mod.MissingFmuError as err:
        missing_prerequisite(str(err))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(VERIFICATION), *filter(None, [env.get("PYTHONPATH")])])
    env["ANIMAL_GAITS_FMU"] = str(fmu)
    return env


def sweep_command(grid: Path, out: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "animal_gaits_verify.sweep.cli", str(grid), "--out", str(out), "--quiet", *args]


def start_sweep(grid: Path, out: Path, workers: int) -> subprocess.Popen:
    """gaits-sweep on a LocalCluster of `workers`, running in the background (output piped)."""
    return subprocess.Popen(sweep_command(grid, out, "--workers", str(workers)), env=sweep_env(), cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def run_sweep_cli(grid: Path, out: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(sweep_command(grid, out, *args), env=sweep_env(), cwd=REPO, capture_output=True, text=True,
                          timeout=PROCESS_TIMEOUT)


def rows_by_id(out: Path) -> dict[str, dict]:
    rows = read_rows(out / "results.csv")
    ids = [r["cell_id"] for r in rows]
    assert len(ids) == len(set(ids)), f"a cell appears twice in {out / 'results.csv'}"
    return {r["cell_id"]: r for r in rows}


def figures(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in RUN_PLACE_COLUMNS}


def descendants(pid: int) -> list[psutil.Process]:
    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def assert_all_gone(processes: list[psutil.Process], timeout: float = 30.0) -> None:
    """Every process of the list has exited (waits up to `timeout`; kills and fails if not)."""
    gone, alive = psutil.wait_procs(processes, timeout=timeout)
    for p in alive:
        p.kill()
    assert not alive, f"processes still running after the sweep: {[p.pid for p in alive]}"


def wait_for_rows(out: Path, n: int, process: subprocess.Popen, timeout: float = PROCESS_TIMEOUT) -> list[dict]:
    """Poll results.csv until it holds `n` rows (the sweep must still be running)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        rows = read_rows(out / "results.csv") if (out / "results.csv").is_file() else []
        if len(rows) >= n:
            return rows
        assert process.poll() is None, f"the sweep exited ({process.returncode}) before {n} rows"
        time.sleep(0.05)
    raise AssertionError(f"no {n} rows in {out / 'results.csv'} after {timeout} s")


class DaskCluster:
    """`dask scheduler` and `dask worker ADDRESS --nthreads 1` processes on localhost."""

    def __init__(self, directory: Path, n_workers: int):
        self.env = sweep_env()
        # The `dask` command of this interpreter's environment, as the README's cluster recipe uses it.
        dask = Path(sys.executable).parent / "dask"
        assert dask.is_file(), f"no dask command beside {sys.executable}"
        scheduler_file = directory / "scheduler.json"
        self.logs = []
        self.processes: list[subprocess.Popen] = []
        self._start([str(dask), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
                            str(scheduler_file)], directory / "scheduler.log")
        deadline = time.monotonic() + 60
        while not scheduler_file.is_file() and time.monotonic() < deadline:
            assert self.processes[0].poll() is None, (directory / "scheduler.log").read_text()
            time.sleep(0.1)
        self.address = json.loads(scheduler_file.read_text())["address"]
        for k in range(n_workers):
            self._start([str(dask), "worker", self.address, "--nthreads", "1",
                         "--no-dashboard", "--name", f"test-worker-{k}"], directory / f"worker-{k}.log")
        from distributed import Client

        with Client(self.address, timeout="30s") as client:
            client.wait_for_workers(n_workers, timeout=120)

    def _start(self, command: list[str], log: Path) -> None:
        handle = log.open("w")
        self.logs.append(handle)
        self.processes.append(subprocess.Popen(command, env=self.env, cwd=REPO, stdout=handle,
                                               stderr=subprocess.STDOUT))

    def all_processes(self) -> list[psutil.Process]:
        out = []
        for p in self.processes:
            try:
                out.append(psutil.Process(p.pid))
            except psutil.NoSuchProcess:
                continue
            out += descendants(p.pid)
        return out

    def close(self) -> None:
        tree = self.all_processes()
        # The workers first, while the scheduler still answers their goodbye, then the scheduler.
        for group in (self.processes[1:], self.processes[:1]):
            for p in group:
                p.terminate()
            for p in group:
                try:
                    p.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait(timeout=10)
        for handle in self.logs:
            handle.close()
        assert_all_gone(tree)
