//! A dense dual active-set solver for small, strictly convex QPs: the method of Goldfarb and
//! Idnani, "A numerically stable dual method for solving strictly convex quadratic programs"
//! (Math. Programming 27, 1983), written from the paper for fixed sizes known at compile time.
//!
//! Problem (the standard form of [`super`], split into its two blocks):
//!
//! ```text
//!     minimize    ½ xᵀ P x + qᵀ x
//!     subject to  A_eq x = b_eq        (ME rows)
//!                 A_in x ≤ b_in        (MI rows)
//! ```
//!
//! with P symmetric positive definite. Multipliers follow the standard form's sign convention
//! (`A x + s = b`): `P x + q + A_eqᵀ z_eq + A_inᵀ z_in = 0`, `z_in ≥ 0`, `z_in,i (b_in,i − a_iᵀx) = 0`;
//! `z_eq` is free. These are the `z` that Clarabel returns for the same problem.
//!
//! # Method
//!
//! The dual method starts at the unconstrained minimiser `x = −P⁻¹ q` (which is dual feasible for
//! the empty active set) and adds violated constraints one at a time, keeping the iterate the
//! minimiser over the current active set with non-negative multipliers; when a multiplier would
//! turn negative on the way, that constraint leaves the set first ("partial step"). The dual
//! objective increases strictly at every step of positive length, so no active set repeats (up
//! to degenerate steps of length zero, bounded by the iteration limit), and a violated
//! constraint that can be reached neither by a primal step nor by freeing an active one proves
//! the problem infeasible.
//!
//! All linear algebra runs on one factorisation:
//! - the Cholesky factor `P = L Lᵀ`, once per solve (a trailing diagonal block of P, like the
//!   WBC's force block, costs only its square roots);
//! - `J = L⁻ᵀ Q`, where `L⁻¹ N = Q [R; 0]` is a QR factorisation of the (transformed) normals `N`
//!   of the active constraints. Then `JᵀPJ = I`, `JᵀN = [R; 0]`, and with `d = Jᵀ a` for a new
//!   normal `a`, the primal step is `dx = −J₂ d₂` and the dual step `dz = −R⁻¹ d₁`.
//! - Adding a constraint rotates `d₂` onto its first entry (Givens rotations applied to the
//!   columns of `J₂`, which leaves `J₁` and `R` untouched) and appends `d₁, ‖d₂‖` as a column of
//!   `R`. Dropping one deletes its column of `R` and restores the triangle with Givens rotations
//!   on the rows of `R` and the matching columns of `J`. No factorisation is ever recomputed
//!   from scratch, and everything is orthogonal: the paper's numerical-stability argument.
//!
//! Equality constraints are all added first (their multipliers are free, they are never
//! dropped); a row that is linearly dependent on the previous ones is reported as
//! [`ActiveSetStatus::NumericalError`] (even when consistent). When nothing is violated any
//! more, the final point and multipliers are recomputed once directly from the factorisation
//! ("polish": `x = J₁ R⁻ᵀ b_A − J₂ J₂ᵀ q`, `z_A = −R⁻¹ (R⁻ᵀ b_A + J₁ᵀ q)`), which removes the
//! rounding accumulated over the steps, and feasibility is checked again.
//!
//! # Warm start
//!
//! [`ActiveSetSolver::solve_warm`] takes a guess of the active inequalities (the previous
//! control period's, say). After the equalities, the guessed rows are added to the factorisation
//! as if they were equalities (a row dependent on those already in is skipped), x is moved to the
//! minimiser over that set, and while some multiplier is negative the most negative one's row is
//! dropped and the minimiser recomputed. The result is dual feasible, which is all the dual
//! method needs from its start, so it continues from there as usual: the optimum is the same
//! (unique, P being positive definite), reached in as few steps as the guess is right. With a
//! correct guess the solve is the factorisation, one direct solve and one feasibility check.
//!
//! Storage is fixed-size (`nalgebra` `SMatrix`/`SVector`, const generics); [`ActiveSetSolver::solve`]
//! allocates nothing. For the WBC (N = 30, ME = 6, MI = 48) the solver is ≈ 30 kB and a
//! [`DenseQp`] ≈ 21 kB: keep them in a `Box` or a long-lived struct rather than on a small stack.

use clarabel::algebra::CscMatrix;
use nalgebra::{SMatrix, SVector};

use super::QpStatus;

