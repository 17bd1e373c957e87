//! The MPC as a sparse QP in the standard form of [`crate::qp`].
//!
//! Variables z = [x_1, …, x_N, u_0, …, u_{N−1}] (12N states, then 12N forces; N = 21).
//! Cost: Σ_{k=1..N} ½‖x_k − x_ref,k‖²_Q + Σ_{k=0..N−1} ½‖u_k‖²_R.
//! Rows, in order:
//! 1. dynamics (12N equalities): x_{k+1} − A_k x_k − B_k u_k = g dt (for k = 0, A_0 x_0 moves to b);
//! 2. swing pins (12N equalities): (1 − c) f = 0 per step, foot and axis, with c the contact flag.
//!    A stance foot's pin row is all zeros (the entry stays in the pattern with value 0);
//! 3. per step and foot (6 rows): the friction pyramid ±f_x ± f_y ≤ μ f_z (qp/contact_force.rs), and
//!    f_z ≤ f_max, −f_z ≤ −f_min. For a swing foot these rows get the slack (1 − c)·f_max at
//!    f = 0, so they are inactive;
//! 4. per state x_k (4 rows): ±roll ≤ 30°, ±pitch ≤ 30° (eq. 2e).
//!
//! Why pins and not zero bounds: a swing foot held at f = 0 by its pyramid and f_z ≤ 0 sits at a
//! vertex where five inequalities are active for three variables. An interior-point method
//! approaches such a degenerate vertex slowly (the slacks must all reach zero together); as
//! equalities the same forces are exact at every iteration and the inequalities keep slack.
//!
//! Every entry that can be non-zero for some input is emitted on every assembly, so the pattern,
//! and Clarabel's symbolic factorisation, never change.

use super::model::{angular_input_block, world_inertia_inverse, yaw_rotation, RigidBody};
use super::state::NX;
use crate::qp::{push_contact_force_rows, Sink, CONTACT_FORCE_ROWS};
use nalgebra::Vector3;

pub const NU: usize = 12;
pub const HORIZON: usize = crate::params::MPC_HORIZON_STEPS;
pub const N_VARIABLES: usize = (NX + NU) * HORIZON;
/// Dynamics rows, then the swing pins.
pub const N_DYNAMICS_ROWS: usize = NX * HORIZON;
pub const N_EQUALITIES: usize = N_DYNAMICS_ROWS + NU * HORIZON;
pub const N_INEQUALITIES: usize = (4 * CONTACT_FORCE_ROWS + 4) * HORIZON;

/// Everything the MPC formulation is built from: the raw inputs a re-implementation needs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MpcInputs {
    /// Step length (s).
    pub dt: f64,
    /// Measured state x_0.
    pub x0: [f64; NX],
    /// Reference states x_ref,k for k = 1..N (index k − 1).
    pub x_ref: [[f64; NX]; HORIZON],
    /// Contact flags c_k for k = 0..N−1, feet FR, FL, RR, RL.
    pub contact: [[bool; 4]; HORIZON],
    /// Foot positions relative to the COM (world axes) used in B_k, k = 0..N−1.
    pub foot_from_com: [[[f64; 3]; 4]; HORIZON],
    /// Yaw linearization point ψ_k for A_k and B_k (the reference yaw), k = 0..N−1.
    pub yaw: [f64; HORIZON],
    pub body: RigidBody,
    /// Gravity, world (m/s²).
    pub gravity: [f64; 3],
    /// The constant accelerations the single-rigid-body model misses, as estimated
    /// (disturbance.rs): linear (m/s²), then angular (rad/s²), world axes. They enter the
    /// dynamics as gravity does: v_{k+1} gains dt (g + a_lin), ω_{k+1} gains dt a_ang.
    pub disturbance: [f64; 6],
    /// Diagonal of Q and the value of R's diagonal.
    pub state_weights: [f64; NX],
    pub force_weight: f64,
    pub friction_coefficient: f64,
    pub force_min: f64,
    pub force_max: f64,
    pub roll_pitch_limit: f64,
}

#[inline]
pub fn state_index(k: usize) -> usize {
    debug_assert!((1..=HORIZON).contains(&k));
    NX * (k - 1)
}
#[inline]
pub fn force_index(k: usize, foot: usize) -> usize {
    NX * HORIZON + NU * k + 3 * foot
}

