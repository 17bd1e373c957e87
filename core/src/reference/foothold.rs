//! Footholds by the Raibert heuristic, paper eq. (1):
//!     p_foot = p_hip + (T_stance / 2) v_ref + k_raibert (v − v_ref) + k_centrifugal (v × ω_ref)
//! with k_raibert = sqrt(h/g) and k_centrifugal = 0.5 sqrt(h/g) (Table I), projected to the
//! ground height of the foot.

use crate::params::{RAIBERT_CENTRIFUGAL_FACTOR, RAIBERT_FEEDBACK_FACTOR};
use nalgebra::Vector3;

/// Inputs of one foothold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootholdInput {
    /// The hip's (shoulder's) world position at touch-down, from the base reference.
    pub hip_at_touchdown: Vector3<f64>,
    /// Expected stance duration after touch-down (s).
    pub stance_duration: f64,
    /// Measured and reference base velocity (world, m/s), reference yaw rate (rad/s).
    pub velocity: Vector3<f64>,
    pub velocity_ref: Vector3<f64>,
    pub yaw_rate_ref: f64,
    /// Nominal base height h (m) and gravity magnitude g (m/s²).
    pub height: f64,
    pub gravity: f64,
    /// Height of the foot point when it stands on the ground (m).
    pub ground_height: f64,
}

pub fn raibert_foothold(i: &FootholdInput) -> Vector3<f64> {
    let k = (i.height / i.gravity).sqrt();
    let k_raibert = RAIBERT_FEEDBACK_FACTOR * k;
    let k_centrifugal = RAIBERT_CENTRIFUGAL_FACTOR * k;
    let omega = Vector3::new(0.0, 0.0, i.yaw_rate_ref);
    let mut p = i.hip_at_touchdown
        + 0.5 * i.stance_duration * i.velocity_ref
        + k_raibert * (i.velocity - i.velocity_ref)
        + k_centrifugal * i.velocity.cross(&omega);
    p.z = i.ground_height;
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_rest_the_foot_goes_under_the_hip() {
        let i = FootholdInput {
            hip_at_touchdown: Vector3::new(0.2, -0.1, 0.4),
            stance_duration: 0.25,
            velocity: Vector3::zeros(),
            velocity_ref: Vector3::zeros(),
            yaw_rate_ref: 0.0,
            height: 0.4,
            gravity: 9.81,
            ground_height: 0.02,
        };
        assert_eq!(raibert_foothold(&i), Vector3::new(0.2, -0.1, 0.02));
        // Moving too fast forward: step further ahead by sqrt(h/g) per m/s of error.
        let fast = FootholdInput {
            velocity: Vector3::new(0.5, 0.0, 0.0),
            ..i
        };
        let p = raibert_foothold(&fast);
        assert!((p.x - (0.2 + 0.5 * (0.4f64 / 9.81).sqrt())).abs() < 1e-12);
    }
}
