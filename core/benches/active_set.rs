//! Dense dual active-set solver vs Clarabel on WBC-size QPs (30 variables, 6 equalities, 48
//! inequalities): 200 random strictly convex QPs (feasible through a known interior point, about
//! 20 active inequalities at the optimum) and 40 real WBC QPs of Aliengo (standing pose with
//! perturbed joints and velocities, five contact patterns). Clarabel runs as the project runs it
//! (`qp::SolverSettings`: gap tolerances 1e-9 abs, 1e-10 rel, presolve and iterative refinement off, built once and
//! updated in place; time limit 1 s instead of 2 ms so that every solve runs to completion). Prints per-solve p50/p99/max measured with `Instant`, then runs criterion.
//!
//! Then the WBC tick's whole QP work (cost, QP data, solve, torques) on consecutive ticks, three
//! ways in one run: before (the sparse standard form assembled, densified, solved cold), the
//! dense form written in place and solved cold, and the same solved warm (what `Wbc::solve`
//! does). On a synthetic trot (`tests/support/real_wbc_qp.rs`), and on the QPs of a real walk
//! when its dump is there: `WBC_QP_DUMP=<wbc.jsonl>`, by default
//! `target/verification/qp_walk_dumps/aliengo/wbc.jsonl` (written by the verification's
//! MuJoCo walk test); each tick is rebuilt from its dumped inputs and checked against the dumped
//! standard form.
//!
//! `cargo bench -p animal_gaits --bench active_set`

use animal_gaits::qp::active_set::{ActiveSetSolver, ActiveSetStatus};
use animal_gaits::qp::SparseMatrix;
use animal_gaits::wbc::qp::{
    assemble_a, assemble_p, build_cost_from_full_tasks, fill_b, joint_torques, WbcDenseQp,
    WbcInputs, WbcWeights,
};
use animal_gaits::wbc::tasks::Cost;
use animal_gaits::wbc::Wbc;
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
use real_wbc_qp::{aliengo, real_wbc_cases, wbc_tick, wbc_trot_sequence, TickTasks, WbcTick};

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

/// The WBC tick as it was before: the cost summed from the full tasks, the sparse
/// standard form assembled, densified and solved cold, the torques.
struct SparseColdTick {
    cost: Cost,
    p: SparseMatrix,
    a: SparseMatrix,
    b: Vec<f64>,
    dense: Box<WbcDenseQp>,
    solver: Box<ActiveSetSolver<N, ME, MI>>,
}

impl SparseColdTick {
    fn new(tick: &WbcTick) -> Self {
        let mut cost = Cost::default();
        build_cost_from_full_tasks(&tick.inputs, &tick.dynamics, &mut cost);
        let p = SparseMatrix::new(N, N, |s| assemble_p(&cost, s));
        let a = SparseMatrix::new(ME + MI, N, |s| assemble_a(&tick.inputs, &tick.dynamics, s));
        SparseColdTick {
            cost,
            p,
            a,
            b: vec![0.0; ME + MI],
            dense: Box::new(WbcDenseQp::zeros()),
            solver: Box::default(),
        }
    }
    fn solve(&mut self, tick: &WbcTick) -> [f64; 12] {
        let (inputs, dyn_) = (&tick.inputs, &*tick.dynamics);
        build_cost_from_full_tasks(inputs, dyn_, &mut self.cost);
        let cost = &self.cost;
        self.p.update(|s| assemble_p(cost, s));
        self.a.update(|s| assemble_a(inputs, dyn_, s));
        fill_b(inputs, dyn_, &mut self.b);
        self.dense
            .set_from_csc(&self.p.csc, self.cost.q.as_slice(), &self.a.csc, &self.b);
        let sol = self.solver.solve(&self.dense);
        assert_eq!(sol.status, ActiveSetStatus::Solved);
        joint_torques(sol.x.as_slice(), dyn_)
    }
}

