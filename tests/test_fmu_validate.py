"""The packed FMU passes fmpy's validation and fmpy can load and simulate it.

Needs target/fmu/AnimalGaits.fmu (`make fmu`). Missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import ctypes
import subprocess
import sys
import tomllib
import zipfile

import numpy as np
import pytest

from animal_gaits_verify import fmu as fmu_mod
from animal_gaits_verify import paths
from conftest import missing_prerequisite

EXPECTED_FUNCTIONS = (
    # 25 common functions
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
    "fmi2Reset", "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal",
    "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    # 9 Co-Simulation functions
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus",
)


@pytest.fixture(scope="module")
def fmu_file():
    try:
        return fmu_mod.fmu_path()
    except fmu_mod.MissingFmuError as err:
        missing_prerequisite(str(err))


def test_fmpy_validate_reports_no_problems(fmu_file):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu_file))
    assert problems == [], "\n".join(problems)
    cli = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(fmu_file)], capture_output=True, text=True)
    assert cli.returncode == 0, cli.stdout + cli.stderr
    assert "No problems found" in cli.stdout


def test_archive_layout(fmu_file):
    with zipfile.ZipFile(fmu_file) as z:
        names = set(z.namelist())
        assert {"modelDescription.xml", "binaries/linux64/AnimalGaits.so"} <= names
        for robot in paths.ROBOT_NAMES:
            assert {f"resources/robots/{robot}.urdf", f"resources/robots/{robot}.toml"} <= names
        assert all("\\" not in n and not n.startswith("/") for n in names)
        assert {i.compress_type for i in z.infolist()} <= {zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED}
        packed_xml = z.read("modelDescription.xml")
    assert packed_xml == (paths.REPO_ROOT / "modelDescription.xml").read_bytes(), \
        "the packed modelDescription.xml differs from the repository's (regenerate, then `make fmu`)"


def test_binary_exports_exactly_the_34_functions(fmu_file, tmp_path):
    with zipfile.ZipFile(fmu_file) as z:
        z.extract("binaries/linux64/AnimalGaits.so", tmp_path)
    so = tmp_path / "binaries/linux64/AnimalGaits.so"
    lib = ctypes.CDLL(str(so))
    for name in EXPECTED_FUNCTIONS:
        assert hasattr(lib, name), f"{name} is not exported"
    assert len(set(EXPECTED_FUNCTIONS)) == 34
    lib.fmi2GetVersion.restype = ctypes.c_char_p
    lib.fmi2GetTypesPlatform.restype = ctypes.c_char_p
    assert lib.fmi2GetVersion() == b"2.0"
    assert lib.fmi2GetTypesPlatform() == b"default"
    nm = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True)
    if nm.returncode == 0:
        exported = {line.split()[-1] for line in nm.stdout.splitlines() if line.strip()}
        assert exported == set(EXPECTED_FUNCTIONS), f"unexpected exports: {sorted(exported - set(EXPECTED_FUNCTIONS))}"


def test_fmpy_simulate_with_validation_loads_and_steps(fmu_file):
    """fmpy's own master (simulate_fmu, validate=True) drives the FMU for 0.5 s of input signals."""
    from fmpy import read_model_description, simulate_fmu

    robot = "aliengo"
    config = tomllib.loads((paths.ROBOTS_DIR / f"{robot}.toml").read_text())
    crouch = config["stand"]["crouch_joint_angles"]
    md = read_model_description(str(fmu_file))
    stop = 0.5
    # Every input as a signal (fmpy warns about inputs without one): start values, but the crouch for q.
    start = {v.name: float(v.start) for v in md.modelVariables if v.causality == "input"}
    start.update({f"q[{k}]": angle for k, angle in enumerate(crouch, start=1)})
    names = list(start)
    signals = np.array([(t, *start.values()) for t in (0.0, stop)],
                       dtype=[("time", float)] + [(n, float) for n in names])
    result = simulate_fmu(str(fmu_file), validate=True, stop_time=stop, input=signals,
                          start_values={"robot": robot, "stand.bandwidth": 50.0},
                          output=[f"tau[{k}]" for k in range(1, 13)])
    step = float(md.defaultExperiment.stepSize)
    assert len(result) == int(round(stop / step)) + 1
    assert result["time"][-1] == pytest.approx(stop)
    tau = np.column_stack([result[f"tau[{k}]"] for k in range(1, 13)])
    assert np.all(np.isfinite(tau))
    assert np.all(tau[0] == 0.0), "no step yet: outputs start at zero"
    assert np.max(np.abs(tau[-1])) > 1.0, "held in the crouch while the reference rises, the joints push"
