"""The README's "Using the FMU in FMI tools" recipes, run verbatim against the packed FMU.

Each recipe is a code block of README.md preceded by `<!-- fmi-recipe: NAME -->`. It runs in its
own process from the repository root (libcosim aborts the whole process on an FMU error, and the
native libraries print their logs straight to the file descriptors), with TMPDIR in the test's
tmp folder (libcosim and fmpy unpack the FMU there). A Python recipe's variables are saved after
it ends, so the test can check what the tool recorded:

- no error: exit status 0 and no error line in the tool's log;
- 4,800 steps of 1/480 s, every torque finite and within the URDF effort limit of its joint;
- torques that are not all zero: the default pose is loaded by gravity, and ecos reads zeros
  from an FMU that returned fmi2Error without stopping.

A missing tool skips locally and fails under CI (conftest.missing_prerequisite).
"""

from __future__ import annotations

import importlib.metadata
import os
import re
import subprocess
import sys
import time
import tomllib
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from animal_gaits_verify import conventions, paths, tolerances
from conftest import missing_prerequisite

README = paths.REPO_ROOT / "README.md"
# The path every recipe names: the FMU that `make fmu` builds.
RECIPE_FMU = "target/fmu/AnimalGaits.fmu"
RECIPE_NAMES = ("fmpy_defaults", "fmpy_start_values", "fmpy_input_signal", "libcosimpy", "ecospy", "fmutool_check")
# What each recipe needs importable (distribution names, as pip knows them).
RECIPE_TOOLS = {
    "fmpy_defaults": ("FMPy",), "fmpy_start_values": ("FMPy",), "fmpy_input_signal": ("FMPy",),
    "libcosimpy": ("libcosimpy",), "ecospy": ("ecospy", "tbb"), "fmutool_check": ("fmu_manipulation_toolbox",),
}
STEP = 1 / 480
STEPS = 4800  # 10 s
N_JOINTS = len(conventions.PROJECT_JOINT_NAMES)
TAU_NAMES = [f"tau[{k}]" for k in range(1, N_JOINTS + 1)]
# An error in any of the tools' logs: fmpy "[ERROR] ...", libcosim "[error] ... [FMI status=error",
# ecos "[error]" or the FMU's "fmi2Error ..." at its debug level, and the same for fatal.
ERROR_LINE = re.compile(r"\[(error|fatal|critical)\]|\bfmi2(error|fatal)\b|status=(error|fatal)|terminate called",
                        re.IGNORECASE)
RECIPE_BLOCK = re.compile(r"<!-- fmi-recipe: (\w+) -->\s*```(\w+)\n(.*?)```", re.DOTALL)
# Saves the variables a Python recipe left behind (argv: recipe, output .npz, names).
EXPORT_HARNESS = (
    "import runpy, sys\n"
    "import numpy as np\n"
    "namespace = runpy.run_path(sys.argv[1], run_name='__main__')\n"
    "np.savez(sys.argv[2], **{name: np.asarray(namespace[name]) for name in sys.argv[3:]})\n"
)
RECIPE_TIMEOUT = 600.0  # s: a hang, not a slow machine (each recipe took 1.3 to 5 s here)


@dataclass
class RecipeRun:
    name: str
    returncode: int
    output: str
    wall_time: float
    values: dict[str, np.ndarray]

    def error_lines(self) -> list[str]:
        return [line for line in self.output.splitlines() if ERROR_LINE.search(line)]

    def describe(self) -> str:
        tail = "\n".join(self.output.splitlines()[-40:])
        return f"recipe {self.name}: exit status {self.returncode}, {self.wall_time:.1f} s; output ends:\n{tail}"


def readme_recipes() -> dict[str, tuple[str, str]]:
    """name -> (language, code) of every `<!-- fmi-recipe: NAME -->` block in README.md."""
    recipes: dict[str, tuple[str, str]] = {}
    for name, language, code in RECIPE_BLOCK.findall(README.read_text()):
        assert name not in recipes, f"README.md has two recipes named {name}"
        recipes[name] = (language, code)
    return recipes


def require_tools(recipe: str) -> None:
    for distribution in RECIPE_TOOLS[recipe]:
        try:
            importlib.metadata.distribution(distribution)
        except importlib.metadata.PackageNotFoundError:
            missing_prerequisite(f"{distribution} is not installed (verification/requirements-lock.txt; make setup)")


def require_recipe_fmu() -> None:
    if not (paths.REPO_ROOT / RECIPE_FMU).is_file():
        missing_prerequisite(f"{RECIPE_FMU} not built: run `make fmu` in {paths.REPO_ROOT}")