/// p50 and p99 of `t`, all samples and the per-tick fastest repetition.
fn tick_percentiles(t: &[f64], count: usize) -> (f64, f64, f64, f64) {
    let (min50, min99, _) = per_problem_min(t, count);
    let mut all = t.to_vec();
    (
        percentile(&mut all, 0.5),
        percentile(&mut all, 0.99),
        min50,
        min99,
    )
}

/// Times the tick's QP work three ways, interleaved pass by pass (so load hits all alike), and
/// checks that they agree.
fn report_ticks(name: &str, ticks: &[WbcTick], reps: usize) {
    let mut before = SparseColdTick::new(&ticks[0]);
    let mut cold = Box::new(Wbc::new(&ticks[0].inputs, &ticks[0].dynamics));
    cold.warm_start = false;
    let mut warm = cold.clone();
    warm.warm_start = true;
    let n = ticks.len();
    let (mut t_before, mut t_cold, mut t_warm) = (Vec::new(), Vec::new(), Vec::new());
    // The solver alone, as `Wbc::solve` times it (its `solve_time`).
    let (mut s_cold, mut s_warm) = (Vec::new(), Vec::new());
    let (mut steps_cold, mut steps_warm, mut worst) = (0u64, 0u64, 0.0f64);
    for rep in 0..reps {
        for (k, tick) in ticks.iter().enumerate() {
            let start = Instant::now();
            let tau_before = black_box(before.solve(black_box(tick)));
            t_before.push(start.elapsed().as_secs_f64() * 1e6);
            let start = Instant::now();
            let c = black_box(cold.solve(black_box(&tick.inputs), &tick.dynamics));
            t_cold.push(start.elapsed().as_secs_f64() * 1e6);
            let start = Instant::now();
            let w = black_box(warm.solve(black_box(&tick.inputs), &tick.dynamics));
            t_warm.push(start.elapsed().as_secs_f64() * 1e6);
            assert!(c.status.is_ok() && w.status.is_ok(), "{name} tick {k}");
            s_cold.push(c.solve_time * 1e6);
            s_warm.push(w.solve_time * 1e6);
            if rep == 0 {
                steps_cold += u64::from(c.iterations);
                steps_warm += u64::from(w.iterations);
                for (j, tau) in tau_before.iter().enumerate() {
                    let scale = tau.abs().max(1.0);
                    worst = worst
                        .max((cold.torques[j] - tau).abs() / scale)
                        .max((warm.torques[j] - tau).abs() / scale);
                }
            }
        }
    }
    println!(
        "{name}: {n} consecutive WBC ticks x {reps}, whole QP work per tick (cost, QP data, \
         solve, torques); active-set steps per tick {:.1} cold, {:.1} warm; torques agree to \
         {worst:.1e} (relative)",
        steps_cold as f64 / n as f64,
        steps_warm as f64 / n as f64
    );
    let rows = [
        ("before: CSC + densify + cold", &t_before),
        ("in-place dense + cold        ", &t_cold),
        ("in-place dense + warm        ", &t_warm),
    ];
    let (b50, b99, _, _) = tick_percentiles(&t_before, n);
    for (label, t) in rows {
        let (p50, p99, min50, min99) = tick_percentiles(t, n);
        println!(
            "  {label} p50 {p50:6.1} µs  p99 {p99:6.1} µs  (per-tick fastest: p50 {min50:6.1} \
             p99 {min99:6.1})  vs before: p50 {:.2}x p99 {:.2}x",
            b50 / p50,
            b99 / p99
        );
    }
    for (label, t) in [("cold", &s_cold), ("warm", &s_warm)] {
        let (p50, p99, min50, min99) = tick_percentiles(t, n);
        println!(
            "  solver alone, {label}: p50 {p50:6.1} µs  p99 {p99:6.1} µs  (per-tick fastest: p50 \
             {min50:6.1} p99 {min99:6.1})"
        );
    }
}

