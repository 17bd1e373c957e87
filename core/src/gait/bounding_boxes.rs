//! Axis-aligned bounding boxes over runs of consecutive search rows, and the lower bound of the
//! matching cost they give: the squared distance from the query to the box.
//!
//! **Layout.** The boxes of a level are stored [`BOX_LANES`] at a time ("a group"), dimension by
//! dimension: for each dimension the lower ends of the group's boxes, then their upper ends. The
//! distance to all boxes of a group is then summed one dimension at a time in `BOX_LANES`
//! independent lanes (one per box), which the compiler vectorizes without the horizontal sums a
//! row-by-row layout needs, and the early exit (every [`EXIT_EVERY`] dimensions: all of the
//! group's boxes already too far) is one test per group. The first dimensions are the trajectory
//! ones, which reject most groups (measured on MANN: about 7 of 10 large boxes after 8 dims), so
//! a rejected group reads 512 of its 2,752 bytes.
//!
//! **Exactness.** A bound must never exceed the cost of a row in its box, or a search could skip
//! the row brute force picks. Per dimension it does not: the clamped difference is rounded from
//! a value no larger than the row's, and rounding is monotone. But the bound sums its terms in
//! another order than the row cost (`feature_row::cost`), so the two sums can round differently;
//! for n ≤ 48 non-negative terms each is within γ_n ≈ 48·2⁻²⁴ of the exact sum. A box is
//! therefore skipped only when its bound exceeds [`prune_threshold`] (the best cost times
//! 1 + 2⁻¹², ≫ the ~52·2⁻²⁴ needed, plus 1e-30 for costs so small that underflow makes relative
//! bounds meaningless), which visits a handful more boxes and never skips one brute force would
//! need.

use super::feature_row::{AlignedRow, Row, PADDED_DIM};
use crate::mocap::features::FEATURE_DIM;

/// Boxes per group (the lanes of the bound's sum).
pub const BOX_LANES: usize = 8;
/// Dimensions summed between two early-exit tests of a group.
pub const EXIT_EVERY: usize = 8;

/// The lower and upper ends of the boxes of one group in one dimension.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LaneBounds {
    min: [f32; BOX_LANES],
    max: [f32; BOX_LANES],
}

/// One box: per-dimension min and max (padding dimensions included, all zero).
#[derive(Debug, Clone, Copy)]
struct Bounds {
    min: Row,
    max: Row,
}

impl Bounds {
    const EMPTY: Bounds = Bounds {
        min: [f32::INFINITY; PADDED_DIM],
        max: [f32::NEG_INFINITY; PADDED_DIM],
    };
    fn include(&mut self, min: &Row, max: &Row) {
        for d in 0..PADDED_DIM {
            self.min[d] = self.min[d].min(min[d]);
            self.max[d] = self.max[d].max(max[d]);
        }
    }
}

/// The bound a box must exceed to be skipped when the best cost so far is `best`.
#[inline]
pub fn prune_threshold(best: f32) -> f32 {
    best * (1.0 + 1.0 / 4096.0) + 1e-30
}

/// One level of boxes: box `b` bounds rows `b * rows_per_box ..` (the last one fewer).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxLevel {
    rows_per_box: usize,
    boxes: usize,
    /// Group-major, `FEATURE_DIM` entries per group.
    bounds: Vec<LaneBounds>,
}

impl BoxLevel {
    /// The boxes of `rows_per_box` consecutive rows (the last one fewer).
    pub(crate) fn new(rows: &[AlignedRow], rows_per_box: usize) -> BoxLevel {
        let boxes: Vec<Bounds> = rows
            .chunks(rows_per_box)
            .map(|chunk| {
                let mut b = Bounds::EMPTY;
                for row in chunk {
                    b.include(&row.0, &row.0);
                }
                b
            })
            .collect();
        BoxLevel::from_boxes(rows_per_box, &boxes)
    }

    /// The boxes that each join `per` consecutive boxes of `finer` (cheaper than from the rows).
    pub(crate) fn coarser(finer: &BoxLevel, per: usize) -> BoxLevel {
        let boxes: Vec<Bounds> = (0..finer.boxes.div_ceil(per))
            .map(|c| {
                let mut b = Bounds::EMPTY;
                for k in c * per..((c + 1) * per).min(finer.boxes) {
                    let f = finer.bounds_of(k);
                    b.include(&f.min, &f.max);
                }
                b
            })
            .collect();
        BoxLevel::from_boxes(finer.rows_per_box * per, &boxes)
    }

    /// Box `k` as one min/max pair.
    fn bounds_of(&self, k: usize) -> Bounds {
        let (group, lane) = (k / BOX_LANES, k % BOX_LANES);
        let mut b = Bounds::EMPTY;
        for (d, e) in self.bounds[group * FEATURE_DIM..(group + 1) * FEATURE_DIM]
            .iter()
            .enumerate()
        {
            b.min[d] = e.min[lane];
            b.max[d] = e.max[lane];
        }
        b
    }

