//! Inertialization (D. Bollo, "Inertialization: High-Performance Animation Transitions in
//! Gears of War", GDC 2018): at a transition the output keeps playing the *source* pose and
//! velocity, and the offset to the *target* motion decays to zero along a quintic in time t1.
//!
//! Per channel the offset is decomposed into a magnitude and a fixed axis (never x, y, z
//! separately): a vector offset along its direction, a rotation offset as an angle about its axis.
//! The quintic for the magnitude is [`Quintic`]; [`VectorOffset`] and [`RotationOffset`] apply it.

use nalgebra::{Unit, UnitQuaternion, Vector3};

/// Bollo's quintic x(t) for one offset magnitude: x(0) = x0, x'(0) = v0, x''(0) = a0 and
/// x(t1) = x'(t1) = x''(t1) = 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Quintic {
    a: f64,
    b: f64,
    c: f64,
    a0: f64,
    v0: f64,
    x0: f64,
    t1: f64,
}

impl Quintic {
    /// No offset.
    pub const ZERO: Quintic = Quintic {
        a: 0.0,
        b: 0.0,
        c: 0.0,
        a0: 0.0,
        v0: 0.0,
        x0: 0.0,
        t1: 0.0,
    };

    /// From the offset magnitude now (`x0 ≥ 0`) and one step `dt` earlier (`x_prev`, measured
    /// along the same axis), with blend time at most `t1`:
    /// 1. v0 = (x0 − x₋₁)/dt, set to 0 if it points away from zero;
    /// 2. t1 ← min(t1, −5·x0/v0), which prevents overshoot;
    /// 3. a0 = (−8·v0·t1 − 20·x0)/t1², set to 0 if negative (it must oppose v0 ≤ 0);
    /// 4. A = −(a0·t1² + 6·v0·t1 + 12·x0)/(2·t1⁵), B = (3·a0·t1² + 16·v0·t1 + 30·x0)/(2·t1⁴),
    ///    C = −(3·a0·t1² + 12·v0·t1 + 20·x0)/(2·t1³).
    pub fn new(x0: f64, x_prev: f64, dt: f64, t1: f64) -> Quintic {
        if x0.is_nan() || x0 <= 1e-12 || t1.is_nan() || t1 <= 0.0 {
            return Quintic::ZERO;
        }
        let mut v0 = (x0 - x_prev) / dt;
        if v0 > 0.0 || !v0.is_finite() {
            v0 = 0.0;
        }
        let t1 = if v0 < 0.0 { t1.min(-5.0 * x0 / v0) } else { t1 };
        let mut a0 = (-8.0 * v0 * t1 - 20.0 * x0) / (t1 * t1);
        if a0 < 0.0 {
            a0 = 0.0;
        }
        let (t2, t3) = (t1 * t1, t1 * t1 * t1);
        let (t4, t5) = (t3 * t1, t3 * t2);
        Quintic {
            a: -(a0 * t2 + 6.0 * v0 * t1 + 12.0 * x0) / (2.0 * t5),
            b: (3.0 * a0 * t2 + 16.0 * v0 * t1 + 30.0 * x0) / (2.0 * t4),
            c: -(3.0 * a0 * t2 + 12.0 * v0 * t1 + 20.0 * x0) / (2.0 * t3),
            a0,
            v0,
            x0,
            t1,
        }
    }

    /// x(t) = A·t⁵ + B·t⁴ + C·t³ + a0/2·t² + v0·t + x0 for 0 ≤ t < t1, and 0 afterwards.
    pub fn eval(&self, t: f64) -> f64 {
        if t >= self.t1 {
            return 0.0;
        }
        let t = t.max(0.0);
        ((((self.a * t + self.b) * t + self.c) * t + 0.5 * self.a0) * t + self.v0) * t + self.x0
    }

    /// The blend time actually used (≤ the requested one).
    pub fn duration(&self) -> f64 {
        self.t1
    }
}

/// Offset of a vector channel (e.g. the root position): p(t) = p_tgt(t) + x(t)·X̂0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VectorOffset {
    axis: Vector3<f64>,
    x: Quintic,
}

impl Default for VectorOffset {
    fn default() -> Self {
        VectorOffset {
            axis: Vector3::x(),
            x: Quintic::ZERO,
        }
    }
}

impl VectorOffset {
    /// X0 = src(0) − tgt(0), x0 = |X0|, X̂0 = X0/x0, x₋₁ = (src(−dt) − tgt(0))·X̂0.
    pub fn new(
        source: &Vector3<f64>,
        source_prev: &Vector3<f64>,
        target: &Vector3<f64>,
        dt: f64,
        t1: f64,
    ) -> Self {
        let d = source - target;
        let x0 = d.norm();
        if x0 <= 1e-12 {
            return VectorOffset::default();
        }
        let axis = d / x0;
        let x_prev = (source_prev - target).dot(&axis);
        VectorOffset {
            axis,
            x: Quintic::new(x0, x_prev, dt, t1),
        }
    }
    pub fn apply(&self, t: f64, target: &Vector3<f64>) -> Vector3<f64> {
        target + self.axis * self.x.eval(t)
    }
}