/// The ticks of a dumped walk (`qp_dump.v1` records), rebuilt from their inputs; prints how
/// many rebuilt standard forms are bit-identical to the dumped ones.
fn dumped_walk(path: &std::path::Path) -> Option<Vec<WbcTick>> {
    let text = std::fs::read_to_string(path).ok()?;
    let controller = aliengo();
    let mut ticks = Vec::new();
    let mut identical = 0;
    let f = |v: &serde_json::Value| v.as_f64().expect("number");
    let arr = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array().expect("array").iter().map(f).collect()
    };
    let a3 = |v: &serde_json::Value| -> [f64; 3] { arr(v).try_into().expect("3 numbers") };
    for line in text.lines() {
        let r: serde_json::Value = serde_json::from_str(line).expect("a JSON record");
        let i = &r["inputs"];
        let contact: Vec<bool> = i["contact"]
            .as_array()?
            .iter()
            .map(|c| c.as_bool().unwrap())
            .collect();
        let w = &i["weights"];
        let mut tick = wbc_tick(
            &controller,
            arr(&i["q"]).try_into().ok()?,
            arr(&i["v"]).try_into().ok()?,
            TickTasks {
                contact: contact.try_into().ok()?,
                base_linear_acceleration: a3(&i["base_linear_acceleration"]),
                base_angular_acceleration: a3(&i["base_angular_acceleration"]),
                foot_acceleration: std::array::from_fn(|leg| a3(&i["foot_acceleration"][leg])),
                force_reference: arr(&i["force_reference"]).try_into().ok()?,
            },
        );
        let inputs: &mut WbcInputs = &mut tick.inputs;
        inputs.friction_coefficient = f(&i["friction_coefficient"]);
        inputs.force_min = f(&i["force_min"]);
        inputs.force_max = f(&i["force_max"]);
        inputs.torque_limit = arr(&i["torque_limit"]).try_into().ok()?;
        inputs.weights = WbcWeights {
            base: f(&w["base"]),
            stance: f(&w["stance"]),
            swing: f(&w["swing"]),
            force: f(&w["force"]),
            regularization: f(&w["regularization"]),
        };
        let mut wbc = Wbc::new(&tick.inputs, &tick.dynamics);
        wbc.solve(&tick.inputs, &tick.dynamics);
        wbc.assemble_standard_form(&tick.inputs, &tick.dynamics);
        let (qp, sf) = (wbc.qp(), &r["standard_form"]);
        let (p, a) = qp.matrices();
        let same = |mine: &[f64], dumped: &serde_json::Value| {
            let d = arr(dumped);
            d.len() == mine.len() && d.iter().zip(mine).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        if same(&p.nzval, &sf["P"]["nzval"])
            && same(&a.nzval, &sf["A"]["nzval"])
            && same(&qp.q, &sf["q"])
            && same(&qp.b, &sf["b"])
        {
            identical += 1;
        }
        ticks.push(tick);
    }
    println!(
        "walk dump {}: {} WBC ticks, {identical} rebuilt standard forms bit-identical to the \
         dumped ones",
        path.display(),
        ticks.len()
    );
    Some(ticks)
}

fn bench(c: &mut Criterion) {
    let mut rng = Rng(0xBE7C_0001);
    let random: Vec<Box<WbcQp>> = (0..200)
        .map(|_| random_qp(&mut rng, Family::WellConditioned))
        .collect();
    let real = real_wbc_qps(40);
    report("random WBC-size", &random, 10);
    report("real WBC (Aliengo, perturbed standing states)", &real, 25);
    report_ticks(
        "synthetic trot (Aliengo, 0.5 s period)",
        &wbc_trot_sequence(480),
        20,
    );
    let dump = std::env::var_os("WBC_QP_DUMP")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../target/verification/qp_walk_dumps/aliengo/wbc.jsonl")
        });
    match dumped_walk(&dump) {
        Some(ticks) => report_ticks("real walk (Aliengo, MuJoCo, dumped)", &ticks, 10),
        None => println!("no walk dump at {} (set WBC_QP_DUMP)", dump.display()),
    }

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
