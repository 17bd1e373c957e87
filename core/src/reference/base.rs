//! The base reference: integrate the plan's speed profile (base/heading-frame vx, vy, wz) from the
//! current planar pose, with the plan's height and zero roll and pitch.
//!
//! While the plan stands (every foot down at every point of the reference, i.e. over the whole
//! MPC horizon) the planar speeds are zero: with no step to come, moving the trunk only twists the legs over their planted feet.
//! A standing dog still drifts a little (on the MANN clips, a 0.0064 rad/s turn while it stood
//! through the mixed scenario's sideways commands); Aliengo followed it, its trunk yawed 0.11 rad
//! in 3 s, one diagonal took the load and it fell at 43 s. With the speeds zeroed it stood
//! until the dog's next steps (53 s).

use crate::gait::plan::GaitPlan;
use nalgebra::Vector3;

/// One point of the base reference, world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseReferencePoint {
    /// Trunk origin position (m).
    pub position: Vector3<f64>,
    /// Yaw (rad); roll and pitch are zero in the reference.
    pub yaw: f64,
    /// Trunk origin velocity (m/s).
    pub velocity: Vector3<f64>,
    /// Yaw rate (rad/s).
    pub yaw_rate: f64,
}

/// Fill `out[k]` with the reference at `t0 + k·dt`, integrating from the planar pose
/// (`x`, `y`, `yaw`) at t0 by the midpoint rule (exact for constant speeds on straight lines,
/// second order on arcs). The height is the plan's, capped at `max_height`: the robot's
/// standing height is the tallest its legs can hold while they also step (a dog's planned
/// height, scaled, can exceed it, and the stance legs then overextend). If the plan has every
/// foot down at every point of `out`, it stands, and the planar speeds are taken as zero.
#[allow(clippy::too_many_arguments)]
pub fn integrate_base_reference(
    plan: &GaitPlan,
    t0: f64,
    dt: f64,
    x: f64,
    y: f64,
    yaw: f64,
    max_height: f64,
    out: &mut [BaseReferencePoint],
) {
    let time = |k: usize| t0 + k as f64 * dt;
    let standing = (0..out.len()).all(|k| plan.at(time(k)).contact.iter().all(|&c| c));
    let (mut px, mut py, mut psi) = (x, y, yaw);
    for (k, point) in out.iter_mut().enumerate() {
        let f = plan.at(time(k));
        let [vx, vy, wz] = if standing { [0.0; 3] } else { f.speed };
        let (s, c) = psi.sin_cos();
        *point = BaseReferencePoint {
            position: Vector3::new(px, py, f.base_height.min(max_height)),
            yaw: psi,
            velocity: Vector3::new(c * vx - s * vy, s * vx + c * vy, 0.0),
            yaw_rate: wz,
        };
        let psi_mid = psi + 0.5 * wz * dt;
        let (sm, cm) = psi_mid.sin_cos();
        px += dt * (cm * vx - sm * vy);
        py += dt * (sm * vx + cm * vy);
        psi += dt * wz;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::plan::PlanFrame;

    fn plan(contact: [bool; 4], speed: [f64; 3]) -> GaitPlan {
        let mut p = GaitPlan::default();
        for _ in 0..60 {
            p.push(PlanFrame {
                contact,
                speed,
                base_height: 0.4,
            });
        }
        p
    }

    #[test]
    fn a_walking_plan_is_integrated_and_a_standing_one_holds_the_pose() {
        let dt = 1.0 / 30.0;
        let mut out = [BaseReferencePoint::default(); 5];
        // Straight forward at 0.5 m/s, heading 0.3 rad: exact along the heading.
        integrate_base_reference(
            &plan([true, false, false, true], [0.5, 0.0, 0.0]),
            0.0,
            dt,
            1.0,
            2.0,
            0.3,
            1.0,
            &mut out,
        );
        let d = 4.0 * dt * 0.5;
        assert!((out[4].position.x - (1.0 + d * 0.3f64.cos())).abs() < 1e-12);
        assert!((out[4].position.y - (2.0 + d * 0.3f64.sin())).abs() < 1e-12);
        // Standing with a slow drift in the plan (a standing dog's 0.0064 rad/s): the pose holds.
        let still = plan([true; 4], [0.01, 0.01, 0.0064]);
        integrate_base_reference(&still, 0.0, dt, 1.0, 2.0, 0.3, 1.0, &mut out);
        for p in &out {
            assert_eq!((p.position.x, p.position.y, p.yaw), (1.0, 2.0, 0.3));
            assert_eq!((p.velocity, p.yaw_rate), (Vector3::zeros(), 0.0));
            assert_eq!(p.position.z, 0.4);
        }
    }
}