def run_recipe(name: str, work_dir: Path, export: tuple[str, ...] = (), substitute: tuple[str, str] | None = None
               ) -> RecipeRun:
    """Run the README recipe `name` in a child process from the repository root; `export`: the
    variables of a Python recipe to bring back; `substitute`: (old, new) text replaced in a shell
    recipe's command (to point it at another FMU)."""
    require_tools(name)
    language, code = readme_recipes()[name]
    work_dir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, TMPDIR=str(work_dir))
    if language == "python":
        script = work_dir / f"{name}.py"
        script.write_text(code)
        values_file = work_dir / f"{name}.npz"
        command = [sys.executable, "-c", EXPORT_HARNESS, str(script), str(values_file), *export]
    elif language == "sh":
        if substitute is not None:
            assert substitute[0] in code, (substitute, code)
            code = code.replace(*substitute)
        values_file = None
        command = ["bash", "-e", "-c", code]
    else:
        raise AssertionError(f"recipe {name}: no runner for ```{language}")
    start = time.perf_counter()
    completed = subprocess.run(command, cwd=paths.REPO_ROOT, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, errors="replace", timeout=RECIPE_TIMEOUT)
    wall = time.perf_counter() - start
    values = {}
    if values_file is not None and completed.returncode == 0:
        with np.load(values_file) as saved:
            values = {k: saved[k] for k in saved.files}
    run = RecipeRun(name, completed.returncode, completed.stdout, wall, values)
    print(f"{name}: exit status {run.returncode}, wall time {wall:.1f} s")
    return run


def effort_limits() -> np.ndarray:
    """The URDF effort limit (N·m) of each tau[k], in the FMU's joint order."""
    root = ET.parse(paths.robot_urdf(default_robot())).getroot()
    effort = {j.get("name"): float(j.find("limit").get("effort")) for j in root.findall("joint")
              if j.find("limit") is not None}
    return np.array([effort[name] for name in conventions.PROJECT_JOINT_NAMES])


def model_variables() -> dict[str, ET.Element]:
    with zipfile.ZipFile(paths.REPO_ROOT / RECIPE_FMU) as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
    return {v.get("name"): v for v in root.iter("ScalarVariable")}


def start_value(name: str) -> str:
    variable = model_variables()[name]
    return next(iter(variable)).get("start")


def default_robot() -> str:
    return start_value("robot")


def assert_clean_run(run: RecipeRun) -> None:
    assert run.returncode == 0, run.describe()
    assert not run.error_lines(), "\n".join(run.error_lines()[:20]) + "\n" + run.describe()


def assert_torques(tau: np.ndarray, label: str) -> None:
    """4,800 steps of finite torques, each within its joint's effort limit, not all zero."""
    assert tau.shape == (STEPS, N_JOINTS), (label, tau.shape)
    assert np.all(np.isfinite(tau)), (label, np.argwhere(~np.isfinite(tau))[:5])
    limits = effort_limits()
    over = np.abs(tau) > limits + tolerances.FMI_TOOL_EFFORT_LIMIT_ROUNDOFF
    assert not over.any(), (label, "beyond the effort limit at (step, joint)", np.argwhere(over)[:5],
                            tau[over][:5], limits)
    assert np.abs(tau).max() > tolerances.FMI_TOOL_DRIVEN_TORQUE, (label, np.abs(tau).max())


def fmpy_torques(result: np.ndarray, label: str) -> np.ndarray:
    """The torques fmpy recorded after each of its 4,800 steps (its first row is the sample
    before the first step), after checking that the run reached 10 s at 1/480 s."""
    times = result["time"]
    assert len(times) == STEPS + 1, (label, len(times))
    np.testing.assert_allclose(np.diff(times), STEP, rtol=0, atol=1e-9, err_msg=label)
    assert abs(times[-1] - STEPS * STEP) < 1e-9, (label, times[-1])
    return np.column_stack([result[name] for name in TAU_NAMES])[1:]


@pytest.fixture(scope="module")
def fmpy_defaults_run(tmp_path_factory) -> RecipeRun:
    """The fmpy defaults recipe, run once for this module (two tests read it)."""
    require_recipe_fmu()
    return run_recipe("fmpy_defaults", tmp_path_factory.mktemp("fmpy_defaults"), ("result",))


def test_readme_has_every_recipe():
    recipes = readme_recipes()
    assert sorted(recipes) == sorted(RECIPE_NAMES), sorted(recipes)
    text = README.read_text()
    assert text.index("## Using the FMU in FMI tools") > text.index("## Comparing simulators")
    for name, (_, code) in recipes.items():
        assert RECIPE_FMU in code, (name, "every recipe runs the FMU that `make fmu` builds")


def test_fmpy_defaults(fmpy_defaults_run):
    assert_clean_run(fmpy_defaults_run)
    assert_torques(fmpy_torques(fmpy_defaults_run.values["result"], "fmpy defaults"), "fmpy defaults")


