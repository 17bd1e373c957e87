"""Sweep grids: a TOML file that names the cells (single co-simulation runs) of a sweep.

    description = "Pushes on the A1 and Aliengo"     # optional
    robots = ["a1", "aliengo"]        # default: every robot of robots/ (a1, aliengo, laikago)
    plants = ["mujoco", "drake"]      # default ["mujoco"]
    gaits = ["default", "trot"]       # default ["default"]: the FMU's default gait (motion matching)
    scenarios = ["stand", "turn"]     # names (DIR/scenarios/NAME.toml beside the grid, then
                                      # verification/scenarios/NAME.toml) or .toml paths relative to the grid
    seeds = [0, 1]                    # default [0]: run_cosim's seed (random perturbations)
    duration = 3.0                    # optional: total simulated s per run (time-scales the scenario,
                                      # as gaits-cosim --duration); default the scenario's own length

    [perturbations]                   # named perturbation sets; default: only `nominal = []`
    nominal = []
    [[perturbations.push_left]]       # a set is a list of perturbation tables (perturbations.py)
    kind = "push"
    start = 1.0
    direction = 90.0
    impulse = 20.0
    duration = 0.1

The top level is a product (robots x plants x gaits x scenarios x perturbations x seeds) if it
has `scenarios`. Each `[[product]]` table is another product: a `name` (the cells' group), any of
the keys above (missing ones come from the top level) and `perturbations` either a list of names
of the top-level sets or a table of its own sets. Each `[[cell]]` is one explicit cell: `robot`,
`scenario`, and optionally `plant`, `gait`, `perturbation` (a set name), `seed`, `duration`,
`group` (nothing comes from the top level). Each `[[bisect]]` table finds, per robot x plant x gait x direction x seed, the smallest
push that fells the robot, by bisection on the impulse:

    [[bisect]]
    name = "push_standing"
    scenario = "stand"
    directions = [0.0, 90.0]          # deg, heading frame: 0 forward, 90 left
    impulse = [0.0, 60.0]             # N s: the bisection's bounds
    tolerance = 2.0                   # N s: stop when the bracket is this narrow
    push_start = 1.0                  # s after walking starts (default 1.0)
    push_duration = 0.1               # s (default 0.1)
    perturbation = "nominal"          # optional: a set the push is added to

Every cell has a full description (Cell.description(): everything that determines the run, the
scenario's contents included, never a machine's path) and a stable id: the first 12 hex digits
of the SHA-256 of its canonical JSON. A bad grid raises GridError naming the file.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from .. import paths, scenarios
from ..perturbations import PerturbationError, parse_perturbations
from ..plants import PLANTS
from ..toml_file import read_toml

DEFAULT_PLANTS = ("mujoco",)
DEFAULT_GAITS = ("default",)
DEFAULT_SEEDS = (0,)
NOMINAL = "nominal"
# The gait value that means "no gait parameter": the FMU's default (gaits-cosim without --gait).
FMU_DEFAULT_GAIT = "default"
DEFAULT_PUSH_START = 1.0      # s after walking starts
DEFAULT_PUSH_DURATION = 0.1   # s
ID_LENGTH = 12

_PRODUCT_KEYS = {"robots", "plants", "gaits", "scenarios", "perturbations", "seeds", "duration"}
_TOP_KEYS = _PRODUCT_KEYS | {"description", "product", "cell", "bisect"}
_BLOCK_KEYS = _PRODUCT_KEYS | {"name"}
_CELL_KEYS = {"robot", "plant", "gait", "scenario", "perturbation", "seed", "duration", "group"}
_BISECT_KEYS = {"name", "robots", "plants", "gaits", "scenario", "seeds", "duration", "directions", "impulse",
                "tolerance", "push_start", "push_duration", "perturbation"}


class GridError(ValueError):
    """A grid that cannot be read; the message names the file and what was expected."""


@dataclass(frozen=True)
class Bisection:
    """The smallest-push search of a bisect cell (N s, deg, s)."""

    direction: float
    impulse_low: float
    impulse_high: float
    tolerance: float
    push_start: float
    push_duration: float

    def push_table(self, impulse: float) -> dict:
        """The perturbation table of a push of `impulse` N s (perturbations.py's `push`)."""
        return {"kind": "push", "start": self.push_start, "direction": self.direction, "impulse": float(impulse),
                "duration": self.push_duration}

    def max_runs(self) -> int:
        """Runs of a full bisection: both bounds, then halvings down to the tolerance."""
        return 2 + max(0, math.ceil(math.log2((self.impulse_high - self.impulse_low) / self.tolerance)))


@dataclass(frozen=True)
class Cell:
    group: str
    robot: str
    plant: str
    gait: str
    scenario: str                   # the name as the grid gives it (its file's stem)
    scenario_data: dict             # the scenario file's TOML contents
    scenario_path: str              # where this machine read it (not part of the id)
    perturbation: str               # the set's name
    perturbation_tables: tuple      # of dicts
    seed: int
    duration: float | None          # total simulated s, or None: the scenario's own
    bisection: Bisection | None = None
    id: str = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "id", cell_id(self.description()))

    @property
    def kind(self) -> str:
        return "bisect" if self.bisection is not None else "run"

    def description(self) -> dict:
        """Everything that determines the cell's run(s), JSON-ready."""
        out = {
            "kind": self.kind, "group": self.group, "robot": self.robot, "plant": self.plant, "gait": self.gait,
            "scenario": self.scenario, "scenario_data": self.scenario_data,
            "perturbation": self.perturbation, "perturbation_tables": [dict(t) for t in self.perturbation_tables],
            "seed": self.seed, "duration": self.duration,
        }
        if self.bisection is not None:
            out["bisection"] = self.bisection.__dict__.copy()
        return out

    def run_duration(self) -> float:
        """Simulated s of one run: the override, else the scenario's walking time plus the FMU's
        default stand-up and start delay (repository_walking_start)."""
        return self.duration or float(self.scenario_data["duration"]) + repository_walking_start()

    def to_json(self) -> dict:
        """description() plus the id and this machine's scenario path (cells.json)."""
        return {"id": self.id, **self.description(), "scenario_path": self.scenario_path}

    @classmethod
    def from_json(cls, data: dict) -> "Cell":
        bisection = Bisection(**data["bisection"]) if data.get("bisection") else None
        cell = cls(group=data["group"], robot=data["robot"], plant=data["plant"], gait=data["gait"],
                   scenario=data["scenario"], scenario_data=data["scenario_data"],
                   scenario_path=data["scenario_path"], perturbation=data["perturbation"],
                   perturbation_tables=tuple(data["perturbation_tables"]), seed=data["seed"],
                   duration=data["duration"], bisection=bisection)
        if "id" in data and data["id"] != cell.id:
            raise GridError(f"cell {data['id']}: its description hashes to {cell.id}")
        return cell


