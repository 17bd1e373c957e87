"""gaits-sweep against the packed FMU: instance reuse by fmi2Reset, the smoke sweep (make test), a
real smallest-push bisection, and a sweep stopped by SIGTERM and resumed. Every run is short
(2.5-3.5 s simulated)."""

from __future__ import annotations

import signal

import numpy as np
import pytest

from animal_gaits_verify import cosim
from animal_gaits_verify.fmu import OUTPUT_NAMES, FmuArchive
from animal_gaits_verify.sweep import cell as cell_mod
from animal_gaits_verify.sweep.grid import load_grid
from animal_gaits_verify.sweep.table import read_rows
from sweep_support import (PROCESS_TIMEOUT, REPO, assert_all_gone, descendants, rows_by_id, run_sweep_cli,
                           start_sweep, wait_for_rows)

SMOKE = REPO / "verification" / "sweeps" / "smoke.toml"
# The solve times are wall-clock measurements, the only outputs that differ between two equal runs.
REPRODUCIBLE = [i for i, name in enumerate(OUTPUT_NAMES) if not name.endswith("solve_time")]


def test_reset_instance_gives_the_fresh_instances_result(archive):
    """A pooled instance, used for another run first and then reset by fmi2Reset, gives the same
    run bit for bit as a fresh instance."""
    profile = cosim.Command(0.4, 0.0, 0.0)
    fresh = cosim.run_cosim("a1", "mujoco", 2.5, profile, archive=archive, strings={"gait": "trot"})
    with FmuArchive(reuse_instances=True) as pool:
        cosim.run_cosim("a1", "mujoco", 2.5, cosim.Command(0.2, 0.1, 0.3), archive=pool)  # default gait, turning
        assert pool.idle_instances == 1
        (kept,) = pool._idle[("cosim_a1", False)]
        reused = cosim.run_cosim("a1", "mujoco", 2.5, profile, archive=pool, strings={"gait": "trot"})
        assert pool._idle[("cosim_a1", False)] == [kept], "the second run did not get the reset instance back"
    assert np.array_equal(fresh.inputs, reused.inputs)
    assert np.array_equal(fresh.outputs[:, REPRODUCIBLE], reused.outputs[:, REPRODUCIBLE])
    for key, column in fresh.plant_columns.items():
        assert np.array_equal(column, reused.plant_columns[key]), key


def test_default_archive_frees_its_instances(archive):
    assert not archive.reuse_instances
    cosim.run_cosim("a1", "mujoco", 0.1, archive=archive)
    assert archive.idle_instances == 0


def test_smoke_sweep_then_nothing_to_resume(tmp_path):
    out = tmp_path / "smoke"
    grid = load_grid(SMOKE)
    done = run_sweep_cli(SMOKE, out, "--workers", "2")
    assert done.returncode == 0, done.stderr
    rows = rows_by_id(out)
    assert set(rows) == {c.id for c in grid.cells}
    for c in grid.cells:
        row = rows[c.id]
        assert row["status"] == "ok" and row["survived"], row
        assert (row["robot"], row["plant"], row["gait"], row["scenario"], row["perturbation"]) == (
            c.robot, c.plant, c.gait, c.scenario, c.perturbation)
        assert row["simulated_s"] == pytest.approx(c.duration)
        assert 0 < row["peak_torque_ratio"] <= 1.0 and row["fault_code"] == 0 and row["wall_time_s"] > 0
        assert (out / "cells" / f"{c.id}.toml").is_file()
    walk = next(c for c in grid.cells if c.group == "walk")
    assert rows[walk.id]["planner_speed_rmse_vx"] is not None and rows[walk.id]["mean_command_vx"] == pytest.approx(0.8)
    report = (out / "report.html").read_text()
    assert all(f'id="cell-{c.id}"' in report for c in grid.cells)
    assert "--perturbation" in report and "data:image/png;base64," in report
    # The scorecard of those rows, written between a README's markers.
    from animal_gaits_verify.sweep import scorecard

    readme = tmp_path / "README.md"
    readme.write_text(f"before\n{scorecard.BEGIN}\nold\n{scorecard.END}\nafter\n")
    assert scorecard.main([str(out), "--grid", str(SMOKE), "--readme", str(readme)]) == 0
    text = readme.read_text()
    assert "old" not in text and f"{len(grid.cells)} of {len(grid.cells)} cells ran (0 failed)" in text
    assert "| stand | default | 1/1 | 1/1 | 1/1 |  |" in text and "| walk | trot |  |  |  | 1/1 |" in text
    # Everything is in the table: a second run runs nothing and keeps the rows as they were.
    again = run_sweep_cli(SMOKE, out, "--workers", "1")
    assert again.returncode == 0, again.stderr
    assert f"{len(grid.cells)} already done, 0 ran" in again.stderr
    assert rows_by_id(out) == rows