/// Tolerances and limits. All tolerances are relative (scale-free). The defaults are tested on
/// P with condition numbers up to ~1e7 (the WBC's: task weights 1e-4 to 1e2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveSetSettings {
    /// Maximum number of active-set changes (one per constraint added, dropped or tried),
    /// equalities included. Default 200: ample for 30 variables (the WBC's QPs take 10 to 25,
    /// random dense QPs of that size with ~20 active rows 30 to 90);
    /// reaching it returns [`ActiveSetStatus::MaxIterations`] with the last (dual-feasible,
    /// possibly primal-infeasible) iterate.
    pub max_iterations: u32,
    /// Inequality `i` counts as violated when
    /// `a_iᵀx − b_i > feasibility_tol · (1 + |b_i| + ‖a_i‖₁ ‖x‖∞)`,
    /// i.e. relative to the size of the terms being compared (the rounding error of `a_iᵀx` is
    /// about `ε ‖a_i‖₁ ‖x‖∞`). Default 1e-10. The returned point satisfies every inequality to
    /// this tolerance, the active ones to rounding.
    pub feasibility_tol: f64,
    /// A constraint normal `a` is treated as linearly dependent on the active normals when
    /// `‖d₂‖ ≤ dependence_tol · ‖d‖` with `d = Jᵀ a` (the sine of the angle between `L⁻¹a` and the
    /// span of the active `L⁻¹aⱼ`). Default 1e-10 (rounding gives ~1e-16·√cond(P)). A dependent
    /// equality is an error; a dependent violated inequality can only enter by freeing an active
    /// one, and if none can be freed the problem is infeasible.
    pub dependence_tol: f64,
    /// P is rejected as [`ActiveSetStatus::NotPositiveDefinite`] when its Cholesky factorisation
    /// fails or a pivot satisfies `L_ii² < min_pivot · max_i P_ii` (numerically singular).
    /// Default 1e-14.
    pub min_pivot: f64,
    /// Recompute x and the multipliers from the factorisation at the end (see the module
    /// documentation). Default true.
    pub polish: bool,
}

impl Default for ActiveSetSettings {
    fn default() -> Self {
        ActiveSetSettings {
            max_iterations: 200,
            feasibility_tol: 1e-10,
            dependence_tol: 1e-10,
            min_pivot: 1e-14,
            polish: true,
        }
    }
}

/// Outcome of [`ActiveSetSolver::solve`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActiveSetStatus {
    /// No solve yet.
    #[default]
    NotSolved,
    /// x is optimal: KKT conditions hold to the tolerances of [`ActiveSetSettings`].
    Solved,
    /// The constraints admit no point (a violated inequality is implied infeasible by the active
    /// ones, equivalently the dual is unbounded).
    Infeasible,
    /// The iteration limit was reached.
    MaxIterations,
    /// P is not (numerically) positive definite.
    NotPositiveDefinite,
    /// Non-finite data, linearly dependent equality rows, or a non-finite result.
    NumericalError,
}

impl ActiveSetStatus {
    /// Whether the solution may be used.
    pub fn is_ok(self) -> bool {
        self == ActiveSetStatus::Solved
    }
}

impl From<ActiveSetStatus> for QpStatus {
    fn from(s: ActiveSetStatus) -> Self {
        match s {
            ActiveSetStatus::NotSolved => QpStatus::NotSolved,
            ActiveSetStatus::Solved => QpStatus::Solved,
            ActiveSetStatus::Infeasible => QpStatus::PrimalInfeasible,
            ActiveSetStatus::MaxIterations => QpStatus::MaxIterations,
            ActiveSetStatus::NotPositiveDefinite | ActiveSetStatus::NumericalError => {
                QpStatus::NumericalError
            }
        }
    }
}

/// The data of one QP (see the module documentation). P must be symmetric; the factorisation
/// reads its lower triangle, the objective all of it.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseQp<const N: usize, const ME: usize, const MI: usize> {
    pub p: SMatrix<f64, N, N>,
    pub q: SVector<f64, N>,
    pub a_eq: SMatrix<f64, ME, N>,
    pub b_eq: SVector<f64, ME>,
    pub a_in: SMatrix<f64, MI, N>,
    /// Right-hand side of `A_in x ≤ b_in`.
    pub b_in: SVector<f64, MI>,
}

impl<const N: usize, const ME: usize, const MI: usize> Default for DenseQp<N, ME, MI> {
    fn default() -> Self {
        Self::zeros()
    }
}

/// Residuals of the KKT conditions at a point (all ∞-norms, all ≥ 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KktResiduals {
    /// ‖P x + q + A_eqᵀ z_eq + A_inᵀ z_in‖∞.
    pub stationarity: f64,
    /// ‖A_eq x − b_eq‖∞.
    pub primal_eq: f64,
    /// max(0, max_i (A_in x − b_in)_i).
    pub primal_in: f64,
    /// max(0, −min_i z_in,i).
    pub dual: f64,
    /// max_i |z_in,i · (b_in − A_in x)_i|.
    pub complementarity: f64,
}

impl KktResiduals {
    pub fn max(&self) -> f64 {
        self.stationarity
            .max(self.primal_eq)
            .max(self.primal_in)
            .max(self.dual)
            .max(self.complementarity)
    }
}

impl<const N: usize, const ME: usize, const MI: usize> DenseQp<N, ME, MI> {
    pub fn zeros() -> Self {
        DenseQp {
            p: SMatrix::zeros(),
            q: SVector::zeros(),
            a_eq: SMatrix::zeros(),
            b_eq: SVector::zeros(),
            a_in: SMatrix::zeros(),
            b_in: SVector::zeros(),
        }
    }

