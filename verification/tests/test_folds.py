"""gaits-folds: the split of the manifest's locomotion clips into folds, and one short real run.

* The rule on a small manifest written here (always runs): which rows are locomotion clips, the
  greedy split, a fold without walking data is an error, no output inside the repository except
  under target/.
* The split of the REAL manifest (../shared/mocap/manifest.csv, read in place): 4 disjoint folds
  that together hold every locomotion clip, the same folds whatever the rows' order, balanced
  within the stated bounds, each with walking data, and fold manifests that are the original rows.
* One real run: fold 1 alone as the planner's database, the A1 in MuJoCo through 4 s of the turn
  (gaits-folds --run, so the grid, gaits-sweep and the table are the ones make folds uses).

Missing clips or FMU skip the tests that need them, except under CI, where they fail.
"""

from __future__ import annotations

import csv
import json
import random

import pytest

from animal_gaits_verify import folds as folds_mod
from animal_gaits_verify import paths
from animal_gaits_verify.sweep.grid import load_grid
from conftest import missing_prerequisite, require_mann_clips

# The real manifest's folds: each fold's seconds within this fraction of the mean (measured:
# 109.8 to 111.9 s, mean 110.5 s; the rule itself only bounds each category's spread by its
# longest clip, which the test checks too).
TOTAL_BALANCE = 0.05

HEADER = ["clip", "frames", "duration_s", "category", "recommendation", "usable_ranges", "usable_loco_s",
          "speed_median", "speed_p90", "speed_max", "yaw_abs_p90_dps", "notes"]


def synthetic_row(clip, category, ranges, seconds, median, notes=""):
    return {"clip": clip, "frames": "600", "duration_s": "10.0", "category": category,
            "recommendation": "include usable ranges", "usable_ranges": ranges, "usable_loco_s": str(seconds),
            "speed_median": str(median), "speed_p90": str(median * 1.5), "speed_max": str(median * 2),
            "yaw_abs_p90_dps": "10.0", "notes": notes}


SYNTHETIC = [
    synthetic_row("walk_a.bvh", "locomotion", "0-600", 30.0, 0.4, "slow walk, with turns"),
    synthetic_row("walk_b.bvh", "locomotion", "0-300", 20.0, 0.5, "walk"),
    synthetic_row("pace_a.bvh", "locomotion", "0-200", 8.0, 1.1, "pace ~1.1 m/s"),
    synthetic_row("trot_a.bvh", "locomotion", "0-100", 5.0, 1.9, "trot"),
    synthetic_row("mix_a.bvh", "mixed", "0-300;400-500", 12.0, 0.3, "walk, sit"),
    synthetic_row("mix_b.bvh", "mixed", "0-100", 4.0, 0.02, "sit, trot ~2 m/s"),
    synthetic_row("sit.bvh", "non-locomotion", "", 0.0, 0.001, "sitting"),
    synthetic_row("idle.bvh", "idle", "0-600", 2.0, 0.01, "standing"),
    synthetic_row("spin.bvh", "special", "0-300", 6.0, 0.4, "spins"),
    synthetic_row("empty.bvh", "locomotion", "", 0.0, 0.5, "no usable range"),
]


def write_manifest(path, rows, header=HEADER):
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=header, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    return path


def membership(folds):
    return [sorted(c.name for c in f.clips) for f in folds]


# ------------------------------------------------------------------ the rule, on a manifest of our own

def test_locomotion_clips_are_the_locomotion_and_mixed_rows_with_usable_ranges():
    clips = folds_mod.locomotion_clips(SYNTHETIC)
    assert [c.name for c in clips] == ["walk_a.bvh", "walk_b.bvh", "pace_a.bvh", "trot_a.bvh", "mix_a.bvh", "mix_b.bvh"]
    assert [c.walking for c in clips] == [True, True, False, False, True, False]


def test_greedy_split_of_a_small_manifest():
    """Longest first into the fold with the fewest seconds of the clip's category (ties: fewest in
    all, then the lowest number): walk_a 1, walk_b 2, mix_a 2 (no mixed in either, fold 2 has less),
    pace_a 2, trot_a 2 (20 + 8 < 30 locomotion s), mix_b 1."""
    folds = folds_mod.split(folds_mod.locomotion_clips(SYNTHETIC), 2)
    assert membership(folds) == [["mix_b.bvh", "walk_a.bvh"], ["mix_a.bvh", "pace_a.bvh", "trot_a.bvh", "walk_b.bvh"]]


def test_a_fold_without_walking_data_is_an_error():
    rows = [synthetic_row("walk.bvh", "locomotion", "0-600", 30.0, 0.4),
            synthetic_row("pace.bvh", "locomotion", "0-600", 20.0, 1.1),
            synthetic_row("trot.bvh", "locomotion", "0-600", 10.0, 1.9)]
    with pytest.raises(folds_mod.FoldError, match="fold2, fold3 would hold no walking clip"):
        folds_mod.split(folds_mod.locomotion_clips(rows), 3)
    with pytest.raises(folds_mod.FoldError, match="cannot fill 4 folds"):
        folds_mod.split(folds_mod.locomotion_clips(rows), 4)


