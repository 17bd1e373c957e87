//! The MPC's state x = [Θ (roll, pitch, yaw), p (COM, world), ω (world), v (COM velocity, world)]
//! (the single rigid body of `model.rs`), named by part instead of by index.

use nalgebra::Vector3;

/// Length of the state vector.
pub const NX: usize = 12;

const ROLL_PITCH_YAW: usize = 0;
const COM: usize = 3;
const ANGULAR_VELOCITY: usize = 6;
const COM_VELOCITY: usize = 9;

/// A state vector read by part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MpcState(pub [f64; NX]);

impl MpcState {
    /// The state vector of its parts.
    pub fn from_parts(
        roll_pitch_yaw: &Vector3<f64>,
        com: &Vector3<f64>,
        angular_velocity: &Vector3<f64>,
        com_velocity: &Vector3<f64>,
    ) -> Self {
        let mut x = [0.0; NX];
        for (start, part) in [
            (ROLL_PITCH_YAW, roll_pitch_yaw),
            (COM, com),
            (ANGULAR_VELOCITY, angular_velocity),
            (COM_VELOCITY, com_velocity),
        ] {
            x[start..start + 3].copy_from_slice(part.as_slice());
        }
        MpcState(x)
    }

    fn part(&self, start: usize) -> Vector3<f64> {
        Vector3::new(self.0[start], self.0[start + 1], self.0[start + 2])
    }

    /// Θ: roll, pitch, yaw (rad), ZYX Euler angles of the trunk.
    pub fn roll_pitch_yaw(&self) -> Vector3<f64> {
        self.part(ROLL_PITCH_YAW)
    }
    /// ψ (rad).
    pub fn yaw(&self) -> f64 {
        self.0[ROLL_PITCH_YAW + 2]
    }
    /// p: the COM, world frame (m).
    pub fn com(&self) -> Vector3<f64> {
        self.part(COM)
    }
    /// ω: the angular velocity, world frame (rad/s).
    pub fn angular_velocity(&self) -> Vector3<f64> {
        self.part(ANGULAR_VELOCITY)
    }
    /// v: the COM velocity, world frame (m/s).
    pub fn com_velocity(&self) -> Vector3<f64> {
        self.part(COM_VELOCITY)
    }
}
