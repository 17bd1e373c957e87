//! Floating-base rigid-body dynamics: M(q) by CRBA, b(q, v) and g(q) by RNEA, feet Jacobians and
//! J̇v, whole-body COM and composite inertia.
//!
//! Equations of motion, in the project's coordinates (v = [ṗ_W, ω_B, q̇]):
//!     M(q) v̇ + b(q, v) + g(q) = Sᵀ τ + Σ_i J_i(q)ᵀ f_i
//! where b holds the Coriolis and centrifugal terms only and g the generalized gravity force.
//!
//! The algorithms run in Featherstone's body coordinates, where the base velocity is
//! v_F = [ω_B, Rᵀ ṗ_W, q̇] = T v. Then M = Tᵀ M_F T and, because v̇_F = T v̇ + Ṫ v with
//! Ṫ v = [0, −ω_B × (Rᵀ ṗ_W), 0], b = Tᵀ RNEA_F(q, v_F, Ṫ v) without gravity.

use super::kinematics::{ConfigVector, FootJacobian, Kinematics, VelocityVector};
use super::model::RobotModel;
use super::spatial::{angular, force_cross, linear, motion_cross, spatial, SpatialVector};
use super::{NUM_BODIES, NUM_LEGS};
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};

pub use super::kinematics::{NQ, NV};

pub type MassMatrix = SMatrix<f64, NV, NV>;

/// Every quantity of one evaluation, and the scratch space to compute them. Fixed-size arrays
/// only: after construction nothing here allocates.
#[derive(Debug, Clone)]
pub struct DynamicsWorkspace {
    pub kinematics: Kinematics,
    pub mass_matrix: MassMatrix,
    pub bias: VelocityVector,
    pub gravity: VelocityVector,
    pub foot_position: [Vector3<f64>; NUM_LEGS],
    pub foot_jacobian: [FootJacobian; NUM_LEGS],
    pub foot_jdot_v: [Vector3<f64>; NUM_LEGS],
    composite: [Matrix6<f64>; NUM_BODIES],
    acc: [SpatialVector; NUM_BODIES],
    force: [SpatialVector; NUM_BODIES],
    featherstone_mass: MassMatrix,
}

impl Default for DynamicsWorkspace {
    fn default() -> Self {
        DynamicsWorkspace {
            kinematics: Kinematics::default(),
            mass_matrix: MassMatrix::zeros(),
            bias: VelocityVector::zeros(),
            gravity: VelocityVector::zeros(),
            foot_position: [Vector3::zeros(); NUM_LEGS],
            foot_jacobian: [FootJacobian::zeros(); NUM_LEGS],
            foot_jdot_v: [Vector3::zeros(); NUM_LEGS],
            composite: [Matrix6::zeros(); NUM_BODIES],
            acc: [SpatialVector::zeros(); NUM_BODIES],
            force: [SpatialVector::zeros(); NUM_BODIES],
            featherstone_mass: MassMatrix::zeros(),
        }
    }
}

/// Which terms an RNEA pass includes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum RneaTerms {
    /// Velocity-product terms with the base acceleration Ṫv (gives b).
    VelocityProducts,
    /// Gravity only, at rest (gives g).
    Gravity,
}

impl DynamicsWorkspace {
    pub fn new() -> Self {
        Self::default()
    }

    /// Kinematics, M, b, g, and the feet's positions, Jacobians and J̇v at (q, v).
    pub fn update_all(&mut self, model: &RobotModel, q: &ConfigVector, v: &VelocityVector) {
        self.kinematics.update(model, q, v);
        self.compute_mass_matrix(model);
        self.compute_bias(model);
        self.compute_gravity(model);
        self.compute_feet(model);
    }

