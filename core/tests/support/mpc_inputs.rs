//! MPC inputs shared by the MPC tests and the solver-settings example: an Aliengo-sized single
//! rigid body (24.937 kg, diagonal inertia) with its four feet 0.40 m below the COM, the
//! controller's weights and the paper's force bounds.

// Each test crate that includes this module uses part of it.
#![allow(dead_code)]

use animal_gaits::mpc::model::RigidBody;
use animal_gaits::mpc::{MpcInputs, HORIZON};
use animal_gaits::params;

pub const MASS: f64 = 24.937;
pub const HEIGHT: f64 = 0.40;

/// Standing still on four feet, the reference equal to the measured state.
pub fn standing_inputs() -> MpcInputs {
    let feet = [
        [0.24, -0.14, -HEIGHT],
        [0.24, 0.14, -HEIGHT],
        [-0.24, -0.14, -HEIGHT],
        [-0.24, 0.14, -HEIGHT],
    ];
    let mut x0 = [0.0; 12];
    x0[5] = HEIGHT;
    MpcInputs {
        dt: 1.0 / 30.0,
        x0,
        x_ref: [x0; HORIZON],
        contact: [[true; 4]; HORIZON],
        foot_from_com: [feet; HORIZON],
        yaw: [0.0; HORIZON],
        body: RigidBody {
            mass: MASS,
            inertia_body: [[0.1, 0.0, 0.0], [0.0, 0.35, 0.0], [0.0, 0.0, 0.4]],
        },
        gravity: [0.0, 0.0, -9.81],
        disturbance: [0.0; 6],
        state_weights: params::MPC_STATE_WEIGHTS,
        force_weight: params::MPC_FORCE_WEIGHT,
        friction_coefficient: 0.6,
        force_min: 0.0,
        force_max: 650.0,
        roll_pitch_limit: params::MPC_ROLL_PITCH_LIMIT,
    }
}

/// A trot schedule: the diagonal pairs (FR, RL) and (FL, RR) alternate every 8 steps, shifted by
/// `phase` steps.
pub fn trot_contact(phase: usize) -> [[bool; 4]; HORIZON] {
    std::array::from_fn(|k| {
        let a = ((k + phase) / 8).is_multiple_of(2);
        [a, !a, !a, a]
    })
}
