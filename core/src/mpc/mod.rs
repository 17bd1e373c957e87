//! Convex single-rigid-body MPC (paper §III-B, eq. 2): 30 Hz, 21 steps of 1/30 s.
//!
//! - `disturbance.rs`: the estimate of what the model misses (offset-free MPC).
//! - `model.rs`: the linearized, discretized single-rigid-body dynamics.
//! - `state.rs`: the state vector and its parts.
//! - `qp.rs`: the sparse QP (states and forces as variables) with a fixed sparsity pattern.
//! - `riccati.rs`: the structure-exploiting interior-point solver (Riccati recursion), default.
//! - `solve.rs`: the persistent solve (Riccati or Clarabel), the plan it yields, and the fallback.

pub mod disturbance;
pub mod model;
pub mod qp;
pub mod riccati;
pub mod solve;
pub mod state;

pub use qp::{MpcInputs, HORIZON, NU};
pub use solve::{Mpc, MpcPlan, MpcSolver};
pub use state::{MpcState, NX};
