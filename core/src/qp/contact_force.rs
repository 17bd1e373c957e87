//! The six inequality rows (A x ≤ b) that bound one contact force f = (fx, fy, fz): the four
//! faces of the friction pyramid, ±fx ± fy ≤ μ fz, then fz ≤ f_max and −fz ≤ −f_min.
//! The MPC writes them per horizon step and foot (in the sparse form and in the Riccati
//! solver), the WBC per leg. Only the left-hand side is shared: the right-hand sides differ
//! (the MPC relaxes a pinned swing foot's rows by f_max, the WBC bounds a swing leg's force to
//! zero) and are written by each QP.
//!
//! Why this pyramid. Coulomb friction allows any tangential force with |f_t| ≤ μ fz: a round
//! cone. A pyramid of four faces is a square section of it. The square of faces ±fx ≤ μ fz,
//! ±fy ≤ μ fz holds the cone inside it: at its corners it allows |f_t| = √2 μ fz, 41 % more
//! traction than the ground gives, and a foot the QP loads there slips. The square here is the
//! largest one inside the cone: its corners touch the cone, on the world x and y axes, so a
//! force along an axis keeps the whole μ fz and one along a diagonal gets μ fz / √2 per axis.
//! (MuJoCo's pyramidal cone for a floor plane is the same square; Drake's cone is round, and
//! the square lies inside it.)

use super::Sink;

/// Rows per contact force, in the order above.
pub const CONTACT_FORCE_ROWS: usize = 6;

/// Row `row` (0 .. CONTACT_FORCE_ROWS) of the bounds: its coefficients on (fx, fy, fz).
pub fn contact_force_row(mu: f64, row: usize) -> [f64; 3] {
    match row {
        0 => [1.0, 1.0, -mu],
        1 => [1.0, -1.0, -mu],
        2 => [-1.0, 1.0, -mu],
        3 => [-1.0, -1.0, -mu],
        4 => [0.0, 0.0, 1.0],
        _ => [0.0, 0.0, -1.0],
    }
}

/// Each structural entry of the rows, as (row 0 .. CONTACT_FORCE_ROWS, axis, value): the pattern
/// is that of μ = 1 (so μ = 0 keeps the fz entries as structural zeros).
pub fn for_each_contact_force_entry(mu: f64, mut emit: impl FnMut(usize, usize, f64)) {
    for r in 0..CONTACT_FORCE_ROWS {
        let pattern = contact_force_row(1.0, r);
        let values = contact_force_row(mu, r);
        for axis in 0..3 {
            if pattern[axis] != 0.0 {
                emit(r, axis, values[axis]);
            }
        }
    }
}

/// Emit the rows `row .. row + CONTACT_FORCE_ROWS` for the force whose x, y, z components are
/// the variables `col`, `col + 1`, `col + 2` (the entries of [`for_each_contact_force_entry`]).
/// Returns the next free row.
pub fn push_contact_force_rows(s: &mut Sink, row: usize, col: usize, mu: f64) -> usize {
    for_each_contact_force_entry(mu, |r, axis, v| s.push(row + r, col + axis, v));
    row + CONTACT_FORCE_ROWS
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest tangential force along direction θ (per unit fz) that the pyramid's four
    /// friction rows allow.
    fn pyramid_traction(mu: f64, theta: f64) -> f64 {
        (0..4)
            .map(|r| {
                let a = contact_force_row(mu, r);
                let along = a[0] * theta.cos() + a[1] * theta.sin();
                if along > 0.0 {
                    -a[2] / along
                } else {
                    f64::INFINITY
                }
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn the_pyramid_lies_inside_the_coulomb_cone_and_touches_it_on_the_axes() {
        let mu = 0.6;
        for i in 0..720 {
            let theta = i as f64 * std::f64::consts::TAU / 720.0;
            let t = pyramid_traction(mu, theta);
            assert!(t <= mu * (1.0 + 1e-12), "θ = {theta}: {t} beyond μ = {mu}");
            assert!(t >= mu / 2f64.sqrt() * (1.0 - 1e-12), "θ = {theta}: {t}");
        }
        for k in 0..4 {
            let theta = k as f64 * std::f64::consts::FRAC_PI_2;
            assert!((pyramid_traction(mu, theta) - mu).abs() < 1e-12);
        }
    }
}
