"""Scenarios: velocity-command profiles stored as TOML files in verification/scenarios/.

A scenario is a piecewise-linear command (vx, vy, wz in the base heading frame: m/s, m/s, rad/s)
given by knots, plus how long it lasts and, optionally, a gait:

    description = "Forward speed ramp 0 -> 0.9 m/s (Kang et al. 2021, Fig. 6)"
    duration = 30.0                 # s of walking
    gait = "trot"                   # optional: the FMU gait source; `--gait` overrides it
    knots = [
      # t (s), vx (m/s), vy (m/s), wz (rad/s)
      [0.0,  0.0, 0.0, 0.0],
      [30.0, 0.9, 0.0, 0.0],
    ]

A scenario may also hold `[[perturbation]]` tables (perturbations.py: pushes, model error,
payloads, friction, sensor noise, latency, terrain, random commands, data), parsed with the file
as their source; a bad one raises perturbations.PerturbationError naming the file and the table.

Knot times are relative to the START OF WALKING, not to the start of the run: the FMU first
stands the robot up (stand.rise_time) and starts the gait locomotion.start_delay later (FMU parameters), so a
scenario means the same thing whatever the rise time. Before the first knot the command is the
first knot's; between knots it is interpolated linearly; after the last knot it is held. Knot
times must start at 0, increase strictly and not exceed `duration`.

A run of a scenario lasts walk_start + duration. A different total run time (`--duration S`)
scales the knot times by (S - walk_start) / duration, so a shortened ramp still reaches its top
speed at the end of the run (the same rule as `--command ramp`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import paths
from .toml_file import read_toml
from .perturbations import Perturbations, parse_perturbations

SCENARIOS_DIR = paths.REPO_ROOT / "verification" / "scenarios"
KNOT_COLUMNS = ("t", "vx", "vy", "wz")
_KEYS = {"description", "duration", "gait", "knots", "perturbation"}


class ScenarioError(ValueError):
    """A scenario that cannot be found or read; the message names the file and what was expected."""


@dataclass(frozen=True)
class Scenario:
    name: str
    path: Path
    description: str
    duration: float                 # s of walking
    knots: np.ndarray               # (K, 4): t relative to the start of walking, vx, vy, wz
    gait: str | None = None
    perturbations: Perturbations = Perturbations()  # the file's [[perturbation]] tables, parsed

    @property
    def is_stand(self) -> bool:
        return bool(np.all(self.knots[:, 1:] == 0.0))

    def run_duration(self, walk_start: float) -> float:
        """Total simulated time of an unscaled run."""
        return walk_start + self.duration

    def absolute_knots(self, walk_start: float, run_duration: float | None = None) -> np.ndarray:
        """Knots with times in run time (t = 0 at the start of the run), time-scaled to fit
        `run_duration` if given."""
        total = self.run_duration(walk_start) if run_duration is None else run_duration
        walking = total - walk_start
        if not walking > 0:
            raise ScenarioError(f"{self.path}: a run of {total:g} s ends before walking starts at {walk_start:g} s")
        out = self.knots.copy()
        out[:, 0] = walk_start + out[:, 0] * (walking / self.duration)
        return out


def scenario_names() -> list[str]:
    return sorted(p.stem for p in SCENARIOS_DIR.glob("*.toml"))


def scenario_path(name_or_file: str) -> Path:
    """A scenario by name (verification/scenarios/<name>.toml) or by a path to a .toml file."""
    candidate = Path(name_or_file).expanduser()
    if name_or_file.endswith(".toml") or candidate.parent != Path("."):
        if not candidate.is_file():
            raise ScenarioError(f"scenario file not found: {candidate}")
        return candidate.resolve()
    path = SCENARIOS_DIR / f"{name_or_file}.toml"
    if not path.is_file():
        raise ScenarioError(f"unknown scenario {name_or_file!r} (available: {', '.join(scenario_names())}; "
                            f"or give a path to a .toml file)")
    return path


def load_scenario(name_or_file: str) -> Scenario:
    path = scenario_path(name_or_file)
    return parse_scenario(read_toml(path, ScenarioError), path)


def parse_scenario(data: dict, path: Path) -> Scenario:
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise ScenarioError(f"{path}: unknown key(s) {', '.join(unknown)} (expected {', '.join(sorted(_KEYS))})")
    duration = data.get("duration")
    if isinstance(duration, bool) or not isinstance(duration, (int, float)) or not (np.isfinite(duration) and duration > 0):
        raise ScenarioError(f"{path}: expected `duration` = a positive number of seconds, got {duration!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ScenarioError(f"{path}: expected `description` to be a string, got {description!r}")
    gait = data.get("gait")
    if gait is not None and (not isinstance(gait, str) or not gait):
        raise ScenarioError(f"{path}: expected `gait` to be a gait name string, got {gait!r}")
    knots = data.get("knots")
    if not isinstance(knots, list) or not knots:
        raise ScenarioError(f"{path}: expected `knots` = a non-empty list of [t, vx, vy, wz] rows")
    rows = []
    for i, row in enumerate(knots):
        if (not isinstance(row, list) or len(row) != len(KNOT_COLUMNS)
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x) for x in row)):
            raise ScenarioError(f"{path}: knot {i + 1} is {row!r}; expected [t, vx, vy, wz] (4 finite numbers: "
                                f"s, m/s, m/s, rad/s)")
        rows.append([float(x) for x in row])
    table = np.array(rows)
    t = table[:, 0]
    if t[0] != 0.0:
        raise ScenarioError(f"{path}: the first knot must be at t = 0 (the start of walking), got t = {t[0]:g}")
    if np.any(np.diff(t) <= 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ScenarioError(f"{path}: knot times must increase strictly; knot {i + 2} (t = {t[i + 1]:g}) "
                            f"follows t = {t[i]:g}")
    if t[-1] > duration:
        raise ScenarioError(f"{path}: the last knot (t = {t[-1]:g} s) is after the end of the scenario "
                            f"(duration = {duration:g} s)")
    perturbations = parse_perturbations(data.get("perturbation", []), str(path))
    return Scenario(name=path.stem, path=path, description=description, duration=float(duration), knots=table,
                    gait=gait, perturbations=perturbations)
