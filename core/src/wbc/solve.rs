//! The persistent WBC solve and its fallback.
//!
//! The active-set path writes the dense QP straight from the cost and the inputs and starts
//! from the previous solve's active set; the sparse standard form (Clarabel's, and the dumps')
//! is assembled only by the Clarabel path or on request ([`Wbc::assemble_standard_form`]).
//! What stays for the next tick is only that active set: P = Σ w AᵀA depends on the foot
//! Jacobians, so on the state, and its factorisation changes every tick.

use super::qp::{
    assemble_a, assemble_p, build_cost, fill_b, fill_dense, joint_torques, WbcDenseQp, WbcInputs,
    N_EQ, N_INEQ,
};
use super::tasks::Cost;
use super::{N_ACC, N_WBC};
use crate::qp::active_set::{ActiveSetSettings, ActiveSetSolver};
use crate::qp::CONTACT_FORCE_ROWS;
use crate::qp::{QpSolver, QpStatus, SolveSummary, SolverSettings, SparseMatrix};
use crate::robot::dynamics::DynamicsWorkspace;
use crate::robot::{NUM_JOINTS, NUM_LEGS};
use crate::snapshot::snapshot_fields;

/// Which solver the WBC uses. Both solve the same standard-form QP; the dump and the
/// verification see the solution of whichever ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WbcSolver {
    /// Dense Goldfarb–Idnani active set (`qp/active_set.rs`): about 20× faster on this QP.
    ActiveSet,
    /// Clarabel, the reference path.
    Clarabel,
}

crate::choice::named_choices!(WbcSolver {
    ActiveSet => "active_set",
    Clarabel => "clarabel",
});

/// The active inequalities of the last successful active-set solve, in the order they entered,
/// and the contacts they were solved with: what the next solve starts from (empty after a
/// failure, and before the first solve).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarmStart {
    rows: [usize; N_WBC],
    len: usize,
    contact: [bool; NUM_LEGS],
}

impl Default for WarmStart {
    fn default() -> Self {
        WarmStart {
            rows: [0; N_WBC],
            len: 0,
            contact: [false; NUM_LEGS],
        }
    }
}

impl WarmStart {
    pub fn rows(&self) -> &[usize] {
        // `len` may come from a restored blob: never trust it to index.
        &self.rows[..self.len.min(N_WBC)]
    }

    fn set(&mut self, rows: &[usize], contact: [bool; NUM_LEGS]) {
        self.len = rows.len().min(N_WBC);
        self.rows[..self.len].copy_from_slice(&rows[..self.len]);
        self.contact = contact;
    }

    /// The guess for a solve with `contact`, into `out`: the rows, less the force rows of each
    /// leg whose contact changed (a leg that lands frees its force; one that lifts off bounds
    /// it to zero by rows the last solve cannot tell). Returns its length.
    fn guess(&self, contact: &[bool; NUM_LEGS], out: &mut [usize; N_WBC]) -> usize {
        let mut len = 0;
        for &row in self.rows() {
            let leg = row / CONTACT_FORCE_ROWS;
            if leg < NUM_LEGS && contact[leg] != self.contact[leg] {
                continue;
            }
            out[len] = row;
            len += 1;
        }
        len
    }
}

snapshot_fields!(WarmStart { rows, len, contact });

#[derive(Debug, Clone)]
pub struct Wbc {
    qp: QpSolver,
    backend: WbcSolver,
    dense: Box<WbcDenseQp>,
    active_set: Box<ActiveSetSolver<N_WBC, N_EQ, N_INEQ>>,
    /// Whether the active-set path starts from the last active set (default true; off, every
    /// solve starts cold: the benches' and tests' reference).
    pub warm_start: bool,
    /// The next solve's warm start (it decides the rounding of the solution, so it is state).
    warm: WarmStart,
    cost: Cost,
    /// Torques and accelerations of the last successful solve (the fallback reuses them).
    pub torques: [f64; NUM_JOINTS],
    pub accelerations: [f64; N_ACC],
    pub forces: [f64; 12],
    pub has_solution: bool,
    pub last: SolveSummary,
    pub failures: u64,
}

snapshot_fields!(Wbc {
    qp,
    torques,
    accelerations,
    forces,
    has_solution,
    last,
    failures,
    warm;
    skip:
    // Settings.
    backend,
    warm_start,
    // Written from the cost and the inputs and read back at every solve (what carries over
    // from one solve to the next is `warm`).
    dense,
    active_set,
    // Built from the inputs at every solve.
    cost,
});

impl Wbc {
    pub fn new(inputs: &WbcInputs, dyn_: &DynamicsWorkspace) -> Self {
        Self::with_solver(inputs, dyn_, WbcSolver::ActiveSet)
    }

