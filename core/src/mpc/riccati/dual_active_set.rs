//! The MPC's QP solved exactly by a dual active-set method (Goldfarb and Idnani, Math.
//! Programming 27, 1983) whose linear algebra is the Riccati recursion of the equality-
//! constrained LQ problem: the fast path beside the interior point of [`super`].
//!
//! # Why
//!
//! On the walking and motion-matching QPs, most solutions have no active inequality and the rest
//! only a few (the friction cone or f_min of a foot about to lift). The interior point pays a
//! Riccati factorisation per iteration (8 to 14); here one factorisation of the plain LQ problem
//! (Q, R: no barrier terms) serves the whole solve, and each constraint that becomes active costs
//! one right-hand-side sweep.
//!
//! # Method
//!
//! Let `K` map a change of the linear cost term to the change of the LQ solution: the minimiser of
//! `½wᵀHw + (g + Nᵀλ)ᵀw` subject to the dynamics is `w(λ) = w_lq − K Nᵀλ`, with `K` symmetric
//! positive semidefinite (`Z (ZᵀHZ)⁻¹ Zᵀ` on the dynamics' null space) and `K n` one sweep
//! ([`RiccatiMpcSolver::gain_sweep`] on the linear term `n`). With the active rows `A` held as
//! equalities, the multipliers solve `S λ_A = N_A w_lq − h_A`, `S = N_A K N_Aᵀ`: a small dense
//! matrix (at most [`MAX_ACTIVE`] rows) factorised by Cholesky and grown a row at a time; `w`
//! itself is formed (one more sweep, on the linear term `N_Aᵀλ_A`) only after each addition.
//!
//! From `w_lq` (dual feasible for the empty set) the dual method adds the most violated row `p`,
//! raising its multiplier `t` while the active rows stay satisfied: `λ_A(t) = λ_A − t r` with
//! `r = S⁻¹ N_A K n_p`, and the row's value falls at the rate `γ = n_pᵀKn_p − (N_A K n_p)ᵀ r`
//! (the Schur complement of `S` in the grown matrix, so also the square of the new Cholesky
//! diagonal). If an active multiplier reaches zero first, that row leaves the set ("partial
//! step") and `p` is tried again; a row that no step can reach (`γ = 0` and no multiplier to
//! free) proves the QP infeasible. Each full step raises the dual objective, so no active set
//! repeats.
//!
//! The solution is then recomputed from the final active set in one piece (`λ_A` from `S`, `w`
//! by a sweep), so no rounding accumulates along the path, and it must
//! pass the interior point's own stopping test (residuals, gap) before it is used. Anything else
//! — a set larger than [`MAX_ACTIVE`], the iteration limit, a numerically singular `S`, or a
//! failed final test — hands the QP to the interior point, so the answer is the same QP's
//! solution either way, and [`DualActiveSetMpc::interior_point_fallbacks`] counts how often.

use super::{
    contact_force_row, foot_row_value, QpStatus, RiccatiMpcSolver, SolveSummary, StepRows,
    ANGLE_ROW, CONTACT_FORCE_ROWS, FEET, HORIZON, V12,
};
use crate::mpc::qp::MpcInputs;
use nalgebra::SMatrix;

/// The largest active set solved here; a QP with more active rows goes to the interior point.
/// The walking and motion-matching QPs of closed-loop runs have at most a few active rows, but a
/// trunk far from its plan saturates friction cones over much of the horizon (the held-robot
/// controller bench: 25 to 45 rows); 64 covers that with the workspace at about 300 kB.
pub const MAX_ACTIVE: usize = 64;

/// Limits of the active-set path. Its stopping test is the interior point's
/// ([`super::RiccatiSettings`]), so both paths deliver the same accuracy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DualActiveSetSettings {
    /// At most this many changes of the active set (additions and removals), then the interior
    /// point takes over. Default 128: twice the largest set, so a solve that adds every row it
    /// can hold and frees half of them still finishes here.
    pub max_changes: u32,
    /// A row is taken as linearly dependent on the active ones (in the metric of `K`) when the
    /// Schur complement `γ` is below this times `n_pᵀKn_p`. Default 1e-10: the Cholesky of `S`
    /// keeps about 5 significant digits in its new diagonal at that ratio.
    pub dependence_tolerance: f64,
}

impl Default for DualActiveSetSettings {
    fn default() -> Self {
        DualActiveSetSettings {
            max_changes: 128,
            dependence_tolerance: 1e-10,
        }
    }
}

