//! The impedance of the standing law and the fault hold, scaled by the robot's own inertia, so that
//! every mode of every robot has the same closed-loop bandwidth ω and the same phase margin
//! against a sensing delay (the derivation of the default ω is in `params.rs`).
//!
//! **Joints.** τ = Λ (ω² e + 2 ζ ω ė), with e the joint angle error, ė its rate and Λ the joints'
//! inertia with the trunk floating: Λ = M_qq − M_qb M_bb⁻¹ M_bq, the Schur complement of the
//! trunk's block of the floating-base mass matrix, which is (M⁻¹)_qq⁻¹. For the robot in the air
//! every joint mode is then a second-order loop of natural frequency ω and damping ratio ζ,
//! whatever the robot and the pose: the fastest loops a joint law meets, since a foot on the ground
//! only adds inertia (a contact constraint can only shrink M⁻¹).
//!
//! **Trunk.** On the ground that added inertia is the trunk's, and the joint law alone leaves the
//! trunk on its legs with the legs' stiffness and the trunk's mass: Aliengo rocked fore and aft at
//! 0.5 Hz with a damping ratio of about 0.1. So the rise also asks the feet for the trunk's own
//! impedance, W = Λ_b (ω² e_b + 2 ζ ω ė_b), with Λ_b = M_bb − M_bq M_qq⁻¹ M_qb = (M⁻¹)_bb⁻¹ the
//! trunk's inertia with the joints free, the smallest the trunk shows, as Λ is the joints'. (With
//! M_bb, the inertia with the joints locked, which counts the legs' masses at their lever arms in
//! roll and pitch, the trunk's loops were too fast and 10 ms of latency fell all three robots.) e_b is the
//! error of the trunk's pose against the one the joint reference puts above the measured feet
//! (position in the world frame, rotation in the body frame: level, at the measured yaw), ė_b the
//! trunk's velocity with the opposite sign. The feet carry W as they carry the weight
//! (`stance_torques`).
//!
//! The trunk's loop closes on the attitude and the base velocity, not on the encoders, and its
//! bandwidth ω_b is the whole-body controller's for the trunk height, √kp of its base task
//! ([`trunk_bandwidth`], 10 rad/s): the trunk then answers alike before and after the hand-over
//! to walking, and the sensors' noise reaches the torques no more than it does while walking. At
//! the joints' 35.6 rad/s, white noise of 0.05 m/s on the base velocity and of 0.005 rad on the
//! attitude shook Aliengo's joints by 6-13 and 4-9 N·m (standard deviations) and felled it at the
//! end of the rise; at 10 rad/s both together give 1.3-3.3 N·m. (The trunk's error taken from the
//! encoders instead, by the legs' kinematics, is no remedy: its gain then acts on the legs' own
//! joint motion, at the trunk's inertia, and the A1 went unstable standing.)
//!
//! Why not one pair of joint gains: 80 N·m/rad and 2 N·m·s/rad on every joint put the A1's hip loop,
//! whose floating inertia is 0.005 kg·m² when crouched, at a crossover of kd / Λ ≈ 400 rad/s, and
//! its 10 ms latency case rocked the trunk in roll at that frequency until it fell. Gains scaled by
//! the diagonal M_jj alone (the inertia with the trunk held still) are twice too stiff for the
//! hips: the trunk's roll is light, and it went unstable at 140 rad/s.

use crate::robot::dynamics::DynamicsWorkspace;
use crate::robot::kinematics::{ConfigVector, VelocityVector};
use crate::robot::model::RobotModel;
use crate::robot::spatial::{roll_pitch_yaw, rotation_log, yaw_rotation};
use crate::robot::NUM_JOINTS;
use crate::robot::NUM_LEGS;
use nalgebra::{SMatrix, SVector, Vector3};

type JointMatrix = SMatrix<f64, NUM_JOINTS, NUM_JOINTS>;
type JointVector = SVector<f64, NUM_JOINTS>;
/// A generalized force or acceleration of the trunk: [world linear (3), body angular (3)].
pub type TrunkVector = SVector<f64, 6>;

/// The impedance law's inertia, bandwidth (rad/s) and damping ratio at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointImpedance {
    /// Λ, the joints' inertia with the trunk floating (kg·m²).
    pub inertia: JointMatrix,
    pub bandwidth: f64,
    pub damping_ratio: f64,
}

