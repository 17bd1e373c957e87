"""Run one sweep cell (a grid.Cell) in the current process and return its results row (table.py).

The runner sends `run_cell` to the Dask workers. Each worker process opens the FMU once
(`worker_archive`: one FmuArchive per FMU path and process, extracted once, with
reuse_instances=True, so each run gets the same fmi2Reset instance back instead of loading and
instantiating the library again) and runs the cell the way `gaits-cosim` runs the command line
of report.rerun_command: the scenario's profile at the cell's duration, the gait (`default`: no
gait parameter, so a zero profile runs `stand`, as in gaits-cosim), the perturbations and the seed.

A fall or an FMU error is a result (survived false, fall_cause), not a failure; anything else
that raises propagates, so Dask retries the cell and the runner records the error.
"""

from __future__ import annotations

import atexit
import os
import socket
import time
from datetime import datetime, timezone
from pathlib import Path

from .. import scenarios
from ..cosim import run_cosim, scenario_profile
from ..cosim_result import CosimResult, walking_start
from ..fmu import FmuArchive, fmu_path
from ..perturbations import parse_perturbations
from .grid import FMU_DEFAULT_GAIT, Cell

_ARCHIVES: dict[str, FmuArchive] = {}

# A cell's run ends this long after it falls (run_cosim's stop_after_fall): the fall's time and
# cause are known then, and simulating a robot on the floor to the end of a 120 s scenario would
# spend most of a sweep on runs whose outcome is settled. The 0.5 s still records the landing
# (the controller's fault mode needs 0.5 s to declare "no foot loaded").
STOP_AFTER_FALL = 0.5  # s


def worker_archive(fmu: str | Path | None = None) -> FmuArchive:
    """This process's FmuArchive of `fmu` (default $ANIMAL_GAITS_FMU, else target/fmu), opened on first use."""
    key = str(fmu_path(fmu))
    archive = _ARCHIVES.get(key)
    if archive is None:
        archive = FmuArchive(key, reuse_instances=True)
        _ARCHIVES[key] = archive
        atexit.register(archive.close)
    return archive


def worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def run_once(cell: Cell, archive: FmuArchive, extra_tables: list[dict] = ()) -> CosimResult:
    """One co-simulation of the cell, with `extra_tables` added to its perturbations (bisect's push)."""
    scenario = scenarios.parse_scenario(cell.scenario_data, Path(cell.scenario_path))
    start = walking_start(archive)
    duration = cell.duration or scenario.run_duration(start)
    profile = scenario_profile(scenario, start, duration, archive)
    gait = cell.gait if cell.gait != FMU_DEFAULT_GAIT else scenario.gait
    strings = {"gait": gait} if gait else {}
    # The scenario's own [[perturbation]] tables first, then the cell's: as gaits-cosim --scenario
    # with --perturbation adds them.
    tables = [dict(t) for t in (*cell.perturbation_tables, *extra_tables)]
    perturbations = scenario.perturbations + parse_perturbations(tables, f"sweep cell {cell.id}")
    return run_cosim(cell.robot, cell.plant, duration, profile, archive=archive, strings=strings,
                     perturbations=perturbations, seed=cell.seed, stop_after_fall=STOP_AFTER_FALL)


def outcome(result: CosimResult) -> dict:
    """The results columns of one run."""
    fall = result.first_fall()
    fault = result.first_fault()
    summary = result.summary() if len(result.time) else {}
    row = {
        "survived": fall is None,
        "fall_time_s": fall[0] if fall else None,
        "fall_cause": fall[1] if fall else None,
        "fault_code": fault[1] if fault else 0,
        "fault_time_s": fault[0] if fault else None,
        "fmu_error": result.failure,
        "peak_torque_ratio": result.peak_torque_ratio(),
        "fallbacks": int(result.column("fallbacks")[-1]) if len(result.time) else None,
    }
    for key, prefix in (("planner_speed_rmse_ma60", "planner_speed_rmse"), ("mean_command", "mean_command"),
                        ("mean_velocity", "mean_velocity")):
        values = summary.get(key)
        for axis, k in zip(("vx", "vy", "wz"), range(3)):
            row[f"{prefix}_{axis}"] = values[k] if values else None
    return row


def simulated_time(result: CosimResult) -> float:
    return len(result.time) * result.step_size


def bisect(cell: Cell, archive: FmuArchive) -> dict:
    """The smallest push of the cell's Bisection that fells the robot: runs at both bounds, then
    halves the bracket [standing impulse, felling impulse] until it is at most the tolerance."""
    b = cell.bisection
    runs: list[tuple[float, CosimResult]] = []

    def fells(impulse: float) -> bool:
        result = run_once(cell, archive, [b.push_table(impulse)])
        runs.append((impulse, result))
        return result.first_fall() is not None

    smallest = largest_standing = None
    if fells(b.impulse_high):
        if fells(b.impulse_low):
            smallest = b.impulse_low
        else:
            standing, felling = b.impulse_low, b.impulse_high
            while felling - standing > b.tolerance:
                middle = 0.5 * (standing + felling)
                if fells(middle):
                    felling = middle
                else:
                    standing = middle
            smallest, largest_standing = felling, standing
    else:
        largest_standing = b.impulse_high
    reported = smallest if smallest is not None else b.impulse_high
    result = next(r for impulse, r in runs if impulse == reported)
    row = outcome(result)
    row.update({"smallest_failing_impulse_Ns": smallest, "largest_surviving_impulse_Ns": largest_standing,
                "bisect_runs": len(runs), "simulated_s": sum(simulated_time(r) for _, r in runs)})
    return row


def coordinates(cell: Cell) -> dict:
    """The results columns that say which cell a row is."""
    b = cell.bisection
    return {
        "cell_id": cell.id, "kind": cell.kind, "group": cell.group, "robot": cell.robot, "plant": cell.plant,
        "gait": cell.gait, "scenario": cell.scenario, "perturbation": cell.perturbation, "seed": cell.seed,
        "duration_s": cell.duration,
        "push_direction_deg": b.direction if b else None, "impulse_low_Ns": b.impulse_low if b else None,
        "impulse_high_Ns": b.impulse_high if b else None, "impulse_tolerance_Ns": b.tolerance if b else None,
    }


def run_cell(cell: Cell, fmu: str | None = None) -> dict:
    """The cell's results row (status ok). Runs on a worker; raises what the run raises."""
    started = datetime.now(timezone.utc).isoformat(timespec="milliseconds")
    t0 = time.perf_counter()
    archive = worker_archive(fmu)
    if cell.bisection is not None:
        row = bisect(cell, archive)
    else:
        result = run_once(cell, archive)
        row = outcome(result)
        row["simulated_s"] = simulated_time(result)
    row.update(coordinates(cell))
    row.update({"status": "ok", "wall_time_s": time.perf_counter() - t0, "worker": worker_name(),
                "started_at": started})
    return row


def failed_row(cell: Cell, error: str) -> dict:
    """The row of a cell that raised or whose worker died, after the retries."""
    row = coordinates(cell)
    row.update({"status": "failed", "error": error})
    return row
