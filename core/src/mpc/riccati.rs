//! The MPC's QP solved by a primal-dual interior-point method whose Newton systems are solved by
//! a Riccati recursion over the 21 steps: the structure-exploiting path (as in HPIPM, Frison and
//! Diehl 2020), beside Clarabel on the sparse standard form ([`super::qp`]), which stays the
//! reference. Both solve the same problem; `gaits-verify qp` checks either against OSQP and
//! CasADi.
//!
//! # Problem, in stages
//!
//! ```text
//! minimize    Σ_{k=1..N} ½‖x_k − x_ref,k‖²_Q + Σ_{k=0..N−1} ½ R ‖u_k‖²
//! subject to  x_{k+1} = Ā_k x_k + B̄_k u_k + c        (x_0 given; Ā = I + A dt, B̄ = B dt, c = g dt)
//!             G u_k ≤ h      per stance foot: the friction pyramid, f_min ≤ f_z ≤ f_max (6 rows)
//!             E x_k ≤ e      ±roll, ±pitch ≤ limit (4 rows), k = 1..N
//!             u_k,foot = 0   per swing foot
//! ```
//!
//! A swing foot's force is zero: its columns of B̄ are dropped and it has no rows, so its Newton
//! step is always zero (its Hessian is R > 0 and its gradient R·0 = 0).
//!
//! # Method
//!
//! Mehrotra's predictor-corrector on the inequalities (slacks s > 0, multipliers z > 0), with the
//! iterate kept dynamically feasible: the start is a rollout of the dynamics, every Newton step
//! satisfies the linearized (= exact, the dynamics are linear) dynamics with Δx_0 = 0, so no
//! dynamics residual ever appears and their multipliers are only needed for the stopping test.
//! Eliminating Δs and Δz leaves, per iteration, an equality-constrained QP in (Δx, Δu) with
//! stage-wise Hessians Q̃_k = Q + Eᵀ W E and R̃_k = R I + Gᵀ W G (W = Z S⁻¹), solved by one
//! backward Riccati sweep (factorisation, shared by predictor and corrector) and two cheap
//! right-hand-side sweeps. Cost per iteration: O(N n³) with n = 12, against a sparse LDLᵀ of the
//! 1,344-row KKT system for Clarabel.
//!
//! # Stopping and output
//!
//! The dynamics multipliers ν follow from stationarity in the states by a backward sweep, and the
//! remaining (force) stationarity residual, the inequality residual and the gap s ᵀz are tested
//! against [`RiccatiSettings`]. The solution is written in the standard form's variable and row
//! order (states, forces; dynamics, pins, foot rows, roll/pitch rows), multipliers included, so
//! the QP dump and its KKT check are the same as for Clarabel. Storage is fixed-size; a solve
//! allocates nothing.

use super::model::{angular_input_block, world_inertia_inverse, yaw_rotation};
use super::qp::{force_index, state_index, MpcInputs, HORIZON, NU, N_DYNAMICS_ROWS, N_EQUALITIES};
use super::state::NX;
use crate::qp::{contact_force_row, QpStatus, SolveSummary, CONTACT_FORCE_ROWS};
use nalgebra::{Matrix6, SMatrix, SVector, Vector3};

mod dual_active_set;
pub use dual_active_set::{DualActiveSetMpc, DualActiveSetSettings, MAX_ACTIVE};

type M12 = SMatrix<f64, 12, 12>;
type V12 = SVector<f64, 12>;

// Structure used by the Riccati sweep: Ā = [I X; 0 I] with X = blkdiag(R_z(ψ)ᵀ dt, I dt) (6 × 6),
// and B̄ is zero in its first six rows (forces act on ω and v only). The products below use the
// blocks, which halves the work of the dense 12 × 12 ones.

/// M Ā.
fn mul_a(m: &M12, x: &Matrix6<f64>) -> M12 {
    let mut out = *m;
    let left = m.fixed_view::<12, 6>(0, 0) * x;
    let mut right = out.fixed_view_mut::<12, 6>(0, 6);
    right += left;
    out
}

/// Āᵀ M.
fn a_tr_mul(x: &Matrix6<f64>, m: &M12) -> M12 {
    let mut out = *m;
    let top = x.tr_mul(&m.fixed_view::<6, 12>(0, 0));
    let mut bottom = out.fixed_view_mut::<6, 12>(6, 0);
    bottom += top;
    out
}

/// M B̄ (B̄'s first six rows are zero).
fn mul_b(m: &M12, b: &M12) -> M12 {
    m.fixed_view::<12, 6>(0, 6) * b.fixed_view::<6, 12>(6, 0)
}

/// B̄ᵀ M.
fn b_tr_mul(b: &M12, m: &M12) -> M12 {
    b.fixed_view::<6, 12>(6, 0)
        .tr_mul(&m.fixed_view::<6, 12>(6, 0))
}

