"""Acceptance tests of the Rust dynamics against Pinocchio, MuJoCo and Drake (see conftest.py).

Groups:
  - engines agree with each other and with the URDF (no Rust needed): validates the references;
  - the definitions of J̇v and b in the project's convention, by finite differences;
  - gaits dynamics vs every engine (needs the binary; fails under CI if it is missing);
  - self-tests: deliberately wrong inputs must make the checks fail (the comparison is not vacuous).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from animal_gaits_verify import conventions as cv
from animal_gaits_verify import dynamics, tolerances
from animal_gaits_verify.engines import MujocoEngine

N_FINITE_DIFFERENCE_STATES = 10


def _failures(rows):
    return [f"{r.robot} {r.quantity} {r.label}: {r.error:.3e} > {r.tolerance:.0e} (worst state {r.worst_state})"
            for r in rows if not r.passed]


# ------------------------------------------------------------------ engines and URDF

def test_urdf_total_mass_same_in_all_engines(standin_run):
    run = standin_run
    rows = [r for r in run.rows if r.quantity == "total_mass" and r.reference == "urdf"]
    assert {r.candidate for r in rows} == set(dynamics.ENGINE_NAMES)
    assert not _failures(rows), _failures(rows)
    assert run.urdf.total_mass > 0


def test_engines_agree(standin_run):
    rows = [r for r in standin_run.rows if (r.candidate, r.reference) in dynamics.ENGINE_PAIRS]
    assert len(rows) == len(dynamics.ENGINE_PAIRS) * len(dynamics.QUANTITIES)
    assert not _failures(rows), "\n".join(_failures(rows))


def test_anchor_state_gravity_is_weight(standin_run):
    """State 0 (identity orientation, v = 0): g's base-z entry is +m|g| and b vanishes."""
    run = standin_run
    gravity = np.asarray(run.output["gravity"])
    for name, results in run.engine_results.items():
        g, b = results[0]["g"], results[0]["b"]
        np.testing.assert_allclose(g[cv.V_LIN], -run.engines[name].total_mass * gravity, rtol=1e-12, atol=1e-12)
        assert np.max(np.abs(b)) == 0.0 or np.max(np.abs(b)) < 1e-12


# ------------------------------------------------------------------ definitions, by finite differences

def _mujoco(run) -> MujocoEngine:
    return run.engines["mujoco"]


def test_jdot_v_is_derivative_of_foot_velocity(standin_run):
    """J̇v = d/dt (J(q(t)) v) along the project-convention motion with v held constant."""
    run, h = standin_run, tolerances.FINITE_DIFFERENCE_STEP
    engine = _mujoco(run)
    for state in run.states[1:1 + N_FINITE_DIFFERENCE_STATES]:
        q, v = np.asarray(state["q"]), np.asarray(state["v"])
        plus = dynamics.engine_results(engine, cv.integrate_constant_velocity(q, v, h), v)
        minus = dynamics.engine_results(engine, cv.integrate_constant_velocity(q, v, -h), v)
        fd = (plus["foot_jac"] @ v - minus["foot_jac"] @ v) / (2 * h)
        for name, eng in run.engines.items():
            jdot_v = dynamics.engine_results(eng, q, v)["foot_jdot_v"]
            err = tolerances.error(jdot_v, fd, tolerances.FINITE_DIFFERENCE)
            assert err < tolerances.FINITE_DIFFERENCE.value, f"{name}: J̇v vs finite difference {err:.2e}"


def test_b_satisfies_power_identity(standin_run):
    """vᵀ b = ½ vᵀ Ṁ v along the constant-v motion (kinetic energy balance; holds for the
    quasi-velocity omega_B too). Without the Ṫv term the Pinocchio b breaks it."""
    run, h = standin_run, tolerances.FINITE_DIFFERENCE_STEP
    engine = _mujoco(run)
    for state in run.states[1:1 + N_FINITE_DIFFERENCE_STATES]:
        q, v = np.asarray(state["q"]), np.asarray(state["v"])
        M_plus = dynamics.engine_results(engine, cv.integrate_constant_velocity(q, v, h), v)["M"]
        M_minus = dynamics.engine_results(engine, cv.integrate_constant_velocity(q, v, -h), v)["M"]
        half_vMdot_v = 0.5 * v @ ((M_plus - M_minus) / (2 * h)) @ v
        for name, eng in run.engines.items():
            vb = v @ dynamics.engine_results(eng, q, v)["b"]
            err = tolerances.error(vb, half_vMdot_v, tolerances.FINITE_DIFFERENCE)
            assert err < tolerances.FINITE_DIFFERENCE.value, f"{name}: vᵀb vs ½vᵀṀv {err:.2e}"


