"""gaits-sweep on a real Dask cluster: a scheduler and two worker processes on localhost give the
local run's results cell by cell, and a sweep whose worker is SIGKILLed still finishes with every
cell in its table. Cells are 2.5-3 s simulated."""

from __future__ import annotations

import os
import signal

import psutil
import pytest

from animal_gaits_verify.sweep.grid import load_grid
from sweep_support import (PROCESS_TIMEOUT, DaskCluster, assert_all_gone, descendants, figures, rows_by_id,
                           run_sweep_cli, start_sweep, wait_for_rows)

# Eight cells: three robots, two gaits, standing; a Drake cell; a pushed trot.
GRID = """
[perturbations]
nominal = []
push = [{ kind = "push", start = 0.3, direction = 45.0, impulse = 8.0, duration = 0.1 }]

[[product]]
name = "stand"
robots = ["a1", "aliengo", "laikago"]
gaits = ["default", "trot"]
scenarios = ["stand"]
perturbations = ["nominal"]
duration = 2.5

[[cell]]
robot = "a1"
plant = "drake"
scenario = "stand"
duration = 2.5

[[cell]]
robot = "laikago"
gait = "trot"
scenario = "const_0.8"
perturbation = "push"
duration = 3.0
"""


@pytest.fixture
def grid_path(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text(GRID)
    assert len(load_grid(path).cells) == 8
    return path


@pytest.fixture
def dask_cluster(tmp_path):
    directory = tmp_path / "cluster"
    directory.mkdir()
    cluster = DaskCluster(directory, n_workers=2)
    yield cluster
    cluster.close()


def test_scheduler_and_two_workers_give_the_local_results(grid_path, tmp_path, dask_cluster):
    local = run_sweep_cli(grid_path, tmp_path / "local", "--workers", "2")
    assert local.returncode == 0, local.stderr
    remote = run_sweep_cli(grid_path, tmp_path / "remote", "--scheduler", dask_cluster.address)
    assert remote.returncode == 0, remote.stderr
    local_rows, remote_rows = rows_by_id(tmp_path / "local"), rows_by_id(tmp_path / "remote")
    assert set(local_rows) == set(remote_rows) == {c.id for c in load_grid(grid_path).cells}
    for cell_id, row in local_rows.items():
        assert row["status"] == "ok", row
        assert figures(remote_rows[cell_id]) == figures(row), cell_id
    # The cluster's two worker processes ran them, not the client.
    workers = {r["worker"] for r in remote_rows.values()}
    worker_pids = {str(p.pid) for p in dask_cluster.all_processes()}
    assert workers and all(w.rsplit(":", 1)[1] in worker_pids for w in workers), (workers, worker_pids)


def test_sweep_survives_a_killed_worker(grid_path, tmp_path):
    out = tmp_path / "out"
    sweep = start_sweep(grid_path, out, workers=2)
    try:
        rows = wait_for_rows(out, 1, sweep)
        # A LocalCluster's nannies run in the sweep's process; the workers are its spawned children.
        tree = descendants(sweep.pid)
        workers = [p for p in tree if any("spawn_main" in part for part in _cmdline(p))]
        assert len(workers) == 2, [(p.pid, _cmdline(p)) for p in tree]
        victim = workers[0]
        os.kill(victim.pid, signal.SIGKILL)
        _, stderr = sweep.communicate(timeout=PROCESS_TIMEOUT)
    finally:
        if sweep.poll() is None:
            sweep.kill()
    assert sweep.returncode in (0, 1), stderr
    assert not victim.is_running() or victim.status() == psutil.STATUS_ZOMBIE
    after = rows_by_id(out)
    assert set(after) == {c.id for c in load_grid(grid_path).cells}
    assert all(r in after.values() for r in rows)
    for row in after.values():
        assert row["status"] == "ok" or "KilledWorker" in row["error"], row
    assert_all_gone(descendants(sweep.pid) + [p for p in tree if p.pid != victim.pid])


def _cmdline(p: psutil.Process) -> list[str]:
    try:
        return p.cmdline()
    except (psutil.NoSuchProcess, psutil.ZombieProcess):
        return []
