//! The two Riccati MPC solvers (the interior point and the dual active set) against Clarabel on the
//! same QPs, including cases where each kind of inequality is active, and its multipliers against the standard form's KKT
//! conditions. (The independent checks, OSQP and CasADi on the dumped QPs, are `gaits-verify qp`
//! in `make test`; this is the fast in-crate guard.)

use animal_gaits::mpc::{Mpc, MpcInputs, MpcSolver, HORIZON};
use clarabel::algebra::CscMatrix;

#[path = "support/mpc_inputs.rs"]
mod mpc_inputs;
use mpc_inputs::{standing_inputs, trot_contact, HEIGHT, MASS};

fn trot_inputs(phase: usize) -> MpcInputs {
    let dt = 1.0 / 30.0;
    let mut x0 = standing_inputs().x0;
    x0[0] = 0.02;
    x0[1] = -0.03;
    x0[9] = 0.4;
    x0[8] = 0.1;
    let x_ref: [[f64; 12]; HORIZON] = std::array::from_fn(|k| {
        let t = (k + 1) as f64 * dt;
        let mut x = x0;
        x[0] = 0.0;
        x[1] = 0.0;
        x[2] = 0.3 * t;
        x[3] = 0.5 * t;
        x[8] = 0.3;
        x[9] = 0.5;
        x
    });
    let foot_from_com = std::array::from_fn(|k| {
        let d = 0.01 * k as f64;
        [
            [0.24 - d, -0.14, -HEIGHT],
            [0.25 - d, 0.15, -HEIGHT],
            [-0.23 - d, -0.13, -HEIGHT],
            [-0.24 - d, 0.14, -HEIGHT],
        ]
    });
    let mut inputs = MpcInputs {
        dt,
        x0,
        x_ref,
        contact: trot_contact(phase),
        foot_from_com,
        yaw: std::array::from_fn(|k| 0.3 * k as f64 * dt),
        // An estimated disturbance in every component, so that both formulations carry it.
        disturbance: [0.2, -0.1, -1.5, 0.4, -0.3, 0.1],
        ..standing_inputs()
    };
    inputs.body.inertia_body[0][1] = 0.001;
    inputs.body.inertia_body[1][0] = 0.001;
    inputs
}

/// y = A x for a CSC matrix.
fn mul(a: &CscMatrix<f64>, x: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
    for (c, xc) in x.iter().enumerate().take(a.n) {
        for k in a.colptr[c]..a.colptr[c + 1] {
            y[a.rowval[k]] += a.nzval[k] * xc;
        }
    }
}

/// y = Aᵀ z.
fn tr_mul(a: &CscMatrix<f64>, z: &[f64], y: &mut [f64]) {
    for (c, out) in y.iter_mut().enumerate().take(a.n) {
        *out = (a.colptr[c]..a.colptr[c + 1])
            .map(|k| a.nzval[k] * z[a.rowval[k]])
            .sum();
    }
}

/// Max |Px + q + Aᵀz| relative to max(1, |q|, |Px|), the primal violation and the gap sᵀz of
/// the solver's (x, z) on the assembled standard form.
fn kkt(mpc: &Mpc) -> (f64, f64, f64) {
    let qp = mpc.qp();
    let (p, a) = qp.matrices();
    let n = qp.n();
    let m = qp.m();
    let mut px = vec![0.0; n];
    // P is stored as its upper triangle; here it is diagonal.
    mul(p, &qp.x, &mut px);
    let mut atz = vec![0.0; n];
    tr_mul(a, &qp.z, &mut atz);
    let scale = px.iter().chain(&qp.q).fold(1.0f64, |s, v| s.max(v.abs()));
    let dual = (0..n)
        .map(|i| (px[i] + qp.q[i] + atz[i]).abs())
        .fold(0.0, f64::max)
        / scale;
    let mut ax = vec![0.0; m];
    mul(a, &qp.x, &mut ax);
    let mut primal: f64 = 0.0;
    let mut gap = 0.0;
    for (r, axr) in ax.iter().enumerate() {
        let s = qp.b[r] - axr;
        if r < qp.m_eq {
            primal = primal.max(s.abs());
        } else {
            primal = primal.max(-s);
            assert!(qp.z[r] >= 0.0, "row {r}: z = {} < 0", qp.z[r]);
            gap += s.max(0.0) * qp.z[r];
        }
    }
    (dual, primal, gap)
}