    pub fn new(
        p: SMatrix<f64, N, N>,
        q: SVector<f64, N>,
        a_eq: SMatrix<f64, ME, N>,
        b_eq: SVector<f64, ME>,
        a_in: SMatrix<f64, MI, N>,
        b_in: SVector<f64, MI>,
    ) -> Self {
        DenseQp {
            p,
            q,
            a_eq,
            b_eq,
            a_in,
            b_in,
        }
    }

    /// From the standard form of [`super`]: `A x + s = b`, the first `ME` rows of `A` equalities,
    /// the remaining `MI` rows `A x ≤ b`. `M` must equal `ME + MI` (checked at compile time).
    /// P must be the full symmetric matrix.
    pub fn from_standard_form<const M: usize>(
        p: &SMatrix<f64, N, N>,
        q: &SVector<f64, N>,
        a: &SMatrix<f64, M, N>,
        b: &SVector<f64, M>,
    ) -> Self {
        let mut qp = Self::zeros();
        qp.set_standard_form(p, q, a, b);
        qp
    }

    /// In-place (allocation-free) version of [`Self::from_standard_form`].
    pub fn set_standard_form<const M: usize>(
        &mut self,
        p: &SMatrix<f64, N, N>,
        q: &SVector<f64, N>,
        a: &SMatrix<f64, M, N>,
        b: &SVector<f64, M>,
    ) {
        const { assert!(M == ME + MI, "standard form needs M = ME + MI rows") };
        self.p.copy_from(p);
        self.q.copy_from(q);
        self.a_eq.copy_from(&a.fixed_rows::<ME>(0));
        self.b_eq.copy_from(&b.fixed_rows::<ME>(0));
        self.a_in.copy_from(&a.fixed_rows::<MI>(ME));
        self.b_in.copy_from(&b.fixed_rows::<MI>(ME));
    }

    /// Load the project's sparse standard form (as held by [`super::QpSolver`]): `p` the upper
    /// triangle of P in CSC (a full symmetric P works too), `a` all `ME + MI` rows in CSC, first
    /// `ME` of them equalities. Allocation-free. Panics on mismatched dimensions.
    pub fn set_from_csc(&mut self, p: &CscMatrix<f64>, q: &[f64], a: &CscMatrix<f64>, b: &[f64]) {
        assert!(
            p.m == N && p.n == N,
            "P is {}x{}, expected {N}x{N}",
            p.m,
            p.n
        );
        assert!(
            a.m == ME + MI && a.n == N,
            "A is {}x{}, expected {}x{N}",
            a.m,
            a.n,
            ME + MI
        );
        assert!(
            q.len() == N && b.len() == ME + MI,
            "q or b has the wrong length"
        );
        self.p.fill(0.0);
        for c in 0..N {
            for k in p.colptr[c]..p.colptr[c + 1] {
                let r = p.rowval[k];
                self.p[(r, c)] = p.nzval[k];
                self.p[(c, r)] = p.nzval[k];
            }
        }
        self.q.copy_from_slice(q);
        self.a_eq.fill(0.0);
        self.a_in.fill(0.0);
        for c in 0..N {
            for k in a.colptr[c]..a.colptr[c + 1] {
                let r = a.rowval[k];
                if r < ME {
                    self.a_eq[(r, c)] += a.nzval[k];
                } else {
                    self.a_in[(r - ME, c)] += a.nzval[k];
                }
            }
        }
        self.b_eq.copy_from_slice(&b[..ME]);
        self.b_in.copy_from_slice(&b[ME..]);
    }

    /// ½ xᵀ P x + qᵀ x.
    pub fn objective(&self, x: &SVector<f64, N>) -> f64 {
        let mut px = SVector::<f64, N>::zeros();
        px.gemv(1.0, &self.p, x, 0.0);
        0.5 * x.dot(&px) + self.q.dot(x)
    }

    /// Whether all data are finite.
    pub fn is_finite(&self) -> bool {
        let fin = |s: &[f64]| s.iter().all(|v| v.is_finite());
        fin(self.p.as_slice())
            && fin(self.q.as_slice())
            && fin(self.a_eq.as_slice())
            && fin(self.b_eq.as_slice())
            && fin(self.a_in.as_slice())
            && fin(self.b_in.as_slice())
    }

    /// KKT residuals of (x, z_eq, z_in) for this QP. Allocation-free.
    pub fn kkt_residuals(
        &self,
        x: &SVector<f64, N>,
        z_eq: &SVector<f64, ME>,
        z_in: &SVector<f64, MI>,
    ) -> KktResiduals {
        let mut g = self.q;
        g.gemv(1.0, &self.p, x, 1.0);
        g.gemv_tr(1.0, &self.a_eq, z_eq, 1.0);
        g.gemv_tr(1.0, &self.a_in, z_in, 1.0);
        let mut r_eq = self.b_eq;
        r_eq.gemv(1.0, &self.a_eq, x, -1.0);
        let mut r_in = self.b_in;
        r_in.gemv(1.0, &self.a_in, x, -1.0); // A_in x − b_in
        let mut res = KktResiduals {
            stationarity: g.amax(),
            primal_eq: r_eq.amax(),
            ..Default::default()
        };
        for i in 0..MI {
            res.primal_in = res.primal_in.max(r_in[i]);
            res.dual = res.dual.max(-z_in[i]);
            res.complementarity = res.complementarity.max((z_in[i] * r_in[i]).abs());
        }
        res
    }
}

