//! The base reference: integrate the plan's speed profile (base/heading-frame vx, vy, wz) from the
//! current planar pose, with the plan's height and zero roll and pitch.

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
/// height, scaled, can exceed it, and the stance legs then overextend).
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
    let (mut px, mut py, mut psi) = (x, y, yaw);
    for (k, point) in out.iter_mut().enumerate() {
        let t = t0 + k as f64 * dt;
        let f = plan.at(t);
        let [vx, vy, wz] = f.speed;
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
