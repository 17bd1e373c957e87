//! The WBC's active-set path as it runs every tick:
//! 1. the dense QP written in place equals, bit for bit, the sparse standard form (what dumps
//!    and Clarabel see) loaded into a dense one;
//! 2. a warm start (from the previous tick's active set, a wrong one, or a random guess) gives
//!    the cold start's optimum, on consecutive trot ticks, on real WBC QPs and on random QPs;
//! 3. a warm solve allocates nothing.

use animal_gaits::qp::active_set::{ActiveSetSolution, ActiveSetSolver, ActiveSetStatus};
use animal_gaits::wbc::qp::WbcDenseQp;
use animal_gaits::wbc::Wbc;

#[path = "support/counting_allocator.rs"]
mod counting_allocator;

#[path = "support/random_qp.rs"]
mod random_qp;
use random_qp::{random_qp, Family, Rng, ME, MI, N};

#[path = "support/real_wbc_qp.rs"]
mod real_wbc_qp;
use real_wbc_qp::{real_wbc_cases, wbc_trot_sequence};

/// Every entry of `a` and `b` has the same bits.
fn assert_bit_identical(a: &WbcDenseQp, b: &WbcDenseQp, what: &str) {
    let parts = [
        (a.p.as_slice(), b.p.as_slice(), "P"),
        (a.q.as_slice(), b.q.as_slice(), "q"),
        (a.a_eq.as_slice(), b.a_eq.as_slice(), "A_eq"),
        (a.b_eq.as_slice(), b.b_eq.as_slice(), "b_eq"),
        (a.a_in.as_slice(), b.a_in.as_slice(), "A_in"),
        (a.b_in.as_slice(), b.b_in.as_slice(), "b_in"),
    ];
    for (x, y, name) in parts {
        for (k, (u, v)) in x.iter().zip(y).enumerate() {
            assert_eq!(
                u.to_bits(),
                v.to_bits(),
                "{what}: {name}[{k}] {u:e} vs {v:e}"
            );
        }
    }
}

/// The standard form of the WBC's last solve, densified.
fn densified_standard_form(wbc: &Wbc) -> Box<WbcDenseQp> {
    let qp = wbc.qp();
    let (p, a) = qp.matrices();
    let mut dense = Box::new(WbcDenseQp::zeros());
    dense.set_from_csc(p, &qp.q, a, &qp.b);
    dense
}

/// Same optimum: x within `1e-8 |x|∞`, the objective within 1e-9 relative, both KKT-clean.
fn assert_same_optimum(
    qp: &WbcDenseQp,
    warm: &ActiveSetSolution<N, ME, MI>,
    cold: &ActiveSetSolution<N, ME, MI>,
    what: &str,
) -> f64 {
    assert_eq!(warm.status, cold.status, "{what}");
    if cold.status != ActiveSetStatus::Solved {
        return 0.0;
    }
    let scale = cold.x.amax().max(1.0);
    let dx = (warm.x - cold.x).amax() / scale;
    assert!(dx < 1e-8, "{what}: |dx|/|x| = {dx:e}");
    let dobj = (warm.objective - cold.objective).abs() / cold.objective.abs().max(1.0);
    assert!(dobj < 1e-9, "{what}: objective {dobj:e}");
    let kkt = qp.kkt_residuals(&warm.x, &warm.z_eq, &warm.z_in).max() / scale;
    assert!(kkt < 1e-8, "{what}: KKT/|x| {kkt:e}");
    dx
}

#[test]
fn dense_form_written_in_place_is_the_standard_form() {
    for (case, (_, wbc)) in real_wbc_cases(20).into_iter().enumerate() {
        assert_bit_identical(
            wbc.dense_qp(),
            &densified_standard_form(&wbc),
            &format!("case {case}"),
        );
    }
    let ticks = wbc_trot_sequence(60);
    let mut wbc = Wbc::new(&ticks[0].inputs, &ticks[0].dynamics);
    for (k, tick) in ticks.iter().enumerate() {
        assert!(
            wbc.solve(&tick.inputs, &tick.dynamics).status.is_ok(),
            "tick {k}"
        );
        wbc.assemble_standard_form(&tick.inputs, &tick.dynamics);
        assert_bit_identical(
            wbc.dense_qp(),
            &densified_standard_form(&wbc),
            &format!("tick {k}"),
        );
    }
}

