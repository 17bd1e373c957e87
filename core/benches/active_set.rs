//! Dense dual active-set solver vs Clarabel on WBC-size QPs (30 variables, 6 equalities, 48
//! inequalities): 200 random strictly convex QPs (feasible through a known interior point, about
//! 20 active inequalities at the optimum) and 40 real WBC QPs of Aliengo (standing pose with
//! perturbed joints and velocities, five contact patterns). Clarabel runs as the project runs it
//! (`qp::SolverSettings`: gap tolerances 1e-9 abs, 1e-10 rel, presolve and iterative refinement off, built once and
//! updated in place; time limit 1 s instead of 2 ms so that every solve runs to completion). Prints per-solve p50/p99/max measured with `Instant`, then runs criterion.
//!
//! `cargo bench -p animal_gaits --bench active_set`

use animal_gaits::qp::active_set::{ActiveSetSolver, ActiveSetStatus};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::{Duration, Instant};

#[path = "../tests/support/random_qp.rs"]
mod random_qp;
use random_qp::{random_qp, Family, Rng, WbcQp, ME, MI, N};

#[path = "../tests/support/real_wbc_qp.rs"]
mod real_wbc_qp;
use real_wbc_qp::real_wbc_cases;

/// The real WBC QPs of `tests/active_set_qp.rs::real_wbc_qps_match_clarabel`, densified.
fn real_wbc_qps(count: usize) -> Vec<Box<WbcQp>> {
    real_wbc_cases(count)
        .iter()
        .map(|(_, wbc)| {
            let qp = wbc.qp();
            let (p, a) = qp.matrices();
            let mut dense = Box::new(WbcQp::zeros());
            dense.set_from_csc(p, &qp.q, a, &qp.b);
            dense
        })
        .collect()
}

