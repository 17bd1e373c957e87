//! Leg odometry: the slow error of the measured trunk velocity, estimated from the feet that stand.
//!
//! A planted foot does not move. Its contact point's world velocity by the legs' kinematics,
//! v_c = v_base + ω × (p_c − p_base) + (leg joint rates' share), is zero in truth, so a constant
//! error b of the measured base velocity (a velocity estimator's drift, an accelerometer bias
//! integrated) shows in every planted foot alike: the kinematic velocity of each is b. The
//! locomotion controller subtracts the estimate b̂ from the measured velocity before anything
//! reads it (the MPC's state, the footholds, the WBC), and b̂ follows the planted feet's mean
//! kinematic velocity under that corrected measurement, the residual error, through a first-order
//! filter: b̂ ← b̂ + (dt/τ)·mean(v_c). A constant b is then removed with time constant τ.
//!
//! Why it matters: a velocity measurement 0.05 m/s off on each world axis, with a 0.02 rad
//! attitude error, felled the A1 walking a 0.5 rad/s turn in MuJoCo and in Drake. The MPC held the
//! measured velocity on the plan, so the trunk really drifted off it, sideways of the feet the
//! footholds put under the plan, until a left foot stepped across the right one (either error
//! alone it survived).
//!
//! τ is the MPC's horizon (0.7 s), as for the load the MPC's model misses (`mpc/disturbance.rs`):
//! it averages the stride's touch-down impacts and the contacts' small creep, and a slip of one
//! foot for a tenth of a second moves the estimate by a seventh of that foot's share of the mean.
//!
//! **The contact point, not the foot sphere's centre.** A stance foot rolls on its sphere: its
//! centre moves at ω_calf × (r ẑ) while the contact point stands, 4 cm/s for the A1's 2 cm sphere
//! and a leg swinging through its stance at 2 rad/s. The centre's velocity would read as a
//! velocity error of that size, along the walk.
//!
//! **Which feet.** Those the plan holds in stance and that were already in stance at the previous
//! tick: at the touch-down tick itself a foot may still be landing.

use crate::robot::dynamics::DynamicsWorkspace;
use crate::robot::model::RobotModel;
use crate::robot::NUM_LEGS;
use crate::snapshot::snapshot_fields;
use nalgebra::Vector3;

/// The estimated error of the measured base velocity (m/s, world frame): the measurement minus
/// the truth.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VelocityBias {
    pub velocity: [f64; 3],
}

snapshot_fields!(VelocityBias { velocity });

impl VelocityBias {
    /// `measured` (m/s, world) with the estimated error taken off.
    pub fn corrected(&self, measured: &[f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| measured[i] - self.velocity[i])
    }

    /// One update of the filter by the residual `mean_planted_velocity` (m/s, world: the planted
    /// feet's mean contact-point velocity under the corrected measurement), over `dt` (s) with
    /// time constant `time_constant` (s). A non-finite residual leaves the estimate as it was.
    pub fn update(&mut self, mean_planted_velocity: &Vector3<f64>, dt: f64, time_constant: f64) {
        if !mean_planted_velocity.iter().all(|x| x.is_finite()) {
            return;
        }
        let gain = (dt / time_constant).min(1.0);
        for i in 0..3 {
            self.velocity[i] += gain * mean_planted_velocity[i];
        }
    }
}

/// The world velocity (m/s) of foot `leg`'s contact point, `radius` (m) below its sphere's centre,
/// by the kinematics in `ws` (which must be up to date with the state's velocities).
pub fn contact_point_velocity(
    model: &RobotModel,
    ws: &DynamicsWorkspace,
    leg: usize,
    radius: f64,
) -> Vector3<f64> {
    let k = &ws.kinematics;
    let foot = &model.feet[leg];
    let centre = k.point_velocity_world(foot.body, &foot.pose.translation);
    centre + k.angular_velocity_world[foot.body].cross(&Vector3::new(0.0, 0.0, -radius))
}