#[test]
fn warm_start_on_a_trot_gives_the_cold_optimum() {
    let ticks = wbc_trot_sequence(240);
    let mut warm = Box::new(Wbc::new(&ticks[0].inputs, &ticks[0].dynamics));
    let mut cold = warm.clone();
    cold.warm_start = false;
    let (mut warm_steps, mut cold_steps, mut warm_started, mut worst) = (0, 0, 0, 0.0f64);
    let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::default());
    for (k, tick) in ticks.iter().enumerate() {
        let guess_len = warm.warm_start_rows().len();
        let w = warm.solve(&tick.inputs, &tick.dynamics);
        let c = cold.solve(&tick.inputs, &tick.dynamics);
        assert!(
            w.status.is_ok() && c.status.is_ok(),
            "tick {k}: {w:?} {c:?}"
        );
        warm_started += usize::from(guess_len > 0);
        warm_steps += w.iterations;
        cold_steps += c.iterations;
        // The same QP, solved cold by a separate solver, against the warm path's solution.
        let qp = warm.dense_qp();
        assert_bit_identical(qp, cold.dense_qp(), &format!("tick {k}"));
        let reference = solver.solve(qp).clone();
        let x = nalgebra::SVector::<f64, N>::from_column_slice(&warm.qp().x);
        let scale = reference.x.amax().max(1.0);
        let dx = (x - reference.x).amax() / scale;
        assert!(dx < 1e-8, "tick {k}: |dx|/|x| = {dx:e}");
        assert!((warm.torques.iter().zip(&cold.torques)).all(|(a, b)| (a - b).abs() < 1e-6));
        worst = worst.max(dx);
    }
    eprintln!(
        "trot: {warm_started} of {} ticks warm-started, active-set steps {warm_steps} warm vs \
         {cold_steps} cold, worst |dx|/|x| {worst:.1e}",
        ticks.len()
    );
    assert!(warm_started >= ticks.len() - 1);
}

#[test]
fn warm_start_from_wrong_and_random_guesses_gives_the_cold_optimum() {
    let mut rng = Rng(0x3A7E);
    let mut cold = Box::new(ActiveSetSolver::<N, ME, MI>::default());
    let mut warm = Box::new(ActiveSetSolver::<N, ME, MI>::default());
    let random_guess = |rng: &mut Rng, len: usize| -> Vec<usize> {
        // Rows repeat and some are out of range: both are to be ignored.
        (0..len)
            .map(|_| (rng.uniform() * (MI + 3) as f64) as usize)
            .collect()
    };
    // Real WBC QPs, each warm-started from the previous case's active set (another contact
    // pattern: a wrong guess) and from random rows.
    let cases = real_wbc_cases(40);
    let mut previous: Vec<usize> = Vec::new();
    let mut worst = 0.0f64;
    for (case, (contact, wbc)) in cases.iter().enumerate() {
        let qp = densified_standard_form(wbc);
        let c = cold.solve(&qp).clone();
        for guess in [
            previous.clone(),
            random_guess(&mut rng, 12),
            (0..MI).collect(),
        ] {
            let w = warm.solve_warm(&qp, &guess).clone();
            let what = format!("WBC case {case} {contact:?}, guess {guess:?}");
            worst = worst.max(assert_same_optimum(&qp, &w, &c, &what));
        }
        previous = c.active_inequalities().to_vec();
    }
    // Random QPs of the WBC's size, guessed from their own optimum, a perturbed one and random.
    let families = [
        Family::WellConditioned,
        Family::WbcScaled,
        Family::Degenerate,
    ];
    for k in 0..90 {
        let qp = random_qp(&mut rng, families[k % 3]);
        let c = cold.solve(&qp).clone();
        let mut perturbed = c.active_inequalities().to_vec();
        perturbed.truncate(perturbed.len() / 2);
        perturbed.extend(random_guess(&mut rng, 6));
        for guess in [
            c.active_inequalities().to_vec(),
            perturbed,
            random_guess(&mut rng, 25),
        ] {
            let w = warm.solve_warm(&qp, &guess).clone();
            let what = format!("random QP {k} ({:?}), guess {guess:?}", families[k % 3]);
            worst = worst.max(assert_same_optimum(&qp, &w, &c, &what));
        }
        // The right guess: no step beyond adding the guessed rows.
        let w = warm.solve_warm(&qp, c.active_inequalities());
        assert!(
            w.iterations as usize <= ME + c.num_active,
            "random QP {k}: {} steps for {} active rows",
            w.iterations,
            c.num_active
        );
    }
    eprintln!("warm vs cold: worst |dx|/|x| {worst:.1e}");
}

#[test]
fn warm_solve_does_not_allocate() {
    let ticks = wbc_trot_sequence(40);
    let mut wbc = Box::new(Wbc::new(&ticks[0].inputs, &ticks[0].dynamics));
    wbc.solve(&ticks[0].inputs, &ticks[0].dynamics);
    assert!(!wbc.warm_start_rows().is_empty() || wbc.last.status.is_ok());
    let before = counting_allocator::allocations();
    for tick in &ticks[1..] {
        std::hint::black_box(wbc.solve(&tick.inputs, &tick.dynamics));
    }
    let n = counting_allocator::allocations() - before;
    assert_eq!(n, 0, "Wbc::solve allocated {n} times");
}

#[test]
fn cost_built_by_blocks_is_the_sum_of_the_full_tasks() {
    use animal_gaits::wbc::qp::{build_cost, build_cost_from_full_tasks};
    use animal_gaits::wbc::tasks::Cost;
    let (mut blocks, mut full) = (Cost::default(), Cost::default());
    let ticks = wbc_trot_sequence(60);
    for (k, tick) in ticks.iter().enumerate() {
        build_cost(&tick.inputs, &tick.dynamics, &mut blocks);
        build_cost_from_full_tasks(&tick.inputs, &tick.dynamics, &mut full);
        for (i, (a, b)) in blocks.p.iter().zip(full.p.iter()).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "tick {k}: P[{i}] {a:e} vs {b:e}");
        }
        for (i, (a, b)) in blocks.q.iter().zip(full.q.iter()).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "tick {k}: q[{i}] {a:e} vs {b:e}");
        }
    }
}
