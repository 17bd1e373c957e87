//! Forward kinematics of the floating-base tree: world poses and velocities of every body,
//! the parent-to-child Plücker transforms, and feet positions, Jacobians and J̇v.

use super::model::RobotModel;
use super::spatial::{linear, spatial, SpatialVector, Transform};
use super::{NUM_BODIES, NUM_LEGS};
use nalgebra::{Matrix3, Quaternion, SMatrix, SVector, Unit, UnitQuaternion, Vector3};

/// Generalized position size: p_world (3) + quaternion wxyz (4) + 12 joints.
pub const NQ: usize = 19;
/// Generalized velocity size: v_world (3) + w_body (3) + 12 joint rates.
pub const NV: usize = 18;

pub type ConfigVector = SVector<f64, NQ>;
pub type VelocityVector = SVector<f64, NV>;
pub type FootJacobian = SMatrix<f64, 3, NV>;

/// The base orientation of `q` (base -> world). The quaternion is normalized here, as MuJoCo,
/// Drake and Pinocchio do, so a slightly denormalized input does not skew the dynamics.
pub fn base_orientation(q: &ConfigVector) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[4], q[5], q[6]))
}

/// Kinematic state of every body, filled by [`Kinematics::update`]. Plain fixed-size arrays, so
/// updating it allocates nothing.
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// Rotation body -> world.
    pub rotation: [Matrix3<f64>; NUM_BODIES],
    /// Body frame origin in world.
    pub position: [Vector3<f64>; NUM_BODIES],
    /// Angular velocity of each body, world coordinates.
    pub angular_velocity_world: [Vector3<f64>; NUM_BODIES],
    /// Velocity of each body's frame origin, world coordinates.
    pub origin_velocity_world: [Vector3<f64>; NUM_BODIES],
    /// Parent -> child Plücker transform of each body (trunk: unused).
    pub x_up: [Transform; NUM_BODIES],
    /// Spatial velocity of each body in its own coordinates (Featherstone's body velocity).
    pub body_velocity: [SpatialVector; NUM_BODIES],
    /// Joint rates, in joint order.
    pub joint_rates: [f64; 12],
    /// Base velocity in the project convention: v_world and w_body.
    pub base_linear_velocity_world: Vector3<f64>,
    pub base_angular_velocity_body: Vector3<f64>,
}

impl Default for Kinematics {
    fn default() -> Self {
        Kinematics {
            rotation: [Matrix3::identity(); NUM_BODIES],
            position: [Vector3::zeros(); NUM_BODIES],
            angular_velocity_world: [Vector3::zeros(); NUM_BODIES],
            origin_velocity_world: [Vector3::zeros(); NUM_BODIES],
            x_up: [Transform::identity(); NUM_BODIES],
            body_velocity: [SpatialVector::zeros(); NUM_BODIES],
            joint_rates: [0.0; 12],
            base_linear_velocity_world: Vector3::zeros(),
            base_angular_velocity_body: Vector3::zeros(),
        }
    }
}

impl Kinematics {
    /// Poses and velocities of every body at (q, v).
    pub fn update(&mut self, model: &RobotModel, q: &ConfigVector, v: &VelocityVector) {
        let r0 = base_orientation(q).to_rotation_matrix().into_inner();
        let p0 = Vector3::new(q[0], q[1], q[2]);
        let v0_world = Vector3::new(v[0], v[1], v[2]);
        let w0_body = Vector3::new(v[3], v[4], v[5]);
        self.rotation[0] = r0;
        self.position[0] = p0;
        self.base_linear_velocity_world = v0_world;
        self.base_angular_velocity_body = w0_body;
        self.body_velocity[0] = spatial(w0_body, r0.transpose() * v0_world);
        self.angular_velocity_world[0] = r0 * w0_body;
        self.origin_velocity_world[0] = v0_world;
        for b in 1..NUM_BODIES {
            let j = b - 1;
            let p = model.parent[b];
            let origin = &model.joint_origin[b];
            let axis = model.axis[b];
            let joint_rotation =
                UnitQuaternion::from_axis_angle(&Unit::new_unchecked(axis), q[7 + j])
                    .to_rotation_matrix()
                    .into_inner();
            let r_local = origin.rotation * joint_rotation;
            self.x_up[b] = Transform::from_pose(&r_local, &origin.translation);
            self.rotation[b] = self.rotation[p] * r_local;
            self.position[b] = self.position[p] + self.rotation[p] * origin.translation;
            let qd = v[6 + j];
            self.joint_rates[j] = qd;
            self.body_velocity[b] = self.x_up[b].apply_motion(&self.body_velocity[p])
                + spatial(axis * qd, Vector3::zeros());
            self.angular_velocity_world[b] =
                self.angular_velocity_world[p] + self.rotation[b] * axis * qd;
            self.origin_velocity_world[b] = self.rotation[b] * linear(&self.body_velocity[b]);
        }
    }