impl JointImpedance {
    /// Λ from the mass matrix of `ws` (which must be up to date).
    pub fn new(ws: &DynamicsWorkspace, bandwidth: f64, damping_ratio: f64) -> Self {
        JointImpedance {
            inertia: floating_joint_inertia(ws),
            bandwidth,
            damping_ratio,
        }
    }

    /// τ = Λ (ω² e + 2 ζ ω ė) for joint angle errors `error` (rad) and their rates (rad/s).
    pub fn torques(
        &self,
        error: &[f64; NUM_JOINTS],
        error_rate: &[f64; NUM_JOINTS],
    ) -> [f64; NUM_JOINTS] {
        let w = self.bandwidth;
        let acceleration = JointVector::from_fn(|j, _| {
            w * w * error[j] + 2.0 * self.damping_ratio * w * error_rate[j]
        });
        (self.inertia * acceleration).into()
    }
}

/// Λ = M_qq − M_qb M_bb⁻¹ M_bq: the joints' inertia with the trunk free (M_qq if the trunk's block
/// were singular, which a rigid trunk with mass is not).
pub fn floating_joint_inertia(ws: &DynamicsWorkspace) -> JointMatrix {
    let m = &ws.mass_matrix;
    let joints: JointMatrix = m.fixed_view::<NUM_JOINTS, NUM_JOINTS>(6, 6).into_owned();
    let trunk: SMatrix<f64, 6, 6> = m.fixed_view::<6, 6>(0, 0).into_owned();
    let coupling: SMatrix<f64, 6, NUM_JOINTS> = m.fixed_view::<6, NUM_JOINTS>(0, 6).into_owned();
    match trunk.cholesky() {
        Some(chol) => joints - coupling.transpose() * chol.solve(&coupling),
        None => joints,
    }
}

/// The trunk's origin relative to its feet's centroid with the trunk level at yaw 0 and the joints
/// at `joint_angles`, by forward kinematics on `ws` (overwritten).
pub fn trunk_above_feet(
    model: &RobotModel,
    ws: &mut DynamicsWorkspace,
    joint_angles: &[f64; NUM_JOINTS],
) -> Vector3<f64> {
    let mut q = ConfigVector::zeros();
    q[3] = 1.0;
    q.fixed_rows_mut::<NUM_JOINTS>(7)
        .copy_from_slice(joint_angles);
    ws.kinematics.update(model, &q, &VelocityVector::zeros());
    ws.compute_feet(model);
    -feet_centroid(ws)
}

/// The mean of the feet's world positions in `ws`.
pub fn feet_centroid(ws: &DynamicsWorkspace) -> Vector3<f64> {
    ws.foot_position.iter().sum::<Vector3<f64>>() / NUM_LEGS as f64
}

/// The trunk loop's bandwidth (rad/s): the whole-body controller's for the trunk height, √kp of
/// its base position task along z (`params::WBC_BASE_POSITION_KP`).
pub fn trunk_bandwidth() -> f64 {
    crate::params::WBC_BASE_POSITION_KP[2].sqrt()
}

/// W = Λ_b (ω² e_b + 2 ζ ω ė_b): the trunk's impedance toward `above_feet` (the trunk's origin
/// relative to the feet's centroid, level, from [`trunk_above_feet`]), level at the measured yaw.
/// `ws` holds the measured state (its trunk rotation, base to world) with its mass matrix and
/// feet.
pub fn trunk_impedance_wrench(
    ws: &DynamicsWorkspace,
    v: &VelocityVector,
    above_feet: &Vector3<f64>,
    bandwidth: f64,
    damping_ratio: f64,
) -> TrunkVector {
    let attitude = ws.kinematics.rotation[0];
    let heading = yaw_rotation(roll_pitch_yaw(&attitude).z);
    let position = ws.kinematics.position[0];
    let position_error = feet_centroid(ws) + heading * above_feet - position;
    let rotation_error = rotation_log(&(attitude.transpose() * heading));
    let mut acceleration = TrunkVector::zeros();
    for i in 0..3 {
        acceleration[i] = bandwidth * bandwidth * position_error[i];
        acceleration[3 + i] = bandwidth * bandwidth * rotation_error[i];
    }
    for i in 0..6 {
        acceleration[i] -= 2.0 * damping_ratio * bandwidth * v[i];
    }
    floating_trunk_inertia(ws) * acceleration
}