const FEET: usize = 4;
const FOOT_ROWS: usize = FEET * CONTACT_FORCE_ROWS;
/// ±roll, ±pitch.
const ANGLE_ROWS: usize = 4;

/// Stopping rule and limits. The defaults match the accuracy the verification asks of every MPC
/// solution (forces within 1e-4·m·g of OSQP and CasADi), with margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RiccatiSettings {
    /// Inequality residual ‖G w + s − h‖∞ and force stationarity residual, relative to
    /// max(1, ‖h‖∞) and max(1, ‖∇f‖∞). Default 1e-9.
    pub tol_feas: f64,
    /// Duality gap sᵀz: stop when below this absolute value (default 1e-9, cost units) …
    pub tol_gap_abs: f64,
    /// … or below this times |objective| (default 1e-12). Why the gap is judged (almost)
    /// absolutely: the cost is flat along the forces (R = 1e-5 N⁻²), a force error δf costs only
    /// ~R δf², so a gap of 1e-9 is what keeps δf near 0.01 N. At 1e-10 |J| (|J| ~ 3e3 on motion-
    /// matching QPs) the solver stopped with forces 3.5e-4·m·g from OSQP's, against the
    /// verification's 1e-4·m·g.
    pub tol_gap_rel: f64,
    /// At most this many iterations (default 50; the walking QPs take 8 to 14), then
    /// [`QpStatus::MaxIterations`].
    pub max_iter: u32,
    /// Fraction of the step to the boundary of s, z > 0 that is taken (default 0.99).
    pub step_fraction: f64,
}

impl Default for RiccatiSettings {
    fn default() -> Self {
        RiccatiSettings {
            tol_feas: 1e-9,
            tol_gap_abs: 1e-9,
            tol_gap_rel: 1e-12,
            max_iter: 50,
            step_fraction: 0.99,
        }
    }
}

/// The foot rows of one step that exist, those of its stance feet: (foot, row within the foot,
/// index into [`StepRows::foot`]).
fn stance_rows(stance: [bool; FEET]) -> impl Iterator<Item = (usize, usize, usize)> {
    (0..FEET)
        .filter(move |&foot| stance[foot])
        .flat_map(|foot| {
            (0..CONTACT_FORCE_ROWS).map(move |r| (foot, r, CONTACT_FORCE_ROWS * foot + r))
        })
}

/// An angle row's (state index, sign): +roll, −roll, +pitch, −pitch.
const ANGLE_ROW: [(usize, f64); ANGLE_ROWS] = [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)];

/// Slacks and multipliers of one step's rows (or their Newton steps).
#[derive(Debug, Clone, Copy)]
struct StepRows {
    foot: [f64; FOOT_ROWS],
    angle: [f64; ANGLE_ROWS],
}

impl StepRows {
    const ZERO: StepRows = StepRows {
        foot: [0.0; FOOT_ROWS],
        angle: [0.0; ANGLE_ROWS],
    };
}

/// The solver and all of its workspace (about 170 kB: keep it boxed).
#[derive(Debug, Clone)]
pub struct RiccatiMpcSolver {
    pub settings: RiccatiSettings,
    // Problem data of the current solve.
    a: [M12; HORIZON],
    /// The upper-right block X of Ā_k.
    a_x: [Matrix6<f64>; HORIZON],
    b: [M12; HORIZON],
    /// B̄_k with the swing feet's columns too (the swing pins' multipliers need them).
    b_full: [M12; HORIZON],
    c: V12,
    stance: [[bool; FEET]; HORIZON],
    foot_h: [f64; CONTACT_FORCE_ROWS],
    angle_h: f64,
    mu: f64,
    // Iterate: x_0..x_N, u_0..u_{N−1}; rows of step k: its foot rows (on u_k) and the angle
    // rows of x_{k+1}.
    x: [V12; HORIZON + 1],
    u: [V12; HORIZON],
    s: [StepRows; HORIZON],
    z: [StepRows; HORIZON],
    // Residuals and gradients.
    rp: [StepRows; HORIZON],
    gx: [V12; HORIZON + 1],
    gu: [V12; HORIZON],
    nu: [V12; HORIZON],
    // Riccati factorisation: P_k, the Cholesky factor of H_uu,k and H_ux,k.
    p: [M12; HORIZON + 1],
    l: [M12; HORIZON],
    hux: [M12; HORIZON],
    // For the active set only, once it has swept often enough to pay for them
    // ([`Self::compute_gains`]): H_uu,k⁻¹ and the feedback gain K_k = −H_uu,k⁻¹ H_ux,k, which make
    // a right-hand-side sweep two matrix-vector products a step. The interior point keeps the
    // triangular solves: its barrier terms make H_uu far too ill-conditioned near the optimum for
    // an explicit inverse.
    huu_inv: [M12; HORIZON],
    gain: [M12; HORIZON],
    // Newton direction (the predictor's is kept for the corrector's second-order term).
    dx: [V12; HORIZON + 1],
    du: [V12; HORIZON],
    ds: [StepRows; HORIZON],
    dz: [StepRows; HORIZON],
    ds_aff: [StepRows; HORIZON],
    dz_aff: [StepRows; HORIZON],
    rc: [StepRows; HORIZON],
    kappa: [V12; HORIZON],
    pvec: [V12; HORIZON + 1],
}

