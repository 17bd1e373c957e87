//! Random strictly convex QPs of the WBC's size (30 variables, 6 equalities, 48 inequalities),
//! shared by the active-set tests and the active-set bench. Deterministic and dependency-free.

// Each crate that includes this module uses part of it.
#![allow(dead_code)]

use animal_gaits::qp::active_set::DenseQp;
use animal_gaits::wbc::qp::{N_EQ, N_INEQ};
use animal_gaits::wbc::N_WBC;
use nalgebra::{SMatrix, SVector};

/// SplitMix64 with Box–Muller normals: deterministic, dependency-free.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

pub const N: usize = N_WBC;
pub const ME: usize = N_EQ;
pub const MI: usize = N_INEQ;
pub type WbcQp = DenseQp<N, ME, MI>;

#[derive(Clone, Copy, Debug)]
pub enum Family {
    /// P = BᵀB/N + 0.1 I (condition ~1e2).
    WellConditioned,
    /// P = Bᵀ D B/N + 1e-4 I with D log-uniform in [1e-3, 1e2], like the WBC's task weights.
    WbcScaled,
    /// WellConditioned plus duplicated rows, positively scaled copies, and pairs a x ≤ β,
    /// −a x ≤ −β that make an implicit equality (degenerate active sets).
    Degenerate,
}

/// A random strictly convex QP, feasible by construction (x0 satisfies every inequality with a
/// positive slack), with the unconstrained minimiser far enough away that many rows are active.
pub fn random_qp(rng: &mut Rng, family: Family) -> Box<WbcQp> {
    let mut qp = Box::new(WbcQp::zeros());
    let b = SMatrix::<f64, N, N>::from_fn(|_, _| rng.normal());
    qp.p = match family {
        Family::WellConditioned | Family::Degenerate => {
            b.transpose() * b / N as f64 + SMatrix::<f64, N, N>::identity() * 0.1
        }
        Family::WbcScaled => {
            let d = SVector::<f64, N>::from_fn(|_, _| 10f64.powf(-3.0 + 5.0 * rng.uniform()));
            b.transpose() * SMatrix::<f64, N, N>::from_diagonal(&d) * b / N as f64
                + SMatrix::<f64, N, N>::identity() * 1e-4
        }
    };
    qp.p = (qp.p + qp.p.transpose()) * 0.5;
    let x0 = SVector::<f64, N>::from_fn(|_, _| rng.normal());
    qp.a_eq = SMatrix::from_fn(|_, _| rng.normal());
    qp.b_eq = qp.a_eq * x0;
    qp.a_in = SMatrix::from_fn(|_, _| rng.normal());
    let slack = SVector::<f64, MI>::from_fn(|_, _| rng.uniform());
    qp.b_in = qp.a_in * x0 + slack;
    if let Family::Degenerate = family {
        for i in 0..6 {
            // Exact duplicate of row i.
            let row = qp.a_in.row(i).into_owned();
            qp.a_in.set_row(10 + i, &row);
            qp.b_in[10 + i] = qp.b_in[i];
            // A positively scaled copy (same half-space).
            qp.a_in.set_row(20 + i, &(row * 3.0));
            qp.b_in[20 + i] = 3.0 * qp.b_in[i];
        }
        for i in 0..4 {
            // a x ≤ β and −a x ≤ −β through x0.
            let row = qp.a_in.row(30 + i).into_owned();
            let beta = (row * x0)[0];
            qp.a_in.set_row(30 + i, &row);
            qp.b_in[30 + i] = beta;
            qp.a_in.set_row(40 + i, &(-row));
            qp.b_in[40 + i] = -beta;
        }
    }
    let x_unc = x0 + SVector::<f64, N>::from_fn(|_, _| 3.0 * rng.normal());
    qp.q = -(qp.p * x_unc);
    qp
}
