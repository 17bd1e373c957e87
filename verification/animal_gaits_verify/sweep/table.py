"""The results table of a sweep: DIR/results.csv, one row per finished cell, and its schema
DIR/results.schema.csv (column, type, unit, description).

Rows are appended as cells finish and flushed to disk (flush + fsync) one by one, so an
interrupted sweep loses no finished cell; opening the table again reads the rows it has (a last
line cut off by a kill is dropped) and the runner skips their cell ids.

Values are written as text: floats with repr() (17 significant digits, so a row read back is
bit-identical), booleans as true/false, text on one line (newlines become spaces), a missing value (a figure a run does not have, e.g. the
fall time of a cell that stood) as an empty field.
"""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass
from pathlib import Path

RESULTS_FILE = "results.csv"
SCHEMA_FILE = "results.schema.csv"


@dataclass(frozen=True)
class Column:
    name: str
    type: str          # str, int, float, bool
    unit: str
    description: str


COLUMNS: tuple[Column, ...] = (
    Column("cell_id", "str", "", "stable id of the cell: the first 12 hex digits of the SHA-256 of its canonical JSON "
                                 "(cells.json holds the full description)"),
    Column("kind", "str", "", "run (one co-simulation) or bisect (a smallest-push search of several runs)"),
    Column("group", "str", "", "the grid block the cell comes from ([[product]] or [[bisect]] name; empty: top level)"),
    Column("robot", "str", "", "robot of robots/"),
    Column("plant", "str", "", "simulator: mujoco or drake"),
    Column("gait", "str", "", "FMU gait source; default = the FMU's default (gaits-cosim without --gait)"),
    Column("scenario", "str", "", "scenario name (its file's stem)"),
    Column("perturbation", "str", "", "name of the perturbation set (nominal = none)"),
    Column("seed", "int", "", "seed of the run's random perturbations"),
    Column("duration_s", "float", "s", "total simulated time asked for (empty: the scenario's own length)"),
    Column("push_direction_deg", "float", "deg", "bisect: push direction, heading frame (0 forward, 90 left)"),
    Column("impulse_low_Ns", "float", "N s", "bisect: lower bound of the search"),
    Column("impulse_high_Ns", "float", "N s", "bisect: upper bound of the search"),
    Column("impulse_tolerance_Ns", "float", "N s", "bisect: the search stops when the bracket is this narrow"),
    Column("status", "str", "", "ok (the cell ran; a fall or an FMU error is a result, not a failure) or failed "
                                "(the cell raised, or its worker died, after the retries)"),
    Column("survived", "bool", "", "no fall (cosim_result fall rule) and no FMU error to the end; bisect: the "
                                   "figures below are those of the run at smallest_failing_impulse_Ns (or, if "
                                   "nothing failed, of the run at the upper bound)"),
    Column("fall_time_s", "float", "s", "run time (stand-up included) of the first fall sample or the failed FMU step"),
    Column("fall_cause", "str", "", "tilt (trunk beyond FALL_TILT), non_foot_contact (trunk or leg on the floor), "
                                    "fmu_error (an FMI call failed), empty if it stood"),
    Column("fault_code", "int", "", "first non-zero code of the FMU's `fault` output (core fault.rs), 0 if none"),
    Column("fault_time_s", "float", "s", "run time of that first fault step"),
    Column("fmu_error", "str", "", "the FMU's error message if an FMI call failed"),
    Column("smallest_failing_impulse_Ns", "float", "N s", "bisect: smallest impulse found to fell the robot "
                                                          "(within the tolerance; empty: the upper bound did not)"),
    Column("largest_surviving_impulse_Ns", "float", "N s", "bisect: largest impulse found to leave it standing "
                                                           "(empty: the lower bound fell it)"),
    Column("bisect_runs", "int", "", "bisect: co-simulations run"),
    Column("simulated_s", "float", "s", "simulated time of the cell (bisect: of all its runs)"),
    Column("planner_speed_rmse_vx", "float", "m/s", "summary.json planner_speed_rmse_ma60, vx (tracking.py)"),
    Column("planner_speed_rmse_vy", "float", "m/s", "planner_speed_rmse_ma60, vy"),
    Column("planner_speed_rmse_wz", "float", "rad/s", "planner_speed_rmse_ma60, wz"),
    Column("mean_command_vx", "float", "m/s", "summary.json mean_command over the tracking window, vx"),
    Column("mean_command_vy", "float", "m/s", "mean_command, vy"),
    Column("mean_command_wz", "float", "rad/s", "mean_command, wz"),
    Column("mean_velocity_vx", "float", "m/s", "summary.json mean_velocity (heading frame) over the tracking window, vx"),
    Column("mean_velocity_vy", "float", "m/s", "mean_velocity, vy"),
    Column("mean_velocity_wz", "float", "rad/s", "mean_velocity, wz"),
    Column("peak_torque_ratio", "float", "", "max over steps and joints of |tau| / effort limit (URDF)"),
    Column("fallbacks", "int", "", "the FMU's `fallbacks` counter at the end of the run"),
    Column("wall_time_s", "float", "s", "wall time of the cell on its worker (bisect: all its runs)"),
    Column("worker", "str", "", "host:pid of the worker process that ran it"),
    Column("started_at", "str", "", "UTC time the cell started (ISO 8601): one value per run of the cell"),
    Column("error", "str", "", "status failed: the exception (a KilledWorker: the worker died)"),
)
COLUMN_NAMES = tuple(c.name for c in COLUMNS)
_TYPES = {c.name: c.type for c in COLUMNS}