@functools.cache
def repository_walking_start() -> float:
    """stand.rise_time + locomotion.start_delay as the repository's modelDescription.xml starts them
    (cosim_result.walking_start reads the same values from the opened FMU)."""
    import xml.etree.ElementTree as ET

    from ..fmu_choices import REPOSITORY_MODEL_DESCRIPTION

    root = ET.parse(REPOSITORY_MODEL_DESCRIPTION).getroot()
    starts = {v.get("name"): float(v.find("Real").get("start")) for v in root.iter("ScalarVariable")
              if v.get("name") in ("stand.rise_time", "locomotion.start_delay")}
    return starts["stand.rise_time"] + starts["locomotion.start_delay"]


def canonical_json(description: dict) -> str:
    return json.dumps(description, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)


def cell_id(description: dict) -> str:
    return hashlib.sha256(canonical_json(description).encode()).hexdigest()[:ID_LENGTH]


@dataclass(frozen=True)
class Grid:
    path: Path
    description: str
    cells: tuple[Cell, ...]

    def by_id(self) -> dict[str, Cell]:
        return {c.id: c for c in self.cells}


# ---- reading ---------------------------------------------------------------------------------------

def load_grid(path: str | Path) -> Grid:
    path = Path(path).expanduser()
    if not path.is_file():
        raise GridError(f"grid file not found: {path}")
    path = path.resolve()
    return parse_grid(read_toml(path, GridError), path)


