"""Acceptance tests of `gaits-verify qp`: Rust's dumped MPC and WBC QPs re-solved independently.

The dumps come from the Rust test `locomotion_open_loop` (it writes
target/tmp/qp_dump_open_loop/{mpc,wbc}.jsonl); if they are missing it is run here. Set
GAITS_QP_DUMP_DIR to verify another directory, and GAITS_QP_EVERY=K to check every K-th QP only.
With CI set, a missing dump (or cargo) fails instead of skipping.

Besides "every check passes on every dumped QP", the self-tests show the checks are not vacuous:
a perturbed Rust solution, objective or dual fails exactly the checks that should catch it, and
the CasADi check reads the raw inputs while OSQP reads the matrices (changing one and not the
other separates them).
"""

from __future__ import annotations

import copy
import os
import shutil
import subprocess

import numpy as np
import pytest

from animal_gaits_verify import cli, paths, tolerances
from animal_gaits_verify.qp import kkt, load, verify

from conftest import missing_prerequisite

DEFAULT_DUMP_DIR = paths.REPO_ROOT / "target" / "tmp" / "qp_dump_open_loop"
RUST_TEST = ["cargo", "test", "--release", "-p", "animal_gaits", "--test", "locomotion_open_loop"]


def _has_dumps(directory) -> bool:
    return all(load.dump_path(directory, k).is_file() for k in load.KINDS)