# ------------------------------------------------------------------ gaits dynamics vs engines

def test_rust_output_schema(rust_run):
    dynamics.check_schema(rust_run.output, len(rust_run.states))
    assert rust_run.output["robot"] == rust_run.robot


def test_rust_total_mass_matches_engines(rust_run):
    rows = [r for r in rust_run.rows if r.quantity == "total_mass" and r.candidate == "gaits"]
    assert len(rows) == len(dynamics.ENGINE_NAMES)
    assert not _failures(rows), _failures(rows)


@pytest.mark.parametrize("quantity", [q for q in dynamics.QUANTITIES])
def test_rust_matches_engines(rust_run, quantity):
    rows = [r for r in rust_run.rows if r.quantity == quantity and r.candidate == "gaits"]
    assert {r.reference for r in rows} == set(dynamics.ENGINE_NAMES)
    assert not _failures(rows), "\n".join(_failures(rows))


# ------------------------------------------------------------------ self-tests: the checks can fail

def _candidate_run(request, standin_run):
    """The Rust run if it is available, else the stand-in: the self-tests need no binary (a missing
    or failing binary is reported by the gaits tests themselves)."""
    try:
        return request.getfixturevalue("rust_run")
    except (pytest.skip.Exception, pytest.fail.Exception, RuntimeError, ValueError):
        return standin_run


def test_self_test_perturbed_mass_matrix_is_detected(request, standin_run):
    run = _candidate_run(request, standin_run)
    output = copy.deepcopy(run.output)
    worst = max(range(len(output["results"])), key=lambda k: np.max(np.abs(output["results"][k]["M"])))
    output["results"][worst]["M"][7][8] += tolerances.SELF_TEST_M_PERTURBATION   # FR thigh-calf coupling only
    perturbed = dynamics.output_results(output)
    for name in dynamics.ENGINE_NAMES:
        rows = dynamics.compare_quantities(run.robot, "perturbed", perturbed, name, run.engine_results[name],
                                           tolerances.RUST_VS_ENGINE)
        by_quantity = {r.quantity: r for r in rows}
        assert not by_quantity["M"].passed, f"a 1e-6 change of M went unnoticed against {name}"
        assert by_quantity["M"].worst_state == worst
        assert all(r.passed for q, r in by_quantity.items() if q != "M"), _failures(rows)


def test_self_test_missing_Tdot_correction_is_detected(request, standin_run):
    """Dropping Pinocchio's Ṫv correction (in b and in the foot acceleration) must fail the
    gaits-vs-Pinocchio check, and only for the velocity terms."""
    run = _candidate_run(request, standin_run)
    engine = run.engines["pinocchio"]
    uncorrected = [dynamics.engine_results(engine, s["q"], s["v"], correct_bias=False) for s in run.states]
    rows = dynamics.compare_quantities(run.robot, "gaits", dynamics.output_results(run.output),
                                       "pinocchio-uncorrected", uncorrected, tolerances.RUST_VS_ENGINE)
    by_quantity = {r.quantity: r for r in rows}
    assert by_quantity["b"].error > 1e-2, by_quantity["b"]
    assert by_quantity["foot_jdot_v"].error > 1e-2, by_quantity["foot_jdot_v"]
    assert all(r.passed for q, r in by_quantity.items() if q not in ("b", "foot_jdot_v")), _failures(rows)


def test_self_test_wrong_joint_order_is_rejected(standin_run):
    output = copy.deepcopy(standin_run.output)
    output["joint_names"] = sorted(output["joint_names"])      # Pinocchio's FL, FR, RL, RR order
    with pytest.raises(ValueError, match="joint_names"):
        dynamics.check_schema(output, len(standin_run.states))


# ------------------------------------------------------------------ small unit tests of conventions

def test_velocity_maps_preserve_world_velocity():
    """For a rotation R, each T maps (pdot_W, omega_B) to the engine's own frames."""
    rng = np.random.default_rng(0)
    quat = rng.normal(size=4)
    R = cv.quaternion_wxyz_to_rotation(quat)
    layout = cv.CoordinateLayout("x", 19, 18, 0, 3, "wxyz", 0, 3, tuple(range(7, 19)), tuple(range(6, 18)))
    v = rng.normal(size=18)
    np.testing.assert_allclose(cv.T_mujoco(R, layout) @ v, v)
    vd = cv.T_drake(R, layout) @ v
    np.testing.assert_allclose(vd[3:6], R @ v[3:6])          # Drake's angular block (here at 3) is omega_W
    vp = cv.T_pinocchio(R, layout) @ v
    np.testing.assert_allclose(R @ vp[0:3], v[0:3])          # Pinocchio's linear part is in body axes
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