def test_bisection_finds_the_smallest_felling_push(tmp_path):
    """Aliengo standing, pushed to the left 0.2 s after walking starts: bisection between 0 and
    40 N s to 10 N s (4 real runs), then the bracket checked by two more runs."""
    path = tmp_path / "bisect.toml"
    path.write_text('[[bisect]]\nname = "push_standing"\nrobots = ["aliengo"]\nscenario = "stand"\nduration = 3.0\n'
                    'directions = [90.0]\nimpulse = [0.0, 40.0]\ntolerance = 10.0\npush_start = 0.2\n'
                    'push_duration = 0.1\n')
    (c,) = load_grid(path).cells
    row = cell_mod.run_cell(c)
    assert row["status"] == "ok" and row["bisect_runs"] == c.bisection.max_runs() == 4
    smallest, largest = row["smallest_failing_impulse_Ns"], row["largest_surviving_impulse_Ns"]
    assert smallest is not None and largest is not None
    assert 0 < smallest - largest <= c.bisection.tolerance
    assert not row["survived"] and row["fall_cause"] in ("tilt", "non_foot_contact")
    # Four runs of at most 3 s: the runs that fell ended 0.5 s after their fall (cell.STOP_AFTER_FALL).
    assert 3.0 < row["simulated_s"] <= 4 * 3.0 + 1e-9
    archive = cell_mod.worker_archive()
    assert cell_mod.run_once(c, archive, [c.bisection.push_table(smallest)]).first_fall() is not None
    assert cell_mod.run_once(c, archive, [c.bisection.push_table(largest)]).first_fall() is None


def test_stopped_sweep_resumes_without_running_a_cell_twice(tmp_path):
    grid_path = tmp_path / "grid.toml"
    grid_path.write_text('robots = ["a1", "aliengo", "laikago"]\ngaits = ["default", "trot"]\nscenarios = ["stand"]\n'
                         'duration = 2.5\n')
    grid = load_grid(grid_path)
    out = tmp_path / "out"
    sweep = start_sweep(grid_path, out, workers=1)
    try:
        first = wait_for_rows(out, 2, sweep)
        tree = descendants(sweep.pid)
        sweep.send_signal(signal.SIGTERM)
        _, stderr = sweep.communicate(timeout=PROCESS_TIMEOUT)
    finally:
        if sweep.poll() is None:
            sweep.kill()
    assert sweep.returncode == 130, stderr
    assert "interrupted" in stderr
    assert_all_gone(tree)
    before = rows_by_id(out)
    assert 2 <= len(before) < len(grid.cells)
    assert all(r in before.values() for r in first)
    resumed = run_sweep_cli(grid_path, out, "--workers", "1")
    assert resumed.returncode == 0, resumed.stderr
    assert f"{len(before)} already done, {len(grid.cells) - len(before)} ran" in resumed.stderr
    after = rows_by_id(out)
    assert set(after) == {c.id for c in grid.cells}
    # The rows from before the stop are the same rows (same start time and wall time: not rerun).
    assert all(after[k] == row for k, row in before.items())
    assert len(read_rows(out / "results.csv")) == len(grid.cells)