@pytest.fixture(scope="session")
def dump_dir():
    env = os.environ.get("GAITS_QP_DUMP_DIR")
    if env:
        directory = paths.Path(env)
        if not _has_dumps(directory):
            missing_prerequisite(f"GAITS_QP_DUMP_DIR={env} has no mpc.jsonl and wbc.jsonl")
        return directory
    if not _has_dumps(DEFAULT_DUMP_DIR):
        if shutil.which("cargo") is None:
            missing_prerequisite(f"no QP dumps in {DEFAULT_DUMP_DIR} and no cargo to produce them")
        proc = subprocess.run(RUST_TEST, cwd=paths.REPO_ROOT, capture_output=True, text=True)
        if proc.returncode != 0 or not _has_dumps(DEFAULT_DUMP_DIR):
            pytest.fail(f"`{' '.join(RUST_TEST)}` did not produce the dumps (exit {proc.returncode}):\n"
                        f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return DEFAULT_DUMP_DIR


@pytest.fixture(scope="session")
def verifier(dump_dir):
    gravity, _ = verify.gravity_from_dumps(dump_dir)
    return verify.Verifier(gravity=gravity)


_runs: dict[str, verify.QpRun] = {}


@pytest.fixture(scope="session")
def run_for(dump_dir, verifier):
    every = int(os.environ.get("GAITS_QP_EVERY", "1"))

    def get(kind: str) -> verify.QpRun:
        if kind not in _runs:
            _runs[kind] = verify.verify_dir(dump_dir, every=every, kinds=(kind,), progress=False, verifier=verifier)
        return _runs[kind]
    return get


def _describe_failures(run: verify.QpRun) -> str:
    bad = [r for r in run.rows if not r.ok]
    lines = [f"{r.check} [{r.kind}]: {r.passed}/{r.count} pass, max {r.max_error:.3g} > tol {r.tolerance} {r.unit}; "
             f"worst {r.worst_id} ({r.worst_source}); failing: {', '.join(r.failed_ids[:8])}" for r in bad]
    return "\n".join(lines)


@pytest.mark.parametrize("kind", load.KINDS)
def test_every_dumped_qp_passes_every_check(run_for, kind):
    run = run_for(kind)
    assert run.outcomes, f"no {kind} QPs in the dumps"
    checks = {r.check for r in run.rows}
    expected = {"rust-status", "osqp-status", "osqp-solution", "osqp-objective", "casadi-status", "casadi-solution",
                "casadi-objective", "casadi-vs-osqp", "kkt-primal", "kkt-dual", "kkt-complementarity", "kkt-dual-sign"}
    if kind == "wbc":
        expected |= {"osqp-qdd", "casadi-qdd"}
    assert checks == expected, f"checks run: {sorted(checks)}"
    print(f"\n{verify.summary_text(run)}")
    passed = run.passed
    assert passed, (f"{kind} QP verification failed (see verification/README.md, 'QP checks', for what the "
                    f"checks measure and the known causes):\n{_describe_failures(run)}")


def test_independent_references_agree_with_each_other(run_for):
    """OSQP on Rust's matrices and qpOASES on the CasADi formulation from the raw inputs agree far
    inside the Rust tolerance: the standard form is the documented problem, whatever Rust's
    solver accuracy (this test holds even when the Rust-solution checks fail)."""
    for kind in load.KINDS:
        run = run_for(kind)
        rows = {r.check: r for r in run.rows}
        for check in ("osqp-status", "casadi-status", "casadi-vs-osqp"):
            ok = rows[check].ok
            assert ok, f"{check} [{kind}]: {_describe_failures(run)}"


# ---------------------------------------------------------------------------------------------
# self-tests: the checks are not vacuous

def _results(verifier, d) -> dict[str, bool]:
    return {m.check: m.passed for m in verifier.check(d).measurements}


@pytest.fixture(scope="session")
def samples(dump_dir, verifier):
    """Per kind, the first dumped QP that passes every check unperturbed (the self-tests perturb it)."""
    out = {}
    for kind in load.KINDS:
        for d in load.iter_dump(load.dump_path(dump_dir, kind), limit=50):
            if d.status in load.OK_STATUSES and all(_results(verifier, d).values()):
                out[kind] = d
                break
    missing = set(load.KINDS) - set(out)
    assert not missing, f"no passing {missing} QP among the first 50 to perturb"
    return out


def _passing_sample(verifier, samples, kind):
    return samples[kind]


def _force_slice(d):
    N = len(d.inputs["yaw"]) if d.kind == "mpc" else 0
    return slice(12 * N, 24 * N) if d.kind == "mpc" else slice(18, 30)


def _weight(verifier, d):
    if d.kind == "mpc":
        return d.inputs["body"]["mass"] * np.linalg.norm(d.inputs["gravity"])
    return verifier.dynamics.total_mass(d.robot) * np.linalg.norm(verifier.gravity)


@pytest.mark.parametrize("kind", load.KINDS)
def test_perturbed_rust_force_fails_the_solution_checks(verifier, samples, kind):
    d = copy.deepcopy(_passing_sample(verifier, samples, kind))
    forces = np.arange(d.n)[_force_slice(d)]
    # The largest force entry, moved by 10x the tolerance.
    i = forces[np.argmax(np.abs(d.x[forces]))]
    d.x[i] += 10 * tolerances.QP_TOLERANCES["osqp-solution"].value * _weight(verifier, d)
    r = _results(verifier, d)
    assert not r["osqp-solution"] and not r["casadi-solution"], r
    assert r["casadi-vs-osqp"] and r["osqp-status"] and r["casadi-status"], r


@pytest.mark.parametrize("kind", load.KINDS)
def test_perturbed_rust_objective_fails_the_objective_checks(verifier, samples, kind):
    d = copy.deepcopy(_passing_sample(verifier, samples, kind))
    scale = max(1.0, abs(d.objective))
    d.objective += 10 * tolerances.QP_TOLERANCES["osqp-objective"].value * scale
    r = _results(verifier, d)
    assert not r["osqp-objective"] and not r["casadi-objective"], r
    assert r["osqp-solution"] and r["casadi-solution"], r


@pytest.mark.parametrize("kind", load.KINDS)
def test_perturbed_rust_dual_fails_the_kkt_checks(verifier, samples, kind):
    d = copy.deepcopy(_passing_sample(verifier, samples, kind))
    me = d.m_eq
    # The largest inequality multiplier changes sign, with at least unit size: a QP whose rows are all
    # inactive has multipliers of ~1e-9 (interior point), and a sign flip that small is below any tolerance.
    j = me + int(np.argmax(d.z[me:]))
    d.z[j] = -max(abs(d.z[j]), 1.0)
    r = _results(verifier, d)
    assert not r["kkt-dual-sign"] and not r["kkt-dual"], r
    assert r["kkt-primal"], r


@pytest.mark.parametrize("kind", load.KINDS)
def test_infeasible_rust_primal_fails_kkt_primal(verifier, samples, kind):
    d = copy.deepcopy(_passing_sample(verifier, samples, kind))
    # Violate the first equality row by 1e-3 of its scale (1000x the tolerance).
    row = d.A.getrow(0)
    col = row.indices[np.argmax(np.abs(row.data))]
    scale = max(1.0, np.max(np.abs(d.b)), np.max(np.abs(d.A @ d.x)))
    d.x[col] += 1e-3 * scale / row[0, col]
    assert kkt.residuals(d).primal > 1e2 * tolerances.QP_TOLERANCES["kkt-primal"].value
    assert not _results(verifier, d)["kkt-primal"]


@pytest.mark.parametrize("kind", load.KINDS)
def test_casadi_reads_the_inputs_and_osqp_the_matrices(verifier, samples, kind):
    """Change a raw input but not the matrices: only the CasADi checks move. Change the matrices but
    not the inputs: only the OSQP checks move. So check (b) really is built from the inputs alone."""
    d0 = _passing_sample(verifier, samples, kind)

    d = copy.deepcopy(d0)
    if kind == "mpc":
        d.inputs["x_ref"] = (np.asarray(d.inputs["x_ref"]) + np.r_[np.zeros(5), 0.02, np.zeros(6)]).tolist()  # COM z +2 cm
    else:
        d.inputs["base_linear_acceleration"] = (np.asarray(d.inputs["base_linear_acceleration"]) + [0, 0, 1.0]).tolist()
    r = _results(verifier, d)
    assert r["osqp-solution"] and r["osqp-objective"] and r["kkt-dual"], r
    assert not r["casadi-solution"] and not r["casadi-vs-osqp"], r

    d = copy.deepcopy(d0)
    d.q = d.q.copy()
    fs = np.arange(d.n)[_force_slice(d)]
    # Linear cost on every force that moves an unconstrained one by ~100x the force tolerance.
    shift = 100 * tolerances.QP_TOLERANCES["osqp-solution"].value * _weight(verifier, d)
    d.q[fs] -= d.P.diagonal()[fs] * shift * np.sign(d.x[fs])
    r = _results(verifier, d)
    assert r["casadi-solution"] and r["casadi-objective"], r
    assert not r["osqp-solution"] and not r["casadi-vs-osqp"], r


def test_failed_rust_solve_is_reported_not_checked(verifier, samples):
    d = copy.deepcopy(samples["wbc"])
    d.status = "MaxTime"
    outcome = verifier.check(d)
    assert [(m.check, m.passed) for m in outcome.measurements] == [("rust-status", False)]


def test_malformed_dump_is_rejected(tmp_path, samples):
    import json
    d = samples["wbc"]
    record = {
        "schema": load.SCHEMA, "kind": "wbc", "id": "x", "time": 0.0, "robot": d.robot, "inputs": d.inputs,
        "standard_form": {"form": "", "n": d.n, "m_eq": d.m_eq, "m_ineq": d.m_ineq,
                          "P": {"m": d.n, "n": d.n, "colptr": d.P.indptr.tolist(), "rowval": d.P.indices.tolist(),
                                "nzval": d.P.data.tolist()},  # FULL P, not its upper triangle
                          "q": d.q.tolist(),
                          "A": {"m": d.m, "n": d.n, "colptr": d.A.indptr.tolist(), "rowval": d.A.indices.tolist(),
                                "nzval": d.A.data.tolist()},
                          "b": d.b.tolist()},
        "solution": {"status": "Solved", "x": d.x.tolist(), "z": d.z.tolist(), "objective": d.objective,
                     "iterations": 1, "solve_time": 1e-3},
    }
    path = tmp_path / "wbc.jsonl"
    path.write_text(json.dumps(record) + "\n")
    with pytest.raises(load.DumpFormatError, match="upper triangle"):
        list(load.iter_dump(path))
    record["standard_form"]["P"] = {"m": d.n, "n": d.n, "colptr": d.P_upper.indptr.tolist(),
                                    "rowval": d.P_upper.indices.tolist(), "nzval": d.P_upper.data.tolist()}
    record["standard_form"]["b"] = d.b.tolist()[:-1]
    path.write_text(json.dumps(record) + "\n")
    with pytest.raises(load.DumpFormatError, match="b has shape"):
        list(load.iter_dump(path))


def test_cli_qp_writes_the_report(dump_dir, tmp_path):
    out = tmp_path / "qp_report.json"
    code = cli.main(["qp", str(dump_dir), "--kinds", "mpc", "--limit", "2", "--quiet", "--out", str(out)])
    import json
    report = json.loads(out.read_text())
    assert report["schema"] == "animal_gaits.qp_report.v1"
    assert report["qps"] == {"mpc": 2}
    assert code == (0 if report["passed"] else 1)
    assert {c["check"] for c in report["checks"]} >= {"osqp-solution", "casadi-solution", "kkt-dual"}
    assert cli.main(["qp", str(tmp_path / "nowhere"), "--quiet"]) == 2
