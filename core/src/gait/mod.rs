//! Gait sources: where the contact schedule, base speed profile and base height come from.
//! `plan.rs` holds the interface; each source lives in its own file.

pub mod bounding_boxes;
pub mod extract;
pub mod feature_row;
pub mod inertialization;
pub mod matching;
pub mod motion_matching;
pub mod plan;
pub mod support;
pub mod transfer;
pub mod trot;

/// Which gait source drives the controller after the rise (FMU parameter `gait`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GaitChoice {
    /// Rise and hold the standing pose; no locomotion.
    Stand,
    /// The fixed-period trot of `gait/trot.rs`.
    Trot,
    /// Motion matching over dog motion capture (`gait/motion_matching.rs`).
    MotionMatching,
}

crate::choice::named_choices!(GaitChoice {
    Stand => "stand",
    Trot => "trot",
    MotionMatching => "motion_matching",
});
