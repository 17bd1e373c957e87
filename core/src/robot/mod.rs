//! The robot: URDF loading, the kinematic tree, spatial algebra, kinematics and dynamics,
//! and the controller-side facts of `robots/<name>.toml`.

pub mod config;
pub mod dynamics;
pub mod error;
pub mod kinematics;
pub mod model;
pub mod spatial;
pub mod urdf;

/// Legs in the project's order.
pub const LEG_NAMES: [&str; 4] = ["FR", "FL", "RR", "RL"];
/// Joints of one leg, in order.
pub const LEG_JOINT_PARTS: [&str; 3] = ["hip", "thigh", "calf"];
/// Number of legs.
pub const NUM_LEGS: usize = 4;
/// Number of actuated joints.
pub const NUM_JOINTS: usize = 12;
/// Moving bodies: the trunk plus hip, thigh and calf of each leg.
pub const NUM_BODIES: usize = 1 + NUM_JOINTS;
