"""Gaits come from the data: the independent footfall classifier on `gaits plan` output.

* The classifier itself, on ideal footfall patterns (walk, pace, trot, gallop) built here.
* Acceptance on the REAL MANN clips (../shared/mocap, read in place): the open-loop ramp
  0 -> 0.9 m/s over 30 s with Aliengo's speed scale gives a lateral-sequence walk at low speed,
  a pace in the middle and a trot at the top, and the 60-frame moving average of the planned speed
  follows the command with RMSE <= 0.08 m/s.
* The same on the product's synthetic data/ set.

Bands (commanded robot speed): walk [0.15, 0.30), pace [0.35, 0.60), trot [0.66, 0.90]. They are
the paper's ranges (walk [0, 0.3], pace [0.3, 0.6], trot [0.6, 0.9] m/s), which the notes show
this data gives under k = 0.4 (switches near k·0.8 and k·1.5 m/s of dog speed), with the edges
kept clear of the switches and of the standing start. In each band the expected gait must be the
most common stride label and at least half of the strides; the walk band must hold no trot and
the trot band no walk.

Missing prerequisites (the clips, the `gaits` binary) skip these tests, except under CI, where
they fail.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from animal_gaits_verify import gait_classify as gc
from animal_gaits_verify import paths, plan_plots
from conftest import missing_prerequisite, require_mann_clips

BANDS = {"walk": (0.15, 0.30), "pace": (0.35, 0.60), "trot": (0.66, 0.901)}
RMSE_LIMIT = 0.08


# ------------------------------------------------------------------ the classifier itself

def ideal_contacts(lateral_phase: float, duty: float, freq: float = 1.5, duration: float = 12.0,
                   rate: float = 60.0, hind_phase: float = 0.5):
    """Contacts of a symmetric gait: touchdowns RL 0, RR hind_phase, FL φ, FR φ + 0.5."""
    t = np.arange(0, duration, 1 / rate)
    phase = t * freq
    offsets = {"RL": 0.0, "RR": hind_phase, "FL": lateral_phase, "FR": lateral_phase + 0.5}
    return t, {leg: ((phase - off) % 1.0) < duty for leg, off in offsets.items()}


@pytest.mark.parametrize("phi,duty,freq,expected", [
    (0.25, 0.70, 1.2, "walk"),
    (0.20, 0.62, 1.2, "walk"),
    (0.05, 0.58, 1.4, "pace"),
    (0.95, 0.58, 1.4, "pace"),
    (0.50, 0.35, 2.0, "trot"),
    (0.45, 0.40, 2.0, "trot"),
    (0.75, 0.70, 1.2, "ds-walk"),
])
def test_classifier_recognises_ideal_gaits(phi, duty, freq, expected):
    t, c = ideal_contacts(phi, duty, freq)
    strides = gc.classify_strides(t, c, np.full(len(t), 0.5))
    labels = {s.gait for s in strides}
    assert labels == {expected}, labels
    for s in strides:
        assert abs(s.lateral_phase - phi % 1.0) < 0.03 or abs(s.lateral_phase - phi % 1.0) > 0.97
        assert abs(s.duty_factor["RL"] - duty) < 0.05


def test_classifier_flags_asymmetric_and_irregular_strides():
    t, c = ideal_contacts(0.3, 0.3, 2.2, hind_phase=0.15)  # a gallop-like hind pair
    assert {s.gait for s in gc.classify_strides(t, c, np.zeros(len(t)))} == {"asymmetric"}
    t, c = ideal_contacts(0.25, 0.7, 1.2)
    c["FR"][200:330] = True  # the right fore skips a step
    labels = [s.gait for s in gc.classify_strides(t, c, np.zeros(len(t)))]
    assert "irregular" in labels and labels.count("walk") >= len(labels) - 3


def test_debounce_merges_chatter_but_keeps_real_runs():
    x = np.array([1, 1, 1, 0, 1, 1, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1], dtype=bool)
    y = gc.debounce(x, 3)
    assert y.tolist() == [1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 1, 1, 1, 1, 1, 1]


def test_tracking_rmse_of_a_perfect_plan_is_zero(tmp_path):
    t = np.arange(0, 10, 1 / 60)
    cmd = 0.09 * t
    header = "t,cmd_vx,cmd_vy,cmd_wz,vx,vy,wz,contact_FR,contact_FL,contact_RR,contact_RL,base_height"
    rows = [f"{a:.6f},{b:.6f},0,0,{b:.6f},0,0,1,1,1,1,0.4" for a, b in zip(t, cmd)]
    p = tmp_path / "plan.csv"
    p.write_text("\n".join([header, *rows]) + "\n")
    # The centred moving average of a line is the line, except where the window is cut at the ends.
    assert gc.tracking_rmse(p) < 0.01


# ------------------------------------------------------------------ acceptance

def run_plan(out: Path, *extra: str) -> Path:
    try:
        binary = paths.gaits_binary()
    except paths.MissingBinaryError as err:
        missing_prerequisite(str(err))
    cmd = [str(binary), "plan", "--robot", "aliengo", "--robots-dir", str(paths.ROBOTS_DIR),
           "--command", "ramp", "--out", str(out), *extra]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=paths.REPO_ROOT)
    assert res.returncode == 0, f"{' '.join(cmd)} failed:\n{res.stdout}\n{res.stderr}"
    print(res.stdout)
    return out / "plan.csv"


def check_gaits_and_tracking(csv: Path, label: str):
    strides = gc.classify_plan(csv)
    bands = {g: gc.by_band(strides, list(edges))[0] for g, edges in BANDS.items()}
    report = "\n".join(f"{g}: band {b.low:.2f}-{b.high:.2f} {dict(b.counts)}" for g, b in bands.items())
    rmse = gc.tracking_rmse(csv)
    print(f"{label}:\n{report}\ntracking RMSE {rmse:.4f} m/s")
    plan_plots.plot(csv.parent)
    for gait, band in bands.items():
        assert band.total >= 4, f"{label}: too few strides in the {gait} band\n{report}"
        assert band.majority == gait, f"{label}: expected {gait} at {band.low}-{band.high} m/s\n{report}"
        assert band.fraction(gait) >= 0.5, f"{label}: {gait} is not half of the strides\n{report}"
    assert bands["walk"].counts["trot"] == 0, report
    assert bands["trot"].counts["walk"] == 0, report
    assert rmse <= RMSE_LIMIT, f"{label}: tracking RMSE {rmse:.4f} > {RMSE_LIMIT}"


def test_mann_ramp_walk_pace_trot():
    require_mann_clips()
    out = paths.REPORT_DIR / "plan_mann_ramp"
    csv = run_plan(out, "--mocap", str(paths.MANN_DIR), "--manifest", str(paths.MANN_MANIFEST))
    check_gaits_and_tracking(csv, "MANN clips")


def test_synthetic_data_ramp_walk_pace_trot():
    out = paths.REPORT_DIR / "plan_synthetic_ramp"
    csv = run_plan(out, "--mocap", str(paths.REPO_ROOT / "data"))
    check_gaits_and_tracking(csv, "synthetic data/")


def test_plan_json_matches_csv():
    out = paths.REPORT_DIR / "plan_synthetic_ramp"
    csv = run_plan(out)  # --mocap defaults to data/
    import json

    d = json.loads((out / "plan.json").read_text())
    assert d["schema"] == "animal_gaits.plan.v1"
    assert d["columns"][:7] == ["t", "cmd_vx", "cmd_vy", "cmd_wz", "vx", "vy", "wz"]
    frames = np.array(d["frames"])
    table = gc.read_plan_csv(csv)
    assert frames.shape == (len(table["t"]), 12)
    assert np.allclose(frames[:, 4], table["vx"], atol=1e-5)
    assert d["speed_scale"] == pytest.approx(0.4)
    assert len(d["matches"]) == 61
