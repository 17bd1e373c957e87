//! The six inequality rows (A x ≤ b) that bound one contact force f = (fx, fy, fz): the four
//! faces of the friction pyramid, ±fx ≤ μ fz and ±fy ≤ μ fz, then fz ≤ f_max and −fz ≤ −f_min.
//! The MPC writes them per horizon step and foot (in the sparse form and in the Riccati
//! solver), the WBC per leg. Only the left-hand side is shared: the right-hand sides differ
//! (the MPC relaxes a pinned swing foot's rows by f_max, the WBC bounds a swing leg's force to
//! zero) and are written by each QP.

use super::Sink;

/// Rows per contact force, in the order above.
pub const CONTACT_FORCE_ROWS: usize = 6;

/// Row `row` (0 .. CONTACT_FORCE_ROWS) of the bounds: its coefficients on (fx, fy, fz).
pub fn contact_force_row(mu: f64, row: usize) -> [f64; 3] {
    match row {
        0 => [1.0, 0.0, -mu],
        1 => [-1.0, 0.0, -mu],
        2 => [0.0, 1.0, -mu],
        3 => [0.0, -1.0, -mu],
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