impl Default for RiccatiMpcSolver {
    fn default() -> Self {
        Self::new(RiccatiSettings::default())
    }
}

impl RiccatiMpcSolver {
    pub fn new(settings: RiccatiSettings) -> Self {
        let zm = M12::zeros();
        let zv = V12::zeros();
        RiccatiMpcSolver {
            settings,
            a: [zm; HORIZON],
            a_x: [Matrix6::zeros(); HORIZON],
            b: [zm; HORIZON],
            b_full: [zm; HORIZON],
            c: zv,
            stance: [[false; FEET]; HORIZON],
            foot_h: [0.0; CONTACT_FORCE_ROWS],
            angle_h: 0.0,
            mu: 0.0,
            x: [zv; HORIZON + 1],
            u: [zv; HORIZON],
            s: [StepRows::ZERO; HORIZON],
            z: [StepRows::ZERO; HORIZON],
            rp: [StepRows::ZERO; HORIZON],
            gx: [zv; HORIZON + 1],
            gu: [zv; HORIZON],
            nu: [zv; HORIZON],
            p: [zm; HORIZON + 1],
            l: [zm; HORIZON],
            hux: [zm; HORIZON],
            huu_inv: [zm; HORIZON],
            gain: [zm; HORIZON],
            dx: [zv; HORIZON + 1],
            du: [zv; HORIZON],
            ds: [StepRows::ZERO; HORIZON],
            dz: [StepRows::ZERO; HORIZON],
            ds_aff: [StepRows::ZERO; HORIZON],
            dz_aff: [StepRows::ZERO; HORIZON],
            rc: [StepRows::ZERO; HORIZON],
            kappa: [zv; HORIZON],
            pvec: [zv; HORIZON + 1],
        }
    }

    /// Solve the MPC of `inputs`. On success (`status.is_ok()`), `x_out` (standard-form variables)
    /// and `z_out` (one multiplier per standard-form row) hold the solution; otherwise they are
    /// left untouched.
    pub fn solve(
        &mut self,
        inputs: &MpcInputs,
        x_out: &mut [f64],
        z_out: &mut [f64],
    ) -> SolveSummary {
        let start = std::time::Instant::now();
        self.load(inputs);
        self.initial_point(inputs);
        let mut status = QpStatus::MaxIterations;
        let mut iterations = 0;
        for it in 0..=self.settings.max_iter {
            iterations = it;
            self.residuals(inputs);
            let (gap, converged) = self.converged(inputs);
            if !gap.is_finite() {
                status = QpStatus::NumericalError;
                break;
            }
            if converged {
                status = QpStatus::Solved;
                break;
            }
            if it == self.settings.max_iter {
                break;
            }
            if !self.factor(inputs) {
                status = QpStatus::NumericalError;
                break;
            }
            let m = self.row_count() as f64;
            let mu = gap / m;
            // Predictor: the affine-scaling direction (r_c = s∘z).
            self.set_rc(0.0, false);
            self.newton_direction();
            let alpha_aff = self.max_step();
            let mu_aff = self.gap_after(alpha_aff) / m;
            let sigma = (mu_aff / mu).powi(3).clamp(0.0, 1.0);
            std::mem::swap(&mut self.ds_aff, &mut self.ds);
            std::mem::swap(&mut self.dz_aff, &mut self.dz);
            // Corrector: centring σμ and the second-order term Δs_aff∘Δz_aff.
            self.set_rc(sigma * mu, true);
            self.newton_direction();
            let alpha = (self.settings.step_fraction * self.max_step()).min(1.0);
            self.take_step(alpha);
        }
        let summary = if status.is_ok() {
            self.write_solution(inputs, x_out, z_out);
            SolveSummary {
                status,
                iterations,
                solve_time: 0.0,
                objective: self.objective(inputs),
            }
        } else {
            SolveSummary {
                status,
                iterations,
                ..Default::default()
            }
        };
        SolveSummary {
            solve_time: start.elapsed().as_secs_f64(),
            ..summary
        }
    }

