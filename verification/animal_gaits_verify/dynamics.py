"""Compare `gaits dynamics` (the Rust model) with Pinocchio, MuJoCo and Drake at random states.

Pipeline for one robot:
  1. draw_states: >= 200 random states in the project's convention, fixed seed.
  2. run_gaits_dynamics: write states.json, run the binary, read its output (schema animal_gaits.dynamics.v1).
     Until the binary exists, standin_output produces the same schema from MuJoCo.
  3. engine_results: evaluate every state in every engine, converted to the project's convention.
  4. compare: Rust vs each engine, and engine vs engine, under tolerances.py.
"""

from __future__ import annotations

import json
import math
import subprocess
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from . import conventions as cv
from . import paths, tolerances
from .engines import ENGINES, load_engines
from .urdf import Urdf, read_urdf

SCHEMA = "animal_gaits.dynamics.v1"
QUANTITIES = ("M", "b", "g", "foot_pos", "foot_jac", "foot_jdot_v", "com", "com_inertia", "body_pos", "body_rot")
ENGINE_NAMES = ("pinocchio", "mujoco", "drake")
# Engine-vs-engine pairs (candidate, reference): MuJoCo is the reference because its free joint
# is the project's convention, so its conversion is only a joint permutation.
ENGINE_PAIRS = (("drake", "mujoco"), ("pinocchio", "mujoco"))

DEFAULT_N_STATES = 200
DEFAULT_SEED = 20240611
# Sampling ranges of the random states (uniform in +-value): fast but plausible for a trotting robot.
BASE_POSITION_RANGE = 1.0    # m, each axis
BASE_LINEAR_SPEED = 2.0      # m/s, each axis (world)
BASE_ANGULAR_SPEED = 3.0     # rad/s, each axis (body)
JOINT_SPEED = 10.0           # rad/s


# --------------------------------------------------------------------------------------------
# 1. states

def draw_states(urdf: Urdf, n: int = DEFAULT_N_STATES, seed: int = DEFAULT_SEED) -> list[dict]:
    """n states {q (19), v (18)} in the project's convention.

    State 0 is an anchor that is easy to check by hand: identity orientation, joints at mid-range,
    v = 0. The others: joints uniform within the URDF limits ([-pi, pi] if a joint has none),
    orientation uniform on SO(3) (normalized 4-D Gaussian), position and velocities uniform.
    """
    rng = np.random.default_rng(seed)
    joints = [urdf.joints[name] for name in cv.PROJECT_JOINT_NAMES]
    lower = np.array([j.lower if j.lower is not None else -math.pi for j in joints])
    upper = np.array([j.upper if j.upper is not None else math.pi for j in joints])
    states = []
    for i in range(n):
        q, v = np.zeros(cv.NQ), np.zeros(cv.NV)
        if i == 0:
            q[cv.Q_QUAT] = (1.0, 0.0, 0.0, 0.0)
            q[cv.Q_JOINTS] = 0.5 * (lower + upper)
        else:
            q[cv.Q_POS] = rng.uniform(-BASE_POSITION_RANGE, BASE_POSITION_RANGE, 3)
            quat = rng.normal(size=4)
            q[cv.Q_QUAT] = quat / np.linalg.norm(quat)
            q[cv.Q_JOINTS] = rng.uniform(lower, upper)
            v[cv.V_LIN] = rng.uniform(-BASE_LINEAR_SPEED, BASE_LINEAR_SPEED, 3)
            v[cv.V_ANG] = rng.uniform(-BASE_ANGULAR_SPEED, BASE_ANGULAR_SPEED, 3)
            v[cv.V_JOINTS] = rng.uniform(-JOINT_SPEED, JOINT_SPEED, 12)
        states.append({"q": q.tolist(), "v": v.tolist()})
    return states


