"""`gaits-folds`: split the locomotion clips of the motion-capture manifest into disjoint folds, and
check that every robot walks the ramp and the turn with each fold alone as the planner's database.

**Which clips.** A clip is a locomotion clip if its `category` is `locomotion` or `mixed` (the
categories the FMU's database builder reads from a manifest, core mocap/database.rs
DatabaseOptions::categories; in ../shared/mocap/manifest.csv exactly the rows recommended
"include usable ranges") and it has usable ranges (`usable_ranges` not empty, `usable_loco_s` > 0).
The other rows (idle, non-locomotion, special: standing data, sitting, spins, jumps) are in no fold:
the planner would skip them anyway.

**The split** (deterministic, no random numbers): the clips longest first (`usable_loco_s`, ties
by clip name), each into the fold with the fewest seconds of the clip's category so far (ties: the
fewest seconds in all, then the lowest fold number). Per category this is the greedy longest-first
rule, so within a category the folds' seconds differ by at most that category's longest clip
(the fold that ends fullest was the emptiest when it got its last clip); on the real manifest the
spread is far smaller (README, "Cross-validation on the motion folds").

**Walking data.** A clip walks if its median speed (`speed_median`, the dog's m/s) is in
WALK_SPEED: moving, and below the 0.9 m/s where the dog's walk turns into a pace (data/README.md).
Every fold must hold at least one walking clip, else the split is an error: the turn (0.3 m/s,
0.75 m/s of dog speed at the robots' 0.4 speed ratio) and the ramp's start need walking data.

**Output** (derived from research-only data, so only under target/, never in the repository):
OUT/foldN.csv (the original columns, only fold N's rows, in the manifest's order) and
OUT/folds.json (the split and its figures). With --run also OUT/folds.toml, a gaits-sweep grid of
fold x robot x plant x scenario whose perturbation sets are the folds (perturbation kind `data`:
the FMU's mocap_dir and mocap_manifest), run by gaits-sweep into OUT/sweep (resumable: run the
same command again), and OUT/survival.md, the survival table it prints.

Exit status: 0 done (with --run: every run stood), 1 some run fell or failed, 2 bad arguments
or a manifest that cannot be split, 130 interrupted.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

from . import paths
from .toml_file import toml_value

LOCOMOTION_CATEGORIES = ("locomotion", "mixed")
# Dog m/s of a walking clip's median speed: above 0.1 the dog is moving more than half the clip's
# time; below 0.9 it walks rather than paces (data/README.md, the gait bands of the MANN notes).
WALK_SPEED = (0.1, 0.9)
# The gait names the manifest's free-text notes use, reported per fold to say what it lacks.
GAIT_WORDS = ("walk", "pace", "trot", "canter", "gallop")
DEFAULT_FOLDS = 4
DEFAULT_OUT = paths.REPO_ROOT / "target" / "folds"
SCENARIOS = ("ramp", "turn")
PLANTS = ("mujoco", "drake")
REQUIRED_COLUMNS = ("clip", "category", "usable_ranges", "usable_loco_s", "speed_median", "speed_p90", "speed_max")
SWEEP_DIR = "sweep"
GRID_FILE = "folds.toml"
SUMMARY_FILE = "folds.json"
TABLE_FILE = "survival.md"
# --baseline's perturbation set: every locomotion clip at once, to tell a fold's falls from the
# controller's own.
BASELINE_SET = "all"


class FoldError(ValueError):
    """A manifest that cannot be split as asked; the message says why."""


@dataclass(frozen=True)
class Clip:
    name: str
    category: str
    seconds: float        # usable_loco_s
    speed_median: float   # dog m/s, whole clip
    speed_p90: float
    speed_max: float
    notes: str
    row: dict             # the manifest row as read (every column)

    @property
    def walking(self) -> bool:
        return WALK_SPEED[0] <= self.speed_median < WALK_SPEED[1]

    @property
    def gaits(self) -> tuple[str, ...]:
        return tuple(g for g in GAIT_WORDS if re.search(rf"\b{g}", self.notes, re.IGNORECASE))


@dataclass
class Fold:
    number: int                                  # 1-based
    clips: list[Clip] = field(default_factory=list)

    @property
    def name(self) -> str:
        return f"fold{self.number}"

    @property
    def seconds(self) -> float:
        return sum(c.seconds for c in self.clips)

    def category_seconds(self, category: str) -> float:
        return sum(c.seconds for c in self.clips if c.category == category)

    @property
    def walking_seconds(self) -> float:
        return sum(c.seconds for c in self.clips if c.walking)

    def summary(self) -> dict:
        categories = sorted({c.category for c in self.clips})
        return {
            "fold": self.number, "name": self.name, "clips": [c.name for c in self.clips],
            "seconds": round(self.seconds, 3),
            "seconds_per_category": {k: round(self.category_seconds(k), 3) for k in categories},
            "walking_clips": [c.name for c in self.clips if c.walking],
            "walking_seconds": round(self.walking_seconds, 3),
            "speed_median_range": [min(c.speed_median for c in self.clips), max(c.speed_median for c in self.clips)],
            "speed_p90_max": max(c.speed_p90 for c in self.clips),
            "speed_max": max(c.speed_max for c in self.clips),
            "gaits_in_notes": [g for g in GAIT_WORDS if any(g in c.gaits for c in self.clips)],
        }


def read_manifest(path: str | Path) -> tuple[list[str], list[dict]]:
    """(header, rows) of a manifest CSV; FoldError if a needed column is missing."""
    path = Path(path)
    if not path.is_file():
        raise FoldError(f"manifest not found: {path}")
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        header = list(reader.fieldnames or [])
        rows = list(reader)
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise FoldError(f"{path}: no column {', '.join(missing)} (needed: {', '.join(REQUIRED_COLUMNS)})")
    return header, rows


def _number(row: dict, key: str, where: str) -> float:
    try:
        return float(row[key])
    except (TypeError, ValueError):
        raise FoldError(f"{where}: {key} = {row.get(key)!r} is not a number") from None


def locomotion_clips(rows: list[dict], source: str = "manifest") -> list[Clip]:
    """The rows the module doc calls locomotion clips, in the manifest's order."""
    clips = []
    for i, row in enumerate(rows, start=2):
        if row["category"].strip() not in LOCOMOTION_CATEGORIES or not row["usable_ranges"].strip():
            continue
        where = f"{source} line {i} ({row['clip']})"
        seconds = _number(row, "usable_loco_s", where)
        if seconds <= 0:
            continue
        clips.append(Clip(name=row["clip"], category=row["category"].strip(), seconds=seconds,
                          speed_median=_number(row, "speed_median", where), speed_p90=_number(row, "speed_p90", where),
                          speed_max=_number(row, "speed_max", where), notes=row.get("notes") or "", row=row))
    names = [c.name for c in clips]
    if len(names) != len(set(names)):
        raise FoldError(f"{source}: a clip is listed twice")
    return clips