/// The result of a solve. Fields other than `status` and `iterations` are meaningful when
/// `status` is [`ActiveSetStatus::Solved`]; otherwise they hold the last (finite) iterate, or
/// zeros if there was none.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveSetSolution<const N: usize, const ME: usize, const MI: usize> {
    pub status: ActiveSetStatus,
    pub x: SVector<f64, N>,
    /// Equality multipliers (free sign).
    pub z_eq: SVector<f64, ME>,
    /// Inequality multipliers, ≥ 0, zero on inactive rows.
    pub z_in: SVector<f64, MI>,
    /// ½ xᵀ P x + qᵀ x.
    pub objective: f64,
    /// Active-set changes performed (see [`ActiveSetSettings::max_iterations`]).
    pub iterations: u32,
    /// `active[i]`: inequality `i` is in the final active set.
    pub active: [bool; MI],
    /// The active inequalities in the order they entered (first `num_active` entries).
    pub active_order: [usize; N],
    pub num_active: usize,
}

impl<const N: usize, const ME: usize, const MI: usize> ActiveSetSolution<N, ME, MI> {
    fn new() -> Self {
        ActiveSetSolution {
            status: ActiveSetStatus::NotSolved,
            x: SVector::zeros(),
            z_eq: SVector::zeros(),
            z_in: SVector::zeros(),
            objective: 0.0,
            iterations: 0,
            active: [false; MI],
            active_order: [0; N],
            num_active: 0,
        }
    }

    /// The active inequalities (indices into the rows of `A_in`), in the order they entered.
    pub fn active_inequalities(&self) -> &[usize] {
        &self.active_order[..self.num_active]
    }

    /// The multipliers in the standard form's row order, `[z_eq; z_in]` (`out.len() == ME + MI`).
    pub fn write_standard_z(&self, out: &mut [f64]) {
        assert_eq!(out.len(), ME + MI);
        out[..ME].copy_from_slice(self.z_eq.as_slice());
        out[ME..].copy_from_slice(self.z_in.as_slice());
    }
}

/// The solver: settings, factorisation workspace and the last solution. Build once, call
/// [`Self::solve`] every control period.
#[derive(Debug, Clone)]
pub struct ActiveSetSolver<const N: usize, const ME: usize, const MI: usize> {
    pub settings: ActiveSetSettings,
    /// `J = L⁻ᵀ Q` (see the module documentation).
    j: SMatrix<f64, N, N>,
    /// The Cholesky factor `L` of `P` (lower triangle used).
    l: SMatrix<f64, N, N>,
    /// Upper triangular, `k × k` block used.
    r: SMatrix<f64, N, N>,
    /// `A_inᵀ`, so that each inequality normal is a contiguous column.
    at: SMatrix<f64, N, MI>,
    /// ‖a_i‖₁ and ‖a_i‖₂ of the inequality rows.
    norm1: SVector<f64, MI>,
    norm2: SVector<f64, MI>,
    /// Number of active constraints (equalities included).
    k: usize,
    /// Active constraints by position: `< ME` an equality, else `ME + inequality index`.
    act: [usize; N],
    /// Multipliers of the active constraints, by position.
    u: SVector<f64, N>,
    /// Work vectors.
    d: SVector<f64, N>,
    /// `w = Jᵀ q` ([`Self::active_set_point`]).
    w: SVector<f64, N>,
    /// `y = [R⁻ᵀ b_A; −J₂ᵀ q]` ([`Self::active_set_point`]).
    y: SVector<f64, N>,
    /// The nonzero entries of `normal` (first `normal_nnz`), when it is sparse.
    normal_nz: [usize; N],
    normal_nnz: usize,
    dz: SVector<f64, N>,
    dx: SVector<f64, N>,
    normal: SVector<f64, N>,
    slack: SVector<f64, MI>,
    sol: ActiveSetSolution<N, ME, MI>,
}

impl<const N: usize, const ME: usize, const MI: usize> Default for ActiveSetSolver<N, ME, MI> {
    fn default() -> Self {
        Self::new(ActiveSetSettings::default())
    }
}

/// Givens rotation (c, s, h) with `[c s; −s c] [a; b] = [h; 0]`.
#[inline]
fn givens(a: f64, b: f64) -> (f64, f64, f64) {
    if b == 0.0 {
        return (1.0, 0.0, a);
    }
    let h = (a * a + b * b).sqrt();
    (a / h, b / h, h)
}

/// Rotate two columns: `(x, y) ← (c x + s y, −s x + c y)`.
#[inline]
fn rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    for (xi, yi) in x.iter_mut().zip(y.iter_mut()) {
        let (a, b) = (*xi, *yi);
        *xi = c * a + s * b;
        *yi = c * b - s * a;
    }
}

