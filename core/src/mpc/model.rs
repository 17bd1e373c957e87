//! Single-rigid-body dynamics, linearized as in Di Carlo et al. (2018) and the paper's eq. (2):
//! state x = [Θ (roll, pitch, yaw), p (COM, world), ω (world), v (COM velocity, world)],
//! input u = the four feet's world-frame ground reaction forces.
//!
//! ```text
//! Θ̇ = R_z(ψ)ᵀ ω          (small roll and pitch)
//! ṗ = v
//! ω̇ = I_W⁻¹ Σ r_i × f_i,  I_W = R_z(ψ) I_B R_z(ψ)ᵀ
//! v̇ = Σ f_i / m + g
//! ```
//!
//! discretized by forward Euler over one MPC step: x⁺ = (I + A dt) x + B dt u + g dt.

use nalgebra::{Matrix3, Vector3};

// The attitude helpers live with the spatial algebra, below every controller layer.
pub use crate::robot::spatial::{roll_pitch_yaw, yaw_rotation};

/// Mass properties of the single rigid body.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RigidBody {
    pub mass: f64,
    /// Rotational inertia about the COM, body axes.
    pub inertia_body: [[f64; 3]; 3],
}

/// World-axes inertia inverse at a yaw: (R_z I_B R_zᵀ)⁻¹ = R_z I_B⁻¹ R_zᵀ.
pub fn world_inertia_inverse(body: &RigidBody, yaw: f64) -> Matrix3<f64> {
    let i_b = Matrix3::from_fn(|r, c| body.inertia_body[r][c]);
    let inv = i_b.try_inverse().unwrap_or_else(Matrix3::identity);
    let rz = yaw_rotation(yaw);
    rz * inv * rz.transpose()
}

/// The angular-rate block of B for a foot at `r` (from the COM): I_W⁻¹ [r]×.
pub fn angular_input_block(inertia_inverse_world: &Matrix3<f64>, r: &Vector3<f64>) -> Matrix3<f64> {
    inertia_inverse_world * crate::robot::spatial::skew(r)
}

/// Unwrap `angle` to within π of `reference`.
pub fn unwrap_angle(angle: f64, reference: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    angle - two_pi * ((angle - reference) / two_pi).round()
}
