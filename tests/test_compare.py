"""`gaits-compare` end to end: Aliengo, the ramp scenario, both plants; and the A1's
survival in the 0.8 m/s and ramp scenarios, both plants.

The CI run is the full scenario, 32 s: the 2 s stand-up (rise 1.5 s + 0.5 s start delay), then
the 30 s ramp from 0 to 0.9 m/s, with the FMU's default gait (motion matching on the packed
synthetic data). A ramp time-scaled to 8 s was tried first and is not a fair test of motion
matching: accelerating 4x faster than the paper's ramp, the planner's transitions outrun the
controller and MuJoCo's Aliengo fell at 9 s. About 45 s of wall time (MuJoCo ~10 s, Drake ~28 s,
plots ~5 s). All three robots: `gaits-compare --robot all --scenario stand,const_0.8,ramp`.

Asserts: neither plant falls, the report and metrics are written and sane (tracking error bounded,
classified gaits present, both engines' figures and their difference present, every plot exists).
Needs target/fmu/AnimalGaits.fmu (`make fmu`). Missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import json

import pytest

from animal_gaits_verify import compare, fmu, tolerances
from conftest import missing_prerequisite

RUN_DURATION = 32.0  # s: 2 s stand-up + the 30 s ramp


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    try:
        fmu.fmu_path()
    except fmu.MissingFmuError as err:
        missing_prerequisite(str(err))
    out = tmp_path_factory.mktemp("compare")
    status = compare.main(["--robot", "aliengo", "--scenario", "ramp", "--plants", "mujoco,drake",
                           "--duration", str(RUN_DURATION), "--out", str(out), "--no-video", "--quiet"])
    return status, out


def test_both_plants_survive_the_ramp(report):
    status, out = report
    data = json.loads((out / "metrics.json").read_text())
    runs = {r["plant"]: r for r in data["runs"]}
    assert set(runs) == {"mujoco", "drake"}
    for plant, r in runs.items():
        assert r["survived"], (plant, r["fall_time_s"], r["fmu_failure"])
        assert r["simulated_s"] == pytest.approx(RUN_DURATION)
    assert status == 0


def test_metrics_are_sane(report):
    _, out = report
    data = json.loads((out / "metrics.json").read_text())
    for r in data["runs"]:
        assert 0 < r["velocity_rmse_vs_command"]["vx"] <= tolerances.COMPARE_RAMP_VX_RMSE, r["plant"]
        assert r["mean_abs_tau_Nm"] > 0 and 0 < r["peak_tau_over_limit"] <= 1.0 + 1e-9
        assert r["contact_force_peak_N"] > 0
        low, high = r["base_height_m"]["min"], r["base_height_m"]["max"]
        assert 0.5 * r["base_height_m"]["nominal"] < low <= high < 1.2 * r["base_height_m"]["nominal"]
        assert r["foot_slip_m_per_s"]["mean"] is not None and r["foot_slip_m_per_s"]["mean"] >= 0
        assert r["stance_penetration_mm"]["mean"] > 0  # both contact models are compliant
        for key in ("gait_bands_planned", "gait_bands_plant"):
            assert sum(b["strides"] for b in r[key]) > 0, key
    (diff,) = data["differences"]
    assert diff["plants"] == ["mujoco", "drake"]
    assert abs(diff["velocity_rmse_vs_command_vx"]) <= tolerances.COMPARE_ENGINES_VX_RMSE_DIFFERENCE
    assert 0 <= diff["plant_contact_agreement"] <= 1
    assert set(data["contact_parameters"]) == {"mujoco", "drake"}


def test_report_shows_both_engines_and_the_contact_models(report):
    _, out = report
    html = (out / "report.html").read_text()
    for text in ("aliengo, scenario ramp", "Differences between the engines", "Contact models and what differs",
                 "drake − mujoco", "velocity RMSE vs command, vx", "classified gait", "SAP", "solref"):
        assert text in html, text
    for name in ("velocity", "position", "footfalls", "height_sway"):
        png = out / "aliengo-ramp" / f"{name}.png"
        assert png.is_file() and png.stat().st_size > 10_000, png
        assert f"aliengo-ramp/{name}.png" in html


def test_bad_arguments_exit_2(capsys):
    assert compare.main(["--robot", "nosuch", "--quiet"]) == 2
    assert compare.main(["--plants", "mujoco,bullet", "--quiet"]) == 2
    assert compare.main(["--scenario", "nope", "--quiet"]) == 2
    assert compare.main(["--duration", "-3", "--quiet"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 4 and all(line.startswith("gaits-compare: error: ") for line in lines)


def test_videos_from_the_video_module_are_embedded(tmp_path, monkeypatch):
    """The report embeds whatever animal_gaits_verify.video.render_run returns, fed with qpos rows
    [x, y, z, qw, qx, qy, qz, 12 joints] built from the FMU inputs. A recording stand-in for the
    module checks that contract (the real module comes with the viewer issue); Laikago standing,
    3 s, one plant (~2 s)."""
    import sys
    import types

    import numpy as np

    try:
        fmu.fmu_path()
    except fmu.MissingFmuError as err:
        missing_prerequisite(str(err))
    calls = []
    stand_in = types.ModuleType("animal_gaits_verify.video")

    class RenderUnavailable(Exception):
        pass

    def render_run(robot, qpos, dt, out_dir):
        calls.append((robot, qpos, dt))
        path = out_dir / "run.mp4"
        path.write_bytes(b"not a real video")
        return [path]

    stand_in.RenderUnavailable, stand_in.render_run = RenderUnavailable, render_run
    monkeypatch.setitem(sys.modules, "animal_gaits_verify.video", stand_in)
    assert compare.main(["--robot", "laikago", "--scenario", "stand", "--plants", "mujoco", "--duration", "3",
                         "--out", str(tmp_path), "--quiet"]) == 0
    (robot, qpos, dt), = calls
    assert robot == "laikago" and qpos.shape == (int(round(3 / dt)), 19)
    assert np.allclose(np.linalg.norm(qpos[:, 3:7], axis=1), 1.0)
    assert qpos[-1, 2] > 0.3  # stood up: the trunk height column is base.p[3]
    assert "<video controls" in (tmp_path / "report.html").read_text()
    assert "laikago-stand/mujoco/run.mp4" in (tmp_path / "report.html").read_text()


def test_a1_survives_both_scenarios_in_both_plants(tmp_path):
    """The A1, the smallest robot and the one whose pace is hardest to hold (robots/a1.toml):
    the 0.8 m/s scenario and the full ramp in both plants, default gait. About 45 s of wall time."""
    try:
        fmu.fmu_path()
    except fmu.MissingFmuError as err:
        missing_prerequisite(str(err))
    status = compare.main(["--robot", "a1", "--scenario", "const_0.8,ramp", "--plants", "mujoco,drake",
                           "--out", str(tmp_path), "--no-video", "--quiet"])
    data = json.loads((tmp_path / "metrics.json").read_text())
    runs = [(r["scenario"], r["plant"], r) for r in data["runs"]]
    assert len(runs) == 4, [(s, p) for s, p, _ in runs]
    for scenario, plant, r in runs:
        assert r["survived"], (scenario, plant, r["fall_time_s"], r["fmu_failure"])
    assert status == 0
