//! The controller's inputs: what it measures and the velocity it is asked for, in the FMU's
//! conventions. Every layer above reads them; this module uses only the robot's state vectors.

use crate::robot::kinematics::{ConfigVector, VelocityVector};
use crate::robot::NUM_JOINTS;

/// What the controller measures, in the FMU's conventions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensors {
    /// Trunk origin, world frame (m).
    pub base_position_world: [f64; 3],
    /// Trunk orientation (w, x, y, z), base -> world.
    pub base_quat_wxyz: [f64; 4],
    /// Trunk-origin linear velocity, world frame (m/s).
    pub base_velocity_world: [f64; 3],
    /// Trunk angular velocity, body frame, as a gyro measures it (rad/s).
    pub base_angular_velocity_body: [f64; 3],
    /// Joint angles, FR, FL, RR, RL × hip, thigh, calf (rad).
    pub q: [f64; NUM_JOINTS],
    /// Joint rates (rad/s).
    pub qd: [f64; NUM_JOINTS],
}

impl Sensors {
    /// (q, v) in the project's convention: q = [p_world, quat wxyz, joints], v = [v_world, w_body, qd].
    pub fn state_vectors(&self) -> (ConfigVector, VelocityVector) {
        let mut q = ConfigVector::zeros();
        let mut v = VelocityVector::zeros();
        q.fixed_rows_mut::<3>(0)
            .copy_from_slice(&self.base_position_world);
        q.fixed_rows_mut::<4>(3)
            .copy_from_slice(&self.base_quat_wxyz);
        q.fixed_rows_mut::<12>(7).copy_from_slice(&self.q);
        v.fixed_rows_mut::<3>(0)
            .copy_from_slice(&self.base_velocity_world);
        v.fixed_rows_mut::<3>(3)
            .copy_from_slice(&self.base_angular_velocity_body);
        v.fixed_rows_mut::<12>(6).copy_from_slice(&self.qd);
        (q, v)
    }
}

/// The velocity command, base frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    pub vx: f64,
    pub vy: f64,
    pub wz: f64,
}