/// A vector shaped like the QP's variables: states x_0..x_N and forces u_0..u_{N−1}.
#[derive(Debug, Clone, Copy)]
struct Trajectory {
    x: [V12; HORIZON + 1],
    u: [V12; HORIZON],
}

impl Trajectory {
    fn zero() -> Trajectory {
        Trajectory {
            x: [V12::zeros(); HORIZON + 1],
            u: [V12::zeros(); HORIZON],
        }
    }

    /// self += a · other.
    fn add_scaled(&mut self, a: f64, other: &Trajectory) {
        for (x, o) in self.x.iter_mut().zip(&other.x) {
            *x += o * a;
        }
        for (u, o) in self.u.iter_mut().zip(&other.u) {
            *u += o * a;
        }
    }
}

/// From this sweep of a solve on, sweeps run on the gains (H_uu⁻¹ and K), formed once then: they
/// cost about five sweeps on the Cholesky factors and make each later sweep 2.6 times cheaper
/// (instructions, measured with callgrind on the dumped walking QPs), while most solves need only
/// one to three sweeps.
const GAIN_BREAK_EVEN: u32 = 5;

/// Up to this many active rows, w is summed from the stored responses; beyond, one sweep is
/// cheaper (measured in instructions on the held-robot controller bench: a sweep costs about as
/// much as 12 to 15 response sums).
const SWEEP_BREAK_EVEN: usize = 12;

/// One inequality row: row `r` of a stance foot's force at step k, or angle row `j` of x_{k+1}.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Row {
    Foot { k: usize, foot: usize, r: usize },
    Angle { k: usize, j: usize },
}

type SquareActive = SMatrix<f64, MAX_ACTIVE, MAX_ACTIVE>;

/// The workspace of the active-set path (boxed inside the MPC; nothing is allocated per solve).
#[derive(Debug, Clone)]
pub struct DualActiveSetMpc {
    pub settings: DualActiveSetSettings,
    /// Solves handed to the interior point since construction.
    pub interior_point_fallbacks: u64,
    /// Rows active at the last solve's optimum (when it finished here).
    pub last_active_rows: usize,
    rows: [Row; MAX_ACTIVE],
    lambda: [f64; MAX_ACTIVE],
    /// −K n_j for each active row j: the change of w per unit of its multiplier.
    response: [Trajectory; MAX_ACTIVE],
    /// S = N_A K N_Aᵀ and its lower Cholesky factor (their leading `active` × `active` blocks).
    schur: SquareActive,
    chol: SquareActive,
    active: usize,
    /// The LQ solution without inequalities, and the current iterate.
    w_lq: Trajectory,
    w: Trajectory,
    /// −K n_p of the row being added.
    response_p: Trajectory,
    /// Sweeps so far in this solve.
    sweeps: u32,
}

impl Default for DualActiveSetMpc {
    fn default() -> Self {
        DualActiveSetMpc {
            settings: DualActiveSetSettings::default(),
            interior_point_fallbacks: 0,
            last_active_rows: 0,
            rows: [Row::Angle { k: 0, j: 0 }; MAX_ACTIVE],
            lambda: [0.0; MAX_ACTIVE],
            response: [Trajectory::zero(); MAX_ACTIVE],
            schur: SquareActive::zeros(),
            chol: SquareActive::zeros(),
            active: 0,
            w_lq: Trajectory::zero(),
            w: Trajectory::zero(),
            response_p: Trajectory::zero(),
            sweeps: 0,
        }
    }
}

/// Why the active-set path gave the QP to the interior point.
enum Handover {
    TooManyActive,
    TooManyChanges,
    Singular,
    Infeasible,
    FinalTest,
}

impl RiccatiMpcSolver {
    /// Solve the MPC of `inputs` by the dual active set, falling back to the interior point
    /// ([`Self::solve`]) when it cannot finish; outputs as [`Self::solve`].
    pub fn solve_active_set(
        &mut self,
        inputs: &MpcInputs,
        work: &mut DualActiveSetMpc,
        x_out: &mut [f64],
        z_out: &mut [f64],
    ) -> SolveSummary {
        let start = std::time::Instant::now();
        match self.active_set(inputs, work) {
            Ok(changes) => {
                self.write_solution(inputs, x_out, z_out);
                SolveSummary {
                    status: QpStatus::Solved,
                    iterations: changes,
                    solve_time: start.elapsed().as_secs_f64(),
                    objective: self.objective(inputs),
                }
            }
            Err(_) => {
                work.interior_point_fallbacks += 1;
                let summary = self.solve(inputs, x_out, z_out);
                SolveSummary {
                    solve_time: start.elapsed().as_secs_f64(),
                    ..summary
                }
            }
        }
    }

