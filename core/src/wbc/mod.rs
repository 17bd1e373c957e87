//! Whole-body controller QP (paper §III-C, eqs. 3–5) at 120 Hz.
//!
//! Decision variables x = [q̈ (18), f (12)]; torques follow from the actuated rows of the
//! equations of motion, τ = M_j q̈ + h_j − J_jᵀ f (so τ is not a variable: 30 instead of 42).
//! - `tasks.rs`: tasks as values (A, b, weight) and the implicit PD of eq. (5).
//! - `targets.rs`: the base and swing tasks' targets, from the MPC plan and the swing trajectory.
//! - `qp.rs`: the QP: floating-base equations of motion, friction, force and torque limits.
//! - `solve.rs`: the persistent solve and the fallback.

/// The decision variables: the generalized accelerations q̈ (18), then the foot forces f (12).
pub const N_ACC: usize = 18;
pub const N_FORCE: usize = 12;
pub const N_WBC: usize = N_ACC + N_FORCE;

pub mod qp;
pub mod solve;
pub mod targets;
pub mod tasks;

pub use qp::{WbcInputs, WbcWeights};
pub use solve::{Wbc, WbcSolver};