    /// Stage matrices Ā_k, B̄_k (stance columns only) and the rows' right-hand sides.
    fn load(&mut self, inputs: &MpcInputs) {
        let dt = inputs.dt;
        for k in 0..HORIZON {
            let a = &mut self.a[k];
            a.fill_with_identity();
            let rzt = yaw_rotation(inputs.yaw[k]).transpose();
            for r in 0..3 {
                for c in 0..3 {
                    a[(r, 6 + c)] = dt * rzt[(r, c)];
                }
                a[(3 + r, 9 + r)] = dt;
            }
            self.a_x[k] = a.fixed_view::<6, 6>(0, 6).into_owned();
            self.stance[k] = inputs.contact[k];
            full_input_matrix(inputs, k, &mut self.b_full[k]);
            self.b[k] = self.b_full[k];
            for foot in 0..FEET {
                if !inputs.contact[k][foot] {
                    for r in 0..NX {
                        for c in 0..3 {
                            self.b[k][(r, 3 * foot + c)] = 0.0;
                        }
                    }
                }
            }
        }
        self.c = V12::zeros();
        for i in 0..3 {
            self.c[6 + i] = dt * inputs.disturbance[3 + i];
            self.c[9 + i] = dt * (inputs.gravity[i] + inputs.disturbance[i]);
        }
        self.foot_h = [0.0, 0.0, 0.0, 0.0, inputs.force_max, -inputs.force_min];
        self.angle_h = inputs.roll_pitch_limit;
        self.mu = inputs.friction_coefficient;
    }

    fn row_count(&self) -> usize {
        let stance: usize = self.stance.iter().flatten().filter(|&&c| c).count();
        stance * CONTACT_FORCE_ROWS + HORIZON * ANGLE_ROWS
    }

    /// The start: each stance foot carries an equal share of the weight (within its bounds), the
    /// states are the rollout of those forces, and every slack is the row's residual floored at
    /// 1 (N for the force rows, rad for the angle rows: a distance from the boundary that is
    /// small against the rows' ranges, 0–650 N and ±0.52 rad); z = 1 / s (μ = 1).
    fn initial_point(&mut self, inputs: &MpcInputs) {
        let weight = -inputs.body.mass * (inputs.gravity[2] + inputs.disturbance[2]);
        self.x[0] = V12::from_column_slice(&inputs.x0);
        for k in 0..HORIZON {
            let n = self.stance[k].iter().filter(|&&c| c).count();
            self.u[k] = V12::zeros();
            if n > 0 {
                let share = (weight / n as f64)
                    .clamp(inputs.force_min, inputs.force_max.max(inputs.force_min));
                for foot in 0..FEET {
                    if self.stance[k][foot] {
                        self.u[k][3 * foot + 2] = share;
                    }
                }
            }
            self.x[k + 1] = self.a[k] * self.x[k] + self.b[k] * self.u[k] + self.c;
        }
        for k in 0..HORIZON {
            for foot in 0..FEET {
                for r in 0..CONTACT_FORCE_ROWS {
                    let j = CONTACT_FORCE_ROWS * foot + r;
                    if self.stance[k][foot] {
                        let residual = self.foot_h[r] - self.foot_value(k, foot, r);
                        self.s[k].foot[j] = residual.max(1.0);
                        self.z[k].foot[j] = 1.0 / self.s[k].foot[j];
                    } else {
                        self.s[k].foot[j] = 1.0;
                        self.z[k].foot[j] = 0.0;
                    }
                }
            }
            for (j, &(i, sign)) in ANGLE_ROW.iter().enumerate() {
                let residual = self.angle_h - sign * self.x[k + 1][i];
                self.s[k].angle[j] = residual.max(1.0);
                self.z[k].angle[j] = 1.0 / self.s[k].angle[j];
            }
        }
    }

    /// a_jᵀ u_k for foot row r of `foot`.
    #[inline]
    fn foot_value(&self, k: usize, foot: usize, r: usize) -> f64 {
        foot_row_value(self.mu, r, &self.u[k], foot)
    }

    #[inline]
    fn foot_step_value(&self, k: usize, foot: usize, r: usize) -> f64 {
        foot_row_value(self.mu, r, &self.du[k], foot)
    }

    /// The scale the feasibility tolerance is relative to: max(1, ‖h‖∞).
    fn feasibility_scale(&self, inputs: &MpcInputs) -> f64 {
        1.0f64
            .max(inputs.force_max.abs())
            .max(inputs.force_min.abs())
            .max(self.angle_h.abs())
    }