    /// The active-set solve; on success the iterate (x, u, s, z) holds the solution.
    fn active_set(
        &mut self,
        inputs: &MpcInputs,
        work: &mut DualActiveSetMpc,
    ) -> Result<u32, Handover> {
        self.load(inputs);
        self.initial_point(inputs);
        // No barrier: the factorisation is the plain LQ problem's.
        for k in 0..HORIZON {
            self.s[k] = StepRows {
                foot: [1.0; FEET * CONTACT_FORCE_ROWS],
                angle: [1.0; super::ANGLE_ROWS],
            };
            self.z[k] = StepRows::ZERO;
        }
        if !self.factor(inputs) {
            return Err(Handover::Singular);
        }
        work.sweeps = 0;
        // w_lq = rollout + the LQ step from it (the problem is quadratic: one step is exact).
        self.residuals(inputs);
        let (gx, gu) = (self.gx, self.gu);
        self.sweep(work, &gx, &gu, HORIZON - 1);
        for k in 0..=HORIZON {
            work.w_lq.x[k] = self.x[k] + self.dx[k];
        }
        for k in 0..HORIZON {
            work.w_lq.u[k] = self.u[k] + self.du[k];
        }
        work.w = work.w_lq;
        work.active = 0;
        let tol = self.settings.tol_feas * self.feasibility_scale(inputs);
        let mut changes = 0u32;
        while let Some(p) = self.most_violated(work, tol) {
            self.response_to(p, work);
            let violation_lq = self.row_value(p, &work.w_lq) - self.row_bound(p);
            let mut t_p = 0.0;
            loop {
                changes += 1;
                if changes > work.settings.max_changes {
                    return Err(Handover::TooManyChanges);
                }
                // s_p = N_A K n_p, r = S⁻¹ s_p, γ = n_pᵀKn_p − s_pᵀ r.
                let m = work.active;
                let mut s_p = [0.0; MAX_ACTIVE];
                for i in 0..m {
                    s_p[i] = -self.row_value(work.rows[i], &work.response_p);
                }
                let s_pp = -self.row_value(p, &work.response_p);
                let mut y = s_p;
                forward_substitute(&work.chol, m, &mut y);
                let gamma = s_pp - y[..m].iter().map(|v| v * v).sum::<f64>();
                let mut r = y;
                backward_substitute(&work.chol, m, &mut r);
                // NaN counts as dependent.
                let dependent =
                    gamma.is_nan() || gamma <= work.settings.dependence_tolerance * s_pp.abs();
                // n_pᵀw at the current multipliers, w = w_lq − K (N_Aᵀλ_A + n_p t_p), without
                // forming w: n_pᵀ K n_i = s_p,i by symmetry.
                let violation = violation_lq
                    - (0..m).map(|i| work.lambda[i] * s_p[i]).sum::<f64>()
                    - s_pp * t_p;
                let t_full = if dependent {
                    f64::INFINITY
                } else {
                    violation / gamma
                };
                let mut t_partial = f64::INFINITY;
                let mut leaving = usize::MAX;
                for i in 0..m {
                    if r[i] > 0.0 && work.lambda[i] / r[i] < t_partial {
                        t_partial = work.lambda[i] / r[i];
                        leaving = i;
                    }
                }
                let t = t_full.min(t_partial);
                if !t.is_finite() {
                    return Err(Handover::Infeasible);
                }
                for i in 0..m {
                    work.lambda[i] -= t * r[i];
                }
                t_p += t;
                if t_full <= t_partial {
                    if m == MAX_ACTIVE {
                        return Err(Handover::TooManyActive);
                    }
                    // Grow S, its Cholesky factor (by the row (y, √γ)) and the set by p.
                    for i in 0..m {
                        work.schur[(m, i)] = s_p[i];
                        work.schur[(i, m)] = s_p[i];
                        work.chol[(m, i)] = y[i];
                    }
                    work.schur[(m, m)] = s_pp;
                    work.chol[(m, m)] = gamma.sqrt();
                    work.rows[m] = p;
                    work.lambda[m] = t_p;
                    work.response[m] = work.response_p;
                    work.active = m + 1;
                    self.multiplier_iterate(work);
                    break;
                }
                self.remove_active(work, leaving)?;
            }
        }
        self.finish(inputs, work)?;
        Ok(changes)
    }