/// The mean contact-point velocity (m/s, world) of the feet marked `planted`, or `None` if none is.
pub fn mean_planted_velocity(
    model: &RobotModel,
    ws: &DynamicsWorkspace,
    planted: &[bool; NUM_LEGS],
    radius: f64,
) -> Option<Vector3<f64>> {
    let mut sum = Vector3::zeros();
    let mut n = 0;
    for leg in 0..NUM_LEGS {
        if planted[leg] {
            sum += contact_point_velocity(model, ws, leg, radius);
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::kinematics::{ConfigVector, VelocityVector};
    use std::path::Path;

    fn a1() -> RobotModel {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
        RobotModel::from_urdf_file(&dir.join("a1.urdf")).unwrap()
    }

    fn standing(model: &RobotModel, v: &VelocityVector) -> DynamicsWorkspace {
        let mut q = ConfigVector::zeros();
        q[2] = 0.27;
        q[3] = 1.0;
        for leg in 0..4 {
            q[7 + 3 * leg + 1] = 0.9;
            q[7 + 3 * leg + 2] = -1.8;
        }
        let mut ws = DynamicsWorkspace::new();
        ws.update_all(model, &q, v);
        ws
    }

    #[test]
    fn a_biased_velocity_shows_in_every_planted_foot_and_is_filtered_out() {
        let model = a1();
        let radius = model.foot_radius.unwrap();
        // The trunk still on still legs, but the measurement says 5 cm/s on each axis.
        let mut v = VelocityVector::zeros();
        let bias = [0.05, 0.05, 0.05];
        v.fixed_rows_mut::<3>(0).copy_from_slice(&bias);
        let ws = standing(&model, &v);
        for leg in 0..4 {
            let vc = contact_point_velocity(&model, &ws, leg, radius);
            assert!((vc - Vector3::from(bias)).norm() < 1e-12, "{vc}");
        }
        let mut estimate = VelocityBias::default();
        let planted = [true, false, true, true];
        let dt = 1.0 / 120.0;
        let tau = 0.7;
        for _ in 0..(5.0 * tau / dt) as usize {
            let mut corrected = v;
            corrected
                .fixed_rows_mut::<3>(0)
                .copy_from_slice(&estimate.corrected(&bias));
            let ws = standing(&model, &corrected);
            let mean = mean_planted_velocity(&model, &ws, &planted, radius).unwrap();
            estimate.update(&mean, dt, tau);
        }
        // Five time constants: within e^-5 of the bias.
        for i in 0..3 {
            assert!((estimate.velocity[i] - bias[i]).abs() < 0.01 * bias[i]);
        }
        assert!(mean_planted_velocity(&model, &ws, &[false; 4], radius).is_none());
    }

    #[test]
    fn a_foot_rolling_on_its_sphere_has_a_still_contact_point() {
        let model = a1();
        let radius = model.foot_radius.unwrap();
        // The FR calf turning at 2 rad/s about its knee, the trunk still: the sphere's centre moves,
        // the contact point by the centre's velocity plus ω × (−r ẑ).
        let mut v = VelocityVector::zeros();
        v[6 + 2] = 2.0;
        let ws = standing(&model, &v);
        let foot = &model.feet[0];
        let centre = ws
            .kinematics
            .point_velocity_world(foot.body, &foot.pose.translation);
        let contact = contact_point_velocity(&model, &ws, 0, radius);
        let omega = ws.kinematics.angular_velocity_world[foot.body];
        assert!(centre.x.abs() > 0.1, "{centre}");
        assert!((contact - centre - omega.cross(&Vector3::new(0.0, 0.0, -radius))).norm() < 1e-12);
        // The knee's rate about the lateral axis moves the contact point less along the walk than
        // the centre by r·ω.
        assert!(((centre.x - contact.x).abs() - radius * omega.y.abs()).abs() < 1e-12);
        // A non-finite residual is ignored.
        let mut estimate = VelocityBias::default();
        estimate.update(&Vector3::new(f64::NAN, 0.0, 0.0), 0.01, 0.7);
        assert_eq!(estimate.velocity, [0.0; 3]);
    }
}
