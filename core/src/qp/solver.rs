//! Clarabel, built once per QP shape and updated in place every solve (presolve off, so the
//! sparsity pattern, and the symbolic factorisation, stay fixed).

use super::sparse::SparseMatrix;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Interior-point settings. Defaults: duality gap 1e-9 absolute and 1e-10 relative, feasibility
/// 1e-7. The gap tolerances are tight because the costs are flat along the forces (R = 1e-5 in
/// the MPC): at 1e-7 Clarabel stopped with MPC forces 0.16 N (6.6e-4·m·g) from the optimum,
/// which `gaits-verify qp` caught against OSQP and CasADi; at these values every dumped QP is
/// within 1e-4·m·g, for about 1.5 more iterations on average. At most 30
/// iterations (our QPs take 8 to 15), so a hard problem costs a bounded amount of work and is then
/// reported. There is deliberately no wall-clock limit: it would make the result depend on the
/// machine's load, and the controller must be deterministic (bit-identical reruns after reset). Iterative refinement is
/// off: measured on the trot MPC it costs 35 % of the solve time and changes no digit that the
/// verification tolerances see (the KKT residual checks of `gaits-verify qp` guard this).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    pub tol_gap_abs: f64,
    pub tol_gap_rel: f64,
    pub tol_feas: f64,
    pub max_iter: u32,
    /// Iterative refinement of each KKT solve (Clarabel's default: on).
    pub iterative_refinement: bool,
}

impl SolverSettings {
    pub const fn default_for_control() -> Self {
        SolverSettings {
            tol_gap_abs: 1e-9,
            tol_gap_rel: 1e-10,
            tol_feas: 1e-7,
            max_iter: 30,
            iterative_refinement: false,
        }
    }
    fn clarabel(&self) -> DefaultSettings<f64> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .tol_gap_abs(self.tol_gap_abs)
            .tol_gap_rel(self.tol_gap_rel)
            .tol_feas(self.tol_feas)
            .max_iter(self.max_iter)
            .iterative_refinement_enable(self.iterative_refinement)
            .build()
            .expect("valid Clarabel settings")
    }
}

/// Outcome of a solve, mirrored from Clarabel's status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub enum QpStatus {
    #[default]
    NotSolved,
    Solved,
    AlmostSolved,
    PrimalInfeasible,
    DualInfeasible,
    MaxIterations,
    MaxTime,
    NumericalError,
    InsufficientProgress,
    /// The formulation itself was rejected before solving (e.g. no stance foot in the horizon).
    Rejected,
    /// The solver returned a non-finite solution.
    NonFinite,
}

impl QpStatus {
    /// Whether the solution may be used.
    pub fn is_ok(self) -> bool {
        matches!(self, QpStatus::Solved | QpStatus::AlmostSolved)
    }
    /// Integer code for FMU outputs: 0 solved, 1 almost solved, >= 2 failures.
    pub fn code(self) -> i32 {
        match self {
            QpStatus::Solved => 0,
            QpStatus::AlmostSolved => 1,
            QpStatus::PrimalInfeasible => 2,
            QpStatus::DualInfeasible => 3,
            QpStatus::MaxIterations => 4,
            QpStatus::MaxTime => 5,
            QpStatus::NumericalError => 6,
            QpStatus::InsufficientProgress => 7,
            QpStatus::Rejected => 8,
            QpStatus::NonFinite => 9,
            QpStatus::NotSolved => -1,
        }
    }
    fn from_clarabel(s: SolverStatus) -> Self {
        match s {
            SolverStatus::Solved => QpStatus::Solved,
            SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                QpStatus::PrimalInfeasible
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                QpStatus::DualInfeasible
            }
            SolverStatus::MaxIterations => QpStatus::MaxIterations,
            SolverStatus::MaxTime => QpStatus::MaxTime,
            SolverStatus::NumericalError => QpStatus::NumericalError,
            SolverStatus::InsufficientProgress => QpStatus::InsufficientProgress,
            SolverStatus::Unsolved | SolverStatus::CallbackTerminated => QpStatus::NotSolved,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SolveSummary {
    pub status: QpStatus,
    pub iterations: u32,
    /// Wall-clock seconds inside the solver.
    pub solve_time: f64,
    pub objective: f64,
}

/// A QP in the standard form of [`super`], with its persistent solver.
pub struct QpSolver {
    pub p: SparseMatrix,
    pub q: Vec<f64>,
    pub a: SparseMatrix,
    pub b: Vec<f64>,
    pub m_eq: usize,
    settings: SolverSettings,
    solver: Option<DefaultSolver<f64>>,
    /// The last solution (primal), valid when `summary.status.is_ok()`.
    pub x: Vec<f64>,
    /// The last dual solution (one per row of A).
    pub z: Vec<f64>,
    pub summary: SolveSummary,
}

impl std::fmt::Debug for QpSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QpSolver")
            .field("n", &self.q.len())
            .field("m", &self.b.len())
            .field("summary", &self.summary)
            .finish()
    }
}

