//! The joint impedance of the standing law and the fault hold, scaled by the robot's own inertia.
//!
//! τ = Λ (ω² e + 2 ζ ω ė), with e the joint angle error, ė its rate and Λ the joints' inertia with
//! the trunk floating: Λ = M_qq − M_qb M_bb⁻¹ M_bq, the Schur complement of the trunk's block of
//! the floating-base mass matrix, which is (M⁻¹)_qq⁻¹. For the robot in the air this makes every
//! joint mode a critically damped (at ζ = 1) second-order loop of natural frequency ω, whatever
//! the robot and the pose. A foot on the ground only adds inertia (a contact constraint can only
//! shrink M⁻¹), so every mode with contacts is slower, and its phase margin against a delay is no
//! smaller: the margin the default ω is chosen for (`params.rs`) is a floor.
//!
//! Why not one pair of joint gains: 80 N·m/rad and 2 N·m·s/rad on every joint put the A1's hip loop,
//! whose floating inertia is 0.005 kg·m² when crouched, at a crossover of kd / Λ ≈ 400 rad/s, and
//! its 10 ms latency case rocked the trunk in roll at that frequency until it fell. Gains scaled by
//! the diagonal M_jj alone (the inertia with the trunk held still) are twice too stiff for the
//! hips: the trunk's roll is light, and it went unstable at 140 rad/s.

use crate::robot::dynamics::DynamicsWorkspace;
use crate::robot::NUM_JOINTS;
use nalgebra::{SMatrix, SVector};

type JointMatrix = SMatrix<f64, NUM_JOINTS, NUM_JOINTS>;
type JointVector = SVector<f64, NUM_JOINTS>;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::kinematics::{ConfigVector, VelocityVector};
    use crate::robot::model::RobotModel;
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
        let e = [0.1, -0.2, 0.3, 0.0, 0.05, 0.0, 0.0, 0.0, -0.1, 0.2, 0.0, 0.0];
        let tau = law.torques(&e, &[0.0; 12]);
        let generalized = VelocityVector::from_fn(|i, _| if i < 6 { 0.0 } else { tau[i - 6] });
        let vdot = ws.mass_matrix.cholesky().unwrap().solve(&generalized);
        let qdd: Vec<f64> = vdot.iter().skip(6).copied().collect();
        for j in 0..NUM_JOINTS {
            assert!((qdd[j] - 900.0 * e[j]).abs() < 1e-9, "joint {j}: {}", qdd[j]);
        }
    }
}
