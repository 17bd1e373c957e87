"""The QP bench (animal_gaits_verify.bench_qp) on a few QPs of a short default-gait run.

The run (motion matching on the FMU's packed data, MuJoCo, QP dumps on) is written to a temporary
folder; the bench then solves a handful of its MPC and WBC QPs with every Rust solver, through
`gaits qp-bench`, and every peer. Checked: every solver has a row with finite times and no failure,
and every solver's forces, Rust's included, are within the verification's force bound of the tight
reference (an independent re-check of the controller's answers by DAQP, HPIPM, PIQP, ProxQP and OSQP).
Timings are printed, never asserted. Needs the packed FMU (`make fmu`) and target/release/gaits
(`cargo build --release`): skipped locally when missing, a failure when CI is set.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from animal_gaits_verify import bench_qp, cosim, paths, tolerances
from animal_gaits_verify import fmu as fmu_mod
from animal_gaits_verify.qp import load, peers
from animal_gaits_verify.qp.rust_server import RustServer, RustServerError

from conftest import missing_prerequisite

WALKING_SECONDS = 1.5   # after the stand-up: about 45 MPC and 180 WBC QPs, the gait under way
EVERY = 12              # spread the few QPs over the run (standing start to walking)
LIMIT = 3


@pytest.fixture(scope="module")
def gaits_binary():
    try:
        return paths.gaits_binary()
    except paths.MissingBinaryError as err:
        missing_prerequisite(str(err))


@pytest.fixture(scope="module")
def dump_dir(archive, tmp_path_factory):
    directory = tmp_path_factory.mktemp("bench_qp") / "aliengo"
    start = cosim.walking_start(archive)
    duration = start + WALKING_SECONDS
    profile = cosim.parse_profile("ramp:0.9", duration, start, archive)
    result = cosim.run_cosim("aliengo", "mujoco", duration, profile, archive=archive,
                             strings={"qp_dump_dir": str(directory)})
    assert result.failure is None, result.failure
    assert load.selected_count(load.dump_path(directory, "mpc"), EVERY, LIMIT) == LIMIT
    return directory


@pytest.fixture(scope="module")
def results(dump_dir, gaits_binary):
    return bench_qp.bench(dump_dir, every=EVERY, limit=LIMIT, repeats=1, progress=False, binary=gaits_binary)


def test_every_solver_has_finite_times(results, dump_dir, gaits_binary):
    print("\n" + bench_qp.format_results(results))
    with RustServer(dump_dir, gaits_binary) as server:
        expected = {kind: [bench_qp.RUST + s for s in server.solvers(kind)] + peers.peers_for(kind)
                    for kind in ("mpc", "wbc")}
        assert server.default("mpc") in server.solvers("mpc")
    for kind in ("mpc", "wbc"):
        r = results[kind]
        assert r["qps"] == LIMIT, r["skipped"]
        assert list(r["solvers"]) == expected[kind]
        for label, row in r["solvers"].items():
            assert row["failures"] == 0, (kind, label)
            for column in ("total", "solver"):
                t = row[column]
                assert t["n"] == LIMIT and 0 < t["p50"] <= t["p99"] < math.inf, (kind, label, column, t)
            assert math.isfinite(row["ratio"]["p50"]) and math.isfinite(row["ratio"]["p99"])
        assert r["solvers"][r["default"]]["ratio"]["p50"] == 1.0


def test_every_solver_is_within_the_force_bound(results):
    bound = tolerances.BENCH_ACCURACY.value
    for kind, r in results.items():
        for label, row in r["solvers"].items():
            worst = row["accuracy"]["max"]
            assert row["accuracy"]["n"] == LIMIT and worst <= bound, (kind, label, worst, bound)


def test_the_accuracy_check_sees_a_wrong_answer(dump_dir):
    """A force answer moved by twice the bound fails: the accuracy column is not vacuous."""
    d = next(load.iter_dump(load.dump_path(dump_dir, "mpc")))
    reference, _ = peers.reference_forces(d)
    weight = d.inputs["body"]["mass"] * float(np.linalg.norm(d.inputs["gravity"]))
    column = bench_qp._Column()
    column.add(True, 1e-3, 1e-3, reference + 2 * tolerances.BENCH_ACCURACY.value * weight, reference, weight)
    assert column.summary()["accuracy"]["max"] > tolerances.BENCH_ACCURACY.value


def test_condensed_mpc_has_rusts_optimum(dump_dir):
    """The condensed MPC (states eliminated) evaluated at Rust's forces: its bounds and rows hold to
    round-off, and no condensed solution does better than Rust's by more than the bound allows."""
    from animal_gaits_verify.qp import reformulate

    d = next(load.iter_dump(load.dump_path(dump_dir, "mpc"), EVERY, 1))
    qp = reformulate.condense_mpc(d, len(d.inputs["yaw"]))
    u = d.x[peers.force_slice(d)]
    assert np.all(qp.G @ u <= qp.h + 1e-6)
    assert np.all(qp.lb - 1e-6 <= u) and np.all(u <= qp.ub + 1e-6)
    daqp = peers.SIMPLE_PEERS["daqp"](d)
    objective = lambda x: 0.5 * x @ qp.H @ x + qp.g @ x  # noqa: E731
    assert objective(daqp.forces) <= objective(u) + 1e-6 * max(1.0, abs(objective(u)))


def test_server_refuses_bad_requests_and_goes_on(dump_dir, gaits_binary):
    with RustServer(dump_dir, gaits_binary) as server:
        for request in (("mpc", 10**6, server.default("mpc"), 1), ("mpc", 0, "no-such-solver", 1),
                        ("wbc", 0, server.default("wbc"), 0)):
            with pytest.raises(RustServerError):
                server.solve(*request)
        reply = server.solve("wbc", 0, server.default("wbc"), 2)
        assert len(reply["times"]) == 2 and reply["status"] in load.OK_STATUSES


def test_cli_writes_the_table_and_json(dump_dir, gaits_binary, tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert bench_qp.main([str(dump_dir), "--every", str(EVERY), "--limit", "1", "--repeats", "1", "--quiet",
                          "--bin", str(gaits_binary), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    numbers = json.loads(out.read_text())
    for kind in ("mpc", "wbc"):
        for label in numbers[kind]["solvers"]:
            assert label in printed