def split(clips: list[Clip], n_folds: int = DEFAULT_FOLDS) -> list[Fold]:
    """The module doc's greedy split; FoldError if it cannot give every fold walking data."""
    if n_folds < 2:
        raise FoldError(f"--folds {n_folds}: at least 2")
    if len(clips) < n_folds:
        raise FoldError(f"{len(clips)} locomotion clips cannot fill {n_folds} folds")
    folds = [Fold(i + 1) for i in range(n_folds)]
    for clip in sorted(clips, key=lambda c: (-c.seconds, c.name)):
        target = min(folds, key=lambda f: (f.category_seconds(clip.category), f.seconds, f.number))
        target.clips.append(clip)
    order = {c.name: i for i, c in enumerate(clips)}
    for fold in folds:
        fold.clips.sort(key=lambda c: order[c.name])
    dry = [f.name for f in folds if not any(c.walking for c in f.clips)]
    if dry:
        raise FoldError(f"{', '.join(dry)} would hold no walking clip (median speed in "
                        f"[{WALK_SPEED[0]}, {WALK_SPEED[1]}) m/s): use fewer folds")
    return folds


def refuse_repository_output(out: Path) -> None:
    """The fold manifests derive from research-only data (paths.research_output_error)."""
    message = paths.research_output_error(out, "the folds")
    if message:
        raise FoldError(message)