fn compare(name: &str, inputs: &MpcInputs) {
    for solver in [MpcSolver::Riccati, MpcSolver::ActiveSet] {
        compare_solver(&format!("{name}, {}", solver.name()), inputs, solver);
    }
}

fn compare_solver(name: &str, inputs: &MpcInputs, solver: MpcSolver) {
    let mut fast = Mpc::with_solver(inputs, solver);
    let mut reference = Mpc::with_solver(inputs, MpcSolver::Clarabel);
    let a = fast.solve(0.0, inputs);
    let b = reference.solve(0.0, inputs);
    assert!(a.status.is_ok(), "{name}: {a:?}");
    assert!(b.status.is_ok(), "{name}: Clarabel {b:?}");
    let weight = MASS * 9.81;
    let (df, dx) = fast.plan.max_difference(&reference.plan);
    let dj = (a.objective - b.objective).abs() / a.objective.abs().max(1.0);
    fast.assemble_standard_form(inputs);
    let (dual, primal, gap) = kkt(&fast);
    eprintln!(
        "{name}: {} it (active-set fallbacks, rows: {:?}), Clarabel {} it; max |Δf| {:.2e} m|g|, \
         |Δx| {dx:.2e}, ΔJ {dj:.2e}; KKT dual {dual:.2e}, primal {primal:.2e}, gap {gap:.2e}",
        a.iterations,
        fast.active_set_stats(),
        b.iterations,
        df / weight
    );
    // Forces: 10x tighter than the verification's 1e-4 m|g|. States (rad, m, rad/s, m/s): the
    // cost is flat enough along some directions (objective equal to 1e-11) that two solvers
    // stopping at gap 1e-10 |J| differ by up to 1e-4 there (measured, tilt case).
    assert!(df < 1e-5 * weight, "{name}: forces differ by {df} N");
    assert!(dx < 1e-3, "{name}: states differ by {dx}");
    assert!(
        dj < 1e-8,
        "{name}: objectives {} vs {}",
        a.objective,
        b.objective
    );
    assert!(dual < 1e-7, "{name}: dual residual {dual}");
    assert!(primal < 1e-7, "{name}: primal residual {primal}");
    assert!(gap < 1e-7 * a.objective.abs().max(1.0), "{name}: gap {gap}");
}

#[test]
fn riccati_matches_clarabel_on_trot_phases() {
    for phase in [0, 3, 7] {
        compare(&format!("trot phase {phase}"), &trot_inputs(phase));
    }
}

#[test]
fn riccati_matches_clarabel_with_active_friction_force_and_tilt_rows() {
    // Sideways acceleration on a slippery floor: friction pyramid rows active.
    let mut slippery = trot_inputs(2);
    slippery.friction_coefficient = 0.05;
    for x in slippery.x_ref.iter_mut() {
        x[10] = 1.0;
    }
    compare("friction active", &slippery);
    // A low force ceiling: f_z <= f_max rows active on the two stance feet.
    let mut weak = trot_inputs(5);
    weak.force_max = 135.0;
    compare("force bound active", &weak);
    // A reference roll and pitch beyond the ±30° limit: the tilt rows are active.
    let mut tilted = trot_inputs(1);
    for x in tilted.x_ref.iter_mut() {
        x[0] = 0.8;
        x[1] = -0.7;
    }
    compare("tilt limit active", &tilted);
    // All feet in stance, with a minimum force.
    let mut stand = trot_inputs(0);
    stand.contact = [[true; 4]; HORIZON];
    stand.force_min = 10.0;
    compare("four feet, f_min 10 N", &stand);
}