/// Dense-pattern CSC (every entry stored, so all problems share one sparsity pattern and
/// Clarabel can be updated in place): P upper triangle, A = [A_eq; A_in].
fn csc(qp: &WbcQp) -> (CscMatrix<f64>, CscMatrix<f64>, Vec<f64>) {
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for c in 0..N {
        for r in 0..=c {
            rowval.push(r);
            nzval.push(qp.p[(r, c)]);
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(N, N, colptr, rowval, nzval);
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for c in 0..N {
        for r in 0..ME + MI {
            rowval.push(r);
            nzval.push(if r < ME {
                qp.a_eq[(r, c)]
            } else {
                qp.a_in[(r - ME, c)]
            });
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(ME + MI, N, colptr, rowval, nzval);
    let b = qp.b_eq.iter().chain(qp.b_in.iter()).copied().collect();
    (p, a, b)
}

/// P, A, b, q of one problem in CSC / standard form.
type CscProblem = (CscMatrix<f64>, CscMatrix<f64>, Vec<f64>, Vec<f64>);

/// Clarabel as the project configures it (`qp::SolverSettings::with_time_limit`), except for
/// the time limit.
struct Clarabel {
    solver: DefaultSolver<f64>,
    data: Vec<CscProblem>,
}

impl Clarabel {
    fn new(qps: &[Box<WbcQp>]) -> Self {
        let data: Vec<_> = qps
            .iter()
            .map(|qp| {
                let (p, a, b) = csc(qp);
                (p, a, b, qp.q.as_slice().to_vec())
            })
            .collect();
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .tol_gap_abs(1e-9)
            .tol_gap_rel(1e-10)
            .tol_feas(1e-7)
            .max_iter(50)
            // The project's 2 ms limit would cut the slowest dense random solves short.
            .time_limit(1.0)
            .iterative_refinement_enable(false)
            .build()
            .unwrap();
        let cones = [
            SupportedConeT::ZeroConeT(ME),
            SupportedConeT::NonnegativeConeT(MI),
        ];
        let (p, a, b, q) = &data[0];
        let solver = DefaultSolver::new(p, q, a, b, &cones, settings).unwrap();
        Clarabel { solver, data }
    }
    fn solve(&mut self, i: usize) -> SolverStatus {
        let (p, a, b, q) = &self.data[i];
        self.solver.update_P(&p.nzval).unwrap();
        self.solver.update_A(&a.nzval).unwrap();
        self.solver.update_q(q).unwrap();
        self.solver.update_b(b).unwrap();
        self.solver.solve();
        self.solver.solution.status
    }
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// Per-solve times in µs over `reps` passes through all problems.
fn time_solves(count: usize, reps: usize, mut solve: impl FnMut(usize)) -> Vec<f64> {
    let mut t = Vec::with_capacity(count * reps);
    for _ in 0..reps {
        for i in 0..count {
            let start = Instant::now();
            solve(i);
            t.push(start.elapsed().as_secs_f64() * 1e6);
        }
    }
    t
}

/// The fastest of each problem's repetitions (its cost without preemption by other processes),
/// then p50 / p99 / max over the problems.
fn per_problem_min(t: &[f64], count: usize) -> (f64, f64, f64) {
    let mut m: Vec<f64> = (0..count)
        .map(|i| {
            t.iter()
                .skip(i)
                .step_by(count)
                .copied()
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    (
        percentile(&mut m, 0.5),
        percentile(&mut m, 0.99),
        percentile(&mut m, 1.0),
    )
}

fn report(name: &str, qps: &[Box<WbcQp>], reps: usize) {
    let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::default());
    let mut clarabel = Clarabel::new(qps);
    let mut iters: Vec<u32> = Vec::new();
    let mut active: Vec<usize> = Vec::new();
    for (i, qp) in qps.iter().enumerate() {
        let s = solver.solve(qp);
        assert_eq!(s.status, ActiveSetStatus::Solved, "{name} #{i}");
        iters.push(s.iterations);
        active.push(s.num_active);
        let st = clarabel.solve(i);
        assert!(
            matches!(st, SolverStatus::Solved | SolverStatus::AlmostSolved),
            "{name} #{i}: {st:?}"
        );
    }
    iters.sort();
    active.sort();
    let mut t_as = time_solves(qps.len(), reps, |i| {
        black_box(solver.solve(black_box(&qps[i])).status);
    });
    let mut t_cl = time_solves(qps.len(), reps.div_ceil(5), |i| {
        black_box(clarabel.solve(i));
    });
    let (as_min50, as_min99, as_minmax) = per_problem_min(&t_as, qps.len());
    let (cl_min50, cl_min99, cl_minmax) = per_problem_min(&t_cl, qps.len());
    let (as50, as99, asmax) = (
        percentile(&mut t_as, 0.5),
        percentile(&mut t_as, 0.99),
        percentile(&mut t_as, 1.0),
    );
    let (cl50, cl99, clmax) = (
        percentile(&mut t_cl, 0.5),
        percentile(&mut t_cl, 0.99),
        percentile(&mut t_cl, 1.0),
    );
    println!(
        "{name}: {} QPs (30 vars, 6 eq, 48 ineq), active set: iterations median {} max {}, active \
         inequalities median {} max {}",
        qps.len(),
        iters[iters.len() / 2],
        iters[iters.len() - 1],
        active[active.len() / 2],
        active[active.len() - 1]
    );
    println!(
        "  active-set  p50 {as50:8.1} µs  p99 {as99:8.1} µs  max {asmax:8.1} µs  ({} solves)",
        t_as.len()
    );
    println!(
        "  Clarabel    p50 {cl50:8.1} µs  p99 {cl99:8.1} µs  max {clmax:8.1} µs  ({} solves)",
        t_cl.len()
    );
    println!(
        "  per-problem fastest repetition (no preemption): active-set p50 {as_min50:.1} µs p99 \
         {as_min99:.1} µs max {as_minmax:.1} µs; Clarabel p50 {cl_min50:.1} µs p99 {cl_min99:.1} µs \
         max {cl_minmax:.1} µs"
    );
    println!("  median speed-up {:.1}x", cl50 / as50);
}

fn bench(c: &mut Criterion) {
    let mut rng = Rng(0xBE7C_0001);
    let random: Vec<Box<WbcQp>> = (0..200)
        .map(|_| random_qp(&mut rng, Family::WellConditioned))
        .collect();
    let real = real_wbc_qps(40);
    report("random WBC-size", &random, 10);
    report("real WBC (Aliengo, perturbed standing states)", &real, 25);

    let mut group = c.benchmark_group("wbc_size_qp");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for (name, qps) in [("random", &random), ("real_wbc", &real)] {
        let mut solver = Box::new(ActiveSetSolver::<N, ME, MI>::default());
        let mut i = 0;
        group.bench_function(format!("active_set/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % qps.len();
                black_box(solver.solve(black_box(&qps[i])).status)
            })
        });
        let mut clarabel = Clarabel::new(qps);
        let mut i = 0;
        group.bench_function(format!("clarabel/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % qps.len();
                black_box(clarabel.solve(i))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