def parse_grid(data: dict, path: Path) -> Grid:
    reader = _Reader(path)
    reader.unknown(data, _TOP_KEYS, "the grid")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise reader.error(f"expected `description` to be a string, got {description!r}")
    library = reader.perturbation_sets(data.get("perturbations", {NOMINAL: []}), "`perturbations`")
    top = {k: data[k] for k in _PRODUCT_KEYS if k in data}
    cells: list[Cell] = []
    if "scenarios" in data:
        cells += reader.product(top, library, library, group="")
    elif "perturbations" in data and not any(k in data for k in ("product", "cell", "bisect")):
        raise reader.error("the top level has no `scenarios`, and there is no [[product]], [[cell]] or [[bisect]]")
    for i, block in enumerate(reader.table_list(data, "product")):
        what = f"[[product]] {i + 1}"
        reader.unknown(block, _BLOCK_KEYS, what)
        name = reader.name(block, what)
        merged = {**top, **{k: v for k, v in block.items() if k != "name"}}
        if "scenarios" not in merged:
            raise reader.error(f"{what} ({name}): no `scenarios` (here or at the top level)")
        if "perturbations" in block:
            own = block["perturbations"]
            if isinstance(own, list) and all(isinstance(n, str) for n in own):
                sets = {n: reader.library_set(library, n, what) for n in own}
            else:
                sets = reader.perturbation_sets(own, f"{what} ({name}) `perturbations`")
        else:
            sets = {NOMINAL: ()}
        cells += reader.product(merged, sets, library, group=name)
    for i, entry in enumerate(reader.table_list(data, "cell")):
        cells.append(reader.cell(entry, library, top, f"[[cell]] {i + 1}"))
    for i, block in enumerate(reader.table_list(data, "bisect")):
        cells += reader.bisect(block, library, top, f"[[bisect]] {i + 1}")
    if not cells:
        raise reader.error("the grid has no cells (give top-level `scenarios`, [[product]], [[cell]] or [[bisect]])")
    seen: dict[str, Cell] = {}
    for c in cells:
        if c.id in seen:
            raise reader.error(f"two cells are the same run (id {c.id}): {_label(c)}; remove the duplicate")
        seen[c.id] = c
    return Grid(path=path, description=description, cells=tuple(cells))


def _label(c: Cell) -> str:
    return f"{c.group or 'top'}: {c.robot}/{c.plant}/{c.gait}/{c.scenario}/{c.perturbation}/seed {c.seed}"