/// Dot product with four independent accumulators (lets the compiler vectorise it).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ar, br) = (ac.remainder(), bc.remainder());
    for (x, y) in ac.zip(bc) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (x, y) in ar.iter().zip(br) {
        s += x * y;
    }
    s
}

impl<const N: usize, const ME: usize, const MI: usize> ActiveSetSolver<N, ME, MI> {
    pub fn new(settings: ActiveSetSettings) -> Self {
        ActiveSetSolver {
            settings,
            j: SMatrix::zeros(),
            l: SMatrix::zeros(),
            r: SMatrix::zeros(),
            at: SMatrix::zeros(),
            norm1: SVector::zeros(),
            norm2: SVector::zeros(),
            k: 0,
            act: [0; N],
            u: SVector::zeros(),
            d: SVector::zeros(),
            w: SVector::zeros(),
            y: SVector::zeros(),
            normal_nz: [0; N],
            normal_nnz: 0,
            dz: SVector::zeros(),
            dx: SVector::zeros(),
            normal: SVector::zeros(),
            slack: SVector::zeros(),
            sol: ActiveSetSolution::new(),
        }
    }

    /// The last solution.
    pub fn solution(&self) -> &ActiveSetSolution<N, ME, MI> {
        &self.sol
    }

    /// Solve `qp` from the empty active set. Allocates nothing.
    pub fn solve(&mut self, qp: &DenseQp<N, ME, MI>) -> &ActiveSetSolution<N, ME, MI> {
        self.solve_warm(qp, &[])
    }

    /// Solve `qp` starting from a guessed active set `guess` (indices into the rows of `A_in`,
    /// typically the previous solution's [`ActiveSetSolution::active_inequalities`]): see
    /// "Warm start" in the module documentation. The optimum is the same as from a cold start
    /// (to rounding); only the path to it, and so its cost, changes. Indices out of range or
    /// repeated are ignored. Allocates nothing.
    pub fn solve_warm(
        &mut self,
        qp: &DenseQp<N, ME, MI>,
        guess: &[usize],
    ) -> &ActiveSetSolution<N, ME, MI> {
        let status = self.run(qp, guess);
        self.finish(qp, status);
        &self.sol
    }

    /// Column `c` of J.
    #[inline]
    fn j_col(&self, c: usize) -> &[f64] {
        &self.j.as_slice()[c * N..(c + 1) * N]
    }

    /// Rotate columns `c` and `c + 1` of J.
    #[inline]
    fn rotate_j(&mut self, c: usize, cs: f64, sn: f64) {
        let (left, right) = self.j.as_mut_slice().split_at_mut((c + 1) * N);
        rotate(&mut left[c * N..], &mut right[..N], cs, sn);
    }

    /// dz[..k] ← R⁻¹ dz[..k], with R the leading k × k upper triangle (column-major): back
    /// substitution by columns.
    fn back_substitute_r(&mut self, k: usize) {
        for c in (0..k).rev() {
            let rc = &self.r.as_slice()[c * N..c * N + c + 1];
            let v = self.dz[c] / rc[c];
            self.dz[c] = v;
            for i in 0..c {
                self.dz[i] -= rc[i] * v;
            }
        }
    }

    /// `d = Jᵀ a` for the normal `a` in `self.normal`; returns (‖d₂‖², ‖d‖²). A normal with few
    /// nonzeros (the WBC's friction and force rows have 1 to 3 of 30) is applied as a sum of
    /// rows of J, N·nnz instead of N² multiplications.
    fn project_normal(&mut self) -> (f64, f64) {
        let k = self.k;
        self.normal_nnz = 0;
        for c in 0..N {
            if self.normal[c] != 0.0 {
                self.normal_nz[self.normal_nnz] = c;
                self.normal_nnz += 1;
            }
        }
        if 2 * self.normal_nnz < N {
            let js = self.j.as_slice();
            for c in 0..N {
                let jc = &js[c * N..(c + 1) * N];
                let mut s = 0.0;
                for &r in &self.normal_nz[..self.normal_nnz] {
                    s += jc[r] * self.normal[r];
                }
                self.d[c] = s;
            }
        } else {
            for c in 0..N {
                self.d[c] = dot(self.j_col(c), self.normal.as_slice());
            }
        }
        let d2sq: f64 = (k..N).map(|c| self.d[c] * self.d[c]).sum();
        let d1sq: f64 = (0..k).map(|c| self.d[c] * self.d[c]).sum();
        (d2sq, d1sq + d2sq)
    }

    /// For the normal in `self.normal`: `d = Jᵀ a`, `dz[..k] = −R⁻¹ d₁`, `dx = −J₂ d₂`.
    /// Returns (‖d₂‖², ‖d‖²).
    fn step_directions(&mut self) -> (f64, f64) {
        let k = self.k;
        let norms = self.project_normal();
        // dz = −R⁻¹ d₁, by columns (R is column-major).
        for i in 0..k {
            self.dz[i] = -self.d[i];
        }
        self.back_substitute_r(k);
        // dx = −J₂ d₂.
        self.dx.fill(0.0);
        for c in k..N {
            let dc = -self.d[c];
            if dc != 0.0 {
                let jc = &self.j.as_slice()[c * N..(c + 1) * N];
                for (x, y) in self.dx.iter_mut().zip(jc) {
                    *x += dc * y;
                }
            }
        }
        norms
    }

