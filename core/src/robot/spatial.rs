//! Spatial (6-D) algebra in Featherstone's convention: vectors are [angular; linear],
//! motion vectors and force vectors are kept apart by the functions that act on them.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

pub type SpatialVector = Vector6<f64>;

#[inline]
pub fn angular(v: &SpatialVector) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}
#[inline]
pub fn linear(v: &SpatialVector) -> Vector3<f64> {
    Vector3::new(v[3], v[4], v[5])
}
#[inline]
pub fn spatial(angular: Vector3<f64>, linear: Vector3<f64>) -> SpatialVector {
    Vector6::new(
        angular.x, angular.y, angular.z, linear.x, linear.y, linear.z,
    )
}

/// The skew-symmetric matrix with `skew(a) * b = a x b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The yaw rotation R_z(ψ).
pub fn yaw_rotation(yaw: f64) -> Matrix3<f64> {
    let (s, c) = yaw.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Roll, pitch, yaw (ZYX Euler: R = R_z(yaw) R_y(pitch) R_x(roll)) of a rotation.
pub fn roll_pitch_yaw(r: &Matrix3<f64>) -> Vector3<f64> {
    let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    Vector3::new(roll, pitch, yaw)
}

/// The rotation vector θ·axis of a rotation matrix (the SO(3) logarithm), for θ in [0, π].
///
/// Why not nalgebra's `scaled_axis`: it takes θ = acos((tr R − 1)/2), which is NaN when rounding
/// puts the argument just above 1 (R a product of nearly-equal rotations, as a tracking error is).
/// Here θ = atan2(‖w‖, (tr R − 1)/2) with w = vee(R − Rᵀ)/2 = sin θ·axis, which is finite for
/// any R. Near π, where w loses the axis, the axis comes from (R + I)/2 ≈ axis axisᵀ.
pub fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let w = 0.5
        * Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
    let sin = w.norm();
    let cos = 0.5 * (r.trace() - 1.0);
    let theta = sin.atan2(cos);
    if theta < 1e-6 {
        // θ/sin θ = 1 + θ²/6 + …
        return w * (1.0 + theta * theta / 6.0);
    }
    if theta < std::f64::consts::PI - 1e-6 {
        return w * (theta / sin);
    }
    // Near π: (R + I)/2 = axis axisᵀ (+ O(π − θ)); take its largest column, signed like w.
    let s = (r + Matrix3::identity()) * 0.5;
    let i = (0..3)
        .max_by(|&a, &b| s[(a, a)].total_cmp(&s[(b, b)]))
        .unwrap_or(0);
    let mut axis = s.column(i).into_owned() / s[(i, i)].max(f64::MIN_POSITIVE).sqrt();
    if axis.dot(&w) < 0.0 {
        axis = -axis;
    }
    axis.normalize() * theta
}

/// Motion cross product `v x m` (the derivative of a motion vector `m` carried by velocity `v`).
#[inline]
pub fn motion_cross(v: &SpatialVector, m: &SpatialVector) -> SpatialVector {
    let (w, vl) = (angular(v), linear(v));
    let (mw, ml) = (angular(m), linear(m));
    spatial(w.cross(&mw), w.cross(&ml) + vl.cross(&mw))
}

/// Force cross product `v x* f`.
#[inline]
pub fn force_cross(v: &SpatialVector, f: &SpatialVector) -> SpatialVector {
    let (w, vl) = (angular(v), linear(v));
    let (n, fl) = (angular(f), linear(f));
    spatial(w.cross(&n) + vl.cross(&fl), w.cross(&fl))
}

/// Plücker coordinate transform from frame A to frame B.
///
/// `e` rotates A-coordinates into B-coordinates and `r` is B's origin in A-coordinates.
/// If frame B has orientation `R` (B -> A) and position `p` in A, then `e = Rᵀ`, `r = p`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    pub e: Matrix3<f64>,
    pub r: Vector3<f64>,
}

impl Transform {
    pub fn identity() -> Self {
        Transform {
            e: Matrix3::identity(),
            r: Vector3::zeros(),
        }
    }
    /// From the pose of B in A (rotation B -> A and origin of B in A).
    pub fn from_pose(rotation_b_to_a: &Matrix3<f64>, origin_b_in_a: &Vector3<f64>) -> Self {
        Transform {
            e: rotation_b_to_a.transpose(),
            r: *origin_b_in_a,
        }
    }
    /// Motion vector in A -> the same motion in B.
    #[inline]
    pub fn apply_motion(&self, m: &SpatialVector) -> SpatialVector {
        let w = angular(m);
        let v = linear(m);
        spatial(self.e * w, self.e * (v - self.r.cross(&w)))
    }
    /// Motion vector in B -> the same motion in A.
    #[inline]
    pub fn inverse_apply_motion(&self, m: &SpatialVector) -> SpatialVector {
        let w = self.e.transpose() * angular(m);
        let v = self.e.transpose() * linear(m);
        spatial(w, v + self.r.cross(&w))
    }
    /// Force in B -> the same force in A (the transpose of the motion transform).
    #[inline]
    pub fn transpose_apply_force(&self, f: &SpatialVector) -> SpatialVector {
        let n = self.e.transpose() * angular(f);
        let fl = self.e.transpose() * linear(f);
        spatial(n + self.r.cross(&fl), fl)
    }
    /// The 6x6 motion-transform matrix `[E 0; -E r× E]`.
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let erx = -self.e * skew(&self.r);
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.e);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.e);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&erx);
        x
    }
}

/// Spatial inertia of a rigid body about its frame origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialInertia {
    pub mass: f64,
    /// First moment `m c` (c: COM in the body frame).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin.
    pub inertia_origin: Matrix3<f64>,
}