/// Offset of a rotation channel: q(t) = R(X̂0, x(t))·q_tgt(t).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationOffset {
    axis: Unit<Vector3<f64>>,
    x: Quintic,
}

impl Default for RotationOffset {
    fn default() -> Self {
        RotationOffset {
            axis: Vector3::x_axis(),
            x: Quintic::ZERO,
        }
    }
}

/// Angle (in (−π, π]) of the rotation `q` about `axis`: 2·atan2(vec(q)·axis, w(q)), on the
/// shortest-path hemisphere.
fn angle_about(q: &UnitQuaternion<f64>, axis: &Vector3<f64>) -> f64 {
    let q = q.quaternion();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    2.0 * (s * q.imag().dot(axis)).atan2(s * q.w)
}

impl RotationOffset {
    /// q0 = q_src(0)·q_tgt(0)⁻¹ with axis X̂0 and angle x0; q₋₁ = q_src(−dt)·q_tgt(0)⁻¹ and
    /// x₋₁ = its angle about X̂0.
    pub fn new(
        source: &UnitQuaternion<f64>,
        source_prev: &UnitQuaternion<f64>,
        target: &UnitQuaternion<f64>,
        dt: f64,
        t1: f64,
    ) -> Self {
        let inv = target.inverse();
        let q0 = source * inv;
        let imag = q0.quaternion().imag();
        let n = imag.norm();
        if n <= 1e-12 {
            return RotationOffset::default();
        }
        let sign = if q0.quaternion().w < 0.0 { -1.0 } else { 1.0 };
        let axis = Unit::new_unchecked(imag * (sign / n));
        let x0 = angle_about(&q0, &axis);
        let x_prev = angle_about(&(source_prev * inv), &axis);
        RotationOffset {
            axis,
            x: Quintic::new(x0, x_prev, dt, t1),
        }
    }
    pub fn apply(&self, t: f64, target: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
        let x = self.x.eval(t);
        if x == 0.0 {
            return *target;
        }
        UnitQuaternion::from_axis_angle(&self.axis, x) * target
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(f: impl Fn(f64) -> f64, t: f64) -> f64 {
        let h = 1e-5;
        (f(t + h) - f(t - h)) / (2.0 * h)
    }

    #[test]
    fn quintic_boundary_conditions() {
        let dt = 1.0 / 60.0;
        for (x0, x_prev) in [(0.3, 0.3), (0.3, 0.32), (0.3, 0.5), (1.0, 1.001)] {
            let q = Quintic::new(x0, x_prev, dt, 0.4);
            let t1 = q.duration();
            assert!((q.eval(0.0) - x0).abs() < 1e-12);
            let v0 = ((x0 - x_prev) / dt).min(0.0);
            assert!((d(|t| q.eval(t), 1e-4) - v0).abs() < 1e-2 * (1.0 + v0.abs()));
            // Zero value, slope and curvature at t1.
            let e = 1e-4;
            assert!(q.eval(t1 - e).abs() < 1e-6, "x(t1) for {x0} {x_prev}");
            assert!(d(|t| q.eval(t), t1 - 2.0 * e).abs() < 1e-3);
            assert_eq!(q.eval(t1 + 0.1), 0.0);
            // Decays without overshoot below zero.
            for k in 0..=100 {
                assert!(q.eval(t1 * k as f64 / 100.0) > -1e-9);
            }
        }
    }

    #[test]
    fn vector_offset_starts_at_source_and_ends_at_target() {
        let src = Vector3::new(1.0, 2.0, 0.5);
        let tgt = Vector3::new(1.0, 2.0, 0.4);
        let o = VectorOffset::new(&src, &src, &tgt, 1.0 / 60.0, 0.4);
        assert!((o.apply(0.0, &tgt) - src).norm() < 1e-12);
        assert!((o.apply(0.4, &tgt) - tgt).norm() < 1e-12);
    }

    #[test]
    fn rotation_offset_starts_at_source_and_ends_at_target() {
        let src = UnitQuaternion::from_euler_angles(0.2, -0.1, 2.5);
        let prev = UnitQuaternion::from_euler_angles(0.21, -0.1, 2.49);
        let tgt = UnitQuaternion::from_euler_angles(-0.1, 0.3, -2.9);
        let o = RotationOffset::new(&src, &prev, &tgt, 1.0 / 60.0, 0.4);
        assert!(o.apply(0.0, &tgt).angle_to(&src) < 1e-9);
        assert!(o.apply(0.5, &tgt).angle_to(&tgt) < 1e-12);
    }
}
