//! The dense dual active-set solver (`animal_gaits::qp::active_set`):
//! 1. tiny QPs with closed-form solutions;
//! 2. random strictly convex QPs of the WBC size (30 variables, 6 equalities, 48 inequalities)
//!    against Clarabel at tight tolerances, plus degenerate variants and real WBC QPs;
//! 3. infeasible and ill-posed problems;
//! 4. no heap allocation during `solve` (a per-thread counting global allocator, so tests
//!    running in parallel do not disturb the count).

use animal_gaits::qp::active_set::{
    ActiveSetSettings, ActiveSetSolution, ActiveSetSolver, ActiveSetStatus, DenseQp,
};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{SMatrix, SVector};

// ---------------------------------------------------------------------------------------------
// Allocation counting (per thread): tests/support/counting_allocator.rs.

#[path = "support/counting_allocator.rs"]
mod counting_allocator;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = counting_allocator::allocations();
    f();
    counting_allocator::allocations() - before
}

// ---------------------------------------------------------------------------------------------
// Random problems: tests/support/random_qp.rs.

#[path = "support/random_qp.rs"]
mod random_qp;
use random_qp::{random_qp, Family, Rng, WbcQp, ME, MI, N};

#[path = "support/real_wbc_qp.rs"]
mod real_wbc_qp;
use real_wbc_qp::real_wbc_cases;

// ---------------------------------------------------------------------------------------------
// Clarabel reference.

struct Reference {
    status: SolverStatus,
    x: Vec<f64>,
    z: Vec<f64>,
    objective: f64,
}

/// Clarabel found `case` infeasible (primal infeasible, or almost).
fn assert_clarabel_infeasible(status: &SolverStatus, case: impl std::fmt::Display) {
    assert!(
        matches!(
            status,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible
        ),
        "case {case}: Clarabel {status:?}"
    );
}