    /// The final iterate from the active set alone: S λ = N_A w_lq − h_A, w = w_lq − K N_Aᵀλ;
    /// then the interior point's stopping test on it.
    fn finish(&mut self, inputs: &MpcInputs, work: &mut DualActiveSetMpc) -> Result<(), Handover> {
        let m = work.active;
        let mut lambda = [0.0; MAX_ACTIVE];
        for i in 0..m {
            lambda[i] = self.row_value(work.rows[i], &work.w_lq) - self.row_bound(work.rows[i]);
        }
        forward_substitute(&work.chol, m, &mut lambda);
        backward_substitute(&work.chol, m, &mut lambda);
        work.lambda = lambda;
        self.multiplier_iterate(work);
        // The dual method keeps every multiplier ≥ 0; the recomputation may undershoot by rounding.
        let lambda_scale = lambda[..m].iter().fold(1.0f64, |s, l| s.max(l.abs()));
        if lambda[..m]
            .iter()
            .any(|&l| l.is_nan() || l < -1e-9 * lambda_scale)
        {
            return Err(Handover::FinalTest);
        }
        self.x = work.w.x;
        self.u = work.w.u;
        self.x[0] = V12::from_column_slice(&inputs.x0);
        for k in 0..HORIZON {
            self.z[k] = StepRows::ZERO;
            for foot in 0..FEET {
                for r in 0..CONTACT_FORCE_ROWS {
                    let row = Row::Foot { k, foot, r };
                    let j = CONTACT_FORCE_ROWS * foot + r;
                    self.s[k].foot[j] = if self.stance[k][foot] {
                        (self.row_bound(row) - self.row_value(row, &work.w)).max(0.0)
                    } else {
                        1.0
                    };
                }
            }
            for j in 0..super::ANGLE_ROWS {
                let row = Row::Angle { k, j };
                self.s[k].angle[j] = (self.row_bound(row) - self.row_value(row, &work.w)).max(0.0);
            }
        }
        for i in 0..m {
            let l = lambda[i].max(0.0);
            match work.rows[i] {
                Row::Foot { k, foot, r } => self.z[k].foot[CONTACT_FORCE_ROWS * foot + r] = l,
                Row::Angle { k, j } => self.z[k].angle[j] = l,
            }
        }
        work.last_active_rows = m;
        self.residuals(inputs);
        let (gap, converged) = self.converged(inputs);
        if converged && gap.is_finite() {
            Ok(())
        } else {
            Err(Handover::FinalTest)
        }
    }

    /// Drop active row `i`: its multiplier (zero) and its row and column of S go, and S is
    /// factorised anew (a removal is rare).
    fn remove_active(&self, work: &mut DualActiveSetMpc, i: usize) -> Result<(), Handover> {
        let m = work.active;
        for j in i..m - 1 {
            work.rows[j] = work.rows[j + 1];
            work.lambda[j] = work.lambda[j + 1];
            work.response[j] = work.response[j + 1];
        }
        // Delete row and column i of S.
        for a in 0..m {
            for b in i..m - 1 {
                work.schur[(a, b)] = work.schur[(a, b + 1)];
            }
        }
        for a in i..m - 1 {
            for b in 0..m - 1 {
                work.schur[(a, b)] = work.schur[(a + 1, b)];
            }
        }
        work.active = m - 1;
        for a in 0..work.active {
            for b in 0..=a {
                let mut v = work.schur[(a, b)];
                for c in 0..b {
                    v -= work.chol[(a, c)] * work.chol[(b, c)];
                }
                if a == b {
                    if v.is_nan() || v <= 0.0 {
                        return Err(Handover::Singular);
                    }
                    work.chol[(a, a)] = v.sqrt();
                } else {
                    work.chol[(a, b)] = v / work.chol[(b, b)];
                }
            }
        }
        Ok(())
    }

    /// The inactive row violated most (by more than `tol`, in the row's units per unit normal).
    fn most_violated(&self, work: &DualActiveSetMpc, tol: f64) -> Option<Row> {
        let mut best = None;
        let mut worst = tol;
        let is_active = |row: Row| work.rows[..work.active].contains(&row);
        for k in 0..HORIZON {
            for foot in 0..FEET {
                if !self.stance[k][foot] {
                    continue;
                }
                for r in 0..CONTACT_FORCE_ROWS {
                    let row = Row::Foot { k, foot, r };
                    let a = contact_force_row(self.mu, r);
                    let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                    let v = (self.row_value(row, &work.w) - self.row_bound(row)) / norm;
                    if v > worst && !is_active(row) {
                        worst = v;
                        best = Some(row);
                    }
                }
            }
            for j in 0..super::ANGLE_ROWS {
                let row = Row::Angle { k, j };
                let v = self.row_value(row, &work.w) - self.row_bound(row);
                if v > worst && !is_active(row) {
                    worst = v;
                    best = Some(row);
                }
            }
        }
        best
    }