def write_states(states: list[dict], path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    # json writes shortest round-trip reprs, so the Rust side reads the exact same doubles.
    path.write_text(json.dumps({"states": states}))
    return path


# --------------------------------------------------------------------------------------------
# 2. the Rust output (or a stand-in)

def run_gaits_dynamics(robot: str, states_path: Path, out_path: Path, binary: Path | None = None) -> dict:
    """Run `gaits dynamics --robot <robot> --states <in> --out <out>` from the repo root; return its JSON."""
    binary = binary or paths.gaits_binary()
    out_path.parent.mkdir(parents=True, exist_ok=True)
    cmd = [str(binary), "dynamics", "--robot", robot, "--states", str(states_path), "--out", str(out_path)]
    proc = subprocess.run(cmd, cwd=paths.REPO_ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr}")
    return json.loads(out_path.read_text())


def check_schema(output: dict, n_states: int) -> None:
    """The contract of `gaits dynamics` output; raises ValueError naming the first violation."""
    def need(cond, msg):
        if not cond:
            raise ValueError(f"gaits dynamics output: {msg}")
    need(output.get("schema") == SCHEMA, f"schema {output.get('schema')!r}, expected {SCHEMA!r}")
    need(output.get("nq") == cv.NQ and output.get("nv") == cv.NV, f"nq/nv {output.get('nq')}/{output.get('nv')}")
    need(tuple(output.get("joint_names", ())) == cv.PROJECT_JOINT_NAMES, f"joint_names {output.get('joint_names')}")
    need(tuple(output.get("foot_frames", ())) == cv.PROJECT_FOOT_FRAMES, f"foot_frames {output.get('foot_frames')}")
    need(len(output.get("gravity", ())) == 3, "gravity must have 3 entries")
    need(len(output.get("results", ())) == n_states, f"{len(output.get('results', ()))} results for {n_states} states")
    nb = len(output.get("body_names", ()))
    shapes = {"M": (18, 18), "b": (18,), "g": (18,), "com": (3,), "com_inertia": (3, 3), "foot_pos": (4, 3),
              "foot_jac": (4, 3, 18), "foot_jdot_v": (4, 3), "body_pos": (nb, 3), "body_rot": (nb, 3, 3)}
    for k, result in enumerate(output["results"]):
        for key, shape in shapes.items():
            got = np.asarray(result.get(key, [])).shape
            need(got == shape, f"results[{k}].{key} has shape {got}, expected {shape}")


def standin_output(urdf_path: Path, states: list[dict], robot: str, engine: str = "mujoco") -> dict:
    """A `gaits dynamics`-schema output computed by one engine: lets the whole comparison run (and be
    tested) before the Rust binary exists. Gravity is the engine's own default (MuJoCo: the model
    default), since there is no Rust output to read it from."""
    import mujoco
    gravity = mujoco.MjModel.from_xml_string("<mujoco/>").opt.gravity.tolist()
    eng = ENGINES[engine](urdf_path, gravity)
    results = [to_json_lists(engine_results(eng, s["q"], s["v"])) for s in states]
    return {"schema": SCHEMA, "robot": robot, "gravity": gravity, "total_mass": eng.total_mass,
            "nq": cv.NQ, "nv": cv.NV, "joint_names": list(cv.PROJECT_JOINT_NAMES),
            "foot_frames": list(cv.PROJECT_FOOT_FRAMES), "body_names": eng.body_names,
            "results": results, "standin_engine": engine}


def to_json_lists(result: dict) -> dict:
    return {k: np.asarray(v).tolist() for k, v in result.items()}


# --------------------------------------------------------------------------------------------
# 3. engines in the project's convention

def engine_results(engine, q, v, correct_bias: bool = True) -> dict[str, np.ndarray]:
    """Evaluate one project-convention state in `engine` and convert every quantity back.

    correct_bias=False drops the Ṫv terms (both in b and in the foot acceleration): only for the
    self-test that shows the comparison detects it.
    """
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    T_of, Tdot_v_of = cv.ENGINE_VELOCITY_MAPS[engine.name]
    R = cv.quaternion_wxyz_to_rotation(q[cv.Q_QUAT])
    T = T_of(R, engine.layout)
    Tdot_v = Tdot_v_of(R, v, engine.layout) if correct_bias else np.zeros(engine.layout.nv)
    # The project's vdot = 0 is vdot_E = Ṫv in the engine: evaluate the foot acceleration there.
    nat = engine.evaluate(cv.project_q_to_engine(q, engine.layout), T @ v, Tdot_v)
    return {
        "M": cv.mass_matrix_to_project(nat.M, T),
        "b": cv.bias_to_project(nat.c, nat.M, T, Tdot_v),
        "g": cv.generalized_force_to_project(nat.g, T),
        "foot_pos": nat.foot_pos,
        "foot_jac": np.array([cv.jacobian_to_project(J, T) for J in nat.foot_jac]),
        "foot_jdot_v": nat.foot_acc,
        "com": nat.com,
        "com_inertia": nat.com_inertia,
        "body_pos": nat.body_pos,
        "body_rot": nat.body_rot,
    }


# --------------------------------------------------------------------------------------------
# 4. comparison

@dataclass
class Row:
    robot: str
    quantity: str
    candidate: str       # "gaits" (or the stand-in's name) or an engine
    reference: str       # an engine, or "urdf" for the mass summed from the file
    error: float
    kind: str
    tolerance: float
    worst_state: int

    @property
    def passed(self) -> bool:
        return bool(self.error <= self.tolerance)   # NaN fails

    @property
    def label(self) -> str:
        return f"{self.candidate} vs {self.reference}"


def max_error(candidates: list, references: list, tol: tolerances.Tolerance) -> tuple[float, int]:
    """(max over states of the per-state error, index of the worst state)."""
    errors = [tolerances.error(c, r, tol) for c, r in zip(candidates, references)]
    worst = int(np.nanargmax(errors)) if not all(map(math.isnan, errors)) else 0
    return (float("nan") if any(map(math.isnan, errors)) else errors[worst]), worst


def compare_quantities(robot: str, candidate: str, cand_results: list[dict], reference: str,
                       ref_results: list[dict], table: dict[str, tolerances.Tolerance]) -> list[Row]:
    rows = []
    for q in QUANTITIES:
        tol = table[q]
        err, worst = max_error([r[q] for r in cand_results], [r[q] for r in ref_results], tol)
        rows.append(Row(robot, q, candidate, reference, err, tol.kind, tol.value, worst))
    return rows


def mass_rows(robot: str, candidate: str, candidate_mass: float, engines: dict, urdf: Urdf) -> list[Row]:
    rows = []
    tol = tolerances.RUST_VS_ENGINE["total_mass"]
    for name, eng in engines.items():
        rows.append(Row(robot, "total_mass", candidate, name,
                        tolerances.error(candidate_mass, eng.total_mass, tol), tol.kind, tol.value, 0))
    tol = tolerances.ENGINE_VS_ENGINE["total_mass"]
    for name, eng in engines.items():
        rows.append(Row(robot, "total_mass", name, "urdf",
                        tolerances.error(eng.total_mass, urdf.total_mass, tol), tol.kind, tol.value, 0))
    return rows


@dataclass
class RobotRun:
    """Everything computed for one robot, kept so tests and self-tests can reuse it."""
    robot: str
    urdf_path: Path
    urdf: Urdf
    states: list[dict]
    output: dict                       # gaits output (or stand-in)
    source: str                        # "gaits" or "standin:mujoco"
    engines: dict
    engine_results: dict[str, list[dict]]
    rows: list[Row]


def output_results(output: dict) -> list[dict]:
    return [{k: np.asarray(r[k], dtype=float) for k in QUANTITIES} for r in output["results"]]


def verify_robot(robot: str, n_states: int = DEFAULT_N_STATES, seed: int = DEFAULT_SEED,
                 work_dir: Path | None = None, use_standin: bool = False, binary: Path | None = None,
                 engine_names=ENGINE_NAMES, progress: bool = False) -> RobotRun:
    """Run the whole comparison for one robot (name or .urdf path)."""
    urdf_path = paths.robot_urdf(robot)
    name = paths.robot_name(robot)
    urdf = read_urdf(urdf_path)
    states = draw_states(urdf, n_states, seed)
    work_dir = Path(work_dir) if work_dir else Path(tempfile.mkdtemp(prefix="gaits-verify-"))
    states_path = write_states(states, work_dir / f"{name}_states.json")
    if use_standin:
        output, source = standin_output(urdf_path, states, name), "standin:mujoco"
        (work_dir / f"{name}_standin_dynamics.json").write_text(json.dumps(output))
    else:
        # Pass the name when the file is the repo's robot, so the binary's own name resolution is used.
        arg = name if urdf_path == paths.ROBOTS_DIR / f"{name}.urdf" else str(urdf_path)
        output, source = run_gaits_dynamics(arg, states_path, work_dir / f"{name}_dynamics.json", binary), "gaits"
    check_schema(output, len(states))

    engines = load_engines(urdf_path, output["gravity"], output["body_names"], output["foot_frames"], engine_names)
    iterator = states
    if progress:
        from tqdm import tqdm
        iterator = tqdm(states, desc=f"{name}: engines", unit="state")
    results = {n: [] for n in engines}
    for s in iterator:
        for n, eng in engines.items():
            results[n].append(engine_results(eng, s["q"], s["v"]))

    candidate = "gaits" if source == "gaits" else "standin"
    rust = output_results(output)
    rows = mass_rows(name, candidate, float(output["total_mass"]), engines, urdf)
    for n in engines:
        rows += compare_quantities(name, candidate, rust, n, results[n], tolerances.RUST_VS_ENGINE)
    for cand, ref in ENGINE_PAIRS:
        if cand in engines and ref in engines:
            rows += compare_quantities(name, cand, results[cand], ref, results[ref], tolerances.ENGINE_VS_ENGINE)
    return RobotRun(name, urdf_path, urdf, states, output, source, engines, results, rows)


# --------------------------------------------------------------------------------------------
# report

_SHORT = {"pinocchio": "pin", "mujoco": "mj", "drake": "drake", "gaits": "rust", "standin": "standin"}


def _column(row: Row) -> str:
    """Table column of a row: 'rust-pin', 'drake-mj', ...; the engine-vs-URDF masses share one column."""
    if row.reference == "urdf":
        return "engines-urdf"
    return f"{_SHORT.get(row.candidate, row.candidate)}-{_SHORT.get(row.reference, row.reference)}"


def format_table(rows: list[Row]) -> str:
    """One line per robot x quantity, one column per comparison (max error over states; a cell that
    merges several rows shows their max). FAIL marks an error over its tolerance."""
    columns, keys, cells = [], [], {}
    for r in rows:
        col = _column(r)
        if col not in columns:
            columns.append(col)
        if (r.robot, r.quantity) not in keys:
            keys.append((r.robot, r.quantity))
        cells.setdefault((r.robot, r.quantity, col), []).append(r)
    width = max(11, *(len(c) + 2 for c in columns))
    head = f"{'robot':<8} {'quantity':<12} {'norm':<4} {'tol':>6}" + "".join(f"{c:>{width}}" for c in columns)
    lines = [head, "-" * len(head)]
    for robot, quantity in keys:
        tol = tolerances.RUST_VS_ENGINE[quantity]
        text = f"{robot:<8} {quantity:<12} {tol.kind[:3]:<4} {tol.value:>6.0e}"
        for col in columns:
            group = cells.get((robot, quantity, col))
            if not group:
                text += f"{'-':>{width}}"
                continue
            err = max(r.error for r in group)
            ok = all(r.passed for r in group)
            text += f"{f'{err:.1e}' + ('' if ok else '!'):>{width}}"
        lines.append(text)
    failed = [r for r in rows if not r.passed]
    lines += [
        "",
        "Columns: candidate-reference (rust = gaits dynamics, pin = Pinocchio, mj = MuJoCo, standin = MuJoCo "
        "standing in for rust). '!' = over tolerance.",
        f"'tol' is the rust-vs-engine bound; engine-vs-engine columns use {tolerances.ENGINE_VS_ENGINE['M'].value:.0e} "
        "(tolerances.ENGINE_VS_ENGINE). Norms: see tolerances.py.",
        f"{len(rows) - len(failed)}/{len(rows)} comparisons within tolerance"
        + ("." if not failed else "; FAILED: " + ", ".join(f"{r.robot}/{r.quantity}/{r.label}" for r in failed)),
    ]
    return "\n".join(lines)


def report_dict(runs: list[RobotRun], n_states: int, seed: int) -> dict:
    return {
        "schema": "animal_gaits.verify.dynamics_report.v1",
        "n_states": n_states,
        "seed": seed,
        "sources": {run.robot: run.source for run in runs},
        "norms": tolerances.__doc__.strip(),
        "rows": [dict(asdict(r), passed=r.passed) for run in runs for r in run.rows],
    }


def write_report(runs: list[RobotRun], out_dir: Path, n_states: int, seed: int) -> tuple[Path, Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = [r for run in runs for r in run.rows]
    sources = ", ".join(f"{run.robot}: {run.source}" for run in runs)
    text = f"gaits dynamics verification ({n_states} states, seed {seed}; {sources})\n\n" + format_table(rows) + "\n"
    txt, js = out_dir / "dynamics_report.txt", out_dir / "dynamics_report.json"
    txt.write_text(text)
    js.write_text(json.dumps(report_dict(runs, n_states, seed), indent=1))
    return txt, js
