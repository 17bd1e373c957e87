//! Clarabel, built once per QP shape and updated in place every solve (presolve off, so the
//! sparsity pattern, and the symbolic factorisation, stay fixed).

use super::sparse::SparseMatrix;
use crate::snapshot::{snapshot_fields, Reader, Snapshot, SnapshotError};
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
    /// Every status.
    pub const ALL: [QpStatus; 11] = [
        QpStatus::NotSolved,
        QpStatus::Solved,
        QpStatus::AlmostSolved,
        QpStatus::PrimalInfeasible,
        QpStatus::DualInfeasible,
        QpStatus::MaxIterations,
        QpStatus::MaxTime,
        QpStatus::NumericalError,
        QpStatus::InsufficientProgress,
        QpStatus::Rejected,
        QpStatus::NonFinite,
    ];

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
    /// The data `solver` was built from (see [`ClarabelData`]).
    built_from: Option<ClarabelData>,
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

/// The values of P, q, A and b that Clarabel was built with. Clarabel equilibrates (scales) the
/// problem by factors computed from this data once, at construction, and keeps them through every
/// later update, so its results depend on it: a solver rebuilt from the same data repeats the
/// original's solves bit for bit (a clone, a restored state).
#[derive(Debug, Clone, PartialEq, Default)]
struct ClarabelData {
    p: Vec<f64>,
    q: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

snapshot_fields!(ClarabelData { p, q, a, b });

impl Clone for QpSolver {
    /// A clone rebuilds its Clarabel solver at its first solve (Clarabel's solver is not Clone),
    /// from the data the original was built with.
    fn clone(&self) -> Self {
        QpSolver {
            p: self.p.clone(),
            q: self.q.clone(),
            a: self.a.clone(),
            b: self.b.clone(),
            m_eq: self.m_eq,
            settings: self.settings,
            solver: None,
            built_from: self.built_from.clone(),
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
            built_from: None,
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
        if self.solver.is_none() {
            if let Some(data) = &self.built_from {
                self.solver = self.build_from(data);
            }
        }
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
                Ok(s) => {
                    self.solver = Some(s);
                    self.built_from = Some(ClarabelData {
                        p: self.p.csc.nzval.clone(),
                        q: self.q.clone(),
                        a: self.a.csc.nzval.clone(),
                        b: self.b.clone(),
                    });
                }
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

    /// Clarabel on `data` in this QP's pattern; `None` if Clarabel refuses it (then the next
    /// solve builds from the current data instead).
    fn build_from(&self, data: &ClarabelData) -> Option<DefaultSolver<f64>> {
        let mut p = self.p.csc.clone();
        p.nzval.copy_from_slice(&data.p);
        let mut a = self.a.csc.clone();
        a.nzval.copy_from_slice(&data.a);
        let cones = self.cones();
        DefaultSolver::new(&p, &data.q, &a, &data.b, &cones, self.settings.clarabel()).ok()
    }
}

/// As its [`QpStatus::code`].
impl Snapshot for QpStatus {
    fn save(&self, out: &mut Vec<u8>) {
        i64::from(self.code()).save(out);
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        let mut code = 0i64;
        code.restore(input)?;
        *self = *QpStatus::ALL
            .iter()
            .find(|s| i64::from(s.code()) == code)
            .ok_or(SnapshotError::Invalid {
                what: "QP status code",
                value: code as u64,
            })?;
        Ok(())
    }
}

snapshot_fields!(SolveSummary {
    status,
    iterations,
    solve_time,
    objective,
});

/// The solver state that outlives a solve: the summary and the data Clarabel was built from
/// (Clarabel itself is rebuilt from it at the next solve).
impl Snapshot for QpSolver {
    fn save(&self, out: &mut Vec<u8>) {
        let QpSolver {
            summary,
            built_from,
            // P, q, A, b are assembled and x, z written by each solve before they are read.
            p: _,
            q: _,
            a: _,
            b: _,
            x: _,
            z: _,
            // Fixed at construction.
            m_eq: _,
            settings: _,
            // Rebuilt from `built_from`.
            solver: _,
        } = self;
        summary.save(out);
        built_from.save(out);
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        self.summary.restore(input)?;
        let mut built_from: Option<ClarabelData> = None;
        built_from.restore(input)?;
        if let Some(d) = &built_from {
            let sizes = [
                (d.p.len(), self.p.nnz()),
                (d.q.len(), self.n()),
                (d.a.len(), self.a.nnz()),
                (d.b.len(), self.m()),
            ];
            if let Some(&(saved, _)) = sizes.iter().find(|(saved, own)| saved != own) {
                return Err(SnapshotError::Invalid {
                    what: "QP data length",
                    value: saved as u64,
                });
            }
        }
        self.built_from = built_from;
        self.solver = None;
        Ok(())
    }
}
