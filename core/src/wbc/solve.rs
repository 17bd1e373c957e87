//! The persistent WBC solve and its fallback.

use super::qp::{
    assemble_a, assemble_p, build_cost, fill_b, joint_torques, WbcInputs, N_EQ, N_INEQ,
};
use super::tasks::Cost;
use super::{N_ACC, N_WBC};
use crate::qp::active_set::{ActiveSetSettings, ActiveSetSolver, DenseQp};
use crate::qp::{QpSolver, QpStatus, SolveSummary, SolverSettings, SparseMatrix};
use crate::robot::dynamics::DynamicsWorkspace;
use crate::robot::NUM_JOINTS;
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

#[derive(Debug, Clone)]
pub struct Wbc {
    qp: QpSolver,
    backend: WbcSolver,
    dense: Box<DenseQp<N_WBC, N_EQ, N_INEQ>>,
    active_set: Box<ActiveSetSolver<N_WBC, N_EQ, N_INEQ>>,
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
    failures;
    skip:
    // A setting.
    backend,
    // Loaded from the assembled QP, cold-started (no warm start) and read back at every solve.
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
            dense: Box::new(DenseQp::zeros()),
            active_set: Box::new(ActiveSetSolver::new(ActiveSetSettings::default())),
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
        let cost = &self.cost;
        self.qp.p.update(|s| assemble_p(cost, s));
        self.qp.a.update(|s| assemble_a(inputs, dyn_, s));
        self.qp.q.copy_from_slice(self.cost.q.as_slice());
        fill_b(inputs, dyn_, &mut self.qp.b);
        self.last = match self.backend {
            WbcSolver::Clarabel => self.qp.solve(),
            WbcSolver::ActiveSet => self.solve_active_set(),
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

    /// Solve the assembled QP with the dense active-set solver; the solution goes where
    /// Clarabel's would (`qp.x`, `qp.z`, `qp.summary`), so dumps and fallbacks do not care.
    fn solve_active_set(&mut self) -> SolveSummary {
        let start = std::time::Instant::now();
        let (p, a) = self.qp.matrices();
        self.dense.set_from_csc(p, &self.qp.q, a, &self.qp.b);
        let sol = self.active_set.solve(&self.dense);
        let mut status: QpStatus = sol.status.into();
        if status.is_ok() && sol.x.iter().any(|v| !v.is_finite()) {
            status = QpStatus::NonFinite;
        }
        if status.is_ok() {
            self.qp.x.copy_from_slice(sol.x.as_slice());
            sol.write_standard_z(&mut self.qp.z);
        }
        self.qp.summary = SolveSummary {
            status,
            iterations: sol.iterations,
            solve_time: start.elapsed().as_secs_f64(),
            objective: sol.objective,
        };
        self.qp.summary
    }

    pub fn qp(&self) -> &QpSolver {
        &self.qp
    }
}