def test_cli_writes_the_fold_manifests_and_refuses_the_repository(tmp_path, capsys):
    manifest = write_manifest(tmp_path / "manifest.csv", SYNTHETIC)
    inside = paths.REPO_ROOT / "verification" / "folds-must-not-be-here"
    assert folds_mod.main(["--manifest", str(manifest), "--folds", "2", "--out", str(inside)]) == 2
    assert not inside.exists()
    assert "under target/ only" in capsys.readouterr().err
    out = tmp_path / "folds"
    assert folds_mod.main(["--manifest", str(manifest), "--folds", "2", "--out", str(out)]) == 0
    with (out / "fold1.csv").open(newline="") as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames == HEADER
        assert list(reader) == [SYNTHETIC[0], SYNTHETIC[5]]
    summary = json.loads((out / "folds.json").read_text())
    assert [f["clips"] for f in summary["folds"]] == [["walk_a.bvh", "mix_b.bvh"],
                                                     ["walk_b.bvh", "pace_a.bvh", "trot_a.bvh", "mix_a.bvh"]]
    assert summary["folds"][1]["gaits_in_notes"] == ["walk", "pace", "trot"]


def test_help_exits_zero(capsys):
    with pytest.raises(SystemExit) as exit_info:
        folds_mod.main(["--help"])
    assert exit_info.value.code == 0
    assert "--run" in capsys.readouterr().out


# ------------------------------------------------------------------ the real manifest

@pytest.fixture(scope="module")
def real():
    """(header, rows, locomotion clips, the 4 folds) of ../shared/mocap/manifest.csv."""
    require_mann_clips()
    header, rows = folds_mod.read_manifest(paths.MANN_MANIFEST)
    clips = folds_mod.locomotion_clips(rows)
    return header, rows, clips, folds_mod.split(clips, 4)


def test_real_folds_are_disjoint_and_cover_every_locomotion_clip(real):
    _, rows, clips, folds = real
    names = [c.name for f in folds for c in f.clips]
    assert len(names) == len(set(names)), "a clip is in two folds"
    expected = {r["clip"] for r in rows if r["category"] in ("locomotion", "mixed") and r["usable_ranges"]}
    assert set(names) == expected == {c.name for c in clips}
    assert len(folds) == 4 and all(f.clips for f in folds)


def test_real_split_is_deterministic_whatever_the_rows_order(real):
    _, rows, _, folds = real
    again = folds_mod.split(folds_mod.locomotion_clips(rows), 4)
    shuffled = list(rows)
    random.Random(1).shuffle(shuffled)
    reordered = folds_mod.split(folds_mod.locomotion_clips(shuffled), 4)
    assert membership(again) == membership(folds) == membership(reordered)


def test_real_folds_are_balanced(real):
    _, _, clips, folds = real
    for category in folds_mod.LOCOMOTION_CATEGORIES:
        seconds = [f.category_seconds(category) for f in folds]
        longest = max(c.seconds for c in clips if c.category == category)
        assert max(seconds) - min(seconds) <= longest, (category, seconds)
        assert min(seconds) > 0, (category, seconds)
    totals = [f.seconds for f in folds]
    mean = sum(totals) / len(totals)
    assert all(abs(t - mean) <= TOTAL_BALANCE * mean for t in totals), totals


def test_every_real_fold_has_walking_data(real):
    _, _, _, folds = real
    for fold in folds:
        walking = [c for c in fold.clips if c.walking]
        assert walking, fold.name
        assert fold.walking_seconds > 0.5 * fold.seconds, (fold.name, fold.walking_seconds, fold.seconds)
        assert all(folds_mod.WALK_SPEED[0] <= c.speed_median < folds_mod.WALK_SPEED[1] for c in walking)


def test_real_fold_manifests_are_the_original_rows(real, tmp_path):
    header, rows, _, folds = real
    written = folds_mod.write_folds(folds, header, tmp_path, paths.MANN_MANIFEST)
    order = [r["clip"] for r in rows]
    by_clip = {r["clip"]: r for r in rows}
    for fold, path in zip(folds, written):
        with path.open(newline="") as f:
            reader = csv.DictReader(f)
            assert reader.fieldnames == header
            fold_rows = list(reader)
        assert [r["clip"] for r in fold_rows] == [c.name for c in fold.clips]
        assert all(r == by_clip[r["clip"]] for r in fold_rows)
        positions = [order.index(r["clip"]) for r in fold_rows]
        assert positions == sorted(positions), f"{path.name}: not in the manifest's order"


def test_the_grid_has_one_data_set_per_fold(real, tmp_path):
    header, _, _, folds = real
    manifests = folds_mod.write_folds(folds, header, tmp_path, paths.MANN_MANIFEST)
    grid_path = tmp_path / "folds.toml"
    grid_path.write_text(folds_mod.grid_text(folds, manifests, paths.MANN_DIR, paths.ROBOT_NAMES,
                                             folds_mod.PLANTS, folds_mod.SCENARIOS, None))
    grid = load_grid(grid_path)
    assert len(grid.cells) == 4 * 3 * 2 * 2
    for cell in grid.cells:
        (table,) = cell.perturbation_tables
        assert table["kind"] == "data"
        assert (paths.REPO_ROOT / table["manifest"]).resolve() == (tmp_path / f"{cell.perturbation}.csv").resolve()
        assert (paths.REPO_ROOT / table["mocap_dir"]).resolve() == paths.MANN_DIR.resolve()


# ------------------------------------------------------------------ one real run

def test_one_fold_walks_a_short_turn(real, tmp_path, capsys):
    from animal_gaits_verify import fmu as fmu_mod

    try:
        fmu_mod.fmu_path()
    except fmu_mod.MissingFmuError as err:
        missing_prerequisite(str(err))
    status = folds_mod.main(["--run", "--only", "1", "--robots", "a1", "--plants", "mujoco", "--scenarios", "turn",
                             "--duration", "4", "--out", str(tmp_path), "--quiet"])
    table = (tmp_path / folds_mod.TABLE_FILE).read_text()
    assert status == 0, table
    assert "| 1 | a1 | mujoco | stood (vx " in table and "1 of 1 runs on the folds stood" in table
