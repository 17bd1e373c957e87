//! Transfer of the dog's motion to the robot: a speed factor, a time factor and a height factor
//! per robot.
//!
//! - **Speeds**: forward and sideways speeds are multiplied by
//!   `k = [gait_transfer] robot_speed_per_dog_speed` of `robots/<name>.toml` (0.4 for Aliengo: it maps the speeds at which the MANN dog changes
//!   its footfall pattern onto the paper's robot speed ranges). At a time factor of 1 the dog's
//!   timing is kept (same stride frequencies), so distances and turning radii scale by k as well
//!   and the **yaw rate is not scaled**. Commands go the other way: `vx/k, vy/k, wz`.
//! - **Timing**: `s = [gait_transfer] robot_seconds_per_dog_second`. 1 keeps the
//!   dog's timing (Aliengo, Laikago, and the paper). Below 1 the dog's footfalls run faster on
//!   the robot: strides get shorter (distances scale by k·s), speeds stay k times the dog's, and
//!   yaw rates scale by 1/s (commands: `wz·s`). Which gait comes at which robot speed is
//!   unchanged, since the dog speed for a command is still `v/k`. The A1 uses 0.7: its lateral
//!   pairs fall sideways faster than a taller robot's (fall time sqrt(h/g) = 0.165 s against
//!   0.21 s), and at the dog's timing its pace stumbled (the measurements are in
//!   docs/tuning.md).
//! - **Height**: the trunk-centre height is multiplied by `stand.base_height / h_ref`, where h_ref
//!   is the database's median trunk-centre height (the dog's nominal height: 0.365 m on the MANN
//!   clips, 0.367 m on the synthetic set). The nominal dog height maps exactly to the robot's
//!   standing height; the dog's bobbing (0.5 to 1.4 cm, growing with speed) is scaled by the same
//!   factor (1.16 for Aliengo on the MANN clips).
//! - **Stance width**: the dog's half stance width (the database's median lateral distance of a
//!   standing foot from the midline: 0.045 m on the MANN clips, 0.053 m on the synthetic set)
//!   times the same height factor and the robot's
//!   `[gait_transfer] robot_half_width_per_scaled_dog_half_width` is where
//!   the robot's footholds go sideways before the Raibert feedback (Aliengo, whose standing pose
//!   puts its feet 0.135 m out: 0.062 m × 0.5 = 0.031 m on the synthetic set). A dog walks and
//!   paces on feet almost under its midline; on the robot's wide standing track, the lateral
//!   pairs of a walk or a pace hold the trunk 0.135 m beside their support line, and the MPC,
//!   which then cannot push without rolling the trunk, lets it drop (measured: Aliengo fell at
//!   13.6 s of the MANN ramp, in a pace). The dog's measured width already holds its own
//!   balance corrections, and the Raibert feedback adds the robot's on top (sqrt(h/g) × the
//!   sway velocity, as much again as the nominal width in an Aliengo pace), hence the scale
//!   below 1; docs/tuning.md gives the measurements.

use crate::command::Command;
use crate::robot::config::RobotConfig;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitTransfer {
    /// Robot speed per dog speed (k, (m/s)/(m/s)).
    pub robot_speed_per_dog_speed: f64,
    /// Robot base height per dog trunk-centre height.
    pub height_scale: f64,
    /// The robot's half stance width (m): the dog's, times `height_scale` and the robot's
    /// `[gait_transfer] robot_half_width_per_scaled_dog_half_width`.
    pub stance_half_width: f64,
    /// Robot seconds per dog second (s, s/s).
    pub robot_seconds_per_dog_second: f64,
}

impl GaitTransfer {
    /// From the robot's configuration, the dog's nominal trunk-centre height (m) and its half
    /// stance width (m).
    pub fn new(robot: &RobotConfig, dog_reference_height: f64, dog_stance_half_width: f64) -> Self {
        let height_scale = robot.stand.base_height / dog_reference_height;
        GaitTransfer {
            robot_speed_per_dog_speed: robot.gait_transfer.robot_speed_per_dog_speed,
            height_scale,
            stance_half_width: dog_stance_half_width
                * height_scale
                * robot
                    .gait_transfer
                    .robot_half_width_per_scaled_dog_half_width,
            robot_seconds_per_dog_second: robot.gait_transfer.robot_seconds_per_dog_second,
        }
    }

    /// A robot-unit command as dog-unit (forward, sideways) velocity and yaw rate.
    pub fn command_to_dog(&self, c: &Command) -> ([f64; 2], f64) {
        (
            [
                c.vx / self.robot_speed_per_dog_speed,
                c.vy / self.robot_speed_per_dog_speed,
            ],
            c.wz * self.robot_seconds_per_dog_second,
        )
    }

    /// A dog (forward, sideways, yaw rate) speed in robot units.
    pub fn speed_to_robot(&self, v: [f64; 3]) -> [f64; 3] {
        [
            v[0] * self.robot_speed_per_dog_speed,
            v[1] * self.robot_speed_per_dog_speed,
            v[2] / self.robot_seconds_per_dog_second,
        ]
    }

    /// The robot's time per motion-capture frame of `dog_frame_time` (s).
    pub fn frame_time_to_robot(&self, dog_frame_time: f64) -> f64 {
        dog_frame_time * self.robot_seconds_per_dog_second
    }

    pub fn height_to_robot(&self, h: f64) -> f64 {
        h * self.height_scale
    }
}
