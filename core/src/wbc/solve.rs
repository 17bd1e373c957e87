//! The persistent WBC solve and its fallback.

use super::qp::{
    assemble_a, assemble_p, build_cost, fill_b, joint_torques, WbcInputs, N_ACC, N_EQ, N_INEQ,
    N_WBC,
};
use super::tasks::Cost;
use crate::qp::{QpSolver, SolveSummary, SolverSettings, SparseMatrix};
use crate::robot::dynamics::DynamicsWorkspace;
use crate::robot::NUM_JOINTS;

#[derive(Debug, Clone)]
pub struct Wbc {
    qp: QpSolver,
    cost: Cost,
    /// Torques and accelerations of the last successful solve (the fallback reuses them).
    pub torques: [f64; NUM_JOINTS],
    pub accelerations: [f64; N_ACC],
    pub forces: [f64; 12],
    pub has_solution: bool,
    pub last: SolveSummary,
    pub failures: u64,
}

impl Wbc {
    pub fn new(inputs: &WbcInputs, dyn_: &DynamicsWorkspace) -> Self {
        let mut cost = Cost::default();
        build_cost(inputs, dyn_, &mut cost);
        let p = SparseMatrix::new(N_WBC, N_WBC, |s| assemble_p(&cost, s));
        let a = SparseMatrix::new(N_EQ + N_INEQ, N_WBC, |s| assemble_a(inputs, dyn_, s));
        Wbc {
            qp: QpSolver::new(p, a, N_EQ, SolverSettings::default_for_control()),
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
        self.last = self.qp.solve();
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

    pub fn qp(&self) -> &QpSolver {
        &self.qp
    }
}
