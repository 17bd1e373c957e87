"""DIR/report.html: a static, self-contained report of a sweep's results table (PNG figures
embedded as data URIs), and DIR/cells/<id>.toml, the perturbation file of each cell.

Sections: survival heatmaps (robot x perturbation, one per plant and gait, run cells), fall-time
distributions, the smallest-push table (bisect cells), the slowest cells, failed cells, and every
cell with its figures. Every heatmap entry and table row links to the cell's entry
(#cell-<id>), which gives the one `gaits-cosim` command line that reruns that cell alone (for a
bisect cell: its run at the smallest failing impulse).
"""

from __future__ import annotations

import base64
import html
import io
import shlex
from pathlib import Path

from .. import paths
from ..scenarios import SCENARIOS_DIR
from ..toml_file import toml_value
from .grid import FMU_DEFAULT_GAIT, Cell, Grid
from .runner import read_cells
from .table import COLUMNS, RESULTS_FILE, read_rows

REPORT_FILE = "report.html"
CELLS_DIR = "cells"
SLOWEST = 10
FALL_HISTOGRAM_BINS = 20


def rerun_tables(cell: Cell, row: dict | None) -> list[dict]:
    """The perturbation tables of the run the rerun command reproduces."""
    tables = [dict(t) for t in cell.perturbation_tables]
    if cell.bisection is not None:
        impulse = (row or {}).get("smallest_failing_impulse_Ns")
        tables.append(cell.bisection.push_table(impulse if impulse is not None else cell.bisection.impulse_high))
    return tables


def write_cell_file(out_dir: Path, cell: Cell, row: dict | None) -> Path:
    """DIR/cells/<id>.toml: the cell's description as comments and its `[[perturbation]]` tables."""
    directory = out_dir / CELLS_DIR
    directory.mkdir(exist_ok=True)
    lines = [f"# Sweep cell {cell.id}: {cell.robot} / {cell.plant} / {cell.gait} / {cell.scenario} / "
             f"{cell.perturbation} / seed {cell.seed} (group {cell.group or 'top level'})"]
    if cell.bisection is not None:
        lines.append("# A bisect cell: the push below is the smallest failing impulse found (or the upper bound).")
    lines.append(f"# Rerun: {rerun_command(out_dir, cell)}")
    for table in rerun_tables(cell, row):
        lines += ["", "[[perturbation]]"] + [f"{k} = {toml_value(v)}" for k, v in table.items()]
    path = directory / f"{cell.id}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def _shown_path(path: Path) -> str:
    path = path.resolve()
    return str(path.relative_to(paths.REPO_ROOT)) if path.is_relative_to(paths.REPO_ROOT) else str(path)


def rerun_command(out_dir: Path, cell: Cell) -> str:
    """The gaits-cosim command line that runs this cell alone (from the repository root)."""
    scenario = Path(cell.scenario_path)
    scenario_arg = cell.scenario if scenario.parent == SCENARIOS_DIR else _shown_path(scenario)
    parts = ["gaits-cosim", "--robot", cell.robot, "--plant", cell.plant]
    if cell.gait != FMU_DEFAULT_GAIT:
        parts += ["--gait", cell.gait]
    parts += ["--scenario", scenario_arg, "--perturbation", _shown_path(out_dir / CELLS_DIR / f"{cell.id}.toml"),
              "--seed", str(cell.seed), "--duration", f"{cell.run_duration():g}",
              "--out", f"out/sweep-cells/{cell.id}"]
    return shlex.join(parts)


# ---- figures -----------------------------------------------------------------------------------------

def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(fig) -> str:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100, bbox_inches="tight")
    _pyplot().close(fig)
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode()


def _link(cell_id: str, text: str | None = None) -> str:
    return f'<a href="#cell-{cell_id}">{html.escape(text or cell_id)}</a>'


def _fmt(value, digits: int = 3) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return html.escape(str(value))