    /// Inequality residuals r_p = G w + s − h, gradients of the Lagrangian without the dynamics
    /// (∇f + Gᵀz), the dynamics multipliers ν from state stationarity (backward), leaving the
    /// force stationarity residual in `gu`'s stance entries after [`Self::converged`].
    fn residuals(&mut self, inputs: &MpcInputs) {
        for k in 0..HORIZON {
            for (foot, r, j) in stance_rows(self.stance[k]) {
                self.rp[k].foot[j] =
                    self.foot_value(k, foot, r) + self.s[k].foot[j] - self.foot_h[r];
            }
            for (j, &(i, sign)) in ANGLE_ROW.iter().enumerate() {
                self.rp[k].angle[j] = sign * self.x[k + 1][i] + self.s[k].angle[j] - self.angle_h;
            }
        }
        self.gx[0] = V12::zeros();
        for k in 1..=HORIZON {
            let g = &mut self.gx[k];
            for i in 0..NX {
                g[i] = inputs.state_weights[i] * (self.x[k][i] - inputs.x_ref[k - 1][i]);
            }
            for (j, &(i, sign)) in ANGLE_ROW.iter().enumerate() {
                g[i] += sign * self.z[k - 1].angle[j];
            }
        }
        for k in 0..HORIZON {
            let g = &mut self.gu[k];
            *g = self.u[k] * inputs.force_weight;
            for (foot, r, j) in stance_rows(self.stance[k]) {
                let a = contact_force_row(self.mu, r);
                let zj = self.z[k].foot[j];
                for c in 0..3 {
                    g[3 * foot + c] += a[c] * zj;
                }
            }
        }
        // Stationarity in x_N: g_N + ν_{N−1} = 0; in x_k: g_k + ν_{k−1} − Āᵀ_k ν_k = 0.
        self.nu[HORIZON - 1] = -self.gx[HORIZON];
        for k in (1..HORIZON).rev() {
            self.nu[k - 1] = self.a[k].tr_mul(&self.nu[k]) - self.gx[k];
        }
    }

    /// (sᵀz, whether the stopping rule holds) at the current iterate.
    fn converged(&self, inputs: &MpcInputs) -> (f64, bool) {
        let mut gap = 0.0;
        let mut rp: f64 = 0.0;
        let h_scale = self.feasibility_scale(inputs);
        for k in 0..HORIZON {
            for (_, _, j) in stance_rows(self.stance[k]) {
                gap += self.s[k].foot[j] * self.z[k].foot[j];
                rp = rp.max(self.rp[k].foot[j].abs());
            }
            for j in 0..ANGLE_ROWS {
                gap += self.s[k].angle[j] * self.z[k].angle[j];
                rp = rp.max(self.rp[k].angle[j].abs());
            }
        }
        let mut rd: f64 = 0.0;
        let mut g_scale: f64 = 1.0;
        for k in 0..HORIZON {
            let r = self.gu[k] - self.b[k].tr_mul(&self.nu[k]);
            rd = rd.max(r.amax());
            g_scale = g_scale.max((self.u[k] * inputs.force_weight).amax());
        }
        for g in &self.gx[1..] {
            g_scale = g_scale.max(g.amax());
        }
        let objective = self.objective(inputs).abs();
        let tol = &self.settings;
        let ok = rp <= tol.tol_feas * h_scale
            && rd <= tol.tol_feas * g_scale
            && (gap <= tol.tol_gap_abs || gap <= tol.tol_gap_rel * objective);
        let finite = gap.is_finite() && rp.is_finite() && rd.is_finite();
        (if finite { gap } else { f64::NAN }, ok)
    }

    /// The standard form's objective ½xᵀPx + qᵀx at the current iterate.
    fn objective(&self, inputs: &MpcInputs) -> f64 {
        let mut j = 0.0;
        for k in 1..=HORIZON {
            for i in 0..NX {
                let w = inputs.state_weights[i];
                let x = self.x[k][i];
                j += 0.5 * w * x * x - w * inputs.x_ref[k - 1][i] * x;
            }
        }
        for u in &self.u {
            j += 0.5 * inputs.force_weight * u.norm_squared();
        }
        j
    }

    /// The backward Riccati sweep on Q̃_k, R̃_k: P_k, chol(H_uu,k), H_ux,k. False if an H_uu is
    /// not positive definite (cannot happen with R > 0 and finite data).
    fn factor(&mut self, inputs: &MpcInputs) -> bool {
        self.p[HORIZON] = self.state_hessian(inputs, HORIZON);
        for k in (0..HORIZON).rev() {
            let pb = mul_b(&self.p[k + 1], &self.b[k]);
            let mut huu = b_tr_mul(&self.b[k], &pb);
            self.add_input_hessian(inputs, k, &mut huu);
            let hux = mul_a(&pb.transpose(), &self.a_x[k]);
            let Some(chol) = huu.cholesky() else {
                return false;
            };
            let l = chol.unpack();
            if k >= 1 {
                let mut y = hux;
                if !l.solve_lower_triangular_mut(&mut y) {
                    return false;
                }
                let pa = mul_a(&self.p[k + 1], &self.a_x[k]);
                let mut p =
                    self.state_hessian(inputs, k) + a_tr_mul(&self.a_x[k], &pa) - y.tr_mul(&y);
                // Keep P exactly symmetric against rounding.
                p = (p + p.transpose()) * 0.5;
                self.p[k] = p;
            }
            self.l[k] = l;
            self.hux[k] = hux;
        }
        true
    }