    /// w = w_lq − K N_Aᵀλ_A at the active set's multipliers: the sum of the stored responses, or,
    /// for more than [`SWEEP_BREAK_EVEN`] rows, one sweep on the linear term Σ λ_i n_i.
    fn multiplier_iterate(&mut self, work: &mut DualActiveSetMpc) {
        if work.active <= SWEEP_BREAK_EVEN {
            work.w = work.w_lq;
            for i in 0..work.active {
                work.w.add_scaled(work.lambda[i], &work.response[i]);
            }
            return;
        }
        let mut gx = [V12::zeros(); HORIZON + 1];
        let mut gu = [V12::zeros(); HORIZON];
        let mut last = 0;
        for i in 0..work.active {
            last = last.max(self.add_normal(work.rows[i], work.lambda[i], &mut gx, &mut gu));
        }
        self.sweep(work, &gx, &gu, last);
        for k in 0..=HORIZON {
            work.w.x[k] = work.w_lq.x[k] + self.dx[k];
        }
        for k in 0..HORIZON {
            work.w.u[k] = work.w_lq.u[k] + self.du[k];
        }
    }

    /// (gx, gu) += a · n for the row's normal n; returns the row's step.
    fn add_normal(
        &self,
        row: Row,
        a: f64,
        gx: &mut [V12; HORIZON + 1],
        gu: &mut [V12; HORIZON],
    ) -> usize {
        match row {
            Row::Foot { k, foot, r } => {
                let n = contact_force_row(self.mu, r);
                for c in 0..3 {
                    gu[k][3 * foot + c] += a * n[c];
                }
                k
            }
            Row::Angle { k, j } => {
                let (i, sign) = ANGLE_ROW[j];
                gx[k + 1][i] += a * sign;
                k
            }
        }
    }

    /// One LQ step (into dx, du) for linear terms that vanish after step `last`: on the Cholesky
    /// factors for the first [`GAIN_BREAK_EVEN`] − 1 sweeps of a solve, then on the gains, which
    /// are formed once there.
    fn sweep(
        &mut self,
        work: &mut DualActiveSetMpc,
        gx: &[V12; HORIZON + 1],
        gu: &[V12; HORIZON],
        last: usize,
    ) {
        work.sweeps += 1;
        if work.sweeps < GAIN_BREAK_EVEN {
            self.lq_sweep_to(gx, gu, last);
            return;
        }
        if work.sweeps == GAIN_BREAK_EVEN {
            self.compute_gains();
        }
        self.gain_sweep(gx, gu, last);
    }

    /// −K n for the row's normal n: the LQ step for the linear term n.
    fn response_to(&mut self, row: Row, work: &mut DualActiveSetMpc) {
        let mut gx = [V12::zeros(); HORIZON + 1];
        let mut gu = [V12::zeros(); HORIZON];
        let last = self.add_normal(row, 1.0, &mut gx, &mut gu);
        self.sweep(work, &gx, &gu, last);
        let out = &mut work.response_p;
        out.x = self.dx;
        out.u = self.du;
    }

    /// nᵀw for the row.
    fn row_value(&self, row: Row, w: &Trajectory) -> f64 {
        match row {
            Row::Foot { k, foot, r } => foot_row_value(self.mu, r, &w.u[k], foot),
            Row::Angle { k, j } => {
                let (i, sign) = ANGLE_ROW[j];
                sign * w.x[k + 1][i]
            }
        }
    }

    fn row_bound(&self, row: Row) -> f64 {
        match row {
            Row::Foot { r, .. } => self.foot_h[r],
            Row::Angle { .. } => self.angle_h,
        }
    }
}

/// y ← L⁻¹ y on the leading m × m block.
fn forward_substitute(l: &SquareActive, m: usize, y: &mut [f64; MAX_ACTIVE]) {
    for i in 0..m {
        let mut v = y[i];
        for j in 0..i {
            v -= l[(i, j)] * y[j];
        }
        y[i] = v / l[(i, i)];
    }
}

/// y ← L⁻ᵀ y on the leading m × m block.
fn backward_substitute(l: &SquareActive, m: usize, y: &mut [f64; MAX_ACTIVE]) {
    for i in (0..m).rev() {
        let mut v = y[i];
        for j in i + 1..m {
            v -= l[(j, i)] * y[j];
        }
        y[i] = v / l[(i, i)];
    }
}
