//! The persistent MPC solve, its plan, and the fallback on failure.

use super::qp::{
    assemble_a, assemble_p, fill_b, fill_q, force_index, state_index, MpcInputs, HORIZON, NU,
    N_EQUALITIES, N_INEQUALITIES, N_VARIABLES,
};
use super::riccati::{DualActiveSetMpc, RiccatiMpcSolver};
use super::state::{MpcState, NX};
use crate::qp::{QpSolver, QpStatus, SolveSummary, SolverSettings, SparseMatrix};
use crate::snapshot::snapshot_fields;

/// Which solver the MPC uses. Both solve the same QP and are verified by the same suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MpcSolver {
    /// Dual active set on the Riccati recursion of the LQ problem
    /// ([`super::riccati::DualActiveSetMpc`]), handing the rare QP it cannot finish to the
    /// interior point: the default (`make bench` times it against the others and the peers).
    #[default]
    ActiveSet,
    /// Interior point with a Riccati recursion over the horizon ([`super::riccati`]), about 10x
    /// faster than Clarabel on this QP.
    Riccati,
    /// Clarabel on the sparse standard form: the reference path.
    Clarabel,
}

crate::choice::named_choices!(MpcSolver {
    ActiveSet => "active_set",
    Riccati => "riccati",
    Clarabel => "clarabel",
});

/// The MPC's output: predicted states x_0..x_N at `start_time + k·dt` and forces u_k held over
/// [t_k, t_{k+1}).
#[derive(Debug, Clone, PartialEq)]
pub struct MpcPlan {
    pub start_time: f64,
    pub dt: f64,
    pub states: [[f64; NX]; HORIZON + 1],
    pub forces: [[f64; NU]; HORIZON],
    pub valid: bool,
}

impl Default for MpcPlan {
    fn default() -> Self {
        MpcPlan {
            start_time: 0.0,
            dt: 1.0,
            states: [[0.0; NX]; HORIZON + 1],
            forces: [[0.0; NU]; HORIZON],
            valid: false,
        }
    }
}

snapshot_fields!(MpcPlan {
    start_time,
    dt,
    states,
    forces,
    valid,
});

impl MpcPlan {
    /// The state linearly interpolated at t (clamped to the horizon), as the paper does.
    pub fn state_at(&self, t: f64) -> MpcState {
        let s = ((t - self.start_time) / self.dt).clamp(0.0, HORIZON as f64);
        let k = (s.floor() as usize).min(HORIZON - 1);
        let a = s - k as f64;
        MpcState(std::array::from_fn(|i| {
            (1.0 - a) * self.states[k][i] + a * self.states[k + 1][i]
        }))
    }
    /// The largest absolute differences (forces in N, states in their units) between this plan
    /// and `other`, step by step: how far two solvers' answers to the same MPC are apart.
    pub fn max_difference(&self, other: &MpcPlan) -> (f64, f64) {
        fn max_abs<'a>(a: impl Iterator<Item = &'a f64>, b: impl Iterator<Item = &'a f64>) -> f64 {
            a.zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
        }
        (
            max_abs(self.forces.iter().flatten(), other.forces.iter().flatten()),
            max_abs(self.states.iter().flatten(), other.states.iter().flatten()),
        )
    }
    /// The force held at t (the last one beyond the horizon).
    pub fn force_at(&self, t: f64) -> [f64; NU] {
        let k = (((t - self.start_time) / self.dt).floor().max(0.0) as usize).min(HORIZON - 1);
        self.forces[k]
    }
}

/// The MPC: QP data and solver built once, updated in place each solve.
#[derive(Debug, Clone)]
pub struct Mpc {
    /// The standard form (assembled by Clarabel solves, or on request for dumps) and, on the
    /// Clarabel path, its solver.
    qp: QpSolver,
    riccati: Box<RiccatiMpcSolver>,
    active_set: Box<DualActiveSetMpc>,
    solver: MpcSolver,
    /// The plan in use: the last successful one (a failed solve keeps it, which shifts it in time).
    pub plan: MpcPlan,
    pub last: SolveSummary,
    pub failures: u64,
}

snapshot_fields!(Mpc {
    qp,
    plan,
    last,
    failures;
    skip:
    // Cold-started from the inputs at every solve (no warm start): its iterates and
    // factorisation are written before they are read.
    riccati,
    // The same, plus a count of interior-point fallbacks (a diagnostic, not state).
    active_set,
    // A setting.
    solver,
});

