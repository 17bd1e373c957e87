//! The targets of the WBC's base and swing tasks: accelerations from the implicit PD of eq. (5)
//! towards the MPC's plan (base) and the swing trajectory (swing feet).

use super::tasks::implicit_pd_acceleration3;
use crate::gait::plan::SwingWindow;
use crate::mpc::{MpcState, NU};
use crate::params;
use crate::reference::swing::swing_point;
use crate::robot::kinematics::Kinematics;
use crate::robot::spatial::rotation_log;
use crate::robot::NUM_LEGS;
use nalgebra::{Rotation3, Vector3};

/// How long a swing lasts from now (s) when the plan schedules none: only a plan without frames
/// (no gait source has planned yet) has a foot off the ground and no swing window. 0.25 s is the
/// swing phase of a 0.5 s trot at duty factor 0.5, the trot every robot ran when the pipeline was
/// written (the robots' trot periods are now 0.4–0.5 s, so their swings 0.2–0.25 s).
pub const UNSCHEDULED_SWING_DURATION: f64 = 0.25;

/// The base task's reference and target accelerations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseTarget {
    /// Trunk-origin reference position and velocity, world frame.
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// Trunk-origin linear acceleration, world frame (m/s²).
    pub linear_acceleration: Vector3<f64>,
    /// Angular acceleration, body frame (rad/s²).
    pub angular_acceleration_body: Vector3<f64>,
}

/// What the base target is built from.
pub struct BaseTargetInput<'a> {
    /// The MPC plan's state now (COM reference).
    pub plan_state: &'a MpcState,
    /// The MPC plan's forces now, world frame, if the plan is valid: their sum over the stance
    /// feet (`contact`) over the mass, plus gravity, is the linear feed-forward.
    pub plan_forces: Option<&'a [f64; NU]>,
    pub contact: &'a [bool; NUM_LEGS],
    /// COM offset from the trunk origin, body frame.
    pub com_offset_body: &'a Vector3<f64>,
    pub mass: f64,
    pub gravity: &'a Vector3<f64>,
    /// The linear acceleration the MPC's model adds for what it misses (mpc/disturbance.rs),
    /// world: part of the feed-forward, as gravity is.
    pub disturbance: &'a Vector3<f64>,
    /// The measured state's kinematics.
    pub kinematics: &'a Kinematics,
    /// WBC period (s).
    pub dt: f64,
}

/// The trunk reference from the MPC plan (its COM moved to the trunk origin) and the base
/// accelerations that track it.
pub fn base_target(input: &BaseTargetInput<'_>) -> BaseTarget {
    let x = input.plan_state;
    let k = input.kinematics;
    let rpy = x.roll_pitch_yaw();
    let r_ref = Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z).into_inner();
    let c_w = r_ref * input.com_offset_body;
    let omega_ref = x.angular_velocity();
    let p_ref = x.com() - c_w;
    let v_ref = x.com_velocity() - omega_ref.cross(&c_w);
    let r = k.rotation[0];
    let omega_w = k.angular_velocity_world[0];
    let a_lin_ff = match input.plan_forces {
        Some(f) => {
            let mut total_force = Vector3::zeros();
            for leg in 0..NUM_LEGS {
                if input.contact[leg] {
                    total_force += Vector3::new(f[3 * leg], f[3 * leg + 1], f[3 * leg + 2]);
                }
            }
            total_force / input.mass + input.gravity + input.disturbance
        }
        None => Vector3::zeros(),
    };
    let linear_acceleration = implicit_pd_acceleration3(
        &(p_ref - k.position[0]),
        &(v_ref - k.base_linear_velocity_world),
        &a_lin_ff,
        &params::WBC_BASE_POSITION_KP,
        &params::WBC_BASE_POSITION_KD,
        input.dt,
    );
    let e_rot = rotation_log(&(r_ref * r.transpose()));
    let a_ang_w = implicit_pd_acceleration3(
        &e_rot,
        &(omega_ref - omega_w),
        &Vector3::zeros(),
        &params::WBC_BASE_ORIENTATION_KP,
        &params::WBC_BASE_ORIENTATION_KD,
        input.dt,
    );
    BaseTarget {
        position: p_ref,
        velocity: v_ref,
        linear_acceleration,
        angular_acceleration_body: r.transpose() * a_ang_w,
    }
}

/// One swing foot: where its swing began and where it lands.
pub struct SwingFootInput {
    pub lift_off_position: Vector3<f64>,
    pub lift_off_time: f64,
    pub foothold: Vector3<f64>,
    /// The plan's swing window, if it has one.
    pub window: Option<SwingWindow>,
    pub lift_height: f64,
    /// The foot now, world frame.
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
}

/// The world-frame acceleration that tracks the swing trajectory at the next WBC tick, t + dt.
pub fn swing_foot_acceleration(foot: &SwingFootInput, t: f64, dt: f64) -> Vector3<f64> {
    let w = foot.window.unwrap_or(SwingWindow {
        lift_off: t,
        touch_down: t + UNSCHEDULED_SWING_DURATION,
    });
    // Aim the touch-down slightly below the ground, so a foot that lags its trajectory still
    // reaches the ground when its stance begins.
    let landing = foot.foothold - Vector3::new(0.0, 0.0, params::SWING_LANDING_DEPTH);
    let sp = swing_point(
        &foot.lift_off_position,
        &landing,
        foot.lift_off_time,
        w.touch_down,
        foot.lift_height,
        t + dt,
    );
    implicit_pd_acceleration3(
        &(sp.position - foot.position),
        &(sp.velocity - foot.velocity),
        &sp.acceleration,
        &[params::WBC_SWING_KP; 3],
        &[params::WBC_SWING_KD; 3],
        dt,
    )
}