    pub fn with_solver(inputs: &WbcInputs, dyn_: &DynamicsWorkspace, backend: WbcSolver) -> Self {
        let mut cost = Cost::default();
        build_cost(inputs, dyn_, &mut cost);
        let p = SparseMatrix::new(N_WBC, N_WBC, |s| assemble_p(&cost, s));
        let a = SparseMatrix::new(N_EQ + N_INEQ, N_WBC, |s| assemble_a(inputs, dyn_, s));
        Wbc {
            qp: QpSolver::new(p, a, N_EQ, SolverSettings::default_for_control()),
            backend,
            dense: Box::new(WbcDenseQp::zeros()),
            active_set: Box::new(ActiveSetSolver::new(ActiveSetSettings::default())),
            warm_start: true,
            warm: WarmStart::default(),
            cost,
            torques: [0.0; NUM_JOINTS],
            accelerations: [0.0; N_ACC],
            forces: [0.0; 12],
            has_solution: false,
            last: SolveSummary::default(),
            failures: 0,
        }
    }

    /// Solve; on failure the previous torques stay (callers check `has_solution`).
    pub fn solve(&mut self, inputs: &WbcInputs, dyn_: &DynamicsWorkspace) -> SolveSummary {
        build_cost(inputs, dyn_, &mut self.cost);
        self.last = match self.backend {
            WbcSolver::Clarabel => {
                self.assemble_standard_form(inputs, dyn_);
                self.qp.solve()
            }
            WbcSolver::ActiveSet => {
                fill_dense(inputs, dyn_, &self.cost, &mut self.dense);
                self.solve_active_set(&inputs.contact)
            }
        };
        if self.last.status.is_ok() {
            let tau = joint_torques(&self.qp.x, dyn_);
            if tau.iter().all(|t| t.is_finite()) {
                self.torques = tau;
                self.accelerations.copy_from_slice(&self.qp.x[..N_ACC]);
                self.forces.copy_from_slice(&self.qp.x[N_ACC..]);
                self.has_solution = true;
                return self.last;
            }
            self.last.status = crate::qp::QpStatus::NonFinite;
        }
        self.failures += 1;
        self.last
    }

    /// Write the standard form of the last solve's QP (the cost built by it, `inputs` and
    /// `dyn_` as given to it) into [`Self::qp`]. Every Clarabel solve does this; the active-set
    /// path works on the dense form and needs it only for a QP dump (its solution is written
    /// into `qp().x` and `qp().z` by every solve).
    pub fn assemble_standard_form(&mut self, inputs: &WbcInputs, dyn_: &DynamicsWorkspace) {
        let cost = &self.cost;
        self.qp.p.update(|s| assemble_p(cost, s));
        self.qp.a.update(|s| assemble_a(inputs, dyn_, s));
        self.qp.q.copy_from_slice(self.cost.q.as_slice());
        fill_b(inputs, dyn_, &mut self.qp.b);
    }

    /// Solve the dense QP with the active-set solver, from the last active set; the solution
    /// goes where Clarabel's would (`qp.x`, `qp.z`, `qp.summary`), so dumps and fallbacks do not
    /// care. A warm solve that fails is repeated cold, so the guess never changes the outcome.
    fn solve_active_set(&mut self, contact: &[bool; NUM_LEGS]) -> SolveSummary {
        let start = std::time::Instant::now();
        let mut guess = [0usize; N_WBC];
        let guess_len = if self.warm_start {
            self.warm.guess(contact, &mut guess)
        } else {
            0
        };
        let guess = &guess[..guess_len];
        let mut status = self.active_set.solve_warm(&self.dense, guess).status;
        if !status.is_ok() && !guess.is_empty() {
            status = self.active_set.solve(&self.dense).status;
        }
        let sol = self.active_set.solution();
        let mut status: QpStatus = status.into();
        if status.is_ok() && sol.x.iter().any(|v| !v.is_finite()) {
            status = QpStatus::NonFinite;
        }
        if status.is_ok() {
            self.qp.x.copy_from_slice(sol.x.as_slice());
            sol.write_standard_z(&mut self.qp.z);
            self.warm.set(sol.active_inequalities(), *contact);
        } else {
            self.warm = WarmStart::default();
        }
        self.qp.summary = SolveSummary {
            status,
            iterations: sol.iterations,
            solve_time: start.elapsed().as_secs_f64(),
            objective: sol.objective,
        };
        self.qp.summary
    }

    /// The QP in the sparse standard form and the last solution. On the active-set path the
    /// form is that of the last [`Self::assemble_standard_form`] (the solution is always the
    /// last solve's).
    pub fn qp(&self) -> &QpSolver {
        &self.qp
    }

    /// The last active-set solve's dense QP.
    pub fn dense_qp(&self) -> &WbcDenseQp {
        &self.dense
    }

    /// The active set the last solve ended on (the next solve's guess, less the force rows of
    /// the legs whose contact changes).
    pub fn warm_start_rows(&self) -> &[usize] {
        self.warm.rows()
    }
}