impl SpatialInertia {
    pub fn zero() -> Self {
        SpatialInertia {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            inertia_origin: Matrix3::zeros(),
        }
    }
    /// From mass, COM and the rotational inertia about the COM (all in the body frame).
    pub fn from_com(mass: f64, com: &Vector3<f64>, inertia_com: &Matrix3<f64>) -> Self {
        let cx = skew(com);
        SpatialInertia {
            mass,
            first_moment: mass * com,
            inertia_origin: inertia_com + mass * cx * cx.transpose(),
        }
    }
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }
    /// Rotational inertia about the COM.
    pub fn inertia_about_com(&self) -> Matrix3<f64> {
        let cx = skew(&self.com());
        self.inertia_origin - self.mass * cx * cx.transpose()
    }
    /// The same body described in frame A, where `pose` maps this body's frame into A
    /// (`x_A = rotation * x_body + translation`).
    pub fn expressed_in_parent(&self, rotation: &Matrix3<f64>, translation: &Vector3<f64>) -> Self {
        let com_a = rotation * self.com() + translation;
        let ic_a = rotation * self.inertia_about_com() * rotation.transpose();
        SpatialInertia::from_com(self.mass, &com_a, &ic_a)
    }
    /// Momentum `I v` of a body moving with spatial velocity `v`.
    #[inline]
    pub fn mul_motion(&self, v: &SpatialVector) -> SpatialVector {
        let w = angular(v);
        let vl = linear(v);
        spatial(
            self.inertia_origin * w + self.first_moment.cross(&vl),
            self.mass * vl - self.first_moment.cross(&w),
        )
    }
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        let hx = skew(&self.first_moment);
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.inertia_origin);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(self.mass * Matrix3::identity()));
        m
    }
}

impl std::ops::Add for SpatialInertia {
    type Output = SpatialInertia;
    fn add(self, o: SpatialInertia) -> SpatialInertia {
        SpatialInertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            inertia_origin: self.inertia_origin + o.inertia_origin,
        }
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn rotation_log_inverts_the_exponential_and_stays_finite() {
        for v in [
            Vector3::new(0.3, -0.2, 0.5),
            Vector3::new(1e-9, 2e-9, -1e-9),
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.0, std::f64::consts::PI - 1e-9, 0.0),
            Vector3::new(2.0, 1.0, -1.5).normalize() * 3.0,
        ] {
            let r = Rotation3::from_scaled_axis(v).into_inner();
            let back = rotation_log(&r);
            assert!((back - v).norm() < 1e-7, "{v:?} -> {back:?}");
        }
        // Rounding that puts (tr R - 1)/2 above 1: a product of nearly equal rotations whose
        // entries are slightly off orthonormal.
        let a = Rotation3::from_euler_angles(0.1, -0.2, 1.3).into_inner();
        let b = a * (1.0 + 1e-15);
        let e = rotation_log(&(b * a.transpose()));
        assert!(e.iter().all(|x| x.is_finite()) && e.norm() < 1e-7, "{e:?}");
    }

    use super::*;
    use nalgebra::Rotation3;

    fn sample_transform() -> Transform {
        let r = Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
        Transform::from_pose(&r, &Vector3::new(0.2, -0.5, 0.9))
    }

    #[test]
    fn structured_transform_matches_matrix_form() {
        let x = sample_transform();
        let m = Vector6::new(0.1, -0.4, 0.7, 1.3, 0.2, -0.9);
        let xm = x.motion_matrix();
        assert!((x.apply_motion(&m) - xm * m).norm() < 1e-14);
        assert!((x.inverse_apply_motion(&x.apply_motion(&m)) - m).norm() < 1e-14);
        // Force transform B -> A is the transpose of the motion transform A -> B.
        assert!((x.transpose_apply_force(&m) - xm.transpose() * m).norm() < 1e-14);
    }

    #[test]
    fn inertia_matrix_matches_featherstone_formula() {
        // Reference: Featherstone RBDA eq. 2.63, I = [Ic + m c× c×ᵀ, m c×; m c×ᵀ, m 1].
        let c = Vector3::new(0.1, 0.2, -0.3);
        let ic = Matrix3::new(0.5, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.3);
        let i = SpatialInertia::from_com(2.0, &c, &ic);
        let v = Vector6::new(0.3, -0.2, 0.5, 1.0, 2.0, -1.0);
        assert!((i.mul_motion(&v) - i.matrix() * v).norm() < 1e-14);
        assert!((i.inertia_about_com() - ic).norm() < 1e-14);
        // Kinetic energy of a point mass moving in a straight line: ½ m |v|².
        let p = SpatialInertia::from_com(3.0, &Vector3::zeros(), &Matrix3::zeros());
        let vlin = Vector6::new(0.0, 0.0, 0.0, 1.0, 2.0, 2.0);
        assert!((0.5 * vlin.dot(&p.mul_motion(&vlin)) - 13.5).abs() < 1e-14);
    }

    #[test]
    fn motion_cross_is_matrix_crm() {
        let v = Vector6::new(0.3, -0.2, 0.5, 1.0, 2.0, -1.0);
        let m = Vector6::new(0.1, -0.4, 0.7, 1.3, 0.2, -0.9);
        // crf(v) = -crm(v)ᵀ, so f·(v×m) = -(v×*f)·m.
        let f = Vector6::new(-0.2, 0.5, 0.1, 0.7, -1.1, 0.4);
        assert!((f.dot(&motion_cross(&v, &m)) + force_cross(&v, &f).dot(&m)).abs() < 1e-14);
    }
}