    /// Append the constraint whose `d = Jᵀ a` is in `self.d` (position `k`).
    fn add_constraint(&mut self, index: usize, multiplier: f64) {
        let k = self.k;
        debug_assert!(k < N);
        for i in (k + 1..N).rev() {
            let (cs, sn, h) = givens(self.d[i - 1], self.d[i]);
            if sn == 0.0 {
                continue;
            }
            self.d[i - 1] = h;
            self.d[i] = 0.0;
            self.rotate_j(i - 1, cs, sn);
        }
        for i in 0..=k {
            self.r[(i, k)] = self.d[i];
        }
        self.act[k] = index;
        self.u[k] = multiplier;
        self.k = k + 1;
    }

    /// Remove the active constraint at position `l` (an inequality).
    fn drop_constraint(&mut self, l: usize) {
        debug_assert!(l >= ME && l < self.k);
        let old_k = self.k;
        for c in l..old_k - 1 {
            for i in 0..=c + 1 {
                self.r[(i, c)] = self.r[(i, c + 1)];
            }
            self.act[c] = self.act[c + 1];
            self.u[c] = self.u[c + 1];
        }
        let k = old_k - 1;
        self.k = k;
        // Columns l..k now have a subdiagonal entry at (c + 1, c): rotate it away.
        for c in l..k {
            let (cs, sn, h) = givens(self.r[(c, c)], self.r[(c + 1, c)]);
            self.r[(c, c)] = h;
            self.r[(c + 1, c)] = 0.0;
            if sn == 0.0 {
                continue;
            }
            for jj in c + 1..k {
                let (a, b) = (self.r[(c, jj)], self.r[(c + 1, jj)]);
                self.r[(c, jj)] = cs * a + sn * b;
                self.r[(c + 1, jj)] = cs * b - sn * a;
            }
            self.rotate_j(c, cs, sn);
        }
    }

    /// The minimiser over the current active set, as equalities, straight from the
    /// factorisation: `x = J₁ R⁻ᵀ b_A − J₂ J₂ᵀ q` into `self.dx`, the multipliers
    /// `z_A = −R⁻¹ (R⁻ᵀ b_A + J₁ᵀ q)` (of either sign) into `self.dz[..k]`. Returns whether both
    /// are finite.
    fn active_set_point(&mut self, qp: &DenseQp<N, ME, MI>) -> bool {
        let k = self.k;
        for c in 0..N {
            self.w[c] = dot(self.j_col(c), qp.q.as_slice());
        }
        // y₁ = R⁻ᵀ b_A (forward substitution; column i of R is row i of Rᵀ).
        for i in 0..k {
            let a = self.act[i];
            let bi = if a < ME { qp.b_eq[a] } else { qp.b_in[a - ME] };
            let ri = &self.r.as_slice()[i * N..i * N + i + 1];
            let s = bi - dot(&ri[..i], &self.y.as_slice()[..i]);
            self.y[i] = s / ri[i];
        }
        for c in k..N {
            self.y[c] = -self.w[c];
        }
        // z = −R⁻¹ (y₁ + w₁), back substitution by columns.
        for i in 0..k {
            self.dz[i] = -(self.y[i] + self.w[i]);
        }
        self.back_substitute_r(k);
        self.dx.gemv(1.0, &self.j, &self.y, 0.0);
        self.dx.iter().all(|v| v.is_finite()) && self.dz.rows(0, k).iter().all(|v| v.is_finite())
    }

    /// Recompute x and the active multipliers from the factorisation.
    fn polish(&mut self, qp: &DenseQp<N, ME, MI>) {
        if self.active_set_point(qp) {
            self.sol.x.copy_from(&self.dx);
            for i in 0..self.k {
                self.u[i] = if i < ME {
                    self.dz[i]
                } else {
                    self.dz[i].max(0.0)
                };
            }
        }
    }

    /// Warm start: add the guessed inequalities to the factorisation (skipping any that are
    /// already active or dependent on the active ones), then move to the minimiser over that
    /// set and drop, one at a time, the constraint with the most negative multiplier until all
    /// are non-negative. What is left is a dual-feasible start for the dual method (x minimises
    /// the cost over its active set with multipliers ≥ 0), exactly what a cold start reaches
    /// after its first steps. Returns false when the point is not finite.
    fn warm_start(&mut self, qp: &DenseQp<N, ME, MI>, guess: &[usize]) -> bool {
        let dep = self.settings.dependence_tol;
        for &i in guess {
            if i >= MI || self.sol.active[i] || self.k >= N {
                continue;
            }
            self.normal.copy_from(&self.at.column(i));
            self.sol.iterations += 1;
            let (d2sq, dsq) = self.project_normal();
            if dsq > 0.0 && d2sq > dep * dep * dsq {
                self.add_constraint(ME + i, 0.0);
                self.sol.active[i] = true;
            }
        }
        loop {
            if !self.active_set_point(qp) {
                return false;
            }
            let mut worst: Option<usize> = None;
            for pos in ME..self.k {
                if self.dz[pos] < worst.map_or(0.0, |w| self.dz[w]) {
                    worst = Some(pos);
                }
            }
            let Some(l) = worst else {
                break;
            };
            self.sol.iterations += 1;
            self.sol.active[self.act[l] - ME] = false;
            self.drop_constraint(l);
        }
        self.sol.x.copy_from(&self.dx);
        for i in 0..self.k {
            self.u[i] = self.dz[i];
        }
        true
    }