    /// M(q) by the composite-rigid-body algorithm (needs `kinematics` up to date).
    pub fn compute_mass_matrix(&mut self, model: &RobotModel) {
        let k = &self.kinematics;
        for b in 0..NUM_BODIES {
            self.composite[b] = model.inertia[b].matrix();
        }
        for b in (1..NUM_BODIES).rev() {
            let x = k.x_up[b].motion_matrix();
            let add = x.transpose() * self.composite[b] * x;
            self.composite[model.parent[b]] += add;
        }
        let mf = &mut self.featherstone_mass;
        mf.fill(0.0);
        mf.fixed_view_mut::<6, 6>(0, 0)
            .copy_from(&self.composite[0]);
        for i in 1..NUM_BODIES {
            let s = spatial(model.axis[i], Vector3::zeros());
            let mut f: Vector6<f64> = self.composite[i] * s;
            let vi = 6 + i - 1;
            mf[(vi, vi)] = s.dot(&f);
            let mut j = i;
            while model.parent[j] != 0 {
                f = k.x_up[j].transpose_apply_force(&f);
                j = model.parent[j];
                let sj = spatial(model.axis[j], Vector3::zeros());
                let vj = 6 + j - 1;
                mf[(vi, vj)] = sj.dot(&f);
                mf[(vj, vi)] = mf[(vi, vj)];
            }
            f = k.x_up[j].transpose_apply_force(&f);
            for r in 0..6 {
                mf[(r, vi)] = f[r];
                mf[(vi, r)] = f[r];
            }
        }
        featherstone_to_project_mass(mf, &k.rotation[0], &mut self.mass_matrix);
    }

    /// b(q, v): Coriolis and centrifugal generalized forces (needs `kinematics` up to date).
    pub fn compute_bias(&mut self, model: &RobotModel) {
        let mut out = VelocityVector::zeros();
        self.rnea(model, RneaTerms::VelocityProducts, &mut out);
        self.bias = out;
    }

    /// g(q): generalized gravity force (needs `kinematics` up to date).
    pub fn compute_gravity(&mut self, model: &RobotModel) {
        let mut out = VelocityVector::zeros();
        self.rnea(model, RneaTerms::Gravity, &mut out);
        self.gravity = out;
    }

    /// Feet positions, Jacobians (3×18, world linear velocity) and J̇v.
    pub fn compute_feet(&mut self, model: &RobotModel) {
        let k = &self.kinematics;
        for (l, foot) in model.feet.iter().enumerate() {
            let point = foot.pose.translation;
            self.foot_position[l] = k.point_world(foot.body, &point);
            k.point_jacobian(model, foot.body, &point, &mut self.foot_jacobian[l]);
            self.foot_jdot_v[l] = k.point_jdot_v(model, foot.body, &point);
        }
    }

    fn rnea(&mut self, model: &RobotModel, terms: RneaTerms, out: &mut VelocityVector) {
        let k = &self.kinematics;
        let r0 = k.rotation[0];
        let with_velocity = terms == RneaTerms::VelocityProducts;
        let v_of = |b: usize| {
            if with_velocity {
                k.body_velocity[b]
            } else {
                SpatialVector::zeros()
            }
        };
        // Base acceleration in Featherstone coordinates: Ṫv, or the fictitious upward
        // acceleration −g that stands for gravity acting on every body.
        self.acc[0] = match terms {
            RneaTerms::VelocityProducts => {
                let v0 = k.body_velocity[0];
                spatial(Vector3::zeros(), -angular(&v0).cross(&linear(&v0)))
            }
            RneaTerms::Gravity => spatial(Vector3::zeros(), -(r0.transpose() * model.gravity)),
        };
        let v0 = v_of(0);
        self.force[0] = model.inertia[0].mul_motion(&self.acc[0])
            + force_cross(&v0, &model.inertia[0].mul_motion(&v0));
        for b in 1..NUM_BODIES {
            let p = model.parent[b];
            let vb = v_of(b);
            let qd = if with_velocity {
                k.joint_rates[b - 1]
            } else {
                0.0
            };
            let s_qd = spatial(model.axis[b] * qd, Vector3::zeros());
            self.acc[b] = k.x_up[b].apply_motion(&self.acc[p]) + motion_cross(&vb, &s_qd);
            let inertia = &model.inertia[b];
            self.force[b] =
                inertia.mul_motion(&self.acc[b]) + force_cross(&vb, &inertia.mul_motion(&vb));
        }
        for b in (1..NUM_BODIES).rev() {
            out[6 + b - 1] = model.axis[b].dot(&angular(&self.force[b]));
            let up = k.x_up[b].transpose_apply_force(&self.force[b]);
            self.force[model.parent[b]] += up;
        }
        // Tᵀ on the base rows: the body-frame force pairs with Rᵀ ṗ_W, so the world force R f
        // pairs with ṗ_W; the body torque pairs with ω_B unchanged.
        let f0 = self.force[0];
        let f_world = r0 * linear(&f0);
        let n_body = angular(&f0);
        for r in 0..3 {
            out[r] = f_world[r];
            out[3 + r] = n_body[r];
        }
    }
}

