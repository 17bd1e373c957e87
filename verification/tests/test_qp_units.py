"""Unit tests of the QP verification pieces on a toy QP with a known solution (no Rust dumps needed)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from animal_gaits_verify import tolerances
from animal_gaits_verify.qp import kkt, load, osqp_check
from animal_gaits_verify.qp.casadi_common import plugin_options
from animal_gaits_verify.qp.report import Measurement, aggregate, format_table
from animal_gaits_verify.qp.verify import objective_error


def toy_qp(x=None, z=None) -> load.QpDump:
    """min ½(x1² + x2²) − x1 − x2  s.t.  x1 + x2 = 1 (eq), x1 ≤ 0.25 (ineq).
    Optimum x = (0.25, 0.75); Px + q + Aᵀz = 0 gives z_eq = 0.25, z_in = 0.5 (active, ≥ 0)."""
    P = sp.csc_matrix(np.eye(2))
    A = sp.csc_matrix(np.array([[1.0, 1.0], [1.0, 0.0]]))
    return load.QpDump(
        kind="wbc", id="toy", time=0.0, robot="toy", inputs={}, n=2, m_eq=1, m_ineq=1,
        P_upper=sp.triu(P).tocsc(), q=np.array([-1.0, -1.0]), A=A, b=np.array([1.0, 0.25]), status="Solved",
        x=np.array([0.25, 0.75]) if x is None else np.asarray(x, float),
        z=np.array([0.25, 0.5]) if z is None else np.asarray(z, float),
        objective=0.0, iterations=1, solve_time=0.0)


def test_kkt_of_the_exact_solution_is_zero():
    r = kkt.residuals(toy_qp())
    assert r.primal == 0 and r.dual < 1e-15 and r.complementarity == 0 and r.dual_sign == 0


def test_kkt_detects_each_violation():
    assert kkt.residuals(toy_qp(x=[0.3, 0.7])).primal > 0.04       # x1 ≤ 0.25 violated
    assert kkt.residuals(toy_qp(x=[0.25, 0.8])).primal > 0.04      # equality violated
    assert kkt.residuals(toy_qp(z=[0.25, 0.6])).dual > 0.05        # stationarity
    assert kkt.residuals(toy_qp(z=[0.75, -0.5])).dual_sign > 0.4    # stationary, but z_in < 0
    # Inactive constraint with a positive multiplier: complementarity.
    d = toy_qp(x=[0.0, 1.0], z=[0.0, 1.0])
    d.b = np.array([1.0, 0.5])
    assert kkt.residuals(d).complementarity == pytest.approx(0.5)


def test_osqp_solves_the_toy_qp_to_its_tolerance():
    d = toy_qp()
    res = osqp_check.solve(d)
    assert res.solved
    np.testing.assert_allclose(res.x, [0.25, 0.75], atol=1e-8)
    np.testing.assert_allclose(res.y, [0.25, 0.5], atol=1e-7)   # same sign convention as Clarabel's z
    assert res.objective == pytest.approx(d.standard_objective([0.25, 0.75]))


def test_full_p_from_its_upper_triangle():
    d = toy_qp()
    d.P_upper = sp.csc_matrix(np.array([[2.0, 1.0], [0.0, 3.0]]))
    np.testing.assert_array_equal(d.P.toarray(), [[2.0, 1.0], [1.0, 3.0]])


def test_objective_error_is_relative_with_a_floor_of_one():
    assert objective_error(1e6 + 1.0, 1e6) == pytest.approx(1e-6, rel=1e-6)
    assert objective_error(1e-3, 0.0) == pytest.approx(1e-3)          # near zero: absolute
    assert objective_error(float("nan"), 1.0) == float("inf")


def test_clarabel_is_refused_as_a_reference():
    with pytest.raises(ValueError, match="not an independent check"):
        plugin_options("clarabel")


def test_every_qp_tolerance_is_justified():
    for name, tol in tolerances.QP_TOLERANCES.items():
        assert len(tol.why) > 40, name
        assert tol.value >= 0 and tol.kind in ("relative", "absolute"), name


def test_report_aggregation_counts_and_worst():
    ms = [Measurement("kkt-dual", "mpc", f"q{i}", e, 1e-6, "rel") for i, e in enumerate([1e-9, 5e-7, 2e-6])]
    (row,) = aggregate(ms)
    assert (row.count, row.passed, row.worst_id, row.max_error) == (3, 2, "q2", 2e-6)
    assert not row.ok and row.failed_ids == ["q2"]
    assert "FAIL" in format_table([row])
    (row,) = aggregate([Measurement("osqp-status", "mpc", "a", float("nan"), 0.0, "flag")])
    assert row.passed == 0 and row.worst_id == "a"