    /// `P = L Lᵀ` into `self.l` and `J = L⁻ᵀ` into `self.j` (upper triangular: `Lᵀ J = I`).
    /// A trailing block of P that is diagonal (the WBC's force block, `w_f I`) is factored as
    /// square roots, and its part of J as reciprocals: exactly what the full factorisation
    /// gives there, as its off-diagonal entries are zeros. Returns false if P is not
    /// (numerically) positive definite.
    fn factor_hessian(&mut self, p: &SMatrix<f64, N, N>) -> bool {
        // Start of the diagonal tail: rows s.. have no entry left of their diagonal.
        let mut s = N;
        while s > 0 && (0..s - 1).all(|c| p[(s - 1, c)] == 0.0) {
            s -= 1;
        }
        let max_diag = (0..N).map(|i| p[(i, i)]).fold(0.0, f64::max);
        let min_pivot = self.settings.min_pivot * max_diag;
        self.l.fill(0.0);
        let ls = self.l.as_mut_slice();
        // Left-looking Cholesky of the leading s × s block, by columns.
        for c in 0..s {
            for r in c..s {
                ls[c * N + r] = p[(r, c)];
            }
            for m in 0..c {
                let lcm = ls[m * N + c];
                if lcm != 0.0 {
                    let (left, right) = ls.split_at_mut(c * N);
                    let col_m = &left[m * N..m * N + N];
                    for r in c..s {
                        right[r] -= lcm * col_m[r];
                    }
                }
            }
            let pivot = ls[c * N + c];
            if !(pivot.is_finite() && pivot > 0.0 && pivot >= min_pivot) {
                return false;
            }
            let lcc = pivot.sqrt();
            ls[c * N + c] = lcc;
            for r in c + 1..s {
                ls[c * N + r] /= lcc;
            }
        }
        for c in s..N {
            let pivot = p[(c, c)];
            if !(pivot.is_finite() && pivot > 0.0 && pivot >= min_pivot) {
                return false;
            }
            ls[c * N + c] = pivot.sqrt();
        }
        self.j.fill(0.0);
        let ls = self.l.as_slice();
        let js = self.j.as_mut_slice();
        for c in 0..N {
            let jc = &mut js[c * N..(c + 1) * N];
            jc[c] = 1.0 / ls[c * N + c];
            if c < s {
                for i in (0..c).rev() {
                    let li = &ls[i * N..(i + 1) * N]; // column i of L
                    let sum = dot(&li[i + 1..=c], &jc[i + 1..=c]);
                    jc[i] = -sum / li[i];
                }
            }
        }
        true
    }