    /// World position of a point given in a body's frame.
    pub fn point_world(&self, body: usize, point: &Vector3<f64>) -> Vector3<f64> {
        self.position[body] + self.rotation[body] * point
    }

    /// World velocity of a point fixed to a body, given in that body's frame.
    pub fn point_velocity_world(&self, body: usize, point: &Vector3<f64>) -> Vector3<f64> {
        let r = self.rotation[body] * point;
        self.origin_velocity_world[body] + self.angular_velocity_world[body].cross(&r)
    }

    /// World positions of the four feet.
    pub fn foot_positions(&self, model: &RobotModel) -> [Vector3<f64>; NUM_LEGS] {
        std::array::from_fn(|l| {
            let f = &model.feet[l];
            self.point_world(f.body, &f.pose.translation)
        })
    }

    /// The Jacobian mapping v to the world velocity of a point fixed to `body` (in body coordinates).
    /// Base columns: the translation moves the point one-to-one; the body-frame angular velocity
    /// moves it by `(R ω_B) × r`. Joint columns: `a_j × (p − o_j)` along the chain to the trunk.
    pub fn point_jacobian(
        &self,
        model: &RobotModel,
        body: usize,
        point: &Vector3<f64>,
        jac: &mut FootJacobian,
    ) {
        jac.fill(0.0);
        let p = self.point_world(body, point);
        let r = p - self.position[0];
        jac.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::identity());
        let col_omega = -super::spatial::skew(&r) * self.rotation[0];
        jac.fixed_view_mut::<3, 3>(0, 3).copy_from(&col_omega);
        let mut b = body;
        while b != 0 {
            let axis_world = self.rotation[b] * model.axis[b];
            let col = axis_world.cross(&(p - self.position[b]));
            jac.fixed_view_mut::<3, 1>(0, 6 + b - 1).copy_from(&col);
            b = model.parent[b];
        }
    }

    /// J̇v for a point fixed to `body`: its world acceleration when v̇ = 0 in the project's
    /// coordinates. With ṗ_W, ω_B and q̇ held constant, ω_W = R ω_B is constant too, so
    /// J̇v = ω_W × (v_p − ṗ_W) + Σ_j q̇_j [ (ω_j × a_j) × (p − o_j) + a_j × (v_p − v_oj) ].
    pub fn point_jdot_v(
        &self,
        model: &RobotModel,
        body: usize,
        point: &Vector3<f64>,
    ) -> Vector3<f64> {
        let p = self.point_world(body, point);
        let vp = self.point_velocity_world(body, point);
        let mut acc = self.angular_velocity_world[0].cross(&(vp - self.base_linear_velocity_world));
        let mut b = body;
        while b != 0 {
            let qd = self.joint_rates[b - 1];
            let axis_world = self.rotation[b] * model.axis[b];
            // The axis is fixed in the parent (and in the child): it turns with the parent's ω.
            let axis_rate = self.angular_velocity_world[model.parent[b]].cross(&axis_world);
            acc += qd
                * (axis_rate.cross(&(p - self.position[b]))
                    + axis_world.cross(&(vp - self.origin_velocity_world[b])));
            b = model.parent[b];
        }
        acc
    }
}
