"""The scorecard table from a results table (sweep/scorecard.py; no FMU)."""

from __future__ import annotations

import textwrap

import pytest

from animal_gaits_verify.sweep.grid import load_grid
from animal_gaits_verify.sweep.scorecard import BEGIN, END, ScorecardError, replace_between_markers, scorecard_table


def test_scorecard_counts_products_and_takes_the_weakest_push(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text(textwrap.dedent("""
        robots = ["a1"]
        plants = ["mujoco", "drake"]
        [[product]]
        name = "walk"
        scenarios = ["stand", "turn"]
        [[bisect]]
        name = "push"
        scenario = "stand"
        directions = [0.0, 90.0]
        impulse = [0.0, 40.0]
        tolerance = 5.0
    """))
    grid = load_grid(path)
    by = {(c.group, c.plant, c.scenario, c.bisection.direction if c.bisection else None): c for c in grid.cells}
    rows = {
        by["walk", "mujoco", "stand", None].id: {"status": "ok", "survived": True},
        by["walk", "mujoco", "turn", None].id: {"status": "ok", "survived": False},
        by["walk", "drake", "stand", None].id: {"status": "failed", "survived": None},
        by["push", "mujoco", "stand", 0.0].id: {"status": "ok", "smallest_failing_impulse_Ns": 25.0},
        by["push", "mujoco", "stand", 90.0].id: {"status": "ok", "smallest_failing_impulse_Ns": 10.0},
        by["push", "drake", "stand", 0.0].id: {"status": "ok", "smallest_failing_impulse_Ns": None},
    }
    table = scorecard_table(grid, rows, "results.csv").splitlines()
    assert table[0].startswith("From `results.csv`: 6 of 8 cells ran (1 failed).")
    assert table[2] == "| group | gait | a1 mujoco | a1 drake |"
    assert table[4] == "| walk | default | 1/2 | 0/1 |"
    assert table[5] == "| push | default | 10 N s (90°) | > 40 N s |"


def test_a_baseline_gives_before_and_after_over_the_cells_both_ran(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text(textwrap.dedent("""
        robots = ["a1"]
        plants = ["mujoco"]
        [[product]]
        name = "walk"
        scenarios = ["stand", "turn", "ramp"]
        [[bisect]]
        name = "push"
        scenario = "stand"
        directions = [0.0]
        impulse = [0.0, 40.0]
        tolerance = 5.0
    """))
    grid = load_grid(path)
    by = {(c.group, c.scenario): c for c in grid.cells}
    before = {
        by["walk", "stand"].id: {"status": "ok", "survived": True},
        by["walk", "turn"].id: {"status": "ok", "survived": False},
        by["walk", "ramp"].id: {"status": "ok", "survived": False},
        by["push", "stand"].id: {"status": "ok", "smallest_failing_impulse_Ns": 10.0},
    }
    # The ramp was not run after: it is left out of both sides.
    after = {
        by["walk", "stand"].id: {"status": "ok", "survived": True},
        by["walk", "turn"].id: {"status": "ok", "survived": True},
        by["push", "stand"].id: {"status": "ok", "smallest_failing_impulse_Ns": 15.0},
    }
    table = scorecard_table(grid, after, "after.csv", before).splitlines()
    assert table[0].startswith("Before → after, over the cells both tables ran. From `after.csv`: 3 of 3 cells ran")
    assert table[4] == "| walk | default | 1/2 → 2/2 |"
    assert table[5] == "| push | default | 10 N s (0°) → 15 N s (0°) |"


def test_markers_are_required(tmp_path):
    text = f"intro\n{BEGIN}\nold\n{END}\nrest\n"
    assert replace_between_markers(text, "new", tmp_path) == f"intro\n{BEGIN}\nnew\n{END}\nrest\n"
    with pytest.raises(ScorecardError, match="markers"):
        replace_between_markers("no markers", "new", tmp_path)