    fn run(&mut self, qp: &DenseQp<N, ME, MI>, guess: &[usize]) -> ActiveSetStatus {
        let st = self.settings;
        self.sol.iterations = 0;
        self.k = 0;
        self.sol.active = [false; MI];
        self.sol.x.fill(0.0);
        if !qp.is_finite() {
            return ActiveSetStatus::NumericalError;
        }
        if !self.factor_hessian(&qp.p) {
            return ActiveSetStatus::NotPositiveDefinite;
        }

        // Unconstrained minimiser x = −J Jᵀ q (where the cold start's steps begin).
        let warm = !guess.is_empty();
        if !warm {
            for c in 0..N {
                self.d[c] = -dot(self.j_col(c), qp.q.as_slice());
            }
            self.sol.x.gemv(1.0, &self.j, &self.d, 0.0);
        }

        // Inequality normals as columns, and their norms.
        qp.a_in.transpose_to(&mut self.at);
        for i in 0..MI {
            let col = &self.at.as_slice()[i * N..(i + 1) * N];
            self.norm1[i] = col.iter().map(|v| v.abs()).sum();
            self.norm2[i] = dot(col, col).sqrt();
        }

        // Equalities: all of them, in order, with full steps of either sign. A warm start
        // computes its point from the factorisation afterwards, so it only factors them in.
        for e in 0..ME {
            for c in 0..N {
                self.normal[c] = qp.a_eq[(e, c)];
            }
            self.sol.iterations += 1;
            let (d2sq, dsq) = if warm {
                self.project_normal()
            } else {
                self.step_directions()
            };
            let dep = st.dependence_tol;
            let independent = dsq > 0.0 && d2sq > dep * dep * dsq;
            if !independent {
                return ActiveSetStatus::NumericalError;
            }
            if warm {
                self.add_constraint(e, 0.0);
                continue;
            }
            let s = self.normal.dot(&self.sol.x) - qp.b_eq[e];
            let t = s / d2sq;
            self.sol.x.axpy(t, &self.dx, 1.0);
            for i in 0..self.k {
                self.u[i] += t * self.dz[i];
            }
            self.add_constraint(e, t);
        }

        // A warm start ends on a point computed like the polish.
        let mut polished = false;
        if warm {
            if !self.warm_start(qp, guess) {
                return ActiveSetStatus::NumericalError;
            }
            polished = true;
        }
        loop {
            // The most violated inequality (violation scaled by ‖a_i‖₂).
            for i in 0..MI {
                let ai = &self.at.as_slice()[i * N..(i + 1) * N];
                self.slack[i] = dot(ai, self.sol.x.as_slice()) - qp.b_in[i]; // A_in x − b_in
            }
            let xinf = self.sol.x.amax();
            let mut best: Option<usize> = None;
            let mut best_score = 0.0;
            for i in 0..MI {
                if self.sol.active[i] {
                    continue;
                }
                let v = self.slack[i];
                let tol = st.feasibility_tol * (1.0 + qp.b_in[i].abs() + self.norm1[i] * xinf);
                if v > tol {
                    let score = v / if self.norm2[i] > 0.0 {
                        self.norm2[i]
                    } else {
                        1.0
                    };
                    if score > best_score {
                        best_score = score;
                        best = Some(i);
                    }
                }
            }
            let Some(p) = best else {
                if st.polish && !polished {
                    self.polish(qp);
                    polished = true;
                    continue;
                }
                return ActiveSetStatus::Solved;
            };
            polished = false;

            // Bring p in, freeing blocking constraints on the way.
            let mut zp = 0.0;
            let mut sp = self.slack[p];
            self.normal.copy_from(&self.at.column(p));
            loop {
                if self.sol.iterations >= st.max_iterations {
                    return ActiveSetStatus::MaxIterations;
                }
                self.sol.iterations += 1;
                let (d2sq, dsq) = self.step_directions();
                let dep = st.dependence_tol;
                let primal = d2sq > dep * dep * dsq && dsq > 0.0;
                let t_full = if primal {
                    sp.max(0.0) / d2sq
                } else {
                    f64::INFINITY
                };
                let mut t_part = f64::INFINITY;
                let mut blocking = None;
                for pos in ME..self.k {
                    if self.dz[pos] < 0.0 {
                        let t = self.u[pos] / -self.dz[pos];
                        if t < t_part {
                            t_part = t;
                            blocking = Some(pos);
                        }
                    }
                }
                match blocking {
                    Some(l) if t_part < t_full => {
                        let t = t_part.max(0.0);
                        if primal {
                            self.sol.x.axpy(t, &self.dx, 1.0);
                        }
                        for i in 0..self.k {
                            self.u[i] += t * self.dz[i];
                        }
                        zp += t;
                        self.sol.active[self.act[l] - ME] = false;
                        self.drop_constraint(l);
                        sp = self.normal.dot(&self.sol.x) - qp.b_in[p];
                    }
                    _ if primal => {
                        let t = t_full;
                        self.sol.x.axpy(t, &self.dx, 1.0);
                        for i in 0..self.k {
                            self.u[i] += t * self.dz[i];
                        }
                        zp += t;
                        self.add_constraint(ME + p, zp);
                        self.sol.active[p] = true;
                        break;
                    }
                    _ => return ActiveSetStatus::Infeasible,
                }
            }
        }
    }

    fn finish(&mut self, qp: &DenseQp<N, ME, MI>, mut status: ActiveSetStatus) {
        let sol = &mut self.sol;
        sol.z_eq.fill(0.0);
        sol.z_in.fill(0.0);
        sol.active = [false; MI];
        sol.num_active = 0;
        for pos in 0..self.k {
            let a = self.act[pos];
            if a < ME {
                sol.z_eq[a] = self.u[pos];
            } else {
                sol.z_in[a - ME] = self.u[pos];
                sol.active[a - ME] = true;
                sol.active_order[sol.num_active] = a - ME;
                sol.num_active += 1;
            }
        }
        let finite = sol.x.iter().all(|v| v.is_finite())
            && sol.z_eq.iter().all(|v| v.is_finite())
            && sol.z_in.iter().all(|v| v.is_finite());
        if !finite {
            if status == ActiveSetStatus::Solved {
                status = ActiveSetStatus::NumericalError;
            }
            sol.x.fill(0.0);
            sol.z_eq.fill(0.0);
            sol.z_in.fill(0.0);
            sol.active = [false; MI];
            sol.num_active = 0;
        }
        sol.objective = if status == ActiveSetStatus::NumericalError && !finite {
            0.0
        } else {
            qp.objective(&sol.x)
        };
        if !sol.objective.is_finite() {
            sol.objective = 0.0;
            if status == ActiveSetStatus::Solved {
                status = ActiveSetStatus::NumericalError;
            }
        }
        sol.status = status;
    }
}