/// M = Tᵀ M_F T with T: [ṗ_W, ω_B, q̇] -> [ω_B, Rᵀ ṗ_W, q̇].
fn featherstone_to_project_mass(mf: &MassMatrix, r0: &Matrix3<f64>, m: &mut MassMatrix) {
    let aa: Matrix3<f64> = mf.fixed_view::<3, 3>(0, 0).into_owned();
    let al: Matrix3<f64> = mf.fixed_view::<3, 3>(0, 3).into_owned();
    let ll: Matrix3<f64> = mf.fixed_view::<3, 3>(3, 3).into_owned();
    let pp = r0 * ll * r0.transpose();
    let pw = r0 * al.transpose();
    m.copy_from(mf);
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&pp);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&pw);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&pw.transpose());
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&aa);
    let lj = r0 * mf.fixed_view::<3, 12>(3, 6);
    let aj: SMatrix<f64, 3, 12> = mf.fixed_view::<3, 12>(0, 6).into_owned();
    m.fixed_view_mut::<3, 12>(0, 6).copy_from(&lj);
    m.fixed_view_mut::<3, 12>(3, 6).copy_from(&aj);
    m.fixed_view_mut::<12, 3>(6, 0).copy_from(&lj.transpose());
    m.fixed_view_mut::<12, 3>(6, 3).copy_from(&aj.transpose());
}

/// Whole-body mass properties at a pose: the MPC's single-rigid-body model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompositeBody {
    pub mass: f64,
    /// Whole-body COM in world coordinates.
    pub com_world: Vector3<f64>,
    /// Rotational inertia about the COM, world axes.
    pub inertia_world: Matrix3<f64>,
    /// Rotational inertia about the COM, trunk axes (R_Bᵀ I_W R_B).
    pub inertia_body: Matrix3<f64>,
}

/// Mass, COM and composite rotational inertia about the COM (needs `kinematics` up to date).
pub fn composite_body(model: &RobotModel, k: &Kinematics) -> CompositeBody {
    let mut mass = 0.0;
    let mut first_moment = Vector3::zeros();
    for b in 0..NUM_BODIES {
        let i = &model.inertia[b];
        mass += i.mass;
        first_moment += i.mass * k.point_world(b, &i.com());
    }
    let com = first_moment / mass;
    let mut inertia = Matrix3::zeros();
    for b in 0..NUM_BODIES {
        let i = &model.inertia[b];
        let d = k.point_world(b, &i.com()) - com;
        let r = k.rotation[b];
        inertia += r * i.inertia_about_com() * r.transpose()
            + i.mass * (d.norm_squared() * Matrix3::identity() - d * d.transpose());
    }
    CompositeBody {
        mass,
        com_world: com,
        inertia_world: inertia,
        inertia_body: k.rotation[0].transpose() * inertia * k.rotation[0],
    }
}
