"""The robustness scorecard: a Markdown table of a sweep's results (verification/sweeps/robustness.toml),
written into the README between `<!-- scorecard:begin -->` and `<!-- scorecard:end -->`.

    python -m animal_gaits_verify.sweep.scorecard target/sweeps/robustness --grid verification/sweeps/robustness.toml --readme README.md

One row per grid group and gait, one column per robot and plant:
- a product group: cells that stood / cells of the group (a failed cell, one that raised or lost
  its worker, counts as not stood; a cell not run yet is not counted: the header says how many ran);
- a bisect group: the smallest push that felled the robot over the group's directions, in N s,
  with that direction (deg), or `> HIGH` if no push up to the search's upper bound did.

With `--baseline DIR` (another sweep of the same grid's cells, e.g. the controller before a change)
each entry is `before → after`, both over the cells that both tables ran, so that a partial run
compares like with like.

    python -m animal_gaits_verify.sweep.scorecard target/sweeps/after --grid GRID --baseline docs/robustness/baseline
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .grid import Cell, Grid, GridError, load_grid
from .table import RESULTS_FILE, TableError, read_rows_by_id

BEGIN = "<!-- scorecard:begin -->"
END = "<!-- scorecard:end -->"


class ScorecardError(ValueError):
    pass


def _columns(cells: list[Cell]) -> list[tuple[str, str]]:
    return list(dict.fromkeys((c.robot, c.plant) for c in cells))


def _entry(cells: list[Cell], rows: dict[str, dict]) -> str:
    ran = [(c, rows[c.id]) for c in cells if c.id in rows]
    if not ran:
        return "not run"
    if cells[0].bisection is None:
        stood = sum(r["status"] == "ok" and bool(r["survived"]) for _, r in ran)
        return f"{stood}/{len(ran)}"
    failed = sum(r["status"] != "ok" for _, r in ran)
    felled = [(r["smallest_failing_impulse_Ns"], c.bisection.direction) for c, r in ran
              if r["status"] == "ok" and r["smallest_failing_impulse_Ns"] is not None]
    text = (f"{min(felled)[0]:g} N s ({min(felled)[1]:g}°)" if felled
            else f"> {max(c.bisection.impulse_high for c, _ in ran):g} N s")
    if failed:
        text += f", {failed} failed"
    return text


def scorecard_table(grid: Grid, rows: dict[str, dict], source: str,
                    baseline: dict[str, dict] | None = None) -> str:
    """The table of `rows` over the grid's cells; with `baseline` rows, `before → after` entries
    over the cells both ran."""
    cells = list(grid.cells)
    if baseline is not None:
        cells = [c for c in cells if c.id in rows and c.id in baseline]
    columns = _columns(cells)
    groups = list(dict.fromkeys((c.group, c.gait) for c in cells))
    ran = sum(c.id in rows for c in cells)
    compared = "" if baseline is None else "Before → after, over the cells both tables ran. "
    lines = [f"{compared}From `{source}`: {ran} of {len(cells)} cells ran "
             f"({sum(rows[c.id]['status'] != 'ok' for c in cells if c.id in rows)} failed). "
             "Products: cells that stood / cells run; pushes: the smallest impulse (0.1 s) that felled the robot, "
             "over four directions (0° forward, 90° left), with its direction.",
             "",
             "| group | gait | " + " | ".join(f"{r} {p}" for r, p in columns) + " |",
             "|---|---|" + "---|" * len(columns)]
    for group, gait in groups:
        entries = []
        for robot, plant in columns:
            members = [c for c in cells if (c.group, c.gait, c.robot, c.plant) == (group, gait, robot, plant)]
            if not members:
                entries.append("")
            elif baseline is None:
                entries.append(_entry(members, rows))
            else:
                entries.append(f"{_entry(members, baseline)} → {_entry(members, rows)}")
        lines.append(f"| {group or 'top level'} | {gait} | " + " | ".join(entries) + " |")
    return "\n".join(lines)


def replace_between_markers(text: str, table: str, path: Path) -> str:
    begin, end = text.find(BEGIN), text.find(END)
    if begin < 0 or end < begin:
        raise ScorecardError(f"{path}: no {BEGIN} ... {END} markers to write the scorecard between")
    return text[: begin + len(BEGIN)] + "\n" + table + "\n" + text[end:]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m animal_gaits_verify.sweep.scorecard",
                                     description="Write the robustness scorecard of a sweep's results table.",
                                     epilog="example: python -m animal_gaits_verify.sweep.scorecard "
                                            "target/sweeps/robustness --grid verification/sweeps/robustness.toml "
                                            "--readme README.md")
    parser.add_argument("results_dir", help="the sweep's --out folder (results.csv)")
    parser.add_argument("--grid", required=True, help="the grid the sweep ran")
    parser.add_argument("--readme", default=None, help="rewrite the table between the scorecard markers of this file")
    parser.add_argument("--baseline", default=None,
                        help="a results folder to compare with: entries become 'before -> after' over the cells both ran")
    args = parser.parse_args(argv)
    out = Path(args.results_dir)
    try:
        grid = load_grid(args.grid)
        if not (out / RESULTS_FILE).is_file():
            raise ScorecardError(f"no {out / RESULTS_FILE}: run the sweep first")
        rows = read_rows_by_id(out / RESULTS_FILE)
        baseline = None
        if args.baseline:
            base = Path(args.baseline) / RESULTS_FILE
            if not base.is_file():
                raise ScorecardError(f"no {base}: the --baseline folder needs a results table")
            baseline = read_rows_by_id(base)
        table = scorecard_table(grid, rows, str(out / RESULTS_FILE), baseline)
        if args.readme:
            readme = Path(args.readme)
            readme.write_text(replace_between_markers(readme.read_text(), table, readme))
    except (GridError, TableError, ScorecardError, OSError) as err:
        print(f"scorecard: error: {err}", file=sys.stderr)
        return 2
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
