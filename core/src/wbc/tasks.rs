//! Tasks are values: a task asks for A x ≈ b with weight w and contributes w·½‖A x − b‖² to the
//! cost, i.e. P += w AᵀA and q −= w Aᵀb. The weight multiplies the squared residual once (it is
//! not applied to A and b, which would square it).

use nalgebra::{SMatrix, SVector, Vector3};

use super::N_WBC;

/// A weighted least-squares task of `R` rows over the WBC variables.
#[derive(Debug, Clone, PartialEq)]
pub struct Task<const R: usize> {
    pub a: SMatrix<f64, R, N_WBC>,
    pub b: SVector<f64, R>,
    pub weight: f64,
}

impl<const R: usize> Task<R> {
    pub fn zeros(weight: f64) -> Self {
        Task {
            a: SMatrix::zeros(),
            b: SVector::zeros(),
            weight,
        }
    }
}

/// The quadratic cost ½ xᵀ P x + qᵀ x that tasks add into.
#[derive(Debug, Clone, PartialEq)]
pub struct Cost {
    pub p: SMatrix<f64, N_WBC, N_WBC>,
    pub q: SVector<f64, N_WBC>,
}

impl Default for Cost {
    fn default() -> Self {
        Cost {
            p: SMatrix::zeros(),
            q: SVector::zeros(),
        }
    }
}

impl Cost {
    pub fn clear(&mut self) {
        self.p.fill(0.0);
        self.q.fill(0.0);
    }
    pub fn add<const R: usize>(&mut self, task: &Task<R>) {
        self.p += task.weight * task.a.transpose() * task.a;
        self.q -= task.weight * task.a.transpose() * task.b;
    }

    /// [`Self::add`] of a task whose A is `a` in the columns `first .. first + C` and zero
    /// elsewhere, bit for bit: each entry is the same sum over the task's rows in the same order
    /// (the columns outside only ever add exact zeros, which change no sum), in C²·R instead of
    /// N²·R multiplications.
    pub fn add_block<const R: usize, const C: usize>(
        &mut self,
        weight: f64,
        first: usize,
        a: &SMatrix<f64, R, C>,
        b: &SVector<f64, R>,
    ) {
        for j in 0..C {
            for i in 0..C {
                let mut s = (weight * a[(0, i)]) * a[(0, j)];
                for k in 1..R {
                    s += (weight * a[(k, i)]) * a[(k, j)];
                }
                self.p[(first + i, first + j)] += s;
            }
        }
        for i in 0..C {
            let mut s = (weight * a[(0, i)]) * b[0];
            for k in 1..R {
                s += (weight * a[(k, i)]) * b[k];
            }
            self.q[first + i] -= s;
        }
    }

    /// [`Self::add`] of the task `x[first + i] ≈ b[i]` (A rows of the identity), bit for bit.
    pub fn add_identity<const R: usize>(&mut self, weight: f64, first: usize, b: &SVector<f64, R>) {
        for i in 0..R {
            self.p[(first + i, first + i)] += weight;
            self.q[first + i] -= weight * b[i];
        }
    }
}

/// Implicit PD (eq. 5): the acceleration that the PD law asks for when it is evaluated at the
/// state one step `dt` ahead (x⁺ = x + dt v + dt² a, v⁺ = v + dt a, the reference advancing with
/// its own velocity). Solving a = a_ref + Kp (x_ref⁺ − x⁺) + Kd (v_ref − v⁺) for a gives
///     a = [a_ref + Kp (e + dt ė) + Kd ė] / (1 + Kd dt + Kp dt²),  e = x_ref − x, ė = v_ref − v,
/// which stays stable for gains at which the explicit law would overshoot at the control rate.
pub fn implicit_pd_acceleration(
    error: f64,
    error_rate: f64,
    a_ref: f64,
    kp: f64,
    kd: f64,
    dt: f64,
) -> f64 {
    (a_ref + kp * (error + dt * error_rate) + kd * error_rate) / (1.0 + kd * dt + kp * dt * dt)
}

/// [`implicit_pd_acceleration`] per axis.
pub fn implicit_pd_acceleration3(
    error: &Vector3<f64>,
    error_rate: &Vector3<f64>,
    a_ref: &Vector3<f64>,
    kp: &[f64; 3],
    kd: &[f64; 3],
    dt: f64,
) -> Vector3<f64> {
    Vector3::from_fn(|i, _| {
        implicit_pd_acceleration(error[i], error_rate[i], a_ref[i], kp[i], kd[i], dt)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn implicit_pd_reduces_to_pd_as_dt_vanishes_and_damps_at_high_gain() {
        let a = implicit_pd_acceleration(0.1, -0.2, 0.3, 100.0, 20.0, 0.0);
        assert!((a - (0.3 + 100.0 * 0.1 + 20.0 * -0.2)).abs() < 1e-12);
        // A stiff unit mass stepped at 120 Hz with the implicit law does not overshoot.
        let (kp, kd, dt) = (2000.0, 20.0, 1.0 / 120.0);
        let (mut x, mut v) = (1.0f64, 0.0f64);
        for _ in 0..240 {
            let acc = implicit_pd_acceleration(-x, -v, 0.0, kp, kd, dt);
            v += dt * acc;
            x += dt * v;
            assert!(x.abs() <= 1.0 + 1e-12);
        }
        assert!(x.abs() < 1e-3, "settles, x = {x}");
    }

    #[test]
    fn weights_are_applied_once() {
        let mut t = Task::<1>::zeros(4.0);
        t.a[(0, 0)] = 1.0;
        t.b[0] = 2.0;
        let mut c = Cost::default();
        c.add(&t);
        assert_eq!(c.p[(0, 0)], 4.0);
        assert_eq!(c.q[0], -8.0);
    }
}