class TableError(ValueError):
    """A results file this version cannot append to."""


def format_value(value, type_: str) -> str:
    if value is None:
        return ""
    if type_ == "bool":
        return "true" if value else "false"
    if type_ == "float":
        return repr(float(value))
    if type_ == "int":
        return str(int(value))
    # One line per row, so a row cut off by a kill is exactly the last line without its newline.
    return " ".join(str(value).splitlines())


def parse_value(text: str, type_: str):
    if text == "":
        return None
    if type_ == "bool":
        return text == "true"
    if type_ == "float":
        return float(text)
    if type_ == "int":
        return int(text)
    return text


def write_schema(directory: Path) -> Path:
    path = directory / SCHEMA_FILE
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["column", "type", "unit", "description"])
        for c in COLUMNS:
            w.writerow([c.name, c.type, c.unit, c.description])
    return path


def read_rows(path: Path) -> list[dict]:
    """The complete rows of a results file, typed (a trailing line without its newline is dropped)."""
    if not path.is_file():
        return []
    text = path.read_text()
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames is not None and tuple(reader.fieldnames) != COLUMN_NAMES:
        raise TableError(f"{path}: its columns are not this version's ({SCHEMA_FILE}); write the sweep to a new --out")
    return [{k: parse_value(v, _TYPES[k]) for k, v in row.items()} for row in reader]


def read_rows_by_id(path: Path) -> dict[str, dict]:
    """read_rows keyed by cell id."""
    return {r["cell_id"]: r for r in read_rows(path)}


class ResultsTable:
    """DIR/results.csv opened for appending; `rows` are the ones already there."""

    def __init__(self, directory: Path):
        directory.mkdir(parents=True, exist_ok=True)
        self.path = directory / RESULTS_FILE
        write_schema(directory)
        self.rows = read_rows(self.path)
        complete = self.path.read_text() if self.path.is_file() else ""
        if complete and not complete.endswith("\n"):
            # Drop the cut-off line so the next row starts on a line of its own.
            with self.path.open("r+") as f:
                f.truncate(complete.rfind("\n") + 1)
        self._file = self.path.open("a", newline="")
        self._writer = csv.writer(self._file, lineterminator="\n")
        if self._file.tell() == 0:
            self._writer.writerow(COLUMN_NAMES)
            self._flush()

    @property
    def done_ids(self) -> set[str]:
        return {r["cell_id"] for r in self.rows}

    def append(self, row: dict) -> None:
        unknown = set(row) - set(COLUMN_NAMES)
        if unknown:
            raise KeyError(f"not results columns: {', '.join(sorted(unknown))}")
        self._writer.writerow([format_value(row.get(c.name), c.type) for c in COLUMNS])
        self._flush()
        # Kept as a reader of the file would see them.
        self.rows.append({c.name: parse_value(format_value(row.get(c.name), c.type), c.type) for c in COLUMNS})

    def _flush(self) -> None:
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
