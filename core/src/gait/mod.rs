//! Gait sources: where the contact schedule, base speed profile and base height come from.
//! `plan.rs` holds the interface; each source lives in its own file.

pub mod extract;
pub mod inertialization;
pub mod matching;
pub mod motion_matching;
pub mod plan;
pub mod support;
pub mod transfer;
pub mod trot;
