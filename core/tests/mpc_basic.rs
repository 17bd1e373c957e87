//! MPC sanity on hand-checkable cases: a standing robot carries its weight, a schedule with no
//! stance foot and an infeasible force bound are reported and fall back. Each on both solvers.

const SOLVERS: [MpcSolver; 2] = [MpcSolver::Riccati, MpcSolver::Clarabel];

use animal_gaits::mpc::model::RigidBody;
use animal_gaits::mpc::{Mpc, MpcInputs, MpcSolver, HORIZON};
use animal_gaits::params;
use animal_gaits::qp::QpStatus;

fn standing_inputs() -> MpcInputs {
    let m = 24.937;
    let h = 0.40;
    let feet = [
        [0.24, -0.14, -h],
        [0.24, 0.14, -h],
        [-0.24, -0.14, -h],
        [-0.24, 0.14, -h],
    ];
    let mut x0 = [0.0; 12];
    x0[5] = h;
    MpcInputs {
        dt: 1.0 / 30.0,
        x0,
        x_ref: [x0; HORIZON],
        contact: [[true; 4]; HORIZON],
        foot_from_com: [feet; HORIZON],
        yaw: [0.0; HORIZON],
        body: RigidBody {
            mass: m,
            inertia_body: [[0.1, 0.0, 0.0], [0.0, 0.35, 0.0], [0.0, 0.0, 0.4]],
        },
        gravity: [0.0, 0.0, -9.81],
        state_weights: params::MPC_STATE_WEIGHTS,
        force_weight: params::MPC_FORCE_WEIGHT,
        friction_coefficient: 0.6,
        force_min: 0.0,
        force_max: 650.0,
        roll_pitch_limit: params::MPC_ROLL_PITCH_LIMIT,
    }
}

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

fn no_stance_foot_is_rejected_and_the_plan_is_kept_on(solver: MpcSolver) {
    let inputs = standing_inputs();
    let mut mpc = Mpc::with_solver(&inputs, solver);
    mpc.solve(0.0, &inputs);
    let before = mpc.plan.clone();
    let flying = MpcInputs {
        contact: [[false; 4]; HORIZON],
        ..inputs.clone()
    };
    let s = mpc.solve(1.0 / 30.0, &flying);
    assert_eq!(s.status, QpStatus::Rejected);
    assert_eq!(mpc.plan, before, "the previous plan stays in force");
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
    let inputs = standing_inputs();
    let mut mpc = Mpc::with_solver(&inputs, solver);
    mpc.solve(0.0, &inputs);
    let before = mpc.plan.clone();
    let bad = MpcInputs {
        force_min: 700.0,
        force_max: 650.0,
        ..inputs
    };
    let s = mpc.solve(1.0 / 30.0, &bad);
    assert!(!s.status.is_ok(), "{solver:?}: {s:?}");
    assert_eq!(mpc.plan, before);
    assert!(mpc.plan.force_at(0.05).iter().all(|v| v.is_finite()));
}