def test_fmpy_start_values_are_used(fmpy_defaults_run, tmp_path):
    """The standing pose set as start values (fmpy: in Instantiated) is what the controller
    sees: the recorded inputs are those values, and at the end of the rise the torques differ
    from the defaults run's by the pull toward the standing pose. With constant inputs the
    standing law's impedance is Λ ω² (q_des − q) (stand_impedance.rs); from the crouch it ends at
    Λ ω² (q_stand − q_crouch), from the standing pose at 0, so the difference has the sign of
    q_stand − q_default. An FMU that
    dropped the values would give the defaults run's torques (difference 0)."""
    require_recipe_fmu()
    assert default_robot() == "a1", "the recipe reads robots/a1.toml: the FMU's default robot"
    run = run_recipe("fmpy_start_values", tmp_path, ("result",))
    assert_clean_run(run)
    assert_clean_run(fmpy_defaults_run)
    result = run.values["result"]
    tau = fmpy_torques(result, "fmpy start values")
    assert_torques(tau, "fmpy start values")

    stand = tomllib.loads((paths.ROBOTS_DIR / "a1.toml").read_text())["stand"]
    q_stand = np.array(stand["joint_angles"])
    recorded = {f"q[{k}]": q for k, q in enumerate(q_stand, start=1)} | {"base.p[3]": stand["base_height"]}
    for name, value in recorded.items():
        assert np.all(result[name] == value), (name, value, np.unique(result[name]))

    q_default = np.array([float(start_value(f"q[{k}]")) for k in range(1, N_JOINTS + 1)])
    rise_end = round(float(start_value("stand.rise_time")) / STEP) - 1  # recorded after the step from it
    difference = fmpy_torques(fmpy_defaults_run.values["result"], "fmpy defaults")[rise_end] - tau[rise_end]
    moved = q_stand != q_default
    assert moved.any(), (q_stand, q_default, "the standing pose must differ from the default one")
    print("tau(defaults) - tau(standing start values) at the end of the rise:", np.round(difference, 2))
    assert np.all(np.sign(difference[moved]) == np.sign(q_stand - q_default)[moved]), (difference, q_stand, q_default)
    assert np.all(np.abs(difference[moved]) > tolerances.FMI_START_VALUE_TORQUE_DIFFERENCE), difference


def test_fmpy_input_signal(tmp_path):
    """A cmd.vx ramp through fmpy's structured input: the FMU steps 10 s without error, its
    torques stay finite and within limits, and the recorded cmd.vx is the ramp (fmpy records
    after the step, so each sample holds the value set at the step's start)."""
    require_recipe_fmu()
    run = run_recipe("fmpy_input_signal", tmp_path, ("result", "cmd_vx_ramp"))
    assert_clean_run(run)
    result, ramp = run.values["result"], run.values["cmd_vx_ramp"]
    assert_torques(fmpy_torques(result, "fmpy input signal"), "fmpy input signal")
    expected = np.interp(result["time"][1:] - STEP, ramp["time"], ramp["cmd.vx"])
    np.testing.assert_allclose(result["cmd.vx"][1:], expected, rtol=0, atol=1e-12)


def test_libcosimpy_last_value_observer(tmp_path):
    require_recipe_fmu()
    run = run_recipe("libcosimpy", tmp_path, ("tau",))
    assert_clean_run(run)
    assert_torques(run.values["tau"], "libcosimpy")


def test_ecospy(tmp_path):
    require_recipe_fmu()
    run = run_recipe("ecospy", tmp_path, ("tau",))
    assert_clean_run(run)
    assert_torques(run.values["tau"], "ecospy")


def fmutool_check_problems(run: RecipeRun) -> list[str]:
    """What makes an `fmutool -check` run fail: a non-zero exit status (7: a check failed), any
    line logged at WARNING or above (a malformed <ModelStructure> is only a warning of its parser),
    or a missing verdict of either checker (a check that did not run is no pass)."""
    problems = [f"exit status {run.returncode}"] if run.returncode != 0 else []
    lines = [re.sub(r"\x1b\[[0-9;]*m", "", line) for line in run.output.splitlines()]
    problems += [line for line in lines if re.match(r"\s*(WARNING|ERROR|CRITICAL)\s*\|", line)]
    for verdict in ("This FMU seems to be compliant with FMI-2.0.", "No semantic error against the FMI-2 standard."):
        if not any(verdict in line for line in lines):
            problems.append(f"no verdict {verdict!r}")
    return problems


def test_fmutool_check(tmp_path):
    require_recipe_fmu()
    run = run_recipe("fmutool_check", tmp_path)
    assert not fmutool_check_problems(run), (fmutool_check_problems(run), run.describe())


def test_fmutool_check_flags_a_broken_model_description(tmp_path):
    """The same command on a copy of the FMU whose input cmd.vx has lost its start value (FMI 2.0
    requires one for every input): the check must fail, or the test above proves nothing."""
    require_recipe_fmu()
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(paths.REPO_ROOT / RECIPE_FMU) as source, zipfile.ZipFile(broken, "w") as target:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                cmd_vx = re.search(r'<ScalarVariable name="cmd\.vx".*?</ScalarVariable>', text, re.DOTALL)
                assert cmd_vx and ' start="' in cmd_vx.group(0), "cmd.vx has no start value to remove"
                without = re.sub(r' start="[^"]*"', "", cmd_vx.group(0))
                data = (text[:cmd_vx.start()] + without + text[cmd_vx.end():]).encode()
            target.writestr(item, data)
    run = run_recipe("fmutool_check", tmp_path / "run", substitute=(RECIPE_FMU, str(broken)))
    problems = fmutool_check_problems(run)
    assert any("'cmd.vx': a start value is required" in p for p in problems), (problems, run.describe())
    assert "exit status 7" in problems, problems
