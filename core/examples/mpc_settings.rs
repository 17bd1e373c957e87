//! Experiment: MPC solve time of the Riccati and Clarabel paths, and of Clarabel under other
//! settings, on a trot contact schedule.
use animal_gaits::mpc::{Mpc, MpcInputs, MpcSolver, HORIZON};
use animal_gaits::qp::SolverSettings;

#[path = "../tests/support/mpc_inputs.rs"]
mod mpc_inputs;
use mpc_inputs::{standing_inputs, trot_contact};

fn main() {
    let standing = standing_inputs();
    let mut x0 = standing.x0;
    x0[9] = 0.4;
    let mut x_ref = [x0; HORIZON];
    for (k, x) in x_ref.iter_mut().enumerate() {
        x[3] = 0.5 * (k + 1) as f64 / 30.0;
        x[9] = 0.5;
    }
    let inputs = MpcInputs {
        x0,
        x_ref,
        contact: trot_contact(0),
        ..standing
    };
    // The two solvers of the controller on the same QP: iterations, p50 over 40 solves, and
    // how far apart their forces are.
    let mut riccati = Mpc::with_solver(&inputs, MpcSolver::Riccati);
    let mut clarabel = Mpc::with_solver(&inputs, MpcSolver::Clarabel);
    for (name, mpc) in [("riccati", &mut riccati), ("clarabel", &mut clarabel)] {
        let mut times: Vec<f64> = (0..40)
            .map(|_| mpc.solve(0.0, &inputs).solve_time * 1e3)
            .collect();
        times.sort_by(|a, b| a.partial_cmp(b).unwrap());
        println!(
            "{name:9} {:?} iters {} p50 {:.3} ms objective {:.9}",
            mpc.last.status, mpc.last.iterations, times[20], mpc.last.objective
        );
    }
    let (d, _) = riccati.plan.max_difference(&clarabel.plan);
    println!("max force difference {d:.3e} N");
    // Clarabel under other settings.
    for (name, tol, refine) in [
        ("default 1e-7 refine", 1e-7, true),
        ("1e-7 no refine", 1e-7, false),
        ("1e-6 refine", 1e-6, true),
        ("1e-6 no refine", 1e-6, false),
        ("1e-5 no refine", 1e-5, false),
    ] {
        let s = SolverSettings {
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            max_iter: 50,
            iterative_refinement: refine,
        };
        let mut mpc = Mpc::with_settings(&inputs, s);
        let mut times = Vec::new();
        let mut it = 0;
        for _ in 0..40 {
            let r = mpc.solve(0.0, &inputs);
            times.push(r.solve_time * 1e3);
            it = r.iterations;
        }
        times.sort_by(|a, b| a.partial_cmp(b).unwrap());
        println!(
            "{name:24} iters {it:3} p50 {:.3} ms min {:.3} ms fz0 {:.1}",
            times[20], times[0], mpc.plan.forces[0][2]
        );
    }
}
