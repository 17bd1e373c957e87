"""`gaits-stats`: the gait statistics of issue #16 (gait_stats.py) of the dog, the plan and the plant,
per speed band, as a markdown table, a JSON file and plots.

    gaits-stats                                   # the dog alone, scaled to Aliengo
    gaits-stats --run out/mm --run out/trot       # + two gaits-cosim runs (one of them --gait trot)
    gaits-stats --plan out/plan/plan.csv          # + an open-loop `gaits plan`

Sources, each reduced to strides by gait_stats.stride_records and grouped by gait_stats.aggregate:

* the dog: the manifest's locomotion clips (dog_footfalls.py), banded after scaling to each robot at
  equal Froude number; its row "dog units" holds the same strides in the dog's own metres and
  seconds, its row "transfer" the planner's mapping (robots/<robot>.toml [gait_transfer]);
* each `--run` (a gaits-cosim output folder): the FMU's planned stance and the plant's loaded
  feet (robot_footfalls.py). A run whose gait is `trot` is the fixed trot the acceptance compares
  with;
* each `--plan` (a gaits plan CSV; the robot from the plan.json beside it, else --robot).

The acceptance figures under each band compare the plant's footfalls of every non-trot run with the
dog scaled at equal Froude number (and, for reference, with the transfer-scaled dog):
gait_stats.relative_difference of stride frequency and duty factors (acceptance: within ±15 %), and
gait_stats.variability_ratio of the stride-to-stride CVs against the fixed trot's (below 1: closer
to the dog than the fixed trot).

Output (derived from research-only motion capture, so inside the repository only under target/):
OUT/stats.md, OUT/stats.json, OUT/<robot>_stride_frequency.png and OUT/<robot>_duty_factor.png.
Exit status: 0 done, 2 bad arguments or missing inputs.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path

from . import dog_footfalls, gait_classify, gait_stats, metrics, paths, robot_footfalls, tolerances
from .cosim_result import CosimResult
from .gait_stats import ALL_GAITS, GroupStats, StrideRecord

DEFAULT_OUT = paths.REPO_ROOT / "target" / "gait_stats" / "report"
ACCEPTANCE_RELATIVE = tolerances.GAIT_STATS_RELATIVE_TO_DOG
FIXED_TROT_GAIT = "trot"


@dataclass
class Source:
    label: str
    robot: str | None            # the robot the source belongs to (the dog: the robot it is scaled to)
    kind: str                    # dog, dog-froude, dog-transfer, planned, plant, plan
    gait: str | None             # the run's FMU gait (trot: the fixed trot)
    strides: list[StrideRecord]
    groups: list[GroupStats]
    # Dog units: the robot band (m/s) of each dog-unit band the groups were made with.
    robot_band_of: dict[tuple[float, float], tuple[float, float]] = field(default_factory=dict)

    def band_groups(self, band_index: int) -> list[GroupStats]:
        """The groups (ALL_GAITS first, then each gait) of robot band `band_index` of metrics.SPEED_BANDS."""
        wanted = (metrics.SPEED_BANDS[band_index], metrics.SPEED_BANDS[band_index + 1])
        return [g for g in self.groups if self.robot_band_of.get(g.band, g.band) == wanted]

    def band(self, band_index: int) -> GroupStats | None:
        """The ALL_GAITS group of robot band `band_index`, or None."""
        return next((g for g in self.band_groups(band_index) if g.gait == ALL_GAITS), None)


class ReportError(ValueError):
    """Bad arguments or inputs; the message says which."""


def refuse_repository_output(out: Path) -> None:
    """The report derives from research-only data (paths.research_output_error)."""
    message = paths.research_output_error(out, "the report's files")
    if message:
        raise ReportError(message)


def strides_of(footfalls) -> list[StrideRecord]:
    return gait_stats.stride_records(footfalls)


def source(label, robot, kind, gait, strides, hip_height, edges=metrics.SPEED_BANDS, robot_band_of=None) -> Source:
    return Source(label, robot, kind, gait, strides, gait_stats.aggregate(strides, hip_height, edges),
                  robot_band_of or {})


def dog_sources(strides: list[StrideRecord], dog_h: float, robot: str) -> list[Source]:
    """The dog for one robot: dog units (banded at the Froude-equivalent dog speeds), Froude-scaled,
    transfer-scaled."""
    robot_h = gait_stats.robot_hip_height(robot)
    froude = gait_stats.froude_scaling(dog_h, robot_h)
    transfer = gait_stats.transfer_scaling(robot)
    edges = metrics.SPEED_BANDS
    dog_edges = tuple(e / froude.robot_speed_per_dog_speed for e in edges)
    mapping = {(a, b): (lo, hi) for a, b, lo, hi in zip(dog_edges[:-1], dog_edges[1:], edges[:-1], edges[1:])}
    return [
        source("dog, dog units", robot, "dog", None, strides, dog_h, dog_edges, mapping),
        source(f"dog → {robot}, Froude", robot, "dog-froude", None, gait_stats.scaled(strides, froude), robot_h),
        source(f"dog → {robot}, transfer k={transfer.robot_speed_per_dog_speed:g} s={transfer.robot_seconds_per_dog_second:g}",
               robot, "dog-transfer", None, gait_stats.scaled(strides, transfer), robot_h),
    ]


def run_sources(directory: Path) -> list[Source]:
    result = CosimResult.read_run(directory)
    h = gait_stats.robot_hip_height(result.robot)
    weight = robot_footfalls.robot_weight(result.robot)
    out = []
    for which in (robot_footfalls.PLANNED, robot_footfalls.PLANT):
        strides = strides_of(robot_footfalls.cosim_footfalls(result, which, weight))
        out.append(source(f"{result.robot} {result.gait} ({result.plant}, {directory.name}): {which}",
                          result.robot, which, result.gait, strides, h))
    return out


def plan_source(csv: Path, robot: str | None) -> Source:
    meta = csv.with_suffix(".json")
    if meta.is_file():
        robot = json.loads(meta.read_text()).get("robot", robot)
    if robot is None:
        raise ReportError(f"--plan {csv}: no plan.json beside it to name the robot; give --robot")
    strides = strides_of(robot_footfalls.plan_footfalls(csv))
    return source(f"{robot} plan ({csv.parent.name}/{csv.name})", robot, "plan", "motion_matching", strides,
                  gait_stats.robot_hip_height(robot))


# --- text ---------------------------------------------------------------------------------------

def _f(x, digits=2, scale=1.0) -> str:
    return "–" if x is None else f"{x * scale:.{digits}f}"


def _pct(x) -> str:
    return "–" if x is None else f"{x * 100:+.0f} %"


def gait_text(g: GroupStats) -> str:
    return ", ".join(f"{k} {v}" for k, v in sorted(g.gait_counts.items(), key=lambda kv: -kv[1]))


HEADER = ("| source | strides | gaits | v (m/s) | Fr | f (Hz) | DF fore | DF hind | φ lat | φ diag | CV T | CV DF "
          "| sway (mm) | fore share |\n|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")


def row(label: str, g: GroupStats | None, fore_share_note: str | None = None) -> str:
    if g is None:
        return f"| {label} | 0 | | | | | | | | | | | | |"
    share = fore_share_note if fore_share_note is not None else _f(g.fore_impulse_share)
    return (f"| {label} | {g.strides} | {gait_text(g)} | {_f(g.speed)} | {_f(g.froude, 3)} | {_f(g.stride_frequency)} "
            f"| {_f(g.duty_factor_fore)} | {_f(g.duty_factor_hind)} | {_f(g.lateral_phase)} | {_f(g.diagonal_phase)} "
            f"| {_f(g.cv_period, 3)} | {_f(g.cv_duty_factor, 3)} | {_f(g.sway_amplitude, 1, 1e3)} | {share} |")


def acceptance_lines(runs: list[Source], dog: Source, label: str, trot: Source | None, b: int) -> list[str]:
    d = dog.band(b)
    lines = []
    for r in runs:
        g = r.band(b)
        if g is None or d is None:
            continue
        t = trot.band(b) if trot is not None else None
        lines.append(
            f"- {r.label} against {label}: f {_pct(gait_stats.relative_difference(g.stride_frequency, d.stride_frequency))}, "
            f"DF fore {_pct(gait_stats.relative_difference(g.duty_factor_fore, d.duty_factor_fore))}, "
            f"DF hind {_pct(gait_stats.relative_difference(g.duty_factor_hind, d.duty_factor_hind))} "
            f"(acceptance ±{ACCEPTANCE_RELATIVE:.0%}); variability ratio |robot − dog| / |fixed trot − dog|: "
            f"CV T {_f(gait_stats.variability_ratio(g.cv_period, d.cv_period, t.cv_period if t else None))}, "
            f"CV DF {_f(gait_stats.variability_ratio(g.cv_duty_factor, d.cv_duty_factor, t.cv_duty_factor if t else None))}"
            + ("" if t is not None else " (no fixed-trot run in this band)"))
    return lines


def robot_section(robot: str, dog: list[Source], others: list[Source], dog_h: float) -> str:
    robot_h = gait_stats.robot_hip_height(robot)
    froude = gait_stats.froude_scaling(dog_h, robot_h)
    transfer = gait_stats.transfer_scaling(robot)
    edges = metrics.SPEED_BANDS
    lines = [f"## {robot}", "",
             f"Hip height {robot_h:.3f} m (thigh joints, standing pose). Froude scaling of the dog: speed × "
             f"{froude.robot_speed_per_dog_speed:.3f}, stride frequency × {1 / froude.robot_seconds_per_dog_second:.3f}, "
             f"lengths × {froude.robot_length_per_dog_length:.3f}. Planner transfer: speed × "
             f"{transfer.robot_speed_per_dog_speed:g}, time × {transfer.robot_seconds_per_dog_second:g}.", ""]
    for name, s in (("Froude", dog[1]), ("transfer", dog[2])):
        outside = sum(1 for r in s.strides if r.measured and gait_classify.band_index(r.speed, edges) is None)
        lines.append(f"- dog strides outside every band after the {name} scaling: {outside} of "
                     f"{sum(1 for r in s.strides if r.measured)}")
    lines.append("")
    plants = [s for s in others if s.kind == robot_footfalls.PLANT]
    trot = next((s for s in plants if s.gait == FIXED_TROT_GAIT), None)
    runs = [s for s in plants if s.gait != FIXED_TROT_GAIT]
    for b, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
        fr = (gait_stats.froude_number(lo, robot_h), gait_stats.froude_number(hi, robot_h))
        dog_lo, dog_hi = lo / froude.robot_speed_per_dog_speed, hi / froude.robot_speed_per_dog_speed
        lines += [f"### {lo:.2f}–{hi:.2f} m/s (Fr {fr[0]:.3f}–{fr[1]:.3f}; the dog at equal Fr: "
                  f"{dog_lo:.2f}–{dog_hi:.2f} m/s; by the transfer: {lo / transfer.robot_speed_per_dog_speed:.2f}–"
                  f"{hi / transfer.robot_speed_per_dog_speed:.2f} m/s)", "", HEADER]
        note = f"{gait_stats.DOG_FORE_IMPULSE_SHARE:.2f}†"
        for s in dog:
            lines.append(row(s.label, s.band(b), note))
        for s in others:
            lines.append(row(s.label, s.band(b)))
        lines += ["", "By gait:", "", HEADER]
        for s in dog + others:
            for g in s.band_groups(b):
                if g.gait != ALL_GAITS:
                    lines.append(row(f"{s.label} · {g.gait}", g, note if s in dog else None))
        lines.append("")
        lines += acceptance_lines(runs, dog[1], "the dog (Froude)", trot, b)
        lines += acceptance_lines(runs, dog[2], "the dog (transfer)", trot, b)
        lines.append("")
    return "\n".join(lines)


def report_text(dog_strides: list[StrideRecord], segments, dog_h: float, robots: list[str],
                dog_by_robot: dict[str, list[Source]], others: list[Source]) -> str:
    counts = Counter(r.gait for r in dog_strides)
    clips = sorted({s.clip for s in segments})
    head = [
        "# Gait statistics (issue #16)", "",
        f"Dog: {len(clips)} clips, {len(segments)} usable ranges, {len(dog_strides)} strides ("
        + ", ".join(f"{g} {n}" for g, n in counts.most_common()) + "). "
        f"Hip height h = {dog_h:.3f} m (hip joints, median over standing frames). Contact: foot below "
        f"{dog_footfalls.CONTACT_HEIGHT * 100:g} cm above its own ground level and slower than "
        f"{dog_footfalls.CONTACT_SPEED:g} m/s (dog_footfalls.py).", "",
        f"Bands: metrics.SPEED_BANDS {metrics.SPEED_BANDS} m/s of robot speed, a stride's speed being the mean "
        "horizontal speed of the body over it (not the command). Fr = v² / (g h), h the hip height. "
        "Measured gaits only (irregular and standing strides are left out). CV T, CV DF: stride-to-stride "
        "coefficients of variation (mean square successive difference). Sway: half peak-to-peak per stride, "
        "mean. DF fore / hind: means of FR, FL / RR, RL.", "",
        f"† The dog's fore share of vertical impulse is not measured (no forces in motion capture): "
        f"{gait_stats.DOG_FORE_IMPULSE_SHARE_SOURCE}.", ""]
    body = [robot_section(r, dog_by_robot[r], [s for s in others if s.robot == r], dog_h) for r in robots]
    return "\n".join(head + body) + "\n"


# --- plots --------------------------------------------------------------------------------------

def plot_robot(robot: str, dog: list[Source], others: list[Source], out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = gait_stats.robot_hip_height(robot)
    edges = metrics.SPEED_BANDS
    series = [(dog[1], "0.6", "o", 8), (dog[2], "tab:cyan", "o", 8)]
    colours = iter(["tab:red", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive"])
    for s in others:
        if s.kind in (robot_footfalls.PLANT, "plan"):
            series.append((s, "k" if s.gait == FIXED_TROT_GAIT else next(colours, "tab:gray"),
                           "x" if s.gait == FIXED_TROT_GAIT else "^", 14))

    def dress(ax, ylabel):
        for e in edges[1:-1]:
            ax.axvline(e, color="0.8", lw=1, zorder=0)
        ax.set(xlabel="speed (m/s, robot units)", ylabel=ylabel, xlim=(0, edges[-1]))
        top = ax.secondary_xaxis("top", functions=(lambda v: v * v / (gait_stats.GRAVITY * h),
                                                   lambda fr: (abs(fr) * gait_stats.GRAVITY * h) ** 0.5))
        top.set_xlabel(f"Froude number v²/(g h), h = {h:.3f} m")
        ax.grid(alpha=0.3)

    def means(s: Source, value):
        pts = [(s.band(b).speed, value(s.band(b))) for b in range(len(edges) - 1) if s.band(b) is not None]
        return zip(*pts) if pts else ((), ())

    files = []
    fig, ax = plt.subplots(figsize=(8, 5))
    for s, colour, marker, size in series:
        pts = [(r.speed, r.frequency) for r in s.strides if r.measured]
        if pts:
            ax.scatter(*zip(*pts), s=size, color=colour, marker=marker, alpha=0.5, label=f"{s.label} (strides)")
        x, y = means(s, lambda g: g.stride_frequency)
        ax.plot(x, y, color=colour, marker="s", ms=7, lw=2, markeredgecolor="k")
    dress(ax, "stride frequency (Hz)")
    ax.set_title(f"{robot}: stride frequency; squares: band means (bands {edges} m/s)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    files.append(out / f"{robot}_stride_frequency.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    for ax, legs, name in ((axes[0], gait_stats.FORE_LEGS, "fore"), (axes[1], gait_stats.HIND_LEGS, "hind")):
        for s, colour, marker, size in series:
            pts = [(r.speed, sum(r.duty_factor[leg] for leg in legs) / len(legs)) for r in s.strides if r.measured]
            if pts:
                ax.scatter(*zip(*pts), s=size, color=colour, marker=marker, alpha=0.5, label=f"{s.label} (strides)")
            x, y = means(s, lambda g: g.duty_factor_fore if name == "fore" else g.duty_factor_hind)
            ax.plot(x, y, color=colour, marker="s", ms=7, lw=2, markeredgecolor="k")
        dress(ax, f"duty factor, {name} feet")
        ax.set_ylim(0, 1)
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"{robot}: duty factor; squares: band means", fontsize=10)
    fig.tight_layout()
    files.append(out / f"{robot}_duty_factor.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    return files


# --- command line -------------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="gaits-stats", description=__doc__.split("\n\n")[0],
                                epilog=__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--mocap", type=Path, default=paths.MANN_DIR, help="folder of the dog's BVH clips (default %(default)s)")
    p.add_argument("--manifest", type=Path, default=paths.MANN_MANIFEST,
                   help="manifest CSV of the clips: categories and usable ranges (default %(default)s)")
    p.add_argument("--clips", default=None, help="comma-separated clip file names (default: every locomotion clip)")
    p.add_argument("--run", type=Path, action="append", default=[],
                   help="a gaits-cosim output folder (cosim.csv + summary.json); repeatable")
    p.add_argument("--plan", type=Path, action="append", default=[], help="a gaits plan CSV; repeatable")
    p.add_argument("--robot", action="append", default=[], choices=paths.ROBOT_NAMES,
                   help="robot(s) to scale the dog to (default: those of the runs and plans, else aliengo)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder (default %(default)s)")
    p.add_argument("--no-plots", action="store_true")
    return p


def group_dict(g: GroupStats) -> dict:
    d = asdict(g)
    d["duty_factor_fore"], d["duty_factor_hind"] = g.duty_factor_fore, g.duty_factor_hind
    return d


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        refuse_repository_output(args.out)
        only = [c.strip() for c in args.clips.split(",")] if args.clips else None
        try:
            segments = dog_footfalls.load_segments(args.mocap, args.manifest, only)
        except (FileNotFoundError, ValueError) as err:
            raise ReportError(str(err)) from None
        dog_h = dog_footfalls.dog_hip_height(segments)
        dog_strides = [r for s in segments for r in strides_of(s.footfalls())]
        others = []
        for d in args.run:
            if not (d / "cosim.csv").is_file():
                raise ReportError(f"--run {d}: no cosim.csv")
            others += run_sources(d)
        for csv in args.plan:
            if not csv.is_file():
                raise ReportError(f"--plan {csv}: no such file")
            others.append(plan_source(csv, args.robot[0] if args.robot else None))
    except ReportError as err:
        print(f"gaits-stats: error: {err}", file=sys.stderr)
        return 2
    robots = list(dict.fromkeys(args.robot + [s.robot for s in others])) or ["aliengo"]
    dog_by_robot = {r: dog_sources(dog_strides, dog_h, r) for r in robots}
    text = report_text(dog_strides, segments, dog_h, robots, dog_by_robot, others)
    args.out.mkdir(parents=True, exist_ok=True)
    files = [args.out / "stats.md", args.out / "stats.json"]
    files[0].write_text(text)
    everything = [s for r in robots for s in dog_by_robot[r]] + others
    files[1].write_text(json.dumps({
        "dog_hip_height_m": dog_h, "speed_bands_m_per_s": list(metrics.SPEED_BANDS),
        "dog_fore_impulse_share": {"value": gait_stats.DOG_FORE_IMPULSE_SHARE,
                                   "range": list(gait_stats.DOG_FORE_IMPULSE_SHARE_RANGE),
                                   "source": gait_stats.DOG_FORE_IMPULSE_SHARE_SOURCE},
        "robot_hip_height_m": {r: gait_stats.robot_hip_height(r) for r in robots},
        "sources": [{"label": s.label, "robot": s.robot, "kind": s.kind, "gait": s.gait,
                     "groups": [group_dict(g) for g in s.groups]} for s in everything],
    }, indent=1) + "\n")
    if not args.no_plots:
        for r in robots:
            files += plot_robot(r, dog_by_robot[r], [s for s in others if s.robot == r], args.out)
    print(text)
    print("wrote " + ", ".join(str(f) for f in files))
    return 0


if __name__ == "__main__":
    sys.exit(main())
