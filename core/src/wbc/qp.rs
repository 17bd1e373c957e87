//! The WBC QP in the standard form of [`crate::qp`].
//!
//! Variables x = [q̈ (18), f (12)], q̈ in the project's coordinates (v = [ṗ_W, ω_B, q̇]).
//! Cost: the sum of the tasks (see `tasks.rs`):
//! - base linear acceleration p̈_W = a_lin (weight WBC_WEIGHT_BASE),
//! - base angular acceleration ω̇_B = a_ang (weight WBC_WEIGHT_BASE),
//! - each stance foot J_i q̈ + J̇_i v = 0 (WBC_WEIGHT_STANCE),
//! - each swing foot J_i q̈ + J̇_i v = a_i (WBC_WEIGHT_SWING),
//! - forces f = f_mpc (WBC_WEIGHT_FORCE), and q̈ ≈ 0 (WBC_WEIGHT_REGULARIZATION).
//!
//! Rows, in order:
//! 1. the floating-base rows of the equations of motion (6 equalities):
//!    M_b q̈ − Σ J_i,bᵀ f_i = −h_b + w_b, h = b + g, w_b the estimated external load on the base;
//! 2. per foot (6 rows): ±f_x ± f_y ≤ μ f_z, f_z ≤ c·f_max, −f_z ≤ −c·f_min;
//! 3. torque limits (24 rows): ±(M_j q̈ − J_jᵀ f) ≤ τ_max ∓ h_j.

use super::tasks::{Cost, Task};
use super::{N_ACC, N_FORCE, N_WBC};
use crate::params;
use crate::qp::active_set::DenseQp;
use crate::qp::{for_each_contact_force_entry, Sink, CONTACT_FORCE_ROWS};
use crate::robot::dynamics::DynamicsWorkspace;
use crate::robot::{NUM_JOINTS, NUM_LEGS};
use crate::snapshot::snapshot_fields;
use nalgebra::{SVector, Vector3};

pub const N_EQ: usize = 6;
pub const N_INEQ: usize = CONTACT_FORCE_ROWS * NUM_LEGS + 2 * NUM_JOINTS;

/// The WBC QP in the dense form of the active-set solver.
pub type WbcDenseQp = DenseQp<N_WBC, N_EQ, N_INEQ>;

/// The raw inputs of one WBC QP (the dynamics come from the state q, v).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WbcInputs {
    /// Generalized position (19) and velocity (18), project convention.
    pub q: [f64; 19],
    pub v: [f64; 18],
    pub contact: [bool; NUM_LEGS],
    /// Desired base linear acceleration (world, m/s²) and angular acceleration (body, rad/s²).
    pub base_linear_acceleration: [f64; 3],
    pub base_angular_acceleration: [f64; 3],
    /// Desired world-frame foot accelerations (used for swing feet; stance feet ask for 0).
    pub foot_acceleration: [[f64; 3]; NUM_LEGS],
    /// MPC forces to track, world frame, legs FR, FL, RR, RL.
    pub force_reference: [f64; N_FORCE],
    /// Generalized force on the base coordinates (ṗ_W rows: N, world; ω_B rows: N·m, body) of the
    /// external load the MPC estimates (mpc/disturbance.rs). The floating-base rows hold it, so
    /// that forces which carry a payload the model does not know are not read as accelerating
    /// the trunk (the WBC would then trade them away against the base task).
    pub base_wrench: [f64; 6],
    pub friction_coefficient: f64,
    pub force_min: f64,
    pub force_max: f64,
    pub torque_limit: [f64; NUM_JOINTS],
    pub weights: WbcWeights,
}

snapshot_fields!(WbcInputs {
    weights;
    skip:
    // Written from the state, the plan and the MPC at every WBC tick before the solve.
    q,
    v,
    contact,
    base_linear_acceleration,
    base_angular_acceleration,
    foot_acceleration,
    force_reference,
    base_wrench,
    // The robot's configuration, as built.
    friction_coefficient,
    force_min,
    force_max,
    torque_limit,
});

/// Task weights (factors of ½‖A x − b‖²).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WbcWeights {
    pub base: f64,
    pub stance: f64,
    pub swing: f64,
    pub force: f64,
    pub regularization: f64,
}

snapshot_fields!(WbcWeights {
    base,
    stance,
    swing,
    force,
    regularization,
});