    /// Q̃_k = Q + Eᵀ W E for the state x_k (k = 1..N).
    fn state_hessian(&self, inputs: &MpcInputs, k: usize) -> M12 {
        let mut h = M12::from_diagonal(&V12::from_column_slice(&inputs.state_weights));
        for (j, &(i, _)) in ANGLE_ROW.iter().enumerate() {
            h[(i, i)] += self.z[k - 1].angle[j] / self.s[k - 1].angle[j];
        }
        h
    }

    /// h += R I + Gᵀ W G for the forces u_k.
    fn add_input_hessian(&self, inputs: &MpcInputs, k: usize, h: &mut M12) {
        for i in 0..NU {
            h[(i, i)] += inputs.force_weight;
        }
        for (foot, r, j) in stance_rows(self.stance[k]) {
            let w = self.z[k].foot[j] / self.s[k].foot[j];
            let a = contact_force_row(self.mu, r);
            for p in 0..3 {
                for q in 0..3 {
                    h[(3 * foot + p, 3 * foot + q)] += w * a[p] * a[q];
                }
            }
        }
    }

    /// r_c = s∘z − target (+ Δs_aff∘Δz_aff for the corrector).
    fn set_rc(&mut self, target: f64, second_order: bool) {
        for k in 0..HORIZON {
            for j in 0..FOOT_ROWS {
                let mut v = self.s[k].foot[j] * self.z[k].foot[j] - target;
                if second_order {
                    v += self.ds_aff[k].foot[j] * self.dz_aff[k].foot[j];
                }
                self.rc[k].foot[j] = v;
            }
            for j in 0..ANGLE_ROWS {
                let mut v = self.s[k].angle[j] * self.z[k].angle[j] - target;
                if second_order {
                    v += self.ds_aff[k].angle[j] * self.dz_aff[k].angle[j];
                }
                self.rc[k].angle[j] = v;
            }
        }
    }

    /// The Newton direction for the current r_c: right-hand-side sweeps on the stored
    /// factorisation, then Δs = −r_p − G Δw and Δz = −(r_c + z∘Δs) / s.
    fn newton_direction(&mut self) {
        // Linear terms ĝ = ∇f + Gᵀz + Gᵀ S⁻¹ (Z r_p − r_c).
        let mut gx_hat = self.gx;
        let mut gu_hat = self.gu;
        for k in 0..HORIZON {
            for (foot, r, j) in stance_rows(self.stance[k]) {
                let w = (self.z[k].foot[j] * self.rp[k].foot[j] - self.rc[k].foot[j])
                    / self.s[k].foot[j];
                let a = contact_force_row(self.mu, r);
                for c in 0..3 {
                    gu_hat[k][3 * foot + c] += a[c] * w;
                }
            }
            for (j, &(i, sign)) in ANGLE_ROW.iter().enumerate() {
                let w = (self.z[k].angle[j] * self.rp[k].angle[j] - self.rc[k].angle[j])
                    / self.s[k].angle[j];
                gx_hat[k + 1][i] += sign * w;
            }
        }
        self.lq_sweep(&gx_hat, &gu_hat);
        for k in 0..HORIZON {
            for (foot, r, j) in stance_rows(self.stance[k]) {
                let ds = -self.rp[k].foot[j] - self.foot_step_value(k, foot, r);
                self.ds[k].foot[j] = ds;
                self.dz[k].foot[j] =
                    -(self.rc[k].foot[j] + self.z[k].foot[j] * ds) / self.s[k].foot[j];
            }
            for (j, &(i, sign)) in ANGLE_ROW.iter().enumerate() {
                let ds = -self.rp[k].angle[j] - sign * self.dx[k + 1][i];
                self.ds[k].angle[j] = ds;
                self.dz[k].angle[j] =
                    -(self.rc[k].angle[j] + self.z[k].angle[j] * ds) / self.s[k].angle[j];
            }
        }
    }

    /// The equality-constrained LQ step for the linear terms (ĝx, ĝu) on the stored factorisation:
    /// (Δx, Δu) minimising ½Δwᵀ H̃ Δw + ĝᵀΔw subject to the linearized dynamics with Δx_0 = 0,
    /// written into `dx` and `du`. A backward sweep (κ_k, the cost-to-go gradient) and a forward
    /// rollout; the Newton step of the interior point and every step of the active set.
    fn lq_sweep(&mut self, gx_hat: &[V12; HORIZON + 1], gu_hat: &[V12; HORIZON]) {
        self.lq_sweep_to(gx_hat, gu_hat, HORIZON - 1);
    }