pub fn assemble_p(inputs: &MpcInputs, s: &mut Sink) {
    for k in 1..=HORIZON {
        for i in 0..NX {
            s.push(
                state_index(k) + i,
                state_index(k) + i,
                inputs.state_weights[i],
            );
        }
    }
    for k in 0..HORIZON {
        for i in 0..NU {
            s.push(
                force_index(k, 0) + i,
                force_index(k, 0) + i,
                inputs.force_weight,
            );
        }
    }
}

pub fn assemble_a(inputs: &MpcInputs, s: &mut Sink) {
    let dt = inputs.dt;
    for k in 0..HORIZON {
        let row = NX * k;
        let next = state_index(k + 1);
        for i in 0..NX {
            s.push(row + i, next + i, 1.0);
        }
        if k > 0 {
            // −(I + A_k dt) x_k
            let cur = state_index(k);
            for i in 0..NX {
                s.push(row + i, cur + i, -1.0);
            }
            let rzt = yaw_rotation(inputs.yaw[k]).transpose();
            for r in 0..3 {
                for c in 0..3 {
                    s.push(row + r, cur + 6 + c, -dt * rzt[(r, c)]);
                }
                s.push(row + 3 + r, cur + 9 + r, -dt);
            }
        }
        // −B_k dt u_k
        let inv = world_inertia_inverse(&inputs.body, inputs.yaw[k]);
        for foot in 0..4 {
            let r = Vector3::from(inputs.foot_from_com[k][foot]);
            let ang = angular_input_block(&inv, &r);
            let col = force_index(k, foot);
            for a in 0..3 {
                for b in 0..3 {
                    s.push(row + 6 + a, col + b, -dt * ang[(a, b)]);
                }
                s.push(row + 9 + a, col + a, -dt / inputs.body.mass);
            }
        }
    }
    for k in 0..HORIZON {
        for foot in 0..4 {
            let pin = if inputs.contact[k][foot] { 0.0 } else { 1.0 };
            for axis in 0..3 {
                s.push(
                    N_DYNAMICS_ROWS + NU * k + 3 * foot + axis,
                    force_index(k, foot) + axis,
                    pin,
                );
            }
        }
    }
    let mu = inputs.friction_coefficient;
    let mut row = N_EQUALITIES;
    for k in 0..HORIZON {
        for foot in 0..4 {
            row = push_contact_force_rows(s, row, force_index(k, foot), mu);
        }
    }
    for k in 1..=HORIZON {
        let x = state_index(k);
        for (i, sign) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)] {
            s.push(row, x + i, sign);
            row += 1;
        }
    }
    debug_assert_eq!(row, N_EQUALITIES + N_INEQUALITIES);
}

/// q = −Q x_ref (forces: 0).
pub fn fill_q(inputs: &MpcInputs, q: &mut [f64]) {
    q.iter_mut().for_each(|v| *v = 0.0);
    for k in 1..=HORIZON {
        for i in 0..NX {
            q[state_index(k) + i] = -inputs.state_weights[i] * inputs.x_ref[k - 1][i];
        }
    }
}

/// b: dynamics offsets, then the inequality bounds.
pub fn fill_b(inputs: &MpcInputs, b: &mut [f64]) {
    let dt = inputs.dt;
    b.iter_mut().for_each(|v| *v = 0.0);
    for k in 0..HORIZON {
        let row = NX * k;
        for a in 0..3 {
            b[row + 6 + a] = dt * inputs.disturbance[3 + a];
            b[row + 9 + a] = dt * (inputs.gravity[a] + inputs.disturbance[a]);
        }
    }
    // k = 0: (I + A_0 dt) x_0 joins the right-hand side.
    let x0 = &inputs.x0;
    let rzt = yaw_rotation(inputs.yaw[0]).transpose();
    for i in 0..NX {
        b[i] += x0[i];
    }
    for r in 0..3 {
        for c in 0..3 {
            b[r] += dt * rzt[(r, c)] * x0[6 + c];
        }
        b[3 + r] += dt * x0[9 + r];
    }
    let mut row = N_EQUALITIES;
    for k in 0..HORIZON {
        for foot in 0..4 {
            // Stance: the constraints as written. Swing (pinned to f = 0): slack f_max everywhere.
            let slack = if inputs.contact[k][foot] {
                0.0
            } else {
                inputs.force_max
            };
            for r in 0..4 {
                b[row + r] = slack;
            }
            row += 4;
            b[row] = inputs.force_max;
            b[row + 1] = if inputs.contact[k][foot] {
                -inputs.force_min
            } else {
                inputs.force_max
            };
            row += 2;
        }
    }
    for _ in 1..=HORIZON {
        for _ in 0..4 {
            b[row] = inputs.roll_pitch_limit;
            row += 1;
        }
    }
}