/// Λ_b = M_bb − M_bq M_qq⁻¹ M_qb: the trunk's inertia with the joints free, (M⁻¹)_bb⁻¹ (M_bb if
/// the joints' block were singular, which legs with mass do not make it).
pub fn floating_trunk_inertia(ws: &DynamicsWorkspace) -> SMatrix<f64, 6, 6> {
    let m = &ws.mass_matrix;
    let trunk: SMatrix<f64, 6, 6> = m.fixed_view::<6, 6>(0, 0).into_owned();
    let joints: JointMatrix = m.fixed_view::<NUM_JOINTS, NUM_JOINTS>(6, 6).into_owned();
    let coupling: SMatrix<f64, NUM_JOINTS, 6> = m.fixed_view::<NUM_JOINTS, 6>(6, 0).into_owned();
    match joints.cholesky() {
        Some(chol) => trunk - coupling.transpose() * chol.solve(&coupling),
        None => trunk,
    }
}

/// Joint torques with which the four feet apply the trunk generalized force `trunk_force` and hold
/// the legs against gravity, the trunk's weight included.
///
/// With the robot still, the equations of motion read M v̇ + g = Sᵀτ + J_cᵀ f. The six trunk rows
/// fix the contact forces up to the internal forces: take the minimum-norm f with
/// J_c,trunkᵀ f = g_trunk + `trunk_force`, then τ = g_joints − J_c,jointsᵀ f. If the feet are
/// degenerate (the 6×6 system is singular), return zero torques rather than huge ones.
pub fn stance_torques(ws: &DynamicsWorkspace, trunk_force: &TrunkVector) -> [f64; NUM_JOINTS] {
    // Jᵀ of each foot, once: its trunk rows make the 6×12 map from the feet's forces to the trunk,
    // its joint rows the torques those forces take.
    let jt: [SMatrix<f64, 18, 3>; NUM_LEGS] =
        std::array::from_fn(|l| ws.foot_jacobian[l].transpose());
    let mut a = SMatrix::<f64, 6, 12>::zeros();
    for l in 0..NUM_LEGS {
        a.fixed_view_mut::<6, 3>(0, 3 * l)
            .copy_from(&jt[l].fixed_view::<6, 3>(0, 0));
    }
    let carried: TrunkVector = ws.gravity.fixed_rows::<6>(0).into_owned() + trunk_force;
    let aat = a * a.transpose();
    let mut tau = [0.0; NUM_JOINTS];
    let Some(chol) = aat.cholesky() else {
        return tau;
    };
    let f: SVector<f64, 12> = a.transpose() * chol.solve(&carried);
    for l in 0..NUM_LEGS {
        let fl = f.fixed_rows::<3>(3 * l).into_owned();
        let contribution = jt[l].fixed_view::<12, 3>(6, 0) * fl;
        for j in 0..NUM_JOINTS {
            tau[j] -= contribution[j];
        }
    }
    for (j, t) in tau.iter_mut().enumerate() {
        *t += ws.gravity[6 + j];
    }
    tau
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn workspace(robot: &str) -> DynamicsWorkspace {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
        let model = RobotModel::from_urdf_file(&dir.join(format!("{robot}.urdf"))).unwrap();
        let mut q = ConfigVector::zeros();
        q[3] = 1.0;
        for leg in 0..4 {
            q[7 + 3 * leg + 1] = 0.9;
            q[7 + 3 * leg + 2] = -1.8;
        }
        let mut ws = DynamicsWorkspace::new();
        ws.update_all(&model, &q, &VelocityVector::zeros());
        ws
    }

    #[test]
    fn floating_inertia_is_the_inverse_of_the_joint_block_of_the_inverse_mass_matrix() {
        let ws = workspace("a1");
        let lambda = floating_joint_inertia(&ws);
        let inverse = ws.mass_matrix.try_inverse().unwrap();
        let joint_block: JointMatrix = inverse.fixed_view::<12, 12>(6, 6).into_owned();
        let identity = lambda * joint_block;
        assert!((identity - JointMatrix::identity()).abs().max() < 1e-9);
    }

    #[test]
    fn every_floating_mode_gets_the_bandwidth() {
        // The whole floating robot, no gravity, no contacts: M v̇ = [0; τ] with τ from the law
        // gives every joint q̈ = ω² e, whatever the coupling between the joints and the trunk.
        let ws = workspace("aliengo");
        let law = JointImpedance::new(&ws, 30.0, 1.0);
        let e = [
            0.1, -0.2, 0.3, 0.0, 0.05, 0.0, 0.0, 0.0, -0.1, 0.2, 0.0, 0.0,
        ];
        let tau = law.torques(&e, &[0.0; 12]);
        let generalized = VelocityVector::from_fn(|i, _| if i < 6 { 0.0 } else { tau[i - 6] });
        let vdot = ws.mass_matrix.cholesky().unwrap().solve(&generalized);
        let qdd: Vec<f64> = vdot.iter().skip(6).copied().collect();
        for j in 0..NUM_JOINTS {
            assert!(
                (qdd[j] - 900.0 * e[j]).abs() < 1e-9,
                "joint {j}: {}",
                qdd[j]
            );
        }
    }

    #[test]
    fn floating_trunk_inertia_is_the_inverse_of_the_trunk_block_of_the_inverse_mass_matrix() {
        let ws = workspace("laikago");
        let inverse = ws.mass_matrix.try_inverse().unwrap();
        let trunk_block: SMatrix<f64, 6, 6> = inverse.fixed_view::<6, 6>(0, 0).into_owned();
        let identity = floating_trunk_inertia(&ws) * trunk_block;
        assert!((identity - SMatrix::<f64, 6, 6>::identity()).abs().max() < 1e-9);
    }

    #[test]
    fn the_feet_forces_the_torques_imply_carry_the_trunk_force() {
        // Each leg's 3x3 joint block of its foot Jacobian maps its torques back to the force of
        // its foot (τ_leg = −J_legᵀ f); the four forces must then exert the asked trunk force on
        // top of the weight's share: J_trunkᵀ f = g_trunk + W.
        let ws = workspace("aliengo");
        let wrench = TrunkVector::from_column_slice(&[5.0, -3.0, 40.0, 1.5, -2.0, 0.5]);
        let with = stance_torques(&ws, &wrench);
        let mut carried = TrunkVector::zeros();
        for l in 0..NUM_LEGS {
            let j = &ws.foot_jacobian[l];
            let leg: nalgebra::Matrix3<f64> = j.fixed_view::<3, 3>(0, 6 + 3 * l).into_owned();
            let tau_leg = Vector3::new(with[3 * l], with[3 * l + 1], with[3 * l + 2])
                - ws.gravity.fixed_rows::<3>(6 + 3 * l);
            let force = -leg.transpose().try_inverse().unwrap() * tau_leg;
            carried += j.fixed_view::<3, 6>(0, 0).transpose() * force;
        }
        let expected = ws.gravity.fixed_rows::<6>(0) + wrench;
        assert!(
            (carried - expected).abs().max() < 1e-9,
            "{carried} vs {expected}"
        );
    }

    #[test]
    fn trunk_where_the_joint_reference_puts_it_asks_for_no_force() {
        // At rest, level, at the pose of the reference: no error, no velocity, no wrench.
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
        let model = RobotModel::from_urdf_file(&dir.join("a1.urdf")).unwrap();
        let pose = [
            0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8,
        ];
        let mut scratch = DynamicsWorkspace::new();
        let above_feet = trunk_above_feet(&model, &mut scratch, &pose);
        let yaw = 0.7_f64;
        let quat = [(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()];
        let mut q = ConfigVector::zeros();
        q.fixed_rows_mut::<3>(0).copy_from_slice(&[0.3, -0.2, 0.27]);
        q.fixed_rows_mut::<4>(3).copy_from_slice(&quat);
        q.fixed_rows_mut::<12>(7).copy_from_slice(&pose);
        let mut ws = DynamicsWorkspace::new();
        let v = VelocityVector::zeros();
        ws.update_all(&model, &q, &v);
        let wrench = trunk_impedance_wrench(&ws, &v, &above_feet, 35.0, 1.0);
        assert!(wrench.abs().max() < 1e-9, "{wrench}");
        // Legs more bent than the reference's: the trunk is low above its feet, and is pushed up.
        for leg in 0..4 {
            q[7 + 3 * leg + 1] = 1.0;
            q[7 + 3 * leg + 2] = -2.0;
        }
        ws.update_all(&model, &q, &v);
        let wrench = trunk_impedance_wrench(&ws, &v, &above_feet, 35.0, 1.0);
        assert!(wrench[2] > 0.0, "{wrench}");
    }
}