def survival_section(entries: list[tuple[Cell, dict]]) -> str:
    """One heatmap per plant and gait: robots x perturbation sets, the share of run cells that stood."""
    plt = _pyplot()
    runs = [(c, r) for c, r in entries if c.bisection is None and r["status"] == "ok"]
    out = ["<h2>Survival</h2>",
           "<p>Share of run cells (all scenarios and seeds) that stood to the end, per robot and perturbation set. "
           "Each entry lists its cells (red: fell).</p>"]
    if not runs:
        return "\n".join(out + ["<p>No run cells.</p>"])
    for plant in sorted({c.plant for c, _ in runs}):
        for gait in sorted({c.gait for c, _ in runs if c.plant == plant}):
            subset = [(c, r) for c, r in runs if c.plant == plant and c.gait == gait]
            robots = sorted({c.robot for c, _ in subset})
            perturbations = list(dict.fromkeys(c.perturbation for c, _ in subset))
            share = [[None] * len(perturbations) for _ in robots]
            members: dict[tuple[int, int], list[tuple[Cell, dict]]] = {}
            for c, r in subset:
                members.setdefault((robots.index(c.robot), perturbations.index(c.perturbation)), []).append((c, r))
            for (i, j), cells in members.items():
                share[i][j] = sum(bool(r["survived"]) for _, r in cells) / len(cells)
            fig, ax = plt.subplots(figsize=(max(4.0, 0.9 * len(perturbations) + 2), 0.6 * len(robots) + 1.6))
            import numpy as np

            data = np.array([[np.nan if v is None else v for v in row] for row in share], dtype=float)
            ax.imshow(data, cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
            for (i, j), cells in members.items():
                ax.text(j, i, f"{sum(bool(r['survived']) for _, r in cells)}/{len(cells)}", ha="center", va="center",
                        fontsize=8)
            ax.set_xticks(range(len(perturbations)), perturbations, rotation=40, ha="right", fontsize=8)
            ax.set_yticks(range(len(robots)), robots)
            ax.set_title(f"{plant}, gait {gait}: cells that stood")
            out.append(f'<h3 id="survival-{plant}-{gait}">{html.escape(plant)}, gait {html.escape(gait)}</h3>')
            out.append(f'<img src="{_png(fig)}" alt="survival {plant} {gait}">')
            head = "".join(f"<th>{html.escape(p)}</th>" for p in perturbations)
            body = []
            for i, robot in enumerate(robots):
                tds = []
                for j in range(len(perturbations)):
                    cells = members.get((i, j), [])
                    links = " ".join(
                        f'<a class="{"ok" if r["survived"] else "fell"}" href="#cell-{c.id}">{c.id[:6]}</a>'
                        for c, r in cells)
                    tds.append(f"<td>{sum(bool(r['survived']) for _, r in cells)}/{len(cells)}<br><small>{links}</small></td>"
                               if cells else "<td></td>")
                body.append(f"<tr><th>{html.escape(robot)}</th>{''.join(tds)}</tr>")
            out.append(f"<table><tr><th></th>{head}</tr>{''.join(body)}</table>")
    return "\n".join(out)


def falls_section(entries: list[tuple[Cell, dict]]) -> str:
    plt = _pyplot()
    fallen = [(c, r) for c, r in entries if r["status"] == "ok" and not r["survived"] and c.bisection is None]
    out = ["<h2>Falls</h2>"]
    if not fallen:
        return "\n".join(out + ["<p>No run cell fell.</p>"])
    plants = sorted({c.plant for c, _ in fallen})
    fig, axes = plt.subplots(1, len(plants), figsize=(5 * len(plants), 3.2), squeeze=False)
    for ax, plant in zip(axes[0], plants):
        by_robot = {}
        for c, r in fallen:
            if c.plant == plant:
                by_robot.setdefault(c.robot, []).append(r["fall_time_s"])
        ax.hist(list(by_robot.values()), bins=FALL_HISTOGRAM_BINS, stacked=True, label=list(by_robot))
        ax.set(title=f"{plant}: fall times", xlabel="run time of the fall (s)", ylabel="cells")
        ax.legend(fontsize=8)
    out.append(f'<img src="{_png(fig)}" alt="fall times">')
    rows = "".join(
        f"<tr><td>{_link(c.id)}</td><td>{c.robot}</td><td>{c.plant}</td><td>{html.escape(c.gait)}</td>"
        f"<td>{html.escape(c.scenario)}</td><td>{html.escape(c.perturbation)}</td><td>{c.seed}</td>"
        f"<td>{_fmt(r['fall_time_s'])}</td><td>{_fmt(r['fall_cause'])}</td><td>{r['fault_code'] or ''}</td></tr>"
        for c, r in sorted(fallen, key=lambda e: e[1]["fall_time_s"]))
    out.append("<table><tr><th>cell</th><th>robot</th><th>plant</th><th>gait</th><th>scenario</th><th>perturbation</th>"
               f"<th>seed</th><th>fall time (s)</th><th>cause</th><th>first fault</th></tr>{rows}</table>")
    return "\n".join(out)


def pushes_section(entries: list[tuple[Cell, dict]]) -> str:
    pushes = [(c, r) for c, r in entries if c.bisection is not None]
    out = ["<h2>Smallest push that fells the robot</h2>"]
    if not pushes:
        return "\n".join(out + ["<p>No bisect cells.</p>"])
    pushes.sort(key=lambda e: (e[0].group, e[0].robot, e[0].plant, e[0].gait, e[0].bisection.direction))
    rows = []
    for c, r in pushes:
        b = c.bisection
        smallest = r.get("smallest_failing_impulse_Ns")
        value = (f"{smallest:g}" if smallest is not None else f"&gt; {b.impulse_high:g}") if r["status"] == "ok" else "failed"
        rows.append(f"<tr><td>{_link(c.id)}</td><td>{html.escape(c.group)}</td><td>{c.robot}</td><td>{c.plant}</td>"
                    f"<td>{html.escape(c.gait)}</td><td>{html.escape(c.scenario)}</td><td>{b.direction:g}</td>"
                    f"<td><b>{value}</b></td><td>{_fmt(r.get('largest_surviving_impulse_Ns'))}</td>"
                    f"<td>[{b.impulse_low:g}, {b.impulse_high:g}] ± {b.tolerance:g}</td><td>{_fmt(r.get('bisect_runs'))}</td>"
                    f"<td>{_fmt(r.get('fall_cause'))}</td></tr>")
    out.append("<table><tr><th>cell</th><th>group</th><th>robot</th><th>plant</th><th>gait</th><th>scenario</th>"
               "<th>direction (deg)</th><th>smallest failing impulse (N s)</th><th>largest standing (N s)</th>"
               f"<th>search</th><th>runs</th><th>cause</th></tr>{''.join(rows)}</table>")
    return "\n".join(out)


def slowest_section(entries: list[tuple[Cell, dict]]) -> str:
    timed = sorted([(c, r) for c, r in entries if r.get("wall_time_s") is not None],
                   key=lambda e: e[1]["wall_time_s"], reverse=True)[:SLOWEST]
    out = [f"<h2>Slowest cells (top {SLOWEST})</h2>"]
    if not timed:
        return "\n".join(out + ["<p>No timed cells.</p>"])
    rows = "".join(
        f"<tr><td>{_link(c.id)}</td><td>{c.robot}</td><td>{c.plant}</td><td>{html.escape(c.scenario)}</td>"
        f"<td>{html.escape(c.perturbation)}</td><td>{_fmt(r['wall_time_s'])}</td><td>{_fmt(r['simulated_s'])}</td>"
        f"<td>{_fmt(r['wall_time_s'] / r['simulated_s'] if r.get('simulated_s') else None)}</td>"
        f"<td>{html.escape(r.get('worker') or '')}</td></tr>" for c, r in timed)
    out.append("<table><tr><th>cell</th><th>robot</th><th>plant</th><th>scenario</th><th>perturbation</th>"
               f"<th>wall (s)</th><th>simulated (s)</th><th>wall per simulated s</th><th>worker</th></tr>{rows}</table>")
    return "\n".join(out)


def failed_section(entries: list[tuple[Cell, dict]]) -> str:
    failed = [(c, r) for c, r in entries if r["status"] == "failed"]
    if not failed:
        return ""
    rows = "".join(f"<tr><td>{_link(c.id)}</td><td>{html.escape(r.get('error') or '')}</td></tr>" for c, r in failed)
    return f"<h2>Failed cells</h2><table><tr><th>cell</th><th>error</th></tr>{rows}</table>"


def cells_section(out_dir: Path, entries: list[tuple[Cell, dict]]) -> str:
    shown = [c for c in COLUMNS if c.name not in ("cell_id", "error")]
    out = ["<h2>Cells</h2>"]
    for c, r in entries:
        figures = "".join(f"<tr><th>{html.escape(col.name)}</th><td>{_fmt(r.get(col.name), 6)}"
                          f"{(' ' + html.escape(col.unit)) if col.unit and r.get(col.name) is not None else ''}</td></tr>"
                          for col in shown if r.get(col.name) is not None)
        error = f"<p class='error'>{html.escape(r['error'])}</p>" if r.get("error") else ""
        out.append(f'<div class="cell" id="cell-{c.id}"><h3>cell {c.id}</h3>'
                   f"<p><code>{html.escape(rerun_command(out_dir, c))}</code></p>{error}"
                   f"<table>{figures}</table></div>")
    return "\n".join(out)


STYLE = """
body { font-family: sans-serif; margin: 1.5em; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.85em; }
td, th { border: 1px solid #ccc; padding: 2px 6px; text-align: left; vertical-align: top; }
a.fell { color: #c00; } a.ok { color: #080; }
.cell { border-top: 1px solid #888; margin-top: 1em; }
.error { color: #c00; }
code { font-size: 0.85em; }
"""


def write_report(out_dir: Path, grid: Grid | None = None) -> Path:
    """DIR/report.html and DIR/cells/<id>.toml from DIR/results.csv and DIR/cells.json."""
    cells = read_cells(out_dir)
    if grid is not None:
        cells.update(grid.by_id())
    rows = read_rows(out_dir / RESULTS_FILE)
    entries = [(cells[r["cell_id"]], r) for r in rows if r["cell_id"] in cells]
    for c, r in entries:
        write_cell_file(out_dir, c, r)
    ok = sum(r["status"] == "ok" for _, r in entries)
    stood = sum(bool(r["survived"]) for _, r in entries if r["status"] == "ok")
    missing = len(grid.cells) - sum(c.id in {r["cell_id"] for r in rows} for c in grid.cells) if grid else 0
    title = f"Sweep {grid.path.name}" if grid else f"Sweep {out_dir}"
    intro = (f"<p>{html.escape(grid.description) if grid and grid.description else ''}</p>"
             f"<p>{len(entries)} cells in {RESULTS_FILE}: {ok} ran ({stood} stood), {len(entries) - ok} failed"
             f"{f'; {missing} of the grid not run yet' if missing else ''}. Columns: results.schema.csv.</p>")
    body = [f"<h1>{html.escape(title)}</h1>", intro, survival_section(entries), falls_section(entries),
            pushes_section(entries), slowest_section(entries), failed_section(entries), cells_section(out_dir, entries)]
    path = out_dir / REPORT_FILE
    path.write_text(f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
                    f"<style>{STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")
    return path
