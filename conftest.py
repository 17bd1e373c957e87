"""Shared, session-cached comparison runs and the session report.

The runs are computed once per robot and reused by every test. The report (the table of max
errors) is written at the end of the session to the terminal, whatever -s/capture says, and to
<repo>/target/verification/dynamics_report.{txt,json}.

Missing prerequisites (robot URDF, Rust binary) skip the tests that need them, except when the
environment variable CI is set: then they fail, so CI can never pass by skipping.
"""

from __future__ import annotations

import os

import pytest

from animal_gaits_verify import dynamics, paths
from animal_gaits_verify import fmu as fmu_mod

N_STATES = dynamics.DEFAULT_N_STATES
SEED = dynamics.DEFAULT_SEED

_standin_runs: dict[str, dynamics.RobotRun] = {}
_rust_runs: dict[str, dynamics.RobotRun] = {}


def fmi_status_of(f, *args) -> int:
    """The fmi2Status of a raw fmpy call (fmpy raises for Discard and worse; 0 for OK)."""
    from fmpy.fmi1 import FMICallException

    try:
        result = f(*args)
    except FMICallException as err:
        return err.status
    return 0 if result is None else int(result)


def fmu_messages(fmu) -> list[str]:
    """The log messages of an instance created by FmuArchive.instantiate."""
    return [m.message for m in fmu_mod.log_of(fmu.instanceName)]


def missing_prerequisite(message: str):
    """Skip locally; fail under CI."""
    if os.environ.get("CI"):
        pytest.fail(f"{message} (CI is set, so a missing prerequisite is a failure, not a skip)")
    pytest.skip(message)


def require_mann_clips():
    """The MANN clips and manifest in ../shared (paths.MANN_DIR, MANN_MANIFEST), or skip / fail."""
    if not (paths.MANN_DIR.is_dir() and any(paths.MANN_DIR.glob("*.bvh")) and paths.MANN_MANIFEST.is_file()):
        missing_prerequisite(f"MANN clips or manifest missing: {paths.MANN_DIR}, {paths.MANN_MANIFEST}")


def run_scenario(archive, robot: str, name: str, strings: dict[str, str] | None = None):
    """One MuJoCo run of verification/scenarios/<name>.toml at its own length (stand-up included):
    (the result, that length in s)."""
    from animal_gaits_verify import cosim, scenarios

    scenario = scenarios.load_scenario(name)
    start = cosim.walking_start(archive)
    duration = scenario.run_duration(start)
    profile = cosim.scenario_profile(scenario, start, duration, archive)
    return cosim.run_cosim(robot, "mujoco", duration, profile, archive=archive, strings=strings), duration


def assert_walked(result, label: str, duration: float | None = None) -> None:
    """No FMU error, no fall (cosim's fall rule) and, if given, the whole `duration` simulated."""
    s = result.summary()
    assert result.failure is None, (label, result.failure)
    assert not s["fell"], (label, s["max_tilt"], s["base_height_range"])
    if duration is not None:
        assert len(result.time) * result.step_size >= duration - result.step_size, (label, result.time[-1])


def assert_dumped_qps_pass(directory, every: int, label: str, min_mpc: int = 100, min_wbc: int = 400):
    """`gaits-verify qp` on every `every`-th QP dumped in `directory`: at least `min_mpc` MPC and
    `min_wbc` WBC QPs checked, and every check passes (the failing checks are listed)."""
    from animal_gaits_verify.qp import load, verify

    run = verify.verify_dir(directory, every=every, progress=False, jobs=2)
    print(f"\n{label}: {len(run.outcomes)} QPs\n{verify.summary_text(run)}")
    counts = {k: sum(1 for o in run.outcomes if o.kind == k) for k in load.KINDS}
    assert counts["mpc"] >= min_mpc and counts["wbc"] >= min_wbc, counts
    bad = [f"{r.check} [{r.kind}]: {r.passed}/{r.count}, max {r.max_error:.3g} > {r.tolerance} {r.unit}, worst {r.worst_id}"
           for r in run.rows if not r.ok]
    assert run.passed, "\n".join(bad)


@pytest.fixture(scope="module")
def archive():
    """The packed FMU (target/fmu/AnimalGaits.fmu), extracted once per test module."""
    try:
        a = fmu_mod.FmuArchive()
    except fmu_mod.MissingFmuError as err:
        missing_prerequisite(str(err))
    yield a
    a.close()


@pytest.fixture(scope="session", params=paths.ROBOT_NAMES)
def robot(request) -> str:
    try:
        paths.robot_urdf(request.param)
    except paths.MissingRobotError as err:
        missing_prerequisite(str(err))
    return request.param


@pytest.fixture(scope="session")
def standin_run(robot) -> dynamics.RobotRun:
    """The comparison with a MuJoCo-computed output in place of the Rust one (engine vs engine)."""
    if robot not in _standin_runs:
        _standin_runs[robot] = dynamics.verify_robot(robot, N_STATES, SEED, work_dir=paths.REPORT_DIR / "standin",
                                                     use_standin=True)
    return _standin_runs[robot]


@pytest.fixture(scope="session")
def rust_run(robot) -> dynamics.RobotRun:
    """The comparison of the real `gaits dynamics` output with the engines."""
    if robot not in _rust_runs:
        try:
            paths.gaits_binary()
        except paths.MissingBinaryError as err:
            missing_prerequisite(str(err))
        _rust_runs[robot] = dynamics.verify_robot(robot, N_STATES, SEED, work_dir=paths.REPORT_DIR)
    return _rust_runs[robot]


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    # Prefer the Rust run of each robot; fall back to the stand-in run so the engine agreement
    # is always reported.
    runs = [_rust_runs.get(r) or _standin_runs.get(r) for r in paths.ROBOT_NAMES]
    runs = [r for r in runs if r is not None]
    if not runs:
        return
    txt, js = dynamics.write_report(runs, paths.REPORT_DIR, N_STATES, SEED)
    terminalreporter.write_sep("=", "dynamics verification report")
    terminalreporter.write_line(txt.read_text())
    terminalreporter.write_line(f"written to {txt} and {js}")
