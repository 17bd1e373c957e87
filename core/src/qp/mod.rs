//! Shared QP machinery: the one standard form every QP in the pipeline is written in, a fixed
//! sparsity-pattern assembler, the Clarabel wrapper, and the dump record the verification suite
//! re-solves.
//!
//! Standard form (Clarabel's):
//!     minimize    ½ xᵀ P x + qᵀ x
//!     subject to  A x + s = b,   s ∈ {0}^{m_eq} × R₊^{m_ineq}
//! i.e. the first `m_eq` rows of A x = b are equalities and the remaining rows are A x ≤ b.
//! P is stored as its upper triangle (CSC), A in full (CSC).

pub mod active_set;
pub mod contact_force;
pub mod dump;
pub mod solver;
pub mod sparse;

pub use contact_force::{
    contact_force_row, for_each_contact_force_entry, push_contact_force_rows, CONTACT_FORCE_ROWS,
};
pub use solver::{QpSolver, QpStatus, SolveSummary, SolverSettings};
pub use sparse::{Sink, SparseMatrix};