def write_folds(folds: list[Fold], header: list[str], out: Path, manifest: Path) -> list[Path]:
    """OUT/foldN.csv per fold and OUT/folds.json; the manifests' paths."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for fold in folds:
        path = out / f"{fold.name}.csv"
        with path.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=header, lineterminator="\n")
            writer.writeheader()
            for clip in fold.clips:
                writer.writerow(clip.row)
        written.append(path)
    summary = {"manifest": str(manifest), "rule": {"categories": list(LOCOMOTION_CATEGORIES),
                                                   "walk_speed_median": list(WALK_SPEED)},
               "folds": [f.summary() for f in folds]}
    (out / SUMMARY_FILE).write_text(json.dumps(summary, indent=2) + "\n")
    return written


def split_text(folds: list[Fold]) -> str:
    lines = []
    for fold in folds:
        s = fold.summary()
        per_category = ", ".join(f"{k} {v:.1f} s" for k, v in s["seconds_per_category"].items())
        lo, hi = s["speed_median_range"]
        lines.append(f"{fold.name}: {len(fold.clips)} clips, {fold.seconds:.1f} s ({per_category}); walking "
                     f"{fold.walking_seconds:.1f} s in {len(s['walking_clips'])} clips; median speeds {lo:.3f}-{hi:.3f} "
                     f"m/s, p90 up to {s['speed_p90_max']:.3f}, max {s['speed_max']:.2f} m/s; notes name "
                     f"{', '.join(s['gaits_in_notes']) or 'no gait'}")
        for clip in fold.clips:
            lines.append(f"    {clip.name:24s} {clip.category:10s} {clip.seconds:5.1f} s  median {clip.speed_median:.3f}"
                         f"  p90 {clip.speed_p90:.3f}  max {clip.speed_max:.2f}{'  walking' if clip.walking else ''}")
    return "\n".join(lines)


# ------------------------------------------------------------------------- the check (--run)

def _repo_relative(path: Path) -> str:
    # The sweep runs in the repository root, and the cells' ids hash these strings: relative
    # paths keep the ids the same on every machine with the usual layout (../shared beside it).
    return os.path.relpath(path.resolve(), paths.REPO_ROOT.resolve())


def grid_text(folds: list[Fold], manifests: list[Path], mocap_dir: Path, robots, plants, scenarios,
              duration: float | None, baseline: Path | None = None) -> str:
    """The --run grid: one perturbation set per fold (and BASELINE_SET, the whole `baseline` manifest)."""
    lines = ['description = "Motion folds: each fold of the locomotion clips alone as the planner\'s database"',
             f"robots = {toml_value(list(robots))}", f"plants = {toml_value(list(plants))}",
             f"scenarios = {toml_value(list(scenarios))}"]
    if duration is not None:
        lines.append(f"duration = {duration!r}")
    lines += ["", "[perturbations]"]
    sets = [(f.name, m) for f, m in zip(folds, manifests)] + ([(BASELINE_SET, baseline)] if baseline else [])
    for name, manifest in sets:
        data = {"kind": "data", "mocap_dir": _repo_relative(mocap_dir), "manifest": _repo_relative(manifest)}
        lines.append(f"{name} = {toml_value([data])}")
    return "\n".join(lines) + "\n"


def run_sweep(grid: Path, out: Path, workers: int, quiet: bool) -> int:
    """gaits-sweep on the grid, in the repository root (where the grid's relative paths start)."""
    # The sweep and its workers import this very package, whatever the environment's install of it
    # points at (an editable install can name another checkout).
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).resolve().parents[1]),
                                         *filter(None, [env.get("PYTHONPATH")])])
    command = [sys.executable, "-m", "animal_gaits_verify.sweep.cli", str(grid), "--out", str(out),
               "--workers", str(workers), *(["--quiet"] if quiet else [])]
    try:
        return subprocess.run(command, cwd=paths.REPO_ROOT, env=env).returncode
    except KeyboardInterrupt:
        return 130


