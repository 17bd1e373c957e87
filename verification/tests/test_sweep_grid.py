"""gaits-sweep's grid format and results table (no FMU, no run)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from animal_gaits_verify.sweep import grid as grid_mod
from animal_gaits_verify.sweep.grid import GridError, load_grid
from animal_gaits_verify.sweep.table import COLUMN_NAMES, ResultsTable, read_rows

REPO = Path(__file__).resolve().parents[2]


def write(tmp_path: Path, text: str, name: str = "grid.toml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_product_cells_ids_and_descriptions(tmp_path):
    path = write(tmp_path, """
        robots = ["a1", "aliengo"]
        plants = ["mujoco", "drake"]
        gaits = ["default", "trot"]
        scenarios = ["stand", "turn"]
        seeds = [0, 1, 2]
        duration = 3.0
        [[cell]]
        robot = "laikago"
        scenario = "ramp"
    """)
    g = load_grid(path)
    assert len(g.cells) == 2 * 2 * 2 * 2 * 3 + 1
    assert len({c.id for c in g.cells}) == len(g.cells)
    extra = g.cells[-1]
    assert (extra.robot, extra.plant, extra.gait, extra.seed, extra.duration) == ("laikago", "mujoco", "default", 0, None)
    # The id is the hash of the description, which holds the scenario's contents and no path.
    assert extra.id == grid_mod.cell_id(extra.description())
    assert "scenario_path" not in extra.description()
    assert extra.description()["scenario_data"]["duration"] == 30.0
    # Stable: the same grid elsewhere (another folder) gives the same ids.
    other = tmp_path / "elsewhere"
    other.mkdir()
    assert [c.id for c in load_grid(write(other, path.read_text())).cells] == [c.id for c in g.cells]


def test_ids_change_with_what_determines_the_run(tmp_path):
    base = 'robots = ["a1"]\nscenarios = ["stand"]\nduration = 3.0\n'
    ids = {load_grid(write(tmp_path, base + extra)).cells[0].id
           for extra in ("", "seeds = [1]\n", 'gaits = ["trot"]\n', 'plants = ["drake"]\n')}
    assert len(ids) == 4
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "scenarios" / "stand.toml").write_text("duration = 5.0\nknots = [[0.0, 0.0, 0.0, 0.1]]\n")
    shadowed = load_grid(write(tmp_path, base)).cells[0]
    assert shadowed.scenario_path == str((tmp_path / "scenarios" / "stand.toml").resolve())
    assert shadowed.id not in ids


def test_products_and_perturbation_sets(tmp_path):
    path = write(tmp_path, """
        robots = ["a1"]
        [perturbations]
        nominal = []
        [[product]]
        name = "standing"
        scenarios = ["stand"]
        perturbations = ["nominal"]
        [[product]]
        name = "walking"
        robots = ["aliengo", "laikago"]
        scenarios = ["turn", "const_0.8"]
    """)
    g = load_grid(path)
    assert [(c.group, c.robot, c.scenario, c.perturbation) for c in g.cells] == [
        ("standing", "a1", "stand", "nominal"),
        ("walking", "aliengo", "turn", "nominal"), ("walking", "aliengo", "const_0.8", "nominal"),
        ("walking", "laikago", "turn", "nominal"), ("walking", "laikago", "const_0.8", "nominal")]


@pytest.mark.parametrize("text, message", [
    ('robots = ["a1"]\nscenarios = ["stand"]\ncolour = 1\n', "unknown key(s) colour"),
    ('robots = ["dog"]\nscenarios = ["stand"]\n', "unknown robot 'dog'"),
    ('plants = ["bullet"]\nscenarios = ["stand"]\n', "unknown plant 'bullet'"),
    ('gaits = ["gallop"]\nscenarios = ["stand"]\n', "unknown gait 'gallop'"),
    ('scenarios = ["nowhere"]\n', "scenario 'nowhere' not found"),
    ('scenarios = ["stand"]\nseeds = [-1]\n', "`seeds` = a non-empty list of integers >= 0"),
    ('scenarios = ["stand"]\nduration = 1.0\n', "ends before walking starts"),
    ('scenarios = ["stand", "stand"]\n', "lists a value twice"),
    ('scenarios = []\n', "`scenarios` = a non-empty list"),
    ('description = "nothing"\n', "the grid has no cells"),
    ('[[product]]\nname = "p"\nperturbations = ["pushes"]\nscenarios = ["stand"]\n', "unknown perturbation set 'pushes'"),
    ('[[product]]\nscenarios = ["stand"]\n', "expected `name`"),
    ('[[cell]]\nrobot = "a1"\n', "expected `scenario`"),
    ('[[bisect]]\nname = "b"\nscenario = "stand"\ndirections = [0]\nimpulse = [10, 5]\ntolerance = 1\n', "high > low"),
    ('[[bisect]]\nname = "b"\nscenario = "stand"\ndirections = [0]\nimpulse = [0, 5]\ntolerance = 6\n',
     "not below the bracket"),
    ('[[bisect]]\nname = "b"\nscenario = "stand"\nimpulse = [0, 5]\ntolerance = 1\n', "expected `directions`"),
    ('[[cell]]\nrobot = "a1"\nscenario = "stand"\n[[cell]]\nrobot = "a1"\nscenario = "stand"\n', "two cells are the same run"),
    ('robots = ["a1"\n', "not valid TOML"),
])
def test_bad_grids_name_the_file_and_the_problem(tmp_path, text, message):
    path = write(tmp_path, text, "bad.toml")
    with pytest.raises(GridError) as err:
        load_grid(path)
    assert str(err.value).startswith(f"{path.resolve()}: "), str(err.value)
    assert message in str(err.value)


def test_bad_grid_exits_2_with_one_line(tmp_path, capsys):
    from animal_gaits_verify.sweep.cli import main

    path = write(tmp_path, 'robots = ["dog"]\nscenarios = ["stand"]\n', "bad.toml")
    assert main([str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("gaits-sweep: error: ") and "unknown robot 'dog'" in err[0]
    assert not (tmp_path / "out").exists()


def test_bisection_runs_bound():
    b = grid_mod.Bisection(direction=0.0, impulse_low=0.0, impulse_high=40.0, tolerance=5.0, push_start=0.5,
                           push_duration=0.1)
    assert b.max_runs() == 2 + 3
    assert b.push_table(12.5) == {"kind": "push", "start": 0.5, "direction": 0.0, "impulse": 12.5, "duration": 0.1}


def test_table_round_trip_and_cut_off_line(tmp_path):
    row = {"cell_id": "abc", "kind": "run", "robot": "a1", "seed": 3, "survived": False, "fall_time_s": 0.1 + 0.2,
           "fall_cause": "tilt", "status": "ok", "error": 'a "quoted", multi\nline error'}
    with ResultsTable(tmp_path) as table:
        table.append(row)
        table.append({**row, "cell_id": "def"})
    rows = read_rows(tmp_path / "results.csv")
    assert [r["cell_id"] for r in rows] == ["abc", "def"]
    assert rows[0]["fall_time_s"] == 0.1 + 0.2 and rows[0]["survived"] is False and rows[0]["seed"] == 3
    assert rows[0]["error"] == 'a "quoted", multi line error' and rows[0]["duration_s"] is None
    # A kill in the middle of a row leaves a line without its newline: it is dropped, and the
    # next row starts on its own line.
    with (tmp_path / "results.csv").open("a") as f:
        f.write("ghi,run,,a1")
    with ResultsTable(tmp_path) as table:
        assert table.done_ids == {"abc", "def"}
        table.append({**row, "cell_id": "jkl"})
    assert [r["cell_id"] for r in read_rows(tmp_path / "results.csv")] == ["abc", "def", "jkl"]
    schema = (tmp_path / "results.schema.csv").read_text().splitlines()
    assert schema[0] == "column,type,unit,description" and len(schema) == 1 + len(COLUMN_NAMES)


def test_repository_grids_parse():
    for name in ("smoke.toml", "robustness.toml", "bench.toml"):
        path = REPO / "verification" / "sweeps" / name
        if path.is_file():
            assert load_grid(path).cells
