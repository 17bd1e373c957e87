"""Closed loop: the FMU stands each robot up in MuJoCo and holds its nominal height.

From the crouch, every robot rises and then holds the trunk within
STANDING_HEIGHT_TOLERANCE (1 cm) of the TOML's stand.base_height for 5 s, without falling.
The run is rise_time + SETTLE_TIME + 5 s long, and the hold window is its last 5 s.

Needs target/fmu/AnimalGaits.fmu (`make fmu`). Missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from animal_gaits_verify import cosim, cosim_result, paths
from animal_gaits_verify import fmu as fmu_mod


HOLD = 5.0  # s


_results: dict[str, cosim.CosimResult] = {}


@pytest.fixture(scope="module", params=paths.ROBOT_NAMES)
def standing(request, archive) -> cosim.CosimResult:
    robot = request.param
    if robot not in _results:
        rise = float(archive.variables["stand.rise_time"].start)
        _results[robot] = cosim.run_cosim(robot, "mujoco", rise + cosim_result.SETTLE_TIME + HOLD, archive=archive)
    return _results[robot]


def test_rises_and_holds_nominal_height_without_falling(standing):
    s = standing.summary()
    line = (f"{s['robot']}: nominal {s['nominal_base_height']:.4f} m, hold mean error {s['hold_mean_error'] * 1000:+.2f} mm, "
            f"max |error| {s['hold_max_abs_error'] * 1000:.2f} mm over {s['hold_window'][1] - s['hold_window'][0]:.2f} s, "
            f"max tilt {np.degrees(s['max_tilt']):.2f} deg")
    print(line)
    assert not s["fell"], line
    assert s["hold_window"][1] - s["hold_window"][0] >= HOLD - 1e-9
    assert s["hold_max_abs_error"] <= cosim_result.STANDING_HEIGHT_TOLERANCE, line
    # It did rise: from the crouch to at least most of the way up.
    z = standing.base_height
    assert z[0] < standing.nominal_base_height - 0.05


def test_the_inputs_are_consistent_and_the_robot_comes_to_rest(standing):
    """Unit quaternion inputs, the whole weight on the feet while holding, and at rest at the end.

    (During the rise the trunk moves ~2.4 cm forward, by the legs' geometry, and then settles
    slowly on the soft contacts: ~1 cm/s at the start of the hold window, < 1 mm/s at its end.)
    """
    quat = np.column_stack([standing.column(f"base.quat[{k}]") for k in range(1, 5)])
    assert np.allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-9)
    hold = standing.time >= standing.rise_time + cosim_result.SETTLE_TIME
    assert np.allclose(standing.column("plant.load_ratio")[hold], 1.0, atol=0.01)
    last_second = standing.time >= standing.time[-1] - 1.0
    for name in ("base.v[1]", "base.v[2]", "base.v[3]", "base.w[1]", "base.w[2]", "base.w[3]"):
        assert np.max(np.abs(standing.column(name)[last_second])) < 0.005, name


def test_torques_stay_within_the_effort_limits(standing):
    assert np.all(np.abs(standing.tau) <= standing.effort_limits + 1e-9)


def test_cli_writes_csv_plots_and_summary(archive, tmp_path):
    out = tmp_path / "run"
    run = subprocess.run([sys.executable, "-m", "animal_gaits_verify.cosim", "--robot", "a1", "--duration", "0.2",
                          "--quiet", "--out", str(out), "--fmu", str(archive.path)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    for name in ("cosim.csv", "base_height.png", "torques.png", "summary.json"):
        assert (out / name).is_file(), name
    header = (out / "cosim.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time"
    assert header[1:1 + len(fmu_mod.INPUT_NAMES)] == fmu_mod.INPUT_NAMES
    assert all(n in header for n in fmu_mod.OUTPUT_NAMES)
    assert any(n.startswith("plant.") for n in header)
    rows = np.loadtxt(out / "cosim.csv", delimiter=",", skiprows=1)
    assert rows.shape == (int(round(0.2 / archive.step_size)), len(header))
    assert json.loads((out / "summary.json").read_text())["robot"] == "a1"


@pytest.mark.parametrize("args,message", [
    (["--robot", "spot"], "unknown robot 'spot' (available: a1, aliengo, laikago)"),
    (["--command", "run"], "bad --command 'run'"),
    (["--command", "5,0,0"], "cmd.vx = 5.0 is outside"),
    (["--plant", "bullet"], "unknown plant 'bullet'"),
    (["--param", "stand.bandwidth=-1"], "bad --param 'stand.bandwidth=-1'"),
    (["--fmu", "/nonexistent/AnimalGaits.fmu"], "run `make fmu`"),
])
def test_cli_errors_are_one_line_and_non_zero(archive, args, message):
    fmu_args = [] if "--fmu" in args else ["--fmu", str(archive.path)]
    run = subprocess.run([sys.executable, "-m", "animal_gaits_verify.cosim", *args, *fmu_args, "--quiet"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], run.stderr


def test_cli_help():
    run = subprocess.run([sys.executable, "-m", "animal_gaits_verify.cosim", "--help"], capture_output=True,
                         text=True, timeout=60)
    assert run.returncode == 0
    for option in ("--robot", "--plant", "--duration", "--command", "--out", "--fmu", "--param"):
        assert option in run.stdout
