//! Swing-foot trajectories. The curve: horizontally a quintic smoothstep from the lift-off point
//! to the foothold (zero velocity and acceleration at both ends); vertically the ground height plus
//! a bump h·64 s³(1 − s)³ (peak h at mid-swing, zero velocity and acceleration at both ends), with
//! s the normalized swing time. Positions, velocities and accelerations are exact derivatives.

use nalgebra::Vector3;

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SwingPoint {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub acceleration: Vector3<f64>,
}

/// The swing point at time t of a swing from `lift_off` (at t0) to `foothold` (at t1), lifting
/// `lift_height` above the lift-off height.
pub fn swing_point(
    lift_off: &Vector3<f64>,
    foothold: &Vector3<f64>,
    t0: f64,
    t1: f64,
    lift_height: f64,
    t: f64,
) -> SwingPoint {
    let duration = (t1 - t0).max(1e-3);
    let s = ((t - t0) / duration).clamp(0.0, 1.0);
    let (h, hd, hdd) = quintic_smoothstep(s);
    let (b, bd, bdd) = bump(s);
    let delta = foothold - lift_off;
    let mut position = lift_off + h * delta;
    let mut velocity = (hd / duration) * delta;
    let mut acceleration = (hdd / (duration * duration)) * delta;
    position.z = lift_off.z + h * delta.z + lift_height * b;
    velocity.z = (hd * delta.z + lift_height * bd) / duration;
    acceleration.z = (hdd * delta.z + lift_height * bdd) / (duration * duration);
    SwingPoint {
        position,
        velocity,
        acceleration,
    }
}

/// The quintic smoothstep 10s³ − 15s⁴ + 6s⁵ on [0, 1] (0 at 0, 1 at 1, zero first and second
/// derivatives at both ends) and its first two derivatives. The swing's horizontal curve and the
/// standing controller's rise both follow it.
pub fn quintic_smoothstep(s: f64) -> (f64, f64, f64) {
    let s2 = s * s;
    (
        s2 * s * (10.0 - 15.0 * s + 6.0 * s2),
        30.0 * s2 * (1.0 - s) * (1.0 - s),
        60.0 * s * (1.0 - s) * (1.0 - 2.0 * s),
    )
}

/// 64 s³(1 − s)³ and its first two derivatives (peak 1 at s = ½).
fn bump(s: f64) -> (f64, f64, f64) {
    let u = 1.0 - s;
    let value = 64.0 * s.powi(3) * u.powi(3);
    let d1 = 192.0 * s * s * u * u * (u - s);
    let d2 = 384.0 * s * u * (u * u - 3.0 * s * u + s * s);
    (value, d1, d2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences_and_ends() {
        let a = Vector3::new(0.1, 0.0, 0.02);
        let b = Vector3::new(0.25, 0.05, 0.03);
        let (t0, t1, h) = (1.0, 1.25, 0.08);
        let mid = swing_point(&a, &b, t0, t1, h, 1.125);
        assert!((mid.position.z - (0.025 + h)).abs() < 1e-12);
        let eps = 1e-6;
        for t in [1.03, 1.1, 1.2] {
            let p = swing_point(&a, &b, t0, t1, h, t);
            let pp = swing_point(&a, &b, t0, t1, h, t + eps);
            let pm = swing_point(&a, &b, t0, t1, h, t - eps);
            assert!(((pp.position - pm.position) / (2.0 * eps) - p.velocity).norm() < 1e-6);
            assert!(((pp.velocity - pm.velocity) / (2.0 * eps) - p.acceleration).norm() < 1e-4);
        }
        let end = swing_point(&a, &b, t0, t1, h, t1);
        assert!((end.position - b).norm() < 1e-12 && end.velocity.norm() < 1e-12);
    }
}