impl Default for WbcWeights {
    fn default() -> Self {
        WbcWeights {
            base: params::WBC_WEIGHT_BASE.default,
            stance: params::WBC_WEIGHT_STANCE,
            swing: params::WBC_WEIGHT_SWING.default,
            force: params::WBC_WEIGHT_FORCE.default,
            regularization: params::WBC_WEIGHT_REGULARIZATION,
        }
    }
}

/// Build the cost from the tasks. Each task touches only its own variables (the base task the
/// base accelerations, a foot task the 18 accelerations, the force task the forces), so each is
/// added as its block ([`Cost::add_block`], [`Cost::add_identity`]): the same P and q, bit for
/// bit, as adding the full 30-column tasks ([`build_cost_from_full_tasks`]), at a fraction of
/// the multiplications.
pub fn build_cost(inputs: &WbcInputs, dyn_: &DynamicsWorkspace, cost: &mut Cost) {
    cost.clear();
    let w = &inputs.weights;
    let mut base = SVector::<f64, 6>::zeros();
    base.fixed_rows_mut::<3>(0)
        .copy_from(&Vector3::from(inputs.base_linear_acceleration));
    base.fixed_rows_mut::<3>(3)
        .copy_from(&Vector3::from(inputs.base_angular_acceleration));
    cost.add_identity(w.base, 0, &base);
    for leg in 0..NUM_LEGS {
        let (weight, target) = foot_task(inputs, leg);
        let b = target - dyn_.foot_jdot_v[leg];
        cost.add_block(weight, 0, &dyn_.foot_jacobian[leg], &b);
    }
    cost.add_identity(w.force, N_ACC, &SVector::from(inputs.force_reference));
    for i in 0..N_ACC {
        cost.p[(i, i)] += w.regularization;
    }
}

/// A foot task's weight and target acceleration: a stance foot stays put, a swing foot follows
/// its trajectory.
fn foot_task(inputs: &WbcInputs, leg: usize) -> (f64, Vector3<f64>) {
    if inputs.contact[leg] {
        (inputs.weights.stance, Vector3::zeros())
    } else {
        (
            inputs.weights.swing,
            Vector3::from(inputs.foot_acceleration[leg]),
        )
    }
}

/// [`build_cost`] written as the sum of its full tasks (the definition; the tests check that
/// both give the same bits).
pub fn build_cost_from_full_tasks(inputs: &WbcInputs, dyn_: &DynamicsWorkspace, cost: &mut Cost) {
    cost.clear();
    let w = &inputs.weights;
    let mut base = Task::<6>::zeros(w.base);
    for i in 0..6 {
        base.a[(i, i)] = 1.0;
    }
    base.b
        .fixed_rows_mut::<3>(0)
        .copy_from(&Vector3::from(inputs.base_linear_acceleration));
    base.b
        .fixed_rows_mut::<3>(3)
        .copy_from(&Vector3::from(inputs.base_angular_acceleration));
    cost.add(&base);
    for leg in 0..NUM_LEGS {
        let (weight, target) = foot_task(inputs, leg);
        let mut foot = Task::<3>::zeros(weight);
        foot.a
            .fixed_view_mut::<3, N_ACC>(0, 0)
            .copy_from(&dyn_.foot_jacobian[leg]);
        foot.b = target - dyn_.foot_jdot_v[leg];
        cost.add(&foot);
    }
    let mut force = Task::<N_FORCE>::zeros(w.force);
    for i in 0..N_FORCE {
        force.a[(i, N_ACC + i)] = 1.0;
        force.b[i] = inputs.force_reference[i];
    }
    cost.add(&force);
    for i in 0..N_ACC {
        cost.p[(i, i)] += w.regularization;
    }
}

/// P: the full upper triangle of the (dense) cost Hessian.
pub fn assemble_p(cost: &Cost, s: &mut Sink) {
    for c in 0..N_WBC {
        for r in 0..=c {
            s.push(r, c, cost.p[(r, c)]);
        }
    }
}

/// A in the sparse standard form.
pub fn assemble_a(inputs: &WbcInputs, dyn_: &DynamicsWorkspace, s: &mut Sink) {
    for_each_a_entry(inputs, dyn_, |r, c, v| s.push(r, c, v));
}