    /// The lane layout of `boxes`: each box's bounds are summed over its rows contiguously
    /// (vectorized) and only then spread over the lanes.
    fn from_boxes(rows_per_box: usize, boxes: &[Bounds]) -> BoxLevel {
        // Lanes past the last box are empty boxes (min +inf, max -inf): never near a query.
        let empty = LaneBounds {
            min: [f32::INFINITY; BOX_LANES],
            max: [f32::NEG_INFINITY; BOX_LANES],
        };
        let mut bounds = vec![empty; boxes.len().div_ceil(BOX_LANES) * FEATURE_DIM];
        for (k, b) in boxes.iter().enumerate() {
            let (group, lane) = (k / BOX_LANES, k % BOX_LANES);
            let entries = &mut bounds[group * FEATURE_DIM..(group + 1) * FEATURE_DIM];
            for (d, e) in entries.iter_mut().enumerate() {
                e.min[lane] = b.min[d];
                e.max[lane] = b.max[d];
            }
        }
        BoxLevel {
            rows_per_box,
            boxes: boxes.len(),
            bounds,
        }
    }

    pub fn rows_per_box(&self) -> usize {
        self.rows_per_box
    }
    pub fn boxes(&self) -> usize {
        self.boxes
    }
    pub fn groups(&self) -> usize {
        self.boxes.div_ceil(BOX_LANES)
    }

    /// The lower bounds of the boxes of `group` (box `group * BOX_LANES + lane` in lane `lane`),
    /// or None when all of them exceed `threshold` (the sum may then be partial).
    #[inline]
    pub fn lower_bounds(
        &self,
        query: &Row,
        group: usize,
        threshold: f32,
    ) -> Option<[f32; BOX_LANES]> {
        let entries = &self.bounds[group * FEATURE_DIM..(group + 1) * FEATURE_DIM];
        let mut acc = [0f32; BOX_LANES];
        for (d, e) in entries.iter().enumerate() {
            let x = query[d];
            for l in 0..BOX_LANES {
                // Distance to [min, max]: at most one of the two differences is positive. The
                // comparisons (not f32::max) compile to plain min/max instructions; the query
                // and the bounds are finite.
                let below = e.min[l] - x;
                let above = x - e.max[l];
                let out = if below > above { below } else { above };
                let out = if out > 0.0 { out } else { 0.0 };
                acc[l] += out * out;
            }
            if d % EXIT_EVERY == EXIT_EVERY - 1
                && acc.iter().fold(true, |all, &a| all & (a > threshold))
            {
                return None;
            }
        }
        Some(acc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::feature_row::cost;

    /// xorshift64*: deterministic test values in [-1, 1).
    fn values(seed: u64, n: usize) -> Vec<f32> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s ^= s >> 12;
                s ^= s << 25;
                s ^= s >> 27;
                ((s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32 / (1u32 << 23) as f32) - 1.0
            })
            .collect()
    }

    fn rows(n: usize, seed: u64) -> Vec<AlignedRow> {
        let v = values(seed, n * FEATURE_DIM);
        (0..n)
            .map(|r| {
                let mut row = [0.0; PADDED_DIM];
                row[..FEATURE_DIM].copy_from_slice(&v[r * FEATURE_DIM..(r + 1) * FEATURE_DIM]);
                AlignedRow(row)
            })
            .collect()
    }

    #[test]
    fn bounds_are_below_every_row_cost_and_exact_inside() {
        // 37 rows: the last group has empty lanes and the last box fewer rows.
        let rows = rows(37, 3);
        let level = BoxLevel::new(&rows, 4);
        assert_eq!((level.boxes(), level.groups()), (10, 2));
        let queries = self::rows(50, 11);
        for AlignedRow(q) in queries.iter().chain(&rows) {
            for g in 0..level.groups() {
                let lb = level.lower_bounds(q, g, f32::INFINITY).unwrap();
                for (lane, &bound) in lb.iter().enumerate() {
                    let b = g * BOX_LANES + lane;
                    let r0 = b * 4;
                    if r0 >= rows.len() {
                        assert_eq!(bound, f32::INFINITY, "empty lane");
                        continue;
                    }
                    let inside = rows[r0..(r0 + 4).min(rows.len())]
                        .iter()
                        .map(|x| cost(q, &x.0))
                        .fold(f32::INFINITY, f32::min);
                    assert!(
                        bound <= prune_threshold(inside),
                        "box {b}: {bound} > {inside}"
                    );
                }
            }
        }
        // A query equal to a row is inside its box: bound 0.
        let lb = level.lower_bounds(&rows[5].0, 0, f32::INFINITY).unwrap();
        assert_eq!(lb[1], 0.0);
    }

    #[test]
    fn a_coarser_level_equals_one_built_from_the_rows() {
        let rows = rows(150, 9);
        let fine = BoxLevel::new(&rows, 4);
        assert_eq!(BoxLevel::coarser(&fine, 8), BoxLevel::new(&rows, 32));
    }

    #[test]
    fn a_group_all_beyond_the_threshold_exits() {
        let rows = rows(16, 5);
        let level = BoxLevel::new(&rows, 2);
        let mut far = [0.0; PADDED_DIM];
        far[..FEATURE_DIM].fill(10.0);
        assert!(level.lower_bounds(&far, 0, 1.0).is_none());
        assert!(level.lower_bounds(&far, 0, 1e9).is_some());
    }
}