def outcome_text(row: dict | None) -> str:
    if row is None:
        return "not run"
    if row["status"] != "ok":
        return f"failed ({row.get('error') or 'no error text'})"
    if row["survived"]:
        # Standing up is not walking: a fold that only holds slow data stands through the ramp at
        # its top speed, which the run's mean speed against the mean command shows.
        figures = [f"{axis} {row[f'mean_velocity_{axis}']:.2f}/{row[f'mean_command_{axis}']:.2f}"
                   for axis in ("vx", "wz")
                   if row[f"mean_velocity_{axis}"] is not None and row[f"mean_command_{axis}"]]
        return f"stood ({', '.join(figures)})" if figures else "stood"
    cause = row["fall_cause"] or "?"
    if cause == "fmu_error" and row.get("fmu_error"):
        cause = f"fmu_error: {row['fmu_error']}"
    return f"FELL at {row['fall_time_s']:.2f} s ({cause})"


def survival_table(grid_path: Path, sweep_out: Path) -> tuple[str, int, int]:
    """(markdown table fold x robot x plant with a column per scenario, the folds' runs that stood,
    the folds' runs)."""
    from .sweep.grid import load_grid
    from .sweep.table import RESULTS_FILE, read_rows_by_id

    grid = load_grid(grid_path)
    rows = read_rows_by_id(sweep_out / RESULTS_FILE)
    scenarios = list(dict.fromkeys(c.scenario for c in grid.cells))
    by_key: dict[tuple, dict] = {}
    for c in grid.cells:
        by_key.setdefault((c.perturbation, c.robot, c.plant), {})[c.scenario] = rows.get(c.id)
    lines = ["| fold | robot | plant | " + " | ".join(scenarios) + " |", "|---|---|---|" + "---|" * len(scenarios)]
    legend = ("stood (vx a/b, wz c/d): the run's mean forward speed (m/s, heading frame) and yaw rate (rad/s) "
              "against the command's mean, both from 1 s after walking starts to the end (the sweep's "
              "mean_velocity and mean_command); FELL at t: run time of the first fall sample "
              "(stand-up included) and the fall rule that fired (cosim_result: tilt, non_foot_contact, fmu_error)")
    for (fold, robot, plant), results in sorted(by_key.items()):
        lines.append(f"| {fold.removeprefix('fold')} | {robot} | {plant} | "
                     + " | ".join(outcome_text(results.get(s)) for s in scenarios) + " |")
    # The check is the folds' runs; the baseline's are context.
    cells = [rows.get(c.id) for c in grid.cells if c.perturbation != BASELINE_SET]
    stood = sum(1 for r in cells if r is not None and r["status"] == "ok" and r["survived"])
    return "\n".join(lines) + f"\n\n{legend}", stood, len(cells)


# ------------------------------------------------------------------------------- command line