impl Mpc {
    pub fn new(inputs: &MpcInputs) -> Self {
        Self::with_solver(inputs, MpcSolver::default())
    }

    pub fn with_solver(inputs: &MpcInputs, solver: MpcSolver) -> Self {
        Mpc {
            solver,
            ..Self::with_settings(inputs, SolverSettings::default_for_control())
        }
    }

    /// The Clarabel path with the given settings.
    pub fn with_settings(inputs: &MpcInputs, settings: SolverSettings) -> Self {
        let p = SparseMatrix::new(N_VARIABLES, N_VARIABLES, |s| assemble_p(inputs, s));
        let a = SparseMatrix::new(N_EQUALITIES + N_INEQUALITIES, N_VARIABLES, |s| {
            assemble_a(inputs, s)
        });
        Mpc {
            qp: QpSolver::new(p, a, N_EQUALITIES, settings),
            riccati: Box::default(),
            active_set: Box::default(),
            solver: MpcSolver::Clarabel,
            plan: MpcPlan::default(),
            last: SolveSummary::default(),
            failures: 0,
        }
    }

    /// Formulate and solve at time t. On failure the previous plan stays in force.
    pub fn solve(&mut self, t: f64, inputs: &MpcInputs) -> SolveSummary {
        let any_stance = inputs.contact.iter().any(|c| c.iter().any(|&s| s));
        let all_finite = inputs
            .x0
            .iter()
            .chain(inputs.x_ref.iter().flatten())
            .chain(inputs.foot_from_com.iter().flatten().flatten())
            .all(|v| v.is_finite());
        if !any_stance || !all_finite {
            // No stance foot in the whole horizon: the body cannot be controlled, so a "solution"
            // would be a ballistic flight; report it and keep the previous plan instead.
            self.last = SolveSummary {
                status: QpStatus::Rejected,
                ..Default::default()
            };
            self.failures += 1;
            return self.last;
        }
        self.last = match self.solver {
            MpcSolver::Clarabel => {
                self.assemble_standard_form(inputs);
                self.qp.solve()
            }
            MpcSolver::Riccati => {
                let summary = self.riccati.solve(inputs, &mut self.qp.x, &mut self.qp.z);
                self.qp.summary = summary;
                summary
            }
            MpcSolver::ActiveSet => {
                let summary = self.riccati.solve_active_set(
                    inputs,
                    &mut self.active_set,
                    &mut self.qp.x,
                    &mut self.qp.z,
                );
                self.qp.summary = summary;
                summary
            }
        };
        if self.last.status.is_ok() {
            let x = &self.qp.x;
            let plan = &mut self.plan;
            plan.start_time = t;
            plan.dt = inputs.dt;
            plan.states[0] = inputs.x0;
            for k in 1..=HORIZON {
                plan.states[k].copy_from_slice(&x[state_index(k)..state_index(k) + NX]);
            }
            for k in 0..HORIZON {
                plan.forces[k].copy_from_slice(&x[force_index(k, 0)..force_index(k, 0) + NU]);
            }
            plan.valid = true;
        } else {
            self.failures += 1;
        }
        self.last
    }

    /// Write the standard form of `inputs` into [`Self::qp`]. Every Clarabel solve does this; the
    /// Riccati path works on the stages directly and needs it only for a QP dump or a KKT check
    /// (its solution is written into `qp().x` and `qp().z` by every solve).
    pub fn assemble_standard_form(&mut self, inputs: &MpcInputs) {
        self.qp.p.update(|s| assemble_p(inputs, s));
        self.qp.a.update(|s| assemble_a(inputs, s));
        fill_q(inputs, &mut self.qp.q);
        fill_b(inputs, &mut self.qp.b);
    }

    /// Active-set solves handed to the interior point so far, and the rows active at the last
    /// active-set optimum.
    pub fn active_set_stats(&self) -> (u64, usize) {
        (
            self.active_set.interior_point_fallbacks,
            self.active_set.last_active_rows,
        )
    }

    pub fn solver(&self) -> MpcSolver {
        self.solver
    }

    pub fn qp(&self) -> &QpSolver {
        &self.qp
    }
}
