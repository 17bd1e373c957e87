//! Gait sources: where the contact schedule, base speed profile and base height come from.
//! `plan.rs` holds the interface; each source lives in its own file.

pub mod plan;
pub mod trot;
