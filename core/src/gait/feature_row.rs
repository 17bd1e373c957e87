//! One padded feature row of the matching index and its cost, shared by the search
//! (`matching.rs`) and its bounding boxes (`bounding_boxes.rs`): the bottom of the two.

/// Feature dimensions after zero padding (6 lanes of 8).
pub const PADDED_DIM: usize = 48;
pub(crate) const LANES: usize = 8;

pub type Row = [f32; PADDED_DIM];

/// A row on its own cache lines (48 f32 = 3 lines of 64 bytes): an early-out row reads 1 or 2.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct AlignedRow(pub(crate) Row);

#[inline(always)]
pub(crate) fn reduce(a: &[f32; LANES]) -> f32 {
    ((a[0] + a[4]) + (a[1] + a[5])) + ((a[2] + a[6]) + (a[3] + a[7]))
}

#[inline(always)]
pub(crate) fn accumulate(acc: &mut [f32; LANES], q: &Row, x: &Row, chunk: usize) {
    let o = chunk * LANES;
    for l in 0..LANES {
        let d = q[o + l] - x[o + l];
        acc[l] += d * d;
    }
}

/// Squared distance between a query and a row, always summed in this order (the search's
/// tie-breaking and the boxes' rounding margin rely on it).
#[inline]
pub fn cost(q: &Row, x: &Row) -> f32 {
    let mut acc = [0f32; LANES];
    for c in 0..PADDED_DIM / LANES {
        accumulate(&mut acc, q, x, c);
    }
    reduce(&acc)
}
