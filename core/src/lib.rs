//! Animal Gaits core: the controller pipeline in pure Rust (no FFI, no I/O in hot paths).
//!
//! Conventions used everywhere in this crate (see README "Conventions"):
//! - World frame z-up; base (trunk) frame x forward, y left, z up.
//! - Quaternions are (w, x, y, z) at every interface and rotate base -> world.
//! - Generalized position `q` (19) = [p_world (3), quat wxyz (4), joints (12)].
//! - Generalized velocity `v` (18) = [trunk-origin linear velocity in WORLD (3),
//!   angular velocity in BODY/trunk coordinates (3), joint rates (12)]
//!   (MuJoCo's free-joint convention; a gyro measures the body-frame angular velocity).
//! - Legs FR, FL, RR, RL; joints hip, thigh, calf within each leg.
//! - SI units throughout.

// Index loops mirror the maths (rows, joints, legs) and are kept on purpose.
#![allow(clippy::needless_range_loop)]

mod choice;
pub mod robot;
pub mod wbc;

pub use robot::config::RobotConfig;
pub use robot::dynamics::{DynamicsWorkspace, NQ, NV};
pub use robot::model::RobotModel;
pub mod controller;
pub mod fault;
pub mod gait;
pub mod locomotion;
pub mod mocap;
pub mod mpc;
pub mod params;
pub mod qp;
pub mod reference;
pub mod snapshot;

pub use controller::{
    Command, Controller, ControllerError, ControllerSettings, GaitChoice, Sensors, StandSettings,
};
pub use snapshot::{SnapshotError, SNAPSHOT_FORMAT_VERSION};