/// The structural entries of A, as (row, column, value), always the same entries in the same
/// order (the sparse pattern; no duplicates).
fn for_each_a_entry(
    inputs: &WbcInputs,
    dyn_: &DynamicsWorkspace,
    mut emit: impl FnMut(usize, usize, f64),
) {
    let m = &dyn_.mass_matrix;
    // 1. floating-base rows.
    for r in 0..6 {
        for c in 0..N_ACC {
            emit(r, c, m[(r, c)]);
        }
        for leg in 0..NUM_LEGS {
            for a in 0..3 {
                emit(r, N_ACC + 3 * leg + a, -dyn_.foot_jacobian[leg][(a, r)]);
            }
        }
    }
    // 2. friction and force bounds.
    let mu = inputs.friction_coefficient;
    let mut row = N_EQ;
    for leg in 0..NUM_LEGS {
        for_each_contact_force_entry(mu, |r, axis, v| emit(row + r, N_ACC + 3 * leg + axis, v));
        row += CONTACT_FORCE_ROWS;
    }
    // 3. torque limits: ±(M_j q̈ − J_jᵀ f).
    for sign in [1.0, -1.0] {
        for j in 0..NUM_JOINTS {
            let r = 6 + j;
            for c in 0..N_ACC {
                emit(row, c, sign * m[(r, c)]);
            }
            let leg = j / 3;
            for a in 0..3 {
                emit(
                    row,
                    N_ACC + 3 * leg + a,
                    -sign * dyn_.foot_jacobian[leg][(a, r)],
                );
            }
            row += 1;
        }
    }
    debug_assert_eq!(row, N_EQ + N_INEQ);
}

/// The QP written straight into the active-set solver's dense form, without the sparse one:
/// the same values as the standard form loaded with [`DenseQp::set_from_csc`], bit for bit (P
/// the upper triangle of `cost.p` mirrored, each entry of A added to a zero).
pub fn fill_dense(inputs: &WbcInputs, dyn_: &DynamicsWorkspace, cost: &Cost, qp: &mut WbcDenseQp) {
    for c in 0..N_WBC {
        for r in 0..=c {
            let v = cost.p[(r, c)];
            qp.p[(r, c)] = v;
            qp.p[(c, r)] = v;
        }
    }
    qp.q.copy_from(&cost.q);
    qp.a_eq.fill(0.0);
    qp.a_in.fill(0.0);
    let (a_eq, a_in) = (&mut qp.a_eq, &mut qp.a_in);
    for_each_a_entry(inputs, dyn_, |r, c, v| {
        if r < N_EQ {
            a_eq[(r, c)] += v;
        } else {
            a_in[(r - N_EQ, c)] += v;
        }
    });
    let mut b = [0.0; N_EQ + N_INEQ];
    fill_b(inputs, dyn_, &mut b);
    qp.b_eq.copy_from_slice(&b[..N_EQ]);
    qp.b_in.copy_from_slice(&b[N_EQ..]);
}

pub fn fill_b(inputs: &WbcInputs, dyn_: &DynamicsWorkspace, b: &mut [f64]) {
    for r in 0..6 {
        b[r] = -(dyn_.bias[r] + dyn_.gravity[r]) + inputs.base_wrench[r];
    }
    let mut row = N_EQ;
    for leg in 0..NUM_LEGS {
        let c = if inputs.contact[leg] { 1.0 } else { 0.0 };
        b[row..row + 4].iter_mut().for_each(|v| *v = 0.0);
        b[row + 4] = c * inputs.force_max;
        b[row + 5] = -c * inputs.force_min;
        row += CONTACT_FORCE_ROWS;
    }
    for sign in [1.0, -1.0] {
        for j in 0..NUM_JOINTS {
            let h = dyn_.bias[6 + j] + dyn_.gravity[6 + j];
            b[row] = inputs.torque_limit[j] - sign * h;
            row += 1;
        }
    }
}

/// τ = M_j q̈ + h_j − J_jᵀ f from a solution x = [q̈, f].
pub fn joint_torques(x: &[f64], dyn_: &DynamicsWorkspace) -> [f64; NUM_JOINTS] {
    std::array::from_fn(|j| {
        let r = 6 + j;
        let leg = j / 3;
        let mut tau = dyn_.bias[r] + dyn_.gravity[r];
        for c in 0..N_ACC {
            tau += dyn_.mass_matrix[(r, c)] * x[c];
        }
        for a in 0..3 {
            tau -= dyn_.foot_jacobian[leg][(a, r)] * x[N_ACC + 3 * leg + a];
        }
        tau
    })
}