fn clarabel_csc<const R: usize, const C: usize>(
    m: &SMatrix<f64, R, C>,
    upper_only: bool,
) -> CscMatrix<f64> {
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for c in 0..C {
        for r in 0..R {
            if (!upper_only || r <= c) && m[(r, c)] != 0.0 {
                rowval.push(r);
                nzval.push(m[(r, c)]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(R, C, colptr, rowval, nzval)
}

fn clarabel_solve_csc(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    m_eq: usize,
) -> Reference {
    let m = b.len();
    let cones = [
        SupportedConeT::ZeroConeT(m_eq),
        SupportedConeT::NonnegativeConeT(m - m_eq),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-13)
        .tol_gap_rel(1e-13)
        .tol_feas(1e-13)
        .tol_ktratio(1e-11)
        .max_iter(200)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(p, q, a, b, &cones, settings).unwrap();
    solver.solve();
    Reference {
        status: solver.solution.status,
        x: solver.solution.x.clone(),
        z: solver.solution.z.clone(),
        objective: solver.solution.obj_val,
    }
}

/// P (upper triangle), A = [A_eq; A_in] and b in CSC / standard form.
fn standard_csc<const NN: usize, const E: usize, const I: usize>(
    qp: &DenseQp<NN, E, I>,
) -> (CscMatrix<f64>, CscMatrix<f64>, Vec<f64>) {
    let p = clarabel_csc(&qp.p, true);
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for c in 0..NN {
        for r in 0..E + I {
            let v = if r < E {
                qp.a_eq[(r, c)]
            } else {
                qp.a_in[(r - E, c)]
            };
            if v != 0.0 {
                rowval.push(r);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(E + I, NN, colptr, rowval, nzval);
    let b: Vec<f64> = qp.b_eq.iter().chain(qp.b_in.iter()).copied().collect();
    (p, a, b)
}

fn clarabel_solve<const NN: usize, const E: usize, const I: usize>(
    qp: &DenseQp<NN, E, I>,
) -> Reference {
    let (p, a, b) = standard_csc(qp);
    clarabel_solve_csc(&p, qp.q.as_slice(), &a, &b, E)
}

/// Compare one solved QP with Clarabel; returns (‖Δx‖∞, relative objective difference,
/// max KKT residual).
#[allow(clippy::too_many_arguments)]
fn compare<const NN: usize, const E: usize, const I: usize>(
    qp: &DenseQp<NN, E, I>,
    sol: &ActiveSetSolution<NN, E, I>,
    reference: &Reference,
    x_tol: f64,
    obj_tol: f64,
    kkt_tol: f64,
    unique_z: bool,
    what: &str,
) -> (f64, f64, f64) {
    assert_eq!(
        sol.status,
        ActiveSetStatus::Solved,
        "{what}: {:?}",
        sol.status
    );
    assert_eq!(
        reference.status,
        SolverStatus::Solved,
        "{what}: Clarabel {:?}",
        reference.status
    );
    let dx = sol
        .x
        .iter()
        .zip(&reference.x)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let dobj = (sol.objective - reference.objective).abs() / reference.objective.abs().max(1.0);
    let kkt = qp.kkt_residuals(&sol.x, &sol.z_eq, &sol.z_in);
    assert!(dx <= x_tol, "{what}: |x - x_clarabel| = {dx:e}");
    assert!(dobj <= obj_tol, "{what}: objective rel. diff {dobj:e}");
    assert!(kkt.max() < kkt_tol, "{what}: KKT residuals {kkt:?}");
    if !unique_z {
        // Degenerate active sets (duplicate rows, implicit equalities): the multipliers are not
        // unique, so only the KKT conditions above pin them down.
        return (dx, dobj, kkt.max());
    }
    // Multipliers in the standard form agree too (looser: Clarabel's z converge more slowly).
    let mut z = vec![0.0; E + I];
    sol.write_standard_z(&mut z);
    let zmax = reference.z.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (i, (a, b)) in z.iter().zip(&reference.z).enumerate() {
        assert!(
            (a - b).abs() <= 1e-4 * zmax,
            "{what}: z[{i}] = {a} vs Clarabel {b}"
        );
    }
    (dx, dobj, kkt.max())
}

fn run_family(family: Family, count: usize, seed: u64, x_tol: f64, kkt_tol: f64) {
    let mut rng = Rng(seed);
    let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::default());
    let (mut worst_dx, mut worst_obj, mut worst_kkt) = (0.0f64, 0.0f64, 0.0f64);
    let (mut iters, mut active) = (Vec::new(), Vec::new());
    for k in 0..count {
        let qp = random_qp(&mut rng, family);
        let sol = solver.solve(&qp).clone();
        let reference = clarabel_solve(&*qp);
        let (dx, dobj, kkt) = compare(
            &*qp,
            &sol,
            &reference,
            x_tol,
            1e-8,
            kkt_tol,
            !matches!(family, Family::Degenerate),
            &format!("{family:?} #{k}"),
        );
        worst_dx = worst_dx.max(dx);
        worst_obj = worst_obj.max(dobj);
        worst_kkt = worst_kkt.max(kkt);
        iters.push(sol.iterations);
        active.push(sol.num_active);
    }
    iters.sort();
    active.sort();
    eprintln!(
        "{family:?}: {count} QPs, worst |dx| {worst_dx:.1e}, worst rel. objective {worst_obj:.1e}, \
         worst KKT {worst_kkt:.1e}; iterations median {} max {}; active inequalities median {} \
         range {}..{}",
        iters[count / 2],
        iters[count - 1],
        active[count / 2],
        active[0],
        active[count - 1]
    );
    assert!(
        active[count / 2] >= 5,
        "the random problems should have active constraints"
    );
}

// ---------------------------------------------------------------------------------------------
// 1. Tiny QPs with closed-form solutions.

/// The rows of the box ‖x‖∞ ≤ r as A x ≤ r: x_i ≤ r (rows 0..N), then −x_i ≤ r (rows N..2N).
fn box_rows<const N: usize, const I: usize>() -> SMatrix<f64, I, N> {
    assert_eq!(I, 2 * N);
    SMatrix::from_fn(|r, c| {
        if r == c {
            1.0
        } else if r == N + c {
            -1.0
        } else {
            0.0
        }
    })
}

#[test]
fn box_constrained() {
    // min ½‖x − c‖² s.t. −1 ≤ x ≤ 1, c = (2, −0.5, −3): x = clamp(c) = (1, −0.5, −1).
    let c = SVector::<f64, 3>::new(2.0, -0.5, -3.0);
    let a_in = box_rows::<3, 6>();
    let qp = DenseQp::<3, 0, 6>::new(
        SMatrix::identity(),
        -c,
        SMatrix::zeros(),
        SVector::zeros(),
        a_in,
        SVector::from_element(1.0),
    );
    let mut solver = ActiveSetSolver::default();
    let sol = solver.solve(&qp);
    assert_eq!(sol.status, ActiveSetStatus::Solved);
    assert!((sol.x - SVector::<f64, 3>::new(1.0, -0.5, -1.0)).amax() < 1e-14);
    // x − c + z_upper − z_lower = 0: z for x0 ≤ 1 is 1, for −x2 ≤ 1 is 2.
    let z = SVector::<f64, 6>::from_column_slice(&[1.0, 0.0, 0.0, 0.0, 0.0, 2.0]);
    assert!((sol.z_in - z).amax() < 1e-14, "{}", sol.z_in);
    assert_eq!(sol.active, [true, false, false, false, false, true]);
    let mut order = sol.active_inequalities().to_vec();
    order.sort();
    assert_eq!(order, vec![0, 5]);
    // Objective ½(1 + 0 + 4) − ½‖c‖² + ½‖c‖²... computed directly: ½xᵀx − cᵀx.
    let expected = 0.5 * (1.0 + 0.25 + 1.0) - (2.0 + 0.25 + 3.0);
    assert!((sol.objective - expected).abs() < 1e-14);
}

#[test]
fn one_active_inequality() {
    // min ½(2x² + y²) s.t. x + y ≥ 1: 2x = z, y = z, x + y = 1 → z = 2/3, x = 1/3, y = 2/3.
    let qp = DenseQp::<2, 0, 2>::new(
        SMatrix::<f64, 2, 2>::new(2.0, 0.0, 0.0, 1.0),
        SVector::zeros(),
        SMatrix::zeros(),
        SVector::zeros(),
        // −x − y ≤ −1, and an inactive x ≤ 5.
        SMatrix::<f64, 2, 2>::new(-1.0, -1.0, 1.0, 0.0),
        SVector::<f64, 2>::new(-1.0, 5.0),
    );
    let mut solver = ActiveSetSolver::default();
    let sol = solver.solve(&qp);
    assert_eq!(sol.status, ActiveSetStatus::Solved);
    assert!((sol.x - SVector::<f64, 2>::new(1.0 / 3.0, 2.0 / 3.0)).amax() < 1e-15);
    assert!((sol.z_in[0] - 2.0 / 3.0).abs() < 1e-15 && sol.z_in[1] == 0.0);
    assert!((sol.objective - 1.0 / 3.0).abs() < 1e-15);
    assert_eq!(sol.num_active, 1);
}

#[test]
fn equality_constrained_projection() {
    // min ½‖x − c‖² s.t. A x = b: x = c − Aᵀ(AAᵀ)⁻¹(Ac − b), z = (AAᵀ)⁻¹(Ac − b).
    let mut rng = Rng(7);
    let c = SVector::<f64, 5>::from_fn(|_, _| rng.normal());
    let a = SMatrix::<f64, 2, 5>::from_fn(|_, _| rng.normal());
    let b = SVector::<f64, 2>::from_fn(|_, _| rng.normal());
    let z = (a * a.transpose()).try_inverse().unwrap() * (a * c - b);
    let x = c - a.transpose() * z;
    // Inactive inequalities too: ‖x‖∞ ≤ 100.
    let a_in = box_rows::<5, 10>();
    let qp = DenseQp::<5, 2, 10>::new(
        SMatrix::identity(),
        -c,
        a,
        b,
        a_in,
        SVector::from_element(100.0),
    );
    let mut solver = ActiveSetSolver::default();
    let sol = solver.solve(&qp);
    assert_eq!(sol.status, ActiveSetStatus::Solved);
    assert!((sol.x - x).amax() < 1e-13, "{} vs {}", sol.x, x);
    assert!((sol.z_eq - z).amax() < 1e-13);
    assert_eq!(sol.num_active, 0);
    assert_eq!(sol.iterations, 2);
    // The same problem through the standard-form constructor.
    let mut a_std = SMatrix::<f64, 12, 5>::zeros();
    a_std.fixed_rows_mut::<2>(0).copy_from(&a);
    a_std.fixed_rows_mut::<10>(2).copy_from(&a_in);
    let mut b_std = SVector::<f64, 12>::from_element(100.0);
    b_std.fixed_rows_mut::<2>(0).copy_from(&b);
    let qp2 = DenseQp::<5, 2, 10>::from_standard_form(&SMatrix::identity(), &-c, &a_std, &b_std);
    assert_eq!(qp, qp2);
}

#[test]
fn equality_and_inequality_with_closed_form() {
    // min ½‖x‖² s.t. x0 + x1 + x2 = 3, x0 ≤ 0.5: x = (0.5, 1.25, 1.25),
    // stationarity x + z_e·1 + z_i e0 = 0 → z_e = −1.25, z_i = 0.75.
    let qp = DenseQp::<3, 1, 1>::new(
        SMatrix::identity(),
        SVector::zeros(),
        SMatrix::<f64, 1, 3>::new(1.0, 1.0, 1.0),
        SVector::<f64, 1>::new(3.0),
        SMatrix::<f64, 1, 3>::new(1.0, 0.0, 0.0),
        SVector::<f64, 1>::new(0.5),
    );
    let mut solver = ActiveSetSolver::default();
    let sol = solver.solve(&qp);
    assert_eq!(sol.status, ActiveSetStatus::Solved);
    assert!((sol.x - SVector::<f64, 3>::new(0.5, 1.25, 1.25)).amax() < 1e-15);
    assert!((sol.z_eq[0] + 1.25).abs() < 1e-15);
    assert!((sol.z_in[0] - 0.75).abs() < 1e-15);
}

#[test]
fn two_active_inequalities() {
    // min ½‖x − (2, 2)‖² s.t. x0 ≤ 1, x0 + x1 ≤ 2.5, x1 ≤ 1.6: x = (1, 1.5), x1 ≤ 1.6 inactive.
    // x − (2, 2) + z0 e0 + z1 (1, 1) = 0 → z1 = 0.5, z0 = 0.5.
    let qp = DenseQp::<2, 0, 3>::new(
        SMatrix::identity(),
        SVector::<f64, 2>::new(-2.0, -2.0),
        SMatrix::zeros(),
        SVector::zeros(),
        SMatrix::<f64, 3, 2>::new(1.0, 0.0, 1.0, 1.0, 0.0, 1.0),
        SVector::<f64, 3>::new(1.0, 2.5, 1.6),
    );
    let mut solver = ActiveSetSolver::default();
    let sol = solver.solve(&qp);
    assert_eq!(sol.status, ActiveSetStatus::Solved);
    assert!(
        (sol.x - SVector::<f64, 2>::new(1.0, 1.5)).amax() < 1e-14,
        "{}",
        sol.x
    );
    assert!(
        (sol.z_in - SVector::<f64, 3>::new(0.5, 0.5, 0.0)).amax() < 1e-14,
        "{}",
        sol.z_in
    );
}

/// The exact optimum of a small QP by enumerating active sets: for every subset S of the
/// inequalities (with all equalities), solve the KKT system of the equality-constrained QP; the
/// optimum is the one that is primal feasible with z_S ≥ 0 (unique for P ≻ 0).
fn brute_force<const NN: usize, const E: usize, const I: usize>(
    qp: &DenseQp<NN, E, I>,
) -> Option<(SVector<f64, NN>, f64)> {
    use nalgebra::{DMatrix, DVector};
    let mut best: Option<(SVector<f64, NN>, f64)> = None;
    for mask in 0u32..(1 << I) {
        let rows: Vec<usize> = (0..I).filter(|i| mask & (1 << i) != 0).collect();
        let m = E + rows.len();
        if m > NN {
            continue;
        }
        let mut kkt = DMatrix::<f64>::zeros(NN + m, NN + m);
        let mut rhs = DVector::<f64>::zeros(NN + m);
        kkt.view_mut((0, 0), (NN, NN)).copy_from(&qp.p);
        for c in 0..NN {
            rhs[c] = -qp.q[c];
        }
        for (k, r) in (0..E)
            .map(|e| (qp.a_eq.row(e).into_owned(), qp.b_eq[e]))
            .chain(
                rows.iter()
                    .map(|&i| (qp.a_in.row(i).into_owned(), qp.b_in[i])),
            )
            .enumerate()
        {
            for c in 0..NN {
                kkt[(NN + k, c)] = r.0[c];
                kkt[(c, NN + k)] = r.0[c];
            }
            rhs[NN + k] = r.1;
        }
        let Some(sol) = kkt.clone().lu().solve(&rhs) else {
            continue;
        };
        if (&kkt * &sol - &rhs).amax() > 1e-9 {
            continue;
        }
        let x = SVector::<f64, NN>::from_fn(|i, _| sol[i]);
        let feasible = (qp.a_in * x - qp.b_in).iter().all(|v| *v <= 1e-9);
        let dual_ok = (0..rows.len()).all(|k| sol[NN + E + k] >= -1e-9);
        if feasible && dual_ok {
            let f = qp.objective(&x);
            if best.as_ref().is_none_or(|b| f < b.1) {
                best = Some((x, f));
            }
        }
    }
    best
}

#[test]
fn small_random_qps_match_active_set_enumeration() {
    // N = 4, one equality, 7 inequalities: exact optimum by enumeration. Also checks that the
    // drop path (a constraint leaving the active set) is exercised.
    let mut rng = Rng(3);
    let mut solver = ActiveSetSolver::<4, 1, 7>::default();
    let mut drops = 0;
    for k in 0..300 {
        let b = SMatrix::<f64, 4, 4>::from_fn(|_, _| rng.normal());
        let p = b.transpose() * b + SMatrix::<f64, 4, 4>::identity() * 0.05;
        let x0 = SVector::<f64, 4>::from_fn(|_, _| rng.normal());
        let a_eq = SMatrix::<f64, 1, 4>::from_fn(|_, _| rng.normal());
        let a_in = SMatrix::<f64, 7, 4>::from_fn(|_, _| rng.normal());
        let b_in = a_in * x0 + SVector::<f64, 7>::from_fn(|_, _| 0.5 * rng.uniform());
        let x_unc = x0 + SVector::<f64, 4>::from_fn(|_, _| 2.0 * rng.normal());
        let qp = DenseQp::new(
            (p + p.transpose()) * 0.5,
            -(p * x_unc),
            a_eq,
            a_eq * x0,
            a_in,
            b_in,
        );
        let sol = solver.solve(&qp);
        assert_eq!(sol.status, ActiveSetStatus::Solved, "#{k}");
        let (x, f) = brute_force(&qp).expect("feasible by construction");
        assert!((sol.x - x).amax() < 1e-9, "#{k}: {} vs {}", sol.x, x);
        assert!((sol.objective - f).abs() < 1e-9 * f.abs().max(1.0));
        let kkt = qp.kkt_residuals(&sol.x, &sol.z_eq, &sol.z_in);
        assert!(kkt.max() < 1e-10, "#{k}: {kkt:?}");
        drops += (sol.iterations as usize - 1 - sol.num_active) / 2;
    }
    eprintln!("enumeration check: {drops} constraint drops over 300 problems");
    assert!(drops > 0, "no problem exercised the drop path");
}

#[test]
fn swing_leg_degeneracy() {
    // The WBC's swing-leg pattern: f_z ≤ 0, −f_z ≤ 0 and the four friction rows
    // ±f_x ± f_y ≤ μ f_z, all active at f = 0 (six rows in three variables), plus duplicates.
    let mu = 0.6;
    let rows: [[f64; 3]; 8] = [
        [1.0, 1.0, -mu],
        [1.0, -1.0, -mu],
        [-1.0, 1.0, -mu],
        [-1.0, -1.0, -mu],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [0.0, 0.0, 1.0],
        [2.0, 2.0, -2.0 * mu],
    ];
    let a_in = SMatrix::<f64, 8, 3>::from_fn(|r, c| rows[r][c]);
    for target in [
        [3.0, -2.0, 5.0],
        [0.1, 0.2, -4.0],
        [-1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0],
    ] {
        let qp = DenseQp::<3, 0, 8>::new(
            SMatrix::from_diagonal(&SVector::<f64, 3>::new(1.0, 2.0, 3.0)),
            -SVector::<f64, 3>::from(target),
            SMatrix::zeros(),
            SVector::zeros(),
            a_in,
            SVector::zeros(),
        );
        let mut solver = ActiveSetSolver::default();
        let sol = solver.solve(&qp);
        assert_eq!(sol.status, ActiveSetStatus::Solved, "target {target:?}");
        assert!(sol.x.amax() < 1e-14, "target {target:?}: x = {}", sol.x);
        let kkt = qp.kkt_residuals(&sol.x, &sol.z_eq, &sol.z_in);
        assert!(kkt.max() < 1e-13, "target {target:?}: {kkt:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// 2. Random WBC-size QPs against Clarabel.

#[test]
fn random_wbc_size_qps_match_clarabel() {
    run_family(Family::WellConditioned, 200, 0x5EED_0001, 1e-6, 1e-8);
}

#[test]
fn random_wbc_scaled_qps_match_clarabel() {
    // Condition numbers up to ~1e6, like the WBC's task weights.
    run_family(Family::WbcScaled, 60, 0x5EED_0002, 1e-6, 1e-8);
}

#[test]
fn random_degenerate_qps_match_clarabel() {
    run_family(Family::Degenerate, 60, 0x5EED_0003, 1e-6, 1e-8);
}

#[test]
fn real_wbc_qps_match_clarabel() {
    // The project's own WBC QPs (Aliengo, standing pose with perturbations, several contact
    // patterns; tests/support/real_wbc_qp.rs), loaded from the sparse standard form into a DenseQp.
    let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::default());
    let mut dense = Box::new(WbcQp::zeros());
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    let mut solved = 0;
    for (case, (contact, wbc)) in real_wbc_cases(40).into_iter().enumerate() {
        let qp = wbc.qp();
        let (p, a) = qp.matrices();
        dense.set_from_csc(p, &qp.q, a, &qp.b);
        let sol = solver.solve(&dense).clone();
        let reference = clarabel_solve_csc(p, &qp.q, a, &qp.b, qp.m_eq);
        if reference.status != SolverStatus::Solved {
            // Clarabel reports infeasibility (e.g. no stance foot cannot hold the base): the
            // active-set solver must agree.
            assert_clarabel_infeasible(&reference.status, case);
            assert_eq!(sol.status, ActiveSetStatus::Infeasible, "case {case}");
            continue;
        }
        // x has entries ~1e2 (forces in N) and P spans ~1e-4..1e2: compare relative to |x|∞.
        let scale = reference.x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let (dx, dobj, kkt) = compare(
            &*dense,
            &sol,
            &reference,
            1e-6 * scale,
            1e-8,
            1e-8 * scale,
            false,
            &format!("WBC case {case} {contact:?}"),
        );
        worst = (
            worst.0.max(dx / scale),
            worst.1.max(dobj),
            worst.2.max(kkt / scale),
        );
        solved += 1;
    }
    eprintln!(
        "real WBC QPs: {solved} solved, worst |dx|/|x| {:.1e}, rel. objective {:.1e}, KKT/|x| {:.1e}",
        worst.0, worst.1, worst.2
    );
    assert!(solved >= 30);
}

// ---------------------------------------------------------------------------------------------
// 3. Infeasible and ill-posed problems.

#[test]
fn tiny_infeasible() {
    // x ≤ −1 and x ≥ 1.
    let qp = DenseQp::<1, 0, 2>::new(
        SMatrix::identity(),
        SVector::zeros(),
        SMatrix::zeros(),
        SVector::zeros(),
        SMatrix::<f64, 2, 1>::new(1.0, -1.0),
        SVector::<f64, 2>::new(-1.0, -1.0),
    );
    let mut solver = ActiveSetSolver::default();
    let sol = solver.solve(&qp);
    assert_eq!(sol.status, ActiveSetStatus::Infeasible);
    assert!(sol.x.iter().all(|v| v.is_finite()));
}

#[test]
fn infeasible_wbc_size_qps() {
    let mut rng = Rng(99);
    let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::default());
    for k in 0..20 {
        let mut qp = random_qp(&mut rng, Family::WellConditioned);
        match k % 4 {
            0 => {
                // a x ≤ β and −a x ≤ −β − 1.
                let row = qp.a_in.row(3).into_owned();
                qp.a_in.set_row(7, &(-row));
                qp.b_in[7] = -qp.b_in[3] - 1.0;
            }
            1 => {
                // An inequality contradicting an equality: a_eq x = β, a_eq x ≤ β − 1.
                let row = qp.a_eq.row(2).into_owned();
                qp.a_in.set_row(11, &row);
                qp.b_in[11] = qp.b_eq[2] - 1.0;
            }
            2 => {
                // Infeasibility that needs many rows: x_i ≥ 1 for i < 30 ... via 30 rows, and
                // Σ x_i ≤ 29 (no equalities, so the box rows decide).
                qp.a_eq.fill(0.0);
                qp.a_eq[(0, 0)] = 1.0;
                qp.b_eq.fill(0.0);
                for i in 0..ME {
                    qp.a_eq[(i, i)] = 1.0;
                    qp.b_eq[i] = 1.0;
                }
                qp.a_in.fill(0.0);
                qp.b_in.fill(1.0);
                for i in 0..N {
                    qp.a_in[(i, i)] = -1.0;
                    qp.b_in[i] = -1.0;
                }
                for c in 0..N {
                    qp.a_in[(N, c)] = 1.0;
                }
                qp.b_in[N] = N as f64 - 1.0;
            }
            _ => {
                // A convex combination of rows that is violated: rows 0..3 average to row 4.
                let avg = (qp.a_in.row(0) + qp.a_in.row(1) + qp.a_in.row(2)) / 3.0;
                let avg_b = (qp.b_in[0] + qp.b_in[1] + qp.b_in[2]) / 3.0;
                qp.a_in.set_row(4, &(-avg));
                qp.b_in[4] = -avg_b - 0.5;
            }
        }
        let sol = solver.solve(&qp);
        assert_eq!(sol.status, ActiveSetStatus::Infeasible, "case {k}");
        assert!(sol.x.iter().all(|v| v.is_finite()) && sol.objective.is_finite());
        let reference = clarabel_solve(&*qp);
        assert_clarabel_infeasible(&reference.status, k);
    }
}

#[test]
fn dependent_equalities_are_an_error() {
    let mut rng = Rng(5);
    let mut qp = random_qp(&mut rng, Family::WellConditioned);
    let r = qp.a_eq.row(0) * 2.0 - qp.a_eq.row(1);
    qp.a_eq.set_row(4, &r);
    qp.b_eq[4] = 2.0 * qp.b_eq[0] - qp.b_eq[1];
    let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::default());
    assert_eq!(solver.solve(&qp).status, ActiveSetStatus::NumericalError);
    // A zero equality row too.
    qp.a_eq.set_row(4, &SMatrix::<f64, 1, N>::zeros());
    qp.b_eq[4] = 0.0;
    assert_eq!(solver.solve(&qp).status, ActiveSetStatus::NumericalError);
}

#[test]
fn bad_hessians_and_data() {
    let mut rng = Rng(6);
    let base = random_qp(&mut rng, Family::WellConditioned);
    let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::default());
    // Indefinite.
    let mut qp = base.clone();
    qp.p[(3, 3)] = -1.0;
    assert_eq!(
        solver.solve(&qp).status,
        ActiveSetStatus::NotPositiveDefinite
    );
    // Singular (positive semidefinite only).
    let mut qp = base.clone();
    qp.p.row_mut(5).fill(0.0);
    qp.p.column_mut(5).fill(0.0);
    assert_eq!(
        solver.solve(&qp).status,
        ActiveSetStatus::NotPositiveDefinite
    );
    // NaN data never comes back as a NaN solution.
    for which in 0..3 {
        let mut qp = base.clone();
        match which {
            0 => qp.q[2] = f64::NAN,
            1 => qp.a_in[(7, 3)] = f64::INFINITY,
            _ => qp.b_eq[1] = f64::NAN,
        }
        let sol = solver.solve(&qp);
        assert_eq!(sol.status, ActiveSetStatus::NumericalError);
        assert!(sol.x.iter().all(|v| v.is_finite()) && sol.objective.is_finite());
    }
    // And the solver is fine afterwards.
    assert_eq!(solver.solve(&base).status, ActiveSetStatus::Solved);
}

#[test]
fn iteration_limit() {
    let mut rng = Rng(8);
    let qp = random_qp(&mut rng, Family::WellConditioned);
    let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::new(ActiveSetSettings {
        max_iterations: 10,
        ..Default::default()
    }));
    let sol = solver.solve(&qp);
    assert_eq!(sol.status, ActiveSetStatus::MaxIterations);
    assert_eq!(sol.iterations, 10);
    assert!(sol.x.iter().all(|v| v.is_finite()));
}

// ---------------------------------------------------------------------------------------------
// 4. No allocation in solve.

#[test]
fn solve_does_not_allocate() {
    let mut rng = Rng(11);
    let families = [
        Family::WellConditioned,
        Family::WbcScaled,
        Family::Degenerate,
    ];
    let mut problems: Vec<Box<WbcQp>> = (0..60)
        .map(|k| random_qp(&mut rng, families[k % 3]))
        .collect();
    // An infeasible and an indefinite one as well.
    let mut bad = random_qp(&mut rng, Family::WellConditioned);
    let row = bad.a_in.row(3).into_owned();
    bad.a_in.set_row(7, &(-row));
    bad.b_in[7] = -bad.b_in[3] - 1.0;
    problems.push(bad);
    let mut indefinite = random_qp(&mut rng, Family::WellConditioned);
    indefinite.p[(0, 0)] = -1.0;
    problems.push(indefinite);
    let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::default());
    let mut statuses = Vec::with_capacity(problems.len());
    // The counter sees allocations on this thread.
    assert!(allocations_during(|| drop(std::hint::black_box(vec![0u8; 16]))) > 0);
    let n = allocations_during(|| {
        for qp in &problems {
            statuses.push(solver.solve(qp).status);
        }
    });
    assert_eq!(n, 0, "ActiveSetSolver::solve allocated {n} times");
    assert_eq!(statuses.len(), problems.len());
    assert!(statuses[..60].iter().all(|s| *s == ActiveSetStatus::Solved));
    assert_eq!(statuses[60], ActiveSetStatus::Infeasible);
    assert_eq!(statuses[61], ActiveSetStatus::NotPositiveDefinite);
    // Loading from the sparse standard form does not allocate either.
    let (p, a, b) = standard_csc(&*problems[0]);
    let mut dense = Box::new(WbcQp::zeros());
    let n = allocations_during(|| dense.set_from_csc(&p, problems[0].q.as_slice(), &a, &b));
    assert_eq!(n, 0, "DenseQp::set_from_csc allocated {n} times");
    assert_eq!(*dense, *problems[0]);
}

/// Many more random problems, KKT-checked only (no Clarabel): `cargo test --release --test
/// active_set_qp stress -- --ignored --nocapture`.
#[test]
#[ignore]
fn stress_kkt_only() {
    // Also without the final polish, to see what it buys.
    for polish in [true, false] {
        let mut rng = Rng(0xABCD);
        let settings = ActiveSetSettings {
            polish,
            ..Default::default()
        };
        let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::new(settings));
        let families = [
            Family::WellConditioned,
            Family::WbcScaled,
            Family::Degenerate,
        ];
        let (mut worst, mut max_iter) = (0.0f64, 0);
        for k in 0..30_000 {
            let qp = random_qp(&mut rng, families[k % 3]);
            let sol = solver.solve(&qp);
            assert_eq!(sol.status, ActiveSetStatus::Solved, "#{k}");
            let scale = sol.x.amax().max(1.0);
            let kkt = qp.kkt_residuals(&sol.x, &sol.z_eq, &sol.z_in).max() / scale;
            assert!(kkt < 1e-8, "#{k}: {kkt:e}");
            worst = worst.max(kkt);
            max_iter = max_iter.max(sol.iterations);
        }
        eprintln!("stress (polish {polish}): worst KKT/|x| {worst:.1e}, max iterations {max_iter}");
    }
}
