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
//!
//! Module layers, bottom to top; a module uses only modules below it, and no two modules use
//! each other, directly or through others (a parent's `pub use` of its children only re-exports):
//! 1. `params` (the parameter table), `snapshot` (the state format): nothing of the crate;
//! 2. `robot`: model, kinematics, dynamics, configuration;
//! 3. `command`: the controller's inputs (sensors, velocity command); `stand_impedance`: the
//!    standing law's joint impedance, scaled by the robot's inertia;
//! 4. `qp`: the QP standard form and solvers;
//! 5. `mocap`: BVH, skeleton, features, the motion database;
//! 6. `fault`: the envelope monitor;
//! 7. `mpc`: the single-rigid-body MPC;
//! 8. `gait`: the gait plan and its sources (trot, motion matching);
//! 9. `reference`: base, foothold and swing references from the plan;
//! 10. `wbc`: the whole-body QP and its task targets (from the MPC plan and the swing curves);
//! 11. `locomotion`: the multi-rate pipeline gait -> references -> MPC -> WBC;
//! 12. `controller`: standing, the fault hold and locomotion behind one `step`.

// Index loops mirror the maths (rows, joints, legs) and are kept on purpose.
#![allow(clippy::needless_range_loop)]

mod choice;
pub mod robot;
pub mod wbc;

pub use robot::config::RobotConfig;
pub use robot::dynamics::{DynamicsWorkspace, NQ, NV};
pub use robot::model::RobotModel;
pub mod command;
pub mod controller;
pub mod fault;
pub mod gait;
pub mod leg_odometry;
pub mod locomotion;
pub mod mocap;
pub mod mpc;
pub mod params;
pub mod qp;
pub mod reference;
pub mod snapshot;
pub mod stand_impedance;

pub use command::{Command, Sensors};
pub use controller::{Controller, ControllerError, ControllerSettings, GaitChoice, StandSettings};
pub use snapshot::{SnapshotError, SNAPSHOT_FORMAT_VERSION};