EXAMPLES = """\
examples:
  gaits-folds                                   # the split: target/folds/fold1.csv ... fold4.csv
  gaits-folds --run                             # and the 48 runs (4 folds x 3 robots x 2 plants x 2 scenarios)
  gaits-folds --run --only 2 --robots a1 --plants mujoco --scenarios turn
  make folds                                    # the full check, one worker

--run writes OUT/folds.toml and runs it with gaits-sweep into OUT/sweep (run it again to resume;
OUT/sweep/report.html has the sweep's report), then prints and writes OUT/survival.md."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gaits-folds", formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EXAMPLES,
        description="Split the manifest's locomotion clips (category locomotion or mixed, with usable ranges) into\n"
                    "disjoint folds balanced by category and seconds (greedy, longest first, deterministic), write\n"
                    "one manifest per fold, and with --run walk every robot through the ramp and the turn on each\n"
                    "fold alone.")
    parser.add_argument("--manifest", type=Path, default=paths.MANN_MANIFEST,
                        help=f"the clips' manifest CSV (default {paths.MANN_MANIFEST})")
    parser.add_argument("--mocap-dir", type=Path, default=paths.MANN_DIR,
                        help=f"the folder of the manifest's BVH clips, for --run (default {paths.MANN_DIR})")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT,
                        help="output folder, under target/ if inside the repository (default target/folds)")
    parser.add_argument("--folds", type=int, default=DEFAULT_FOLDS, help=f"number of folds (default {DEFAULT_FOLDS})")
    parser.add_argument("--run", action="store_true", help="run the scenarios on every fold (gaits-sweep)")
    parser.add_argument("--only", type=int, nargs="+", metavar="N", help="--run: only these folds (1-based)")
    parser.add_argument("--robots", nargs="+", default=list(paths.ROBOT_NAMES),
                        help=f"--run: robots (default {' '.join(paths.ROBOT_NAMES)})")
    parser.add_argument("--plants", nargs="+", default=list(PLANTS), help="--run: plants (default mujoco drake)")
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), help="--run: scenarios (default ramp turn)")
    parser.add_argument("--duration", type=float, default=None,
                        help="--run: simulated s per run, the scenario time-scaled (default: its own length)")
    parser.add_argument("--baseline", action="store_true",
                        help=f"--run: also run everything on the whole manifest (fold `{BASELINE_SET}` of the table)")
    parser.add_argument("--workers", type=int, default=1, help="--run: gaits-sweep workers (default 1)")
    parser.add_argument("--quiet", action="store_true", help="--run: no progress bar")
    return parser


def error(message: str) -> int:
    print(f"gaits-folds: error: {message}", file=sys.stderr)
    return 2


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    out = args.out.expanduser().resolve()
    try:
        refuse_repository_output(out)
        header, rows = read_manifest(args.manifest)
        folds = split(locomotion_clips(rows, str(args.manifest)), args.folds)
    except FoldError as err:
        return error(str(err))
    manifests = write_folds(folds, header, out, args.manifest.resolve())
    print(split_text(folds))
    print(f"gaits-folds: {len(folds)} fold manifests in {out}")
    if not args.run:
        return 0
    if args.workers < 1:
        return error(f"--workers {args.workers}: at least 1")
    if not args.mocap_dir.is_dir():
        return error(f"--mocap-dir {args.mocap_dir}: no such folder")
    chosen = args.only or [f.number for f in folds]
    unknown = [n for n in chosen if not 1 <= n <= len(folds)]
    if unknown:
        return error(f"--only {' '.join(map(str, unknown))}: the folds are 1 to {len(folds)}")
    picked = [(f, m) for f, m in zip(folds, manifests) if f.number in chosen]
    grid = out / GRID_FILE
    grid.write_text(grid_text([f for f, _ in picked], [m for _, m in picked], args.mocap_dir, args.robots,
                              args.plants, args.scenarios, args.duration,
                              args.manifest if args.baseline else None))
    from .sweep.grid import GridError, load_grid

    try:
        load_grid(grid)
    except GridError as err:
        return error(str(err))
    status = run_sweep(grid, out / SWEEP_DIR, args.workers, args.quiet)
    if status in (2, 130):
        return status
    table, stood, total = survival_table(grid, out / SWEEP_DIR)
    text = f"{table}\n\n{stood} of {total} runs on the folds stood.\n"
    (out / TABLE_FILE).write_text(text)
    print(f"\n{text}gaits-folds: table in {out / TABLE_FILE}, report {out / SWEEP_DIR / 'report.html'}")
    return 0 if stood == total else 1


if __name__ == "__main__":
    sys.exit(main())