class _Reader:
    """The checks of one grid file; every error names it."""

    def __init__(self, path: Path):
        self.path = path
        self._scenarios: dict[str, tuple[str, dict, str]] = {}

    def error(self, message: str) -> GridError:
        return GridError(f"{self.path}: {message}")

    def unknown(self, table: dict, allowed: set[str], what: str) -> None:
        extra = sorted(set(table) - allowed)
        if extra:
            raise self.error(f"{what}: unknown key(s) {', '.join(extra)} (expected {', '.join(sorted(allowed))})")

    def table_list(self, data: dict, key: str) -> list[dict]:
        value = data.get(key, [])
        if not isinstance(value, list) or not all(isinstance(x, dict) for x in value):
            raise self.error(f"expected [[{key}]] tables, got `{key}` = {value!r}")
        return value

    def name(self, block: dict, what: str) -> str:
        name = block.get("name")
        if not isinstance(name, str) or not name.strip():
            raise self.error(f"{what}: expected `name` = a non-empty string (the cells' group), got {name!r}")
        return name

    # -- values --

    def strings(self, value, key: str, what: str) -> list[str]:
        if not isinstance(value, list) or not value or not all(isinstance(x, str) and x for x in value):
            raise self.error(f"{what}: expected `{key}` = a non-empty list of strings, got {value!r}")
        if len(set(value)) != len(value):
            raise self.error(f"{what}: `{key}` lists a value twice: {value!r}")
        return value

    def number(self, value, key: str, what: str, positive: bool = False, minimum: float | None = None) -> float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
        if ok and positive:
            ok = value > 0
        if ok and minimum is not None:
            ok = value >= minimum
        if not ok:
            need = "a positive number" if positive else f"a number >= {minimum:g}" if minimum is not None else "a number"
            raise self.error(f"{what}: expected `{key}` = {need}, got {value!r}")
        return float(value)

    def robot(self, name: str, what: str) -> str:
        try:
            paths.robot_urdf(name)
        except paths.MissingRobotError:
            available = sorted(p.stem for p in paths.robots_dir().glob("*.urdf"))
            raise self.error(f"{what}: unknown robot {name!r} (available: {', '.join(available)})") from None
        return name

    def plant(self, name: str, what: str) -> str:
        if name not in PLANTS:
            raise self.error(f"{what}: unknown plant {name!r} (available: {', '.join(PLANTS)})")
        return name

    def gait(self, name: str, what: str) -> str:
        from ..fmu_choices import repository_choices

        names = repository_choices().get("gait", ())
        if name != FMU_DEFAULT_GAIT and names and name not in names:
            raise self.error(f"{what}: unknown gait {name!r} (available: {FMU_DEFAULT_GAIT} (the FMU's default), "
                             f"{', '.join(names)})")
        return name

    def seeds(self, value, what: str) -> list[int]:
        if (not isinstance(value, list) or not value
                or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in value)):
            raise self.error(f"{what}: expected `seeds` = a non-empty list of integers >= 0, got {value!r}")
        if len(set(value)) != len(value):
            raise self.error(f"{what}: `seeds` lists a seed twice: {value!r}")
        return value

    def duration(self, value, what: str) -> float | None:
        if value is None:
            return None
        duration = self.number(value, "duration", what, positive=True)
        start = repository_walking_start()
        if duration <= start:
            raise self.error(f"{what}: `duration` = {duration:g} s ends before walking starts at {start:g} s "
                             f"(stand.rise_time + locomotion.start_delay); the run must be longer")
        return duration

    def scenario(self, entry: str, what: str) -> tuple[str, dict, str]:
        """(name, TOML contents, path) of a scenario entry; checked by scenarios.parse_scenario."""
        if entry in self._scenarios:
            return self._scenarios[entry]
        if entry.endswith(".toml") or "/" in entry:
            candidates = [(self.path.parent / entry)]
        else:
            candidates = [self.path.parent / "scenarios" / f"{entry}.toml", scenarios.SCENARIOS_DIR / f"{entry}.toml"]
        found = next((c for c in candidates if c.is_file()), None)
        if found is None:
            raise self.error(f"{what}: scenario {entry!r} not found (looked for {', '.join(map(str, candidates))})")
        found = found.resolve()
        try:
            data = read_toml(found, scenarios.ScenarioError)
            scenarios.parse_scenario(data, found)
        except (scenarios.ScenarioError, PerturbationError) as err:
            raise self.error(f"{what}: {err}") from None
        self._scenarios[entry] = (Path(entry).stem if entry.endswith(".toml") else entry, data, str(found))
        return self._scenarios[entry]

    # -- perturbations --

    def perturbation_sets(self, value, what: str) -> dict[str, tuple]:
        if not isinstance(value, dict) or not value:
            raise self.error(f"{what}: expected a table of named perturbation sets (name = [tables]), got {value!r}")
        out = {}
        for name, tables in value.items():
            if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
                raise self.error(f"{what}: set {name!r} must be a list of perturbation tables ([] = nominal), "
                                 f"got {tables!r}")
            self.check_perturbations(tables, f"{what} set {name!r}")
            out[name] = tuple(tables)
        return out

    def check_perturbations(self, tables: list[dict], what: str, scenario: tuple | None = None) -> None:
        """perturbations.parse_perturbations on a set (it raises PerturbationError), added to a
        scenario's own [[perturbation]] tables if given (e.g. two terrains cannot be combined)."""
        try:
            parsed = parse_perturbations([dict(t) for t in tables], f"{self.path} {what}")
            if scenario is not None:
                scenarios.parse_scenario(scenario[1], Path(scenario[2])).perturbations + parsed
        except (PerturbationError, ValueError) as err:
            raise self.error(f"{what}: {err}") from None

    def library_set(self, library: dict[str, tuple], name: str, what: str) -> tuple:
        if name not in library:
            raise self.error(f"{what}: unknown perturbation set {name!r} (the top-level [perturbations] has: "
                             f"{', '.join(library)})")
        return library[name]

    # -- cells --

    def product(self, spec: dict, sets: dict[str, tuple], library: dict, group: str) -> list[Cell]:
        what = f"[[product]] {group}" if group else "the top-level product"
        robots = [self.robot(r, what) for r in self.strings(spec.get("robots", list(paths.ROBOT_NAMES)), "robots", what)]
        plants = [self.plant(p, what) for p in self.strings(spec.get("plants", list(DEFAULT_PLANTS)), "plants", what)]
        gaits = [self.gait(g, what) for g in self.strings(spec.get("gaits", list(DEFAULT_GAITS)), "gaits", what)]
        scenario_list = [self.scenario(s, what) for s in self.strings(spec.get("scenarios"), "scenarios", what)]
        seeds = self.seeds(spec.get("seeds", list(DEFAULT_SEEDS)), what)
        duration = self.duration(spec.get("duration"), what)
        for s in scenario_list:
            for name, tables in sets.items():
                if tables or s[1].get("perturbation"):
                    self.check_perturbations(list(tables), f"{what} set {name!r} with scenario {s[0]!r}", s)
        return [Cell(group=group, robot=r, plant=p, gait=g, scenario=s[0], scenario_data=s[1], scenario_path=s[2],
                     perturbation=name, perturbation_tables=tables, seed=seed, duration=duration)
                for r, p, g, s, (name, tables), seed in itertools.product(robots, plants, gaits, scenario_list,
                                                                          sets.items(), seeds)]

    def cell(self, entry: dict, library: dict, top: dict, what: str) -> Cell:
        self.unknown(entry, _CELL_KEYS, what)
        for key in ("robot", "scenario"):
            if not isinstance(entry.get(key), str):
                raise self.error(f"{what}: expected `{key}` = a string, got {entry.get(key)!r}")
        name = entry.get("perturbation", NOMINAL)
        tables = () if name == NOMINAL and name not in library else self.library_set(library, name, what)
        s = self.scenario(entry["scenario"], what)
        self.check_perturbations(list(tables), what, s)
        seed = self.seeds([entry.get("seed", 0)], what)[0]
        group = entry.get("group", "cell")
        if not isinstance(group, str):
            raise self.error(f"{what}: expected `group` = a string, got {group!r}")
        return Cell(group=group, robot=self.robot(entry["robot"], what),
                    plant=self.plant(entry.get("plant", DEFAULT_PLANTS[0]), what),
                    gait=self.gait(entry.get("gait", DEFAULT_GAITS[0]), what), scenario=s[0], scenario_data=s[1],
                    scenario_path=s[2], perturbation=name, perturbation_tables=tables, seed=seed,
                    duration=self.duration(entry.get("duration"), what))

    def bisect(self, block: dict, library: dict, top: dict, what: str) -> list[Cell]:
        self.unknown(block, _BISECT_KEYS, what)
        name = self.name(block, what)
        what = f"{what} ({name})"
        if not isinstance(block.get("scenario"), str):
            raise self.error(f"{what}: expected `scenario` = a scenario name or file, got {block.get('scenario')!r}")
        directions = block.get("directions")
        if not isinstance(directions, list) or not directions:
            raise self.error(f"{what}: expected `directions` = a non-empty list of angles (deg), got {directions!r}")
        directions = [self.number(d, "directions", what) for d in directions]
        bounds = block.get("impulse")
        if not isinstance(bounds, list) or len(bounds) != 2:
            raise self.error(f"{what}: expected `impulse` = [low, high] (N s), got {bounds!r}")
        low, high = (self.number(b, "impulse", what, minimum=0.0) for b in bounds)
        if not high > low:
            raise self.error(f"{what}: expected `impulse` = [low, high] with high > low, got {bounds!r}")
        tolerance = self.number(block.get("tolerance"), "tolerance", what, positive=True)
        if tolerance >= high - low:
            raise self.error(f"{what}: `tolerance` = {tolerance:g} N s is not below the bracket {high - low:g} N s")
        start = self.number(block.get("push_start", DEFAULT_PUSH_START), "push_start", what, minimum=0.0)
        push_duration = self.number(block.get("push_duration", DEFAULT_PUSH_DURATION), "push_duration", what,
                                    positive=True)
        base_name = block.get("perturbation", NOMINAL)
        base = () if base_name == NOMINAL and base_name not in library else self.library_set(library, base_name, what)
        self.check_perturbations([*base, Bisection(0.0, low, high, tolerance, start, push_duration).push_table(high)],
                                 what, self.scenario(block["scenario"], what))
        spec = {**{k: top[k] for k in ("robots", "plants", "gaits", "seeds", "duration") if k in top},
                **{k: block[k] for k in ("robots", "plants", "gaits", "seeds", "duration") if k in block},
                "scenarios": [block["scenario"]]}
        cells = []
        for direction in directions:
            bisection = Bisection(direction, low, high, tolerance, start, push_duration)
            for c in self.product(spec, {base_name: base}, library, group=name):
                cells.append(Cell(group=c.group, robot=c.robot, plant=c.plant, gait=c.gait, scenario=c.scenario,
                                  scenario_data=c.scenario_data, scenario_path=c.scenario_path,
                                  perturbation=c.perturbation, perturbation_tables=c.perturbation_tables,
                                  seed=c.seed, duration=c.duration, bisection=bisection))
        return cells
