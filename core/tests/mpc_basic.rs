//! MPC sanity on hand-checkable cases: a standing robot carries its weight, a schedule with no
//! stance foot and an infeasible force bound are reported and fall back. Each on both solvers.

const SOLVERS: [MpcSolver; 2] = [MpcSolver::Riccati, MpcSolver::Clarabel];

use animal_gaits::mpc::{Mpc, MpcInputs, MpcSolver, HORIZON};
use animal_gaits::qp::{QpStatus, SolveSummary};

#[path = "support/mpc_inputs.rs"]
mod mpc_inputs;
use mpc_inputs::standing_inputs;

#[test]
fn standing_robot_carries_its_weight() {
    for solver in SOLVERS {
        standing_robot_carries_its_weight_on(solver);
    }
}

fn standing_robot_carries_its_weight_on(solver: MpcSolver) {
    let inputs = standing_inputs();
    let mut mpc = Mpc::with_solver(&inputs, solver);
    let s = mpc.solve(0.0, &inputs);
    assert_eq!(s.status, QpStatus::Solved, "{solver:?}: {s:?}");
    let f = mpc.plan.force_at(0.0);
    let fz: f64 = (0..4).map(|i| f[3 * i + 2]).sum();
    let weight = inputs.body.mass * 9.81;
    assert!(
        (fz - weight).abs() < 0.02 * weight,
        "sum fz {fz} vs weight {weight}"
    );
    for i in 0..4 {
        assert!(
            (f[3 * i + 2] - weight / 4.0).abs() < 0.05 * weight,
            "foot {i}: {}",
            f[3 * i + 2]
        );
    }
    // Solving again with the same data reuses the solver and gives the same answer.
    let again = mpc.solve(0.0, &inputs);
    assert_eq!(again.status, QpStatus::Solved);
    let f2 = mpc.plan.force_at(0.0);
    assert!(
        f.iter()
            .zip(&f2)
            .all(|(a, b)| (a - b).abs() < 1e-4 * weight),
        "{f:?} vs {f2:?}"
    );
    eprintln!(
        "standing MPC ({solver:?}): {} iterations, {:.3} ms",
        s.iterations,
        1e3 * s.solve_time
    );
}

#[test]
fn no_stance_foot_is_rejected_and_the_plan_is_kept() {
    for solver in SOLVERS {
        no_stance_foot_is_rejected_and_the_plan_is_kept_on(solver);
    }
}

/// Solve the standing MPC, then `failing(standing inputs)` one step later, and check that the
/// first solve's plan stays in force. Returns the MPC and the second solve's summary.
fn fail_after_standing(
    solver: MpcSolver,
    failing: impl FnOnce(MpcInputs) -> MpcInputs,
) -> (Mpc, SolveSummary) {
    let inputs = standing_inputs();
    let mut mpc = Mpc::with_solver(&inputs, solver);
    mpc.solve(0.0, &inputs);
    let before = mpc.plan.clone();
    let s = mpc.solve(1.0 / 30.0, &failing(inputs));
    assert_eq!(
        mpc.plan, before,
        "{solver:?}: the previous plan stays in force"
    );
    (mpc, s)
}

fn no_stance_foot_is_rejected_and_the_plan_is_kept_on(solver: MpcSolver) {
    let (mpc, s) = fail_after_standing(solver, |inputs| MpcInputs {
        contact: [[false; 4]; HORIZON],
        ..inputs
    });
    assert_eq!(s.status, QpStatus::Rejected);
    assert!(mpc.plan.force_at(0.1).iter().all(|v| v.is_finite()));
    assert_eq!(mpc.failures, 1);
}

#[test]
fn infeasible_force_bound_is_reported_and_the_plan_is_kept() {
    for solver in SOLVERS {
        infeasible_force_bound_is_reported_and_the_plan_is_kept_on(solver);
    }
}

fn infeasible_force_bound_is_reported_and_the_plan_is_kept_on(solver: MpcSolver) {
    let (mpc, s) = fail_after_standing(solver, |inputs| MpcInputs {
        force_min: 700.0,
        force_max: 650.0,
        ..inputs
    });
    assert!(!s.status.is_ok(), "{solver:?}: {s:?}");
    assert!(mpc.plan.force_at(0.05).iter().all(|v| v.is_finite()));
}