impl Clone for QpSolver {
    /// A clone rebuilds its Clarabel solver at its first solve (Clarabel's solver is not Clone).
    fn clone(&self) -> Self {
        QpSolver {
            p: self.p.clone(),
            q: self.q.clone(),
            a: self.a.clone(),
            b: self.b.clone(),
            m_eq: self.m_eq,
            settings: self.settings,
            solver: None,
            x: self.x.clone(),
            z: self.z.clone(),
            summary: self.summary,
        }
    }
}

impl QpSolver {
    pub fn new(p: SparseMatrix, a: SparseMatrix, m_eq: usize, settings: SolverSettings) -> Self {
        let n = p.csc.n;
        let m = a.csc.m;
        assert_eq!(a.csc.n, n, "A has {} columns, P is {n}x{n}", a.csc.n);
        assert!(m_eq <= m);
        QpSolver {
            p,
            q: vec![0.0; n],
            a,
            b: vec![0.0; m],
            m_eq,
            settings,
            solver: None,
            x: vec![0.0; n],
            z: vec![0.0; m],
            summary: SolveSummary::default(),
        }
    }

    pub fn n(&self) -> usize {
        self.q.len()
    }
    pub fn m(&self) -> usize {
        self.b.len()
    }
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    fn cones(&self) -> [SupportedConeT<f64>; 2] {
        [
            SupportedConeT::ZeroConeT(self.m_eq),
            SupportedConeT::NonnegativeConeT(self.m() - self.m_eq),
        ]
    }

    /// Solve with the current P, q, A, b. The first call builds Clarabel; later calls update its
    /// data in place.
    pub fn solve(&mut self) -> SolveSummary {
        let rebuilt = match self.solver.as_mut() {
            Some(s) => {
                let updated = s
                    .update_P(&self.p.csc.nzval)
                    .and_then(|_| s.update_A(&self.a.csc.nzval))
                    .and_then(|_| s.update_q(&self.q))
                    .and_then(|_| s.update_b(&self.b));
                updated.is_err()
            }
            None => true,
        };
        if rebuilt {
            let cones = self.cones();
            match DefaultSolver::new(
                &self.p.csc,
                &self.q,
                &self.a.csc,
                &self.b,
                &cones,
                self.settings.clarabel(),
            ) {
                Ok(s) => self.solver = Some(s),
                Err(_) => {
                    self.summary = SolveSummary {
                        status: QpStatus::NumericalError,
                        ..Default::default()
                    };
                    return self.summary;
                }
            }
        }
        let solver = self.solver.as_mut().expect("built above");
        solver.solve();
        let sol = &solver.solution;
        let mut status = QpStatus::from_clarabel(sol.status);
        if status.is_ok() && sol.x.iter().any(|v| !v.is_finite()) {
            status = QpStatus::NonFinite;
        }
        if status.is_ok() {
            self.x.copy_from_slice(&sol.x);
            self.z.copy_from_slice(&sol.z);
        }
        self.summary = SolveSummary {
            status,
            iterations: sol.iterations,
            solve_time: sol.solve_time,
            objective: sol.obj_val,
        };
        self.summary
    }

    /// The matrices as owned CSC copies (for dumps).
    pub fn matrices(&self) -> (&CscMatrix<f64>, &CscMatrix<f64>) {
        (&self.p.csc, &self.a.csc)
    }
}