    /// [`Self::lq_sweep`] for linear terms that vanish after step `last` (ĝu_k = 0 for k > last,
    /// ĝx_k = 0 for k > last + 1): the backward sweep starts there, since the cost-to-go
    /// gradient of the later steps is zero.
    fn lq_sweep_to(&mut self, gx_hat: &[V12; HORIZON + 1], gu_hat: &[V12; HORIZON], last: usize) {
        self.pvec[last + 1] = gx_hat[last + 1];
        for k in last + 1..HORIZON {
            self.kappa[k] = V12::zeros();
        }
        for k in (0..=last).rev() {
            let mut kappa = gu_hat[k] + self.b[k].tr_mul(&self.pvec[k + 1]);
            self.l[k].solve_lower_triangular_mut(&mut kappa);
            self.l[k].tr_solve_lower_triangular_mut(&mut kappa);
            kappa = -kappa;
            if k >= 1 {
                self.pvec[k] =
                    gx_hat[k] + self.a[k].tr_mul(&self.pvec[k + 1]) + self.hux[k].tr_mul(&kappa);
            }
            self.kappa[k] = kappa;
        }
        self.dx[0] = V12::zeros();
        for k in 0..HORIZON {
            let mut fb = self.hux[k] * self.dx[k];
            self.l[k].solve_lower_triangular_mut(&mut fb);
            self.l[k].tr_solve_lower_triangular_mut(&mut fb);
            self.du[k] = self.kappa[k] - fb;
            self.dx[k + 1] = self.a[k] * self.dx[k] + self.b[k] * self.du[k];
        }
    }

    /// H_uu,k⁻¹ = L⁻ᵀL⁻¹ and K_k = −H_uu,k⁻¹ H_ux,k from the stored factorisation.
    fn compute_gains(&mut self) {
        for k in 0..HORIZON {
            let mut l_inv = M12::identity();
            self.l[k].solve_lower_triangular_mut(&mut l_inv);
            self.huu_inv[k] = l_inv.tr_mul(&l_inv);
            self.gain[k] = -(self.huu_inv[k] * self.hux[k]);
        }
    }

    /// [`Self::lq_sweep_to`] on the gains of [`Self::compute_gains`].
    fn gain_sweep(&mut self, gx_hat: &[V12; HORIZON + 1], gu_hat: &[V12; HORIZON], last: usize) {
        self.pvec[last + 1] = gx_hat[last + 1];
        for k in last + 1..HORIZON {
            self.kappa[k] = V12::zeros();
        }
        // Ā = [I X; 0 I] and B̄ = [0; B̄_low]: Āᵀp = p + [0; Xᵀp_top], Ā dx = dx + [X dx_low; 0].
        for k in (0..=last).rev() {
            let p_next = self.pvec[k + 1];
            let bt_p = self.b[k]
                .fixed_view::<6, 12>(6, 0)
                .tr_mul(&p_next.fixed_rows::<6>(6));
            let kappa = -(self.huu_inv[k] * (gu_hat[k] + bt_p));
            if k >= 1 {
                let mut p = gx_hat[k] + p_next + self.hux[k].tr_mul(&kappa);
                let xt_p = self.a_x[k].tr_mul(&p_next.fixed_rows::<6>(0));
                let mut low = p.fixed_rows_mut::<6>(6);
                low += xt_p;
                self.pvec[k] = p;
            }
            self.kappa[k] = kappa;
        }
        self.dx[0] = V12::zeros();
        for k in 0..HORIZON {
            let du = self.kappa[k] + self.gain[k] * self.dx[k];
            let dx = self.dx[k];
            let mut next = dx;
            let x_dx = self.a_x[k] * dx.fixed_rows::<6>(6);
            let b_du = self.b[k].fixed_view::<6, 12>(6, 0) * du;
            {
                let mut top = next.fixed_rows_mut::<6>(0);
                top += x_dx;
            }
            {
                let mut low = next.fixed_rows_mut::<6>(6);
                low += b_du;
            }
            self.du[k] = du;
            self.dx[k + 1] = next;
        }
    }

    /// The largest α ≤ 1 keeping s + αΔs ≥ 0 and z + αΔz ≥ 0.
    fn max_step(&self) -> f64 {
        let mut alpha: f64 = 1.0;
        let mut limit = |v: f64, dv: f64| {
            if dv < 0.0 {
                alpha = alpha.min(-v / dv);
            }
        };
        for k in 0..HORIZON {
            for (_, _, j) in stance_rows(self.stance[k]) {
                limit(self.s[k].foot[j], self.ds[k].foot[j]);
                limit(self.z[k].foot[j], self.dz[k].foot[j]);
            }
            for j in 0..ANGLE_ROWS {
                limit(self.s[k].angle[j], self.ds[k].angle[j]);
                limit(self.z[k].angle[j], self.dz[k].angle[j]);
            }
        }
        alpha
    }

    /// (s + αΔs)ᵀ(z + αΔz).
    fn gap_after(&self, alpha: f64) -> f64 {
        let mut gap = 0.0;
        for k in 0..HORIZON {
            for (_, _, j) in stance_rows(self.stance[k]) {
                gap += (self.s[k].foot[j] + alpha * self.ds[k].foot[j])
                    * (self.z[k].foot[j] + alpha * self.dz[k].foot[j]);
            }
            for j in 0..ANGLE_ROWS {
                gap += (self.s[k].angle[j] + alpha * self.ds[k].angle[j])
                    * (self.z[k].angle[j] + alpha * self.dz[k].angle[j]);
            }
        }
        gap
    }

    fn take_step(&mut self, alpha: f64) {
        for k in 0..HORIZON {
            self.u[k] += self.du[k] * alpha;
            self.x[k + 1] += self.dx[k + 1] * alpha;
            for (_, _, j) in stance_rows(self.stance[k]) {
                self.s[k].foot[j] += alpha * self.ds[k].foot[j];
                self.z[k].foot[j] += alpha * self.dz[k].foot[j];
            }
            for j in 0..ANGLE_ROWS {
                self.s[k].angle[j] += alpha * self.ds[k].angle[j];
                self.z[k].angle[j] += alpha * self.dz[k].angle[j];
            }
        }
    }

    /// The solution in the standard form's order; the states are re-rolled from the forces so
    /// that the dynamics rows hold to rounding, and the multipliers of the dynamics rows (ν) and
    /// of the swing pins follow from stationarity.
    fn write_solution(&mut self, inputs: &MpcInputs, x_out: &mut [f64], z_out: &mut [f64]) {
        for k in 0..HORIZON {
            self.x[k + 1] = self.a[k] * self.x[k] + self.b[k] * self.u[k] + self.c;
        }
        for k in 1..=HORIZON {
            x_out[state_index(k)..state_index(k) + NX].copy_from_slice(self.x[k].as_slice());
        }
        for k in 0..HORIZON {
            x_out[force_index(k, 0)..force_index(k, 0) + NU].copy_from_slice(self.u[k].as_slice());
        }
        self.residuals(inputs);
        for k in 0..HORIZON {
            z_out[NX * k..NX * (k + 1)].copy_from_slice(self.nu[k].as_slice());
            // Pins: stationarity in a swing force, R·0 − B̄ᵀν + z_pin = 0.
            let btnu = self.b_full[k].tr_mul(&self.nu[k]);
            for foot in 0..FEET {
                for c in 0..3 {
                    let i = 3 * foot + c;
                    z_out[N_DYNAMICS_ROWS + NU * k + i] = if self.stance[k][foot] {
                        0.0
                    } else {
                        btnu[i] - self.gu[k][i]
                    };
                }
            }
        }
        let mut row = N_EQUALITIES;
        for k in 0..HORIZON {
            for foot in 0..FEET {
                for r in 0..CONTACT_FORCE_ROWS {
                    z_out[row] = if self.stance[k][foot] {
                        self.z[k].foot[CONTACT_FORCE_ROWS * foot + r]
                    } else {
                        0.0
                    };
                    row += 1;
                }
            }
        }
        for k in 0..HORIZON {
            for j in 0..ANGLE_ROWS {
                z_out[row] = self.z[k].angle[j];
                row += 1;
            }
        }
    }
}

/// a_rᵀ f_foot: foot row `r` of the force of `foot` in a step's forces `f`.
#[inline]
fn foot_row_value(mu: f64, r: usize, f: &V12, foot: usize) -> f64 {
    let a = contact_force_row(mu, r);
    a[0] * f[3 * foot] + a[1] * f[3 * foot + 1] + a[2] * f[3 * foot + 2]
}

/// B̄_k = B_k dt with all four feet (the standard form's input block of step k).
fn full_input_matrix(inputs: &MpcInputs, k: usize, out: &mut M12) {
    let dt = inputs.dt;
    out.fill(0.0);
    let inv = world_inertia_inverse(&inputs.body, inputs.yaw[k]);
    for foot in 0..FEET {
        let r = Vector3::from(inputs.foot_from_com[k][foot]);
        let ang = angular_input_block(&inv, &r);
        for a in 0..3 {
            for b in 0..3 {
                out[(6 + a, 3 * foot + b)] = dt * ang[(a, b)];
            }
            out[(9 + a, 3 * foot + a)] = dt / inputs.body.mass;
        }
    }
}
