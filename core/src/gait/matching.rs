//! The motion-matching search: the nearest database feature to a query, by brute force or with
//! Holden-style bounding boxes. Both return the same match (same costs, same tie-breaking).
//!
//! The index holds the normalized, weighted features of the candidate frames (those with enough
//! future in their range), normalized once when the index is built, as one contiguous array of
//! rows in frame order, each padded from 43 to [`PADDED_DIM`] dimensions (zeros) and aligned to
//! a cache line, so the cost is summed in 8 fixed lanes that the compiler vectorizes. The cost
//! is the squared Euclidean distance in f32, always summed in the same order ([`cost`]), so:
//! - **brute force** scans every row and keeps the first strictly smaller cost;
//! - **bounding boxes** (`bounding_boxes.rs`: per-dimension min/max over runs of
//!   [`SMALL_BLOCK`] and [`LARGE_BLOCK`] consecutive rows) skip a box whose distance to the
//!   query already exceeds the best cost (with the rounding margin of
//!   [`super::bounding_boxes::prune_threshold`]), and stop summing a row once a partial sum of
//!   its own cost is ≥ the best (exact: partial sums of non-negative terms only grow). It visits
//!   the rows in the same order as brute force, so nothing that brute force would pick is
//!   skipped and ties go to the same (first) row.
//!
//! Both start from the cost of the frame the character would play if it kept going (the
//! "current" candidate) and skip the rows within `ignore_surrounding` frames of it, as Holden
//! does, so a transition happens only when another part of the database is strictly better.
//!
//! Block sizes (measured on the MANN database, the planner's own queries, caches cold after a
//! brute-force scan): 16-row small boxes under 128-row large boxes (8 small per large, one
//! group of the layout) beat 8 under 64 and 32 under 256; Holden's 16 under 64 in the
//! row-by-row layout was 1.6x slower.

use super::bounding_boxes::{prune_threshold, BoxLevel, BOX_LANES};
use super::feature_row::{accumulate, reduce, AlignedRow, LANES};
pub use super::feature_row::{cost, Row, PADDED_DIM};
use crate::mocap::features::{FeatureScaling, FEATURE_DIM};
use crate::mocap::MotionDatabase;

/// Rows per small bounding box.
pub const SMALL_BLOCK: usize = 16;
/// Rows per large bounding box: one group of small boxes.
pub const LARGE_BLOCK: usize = SMALL_BLOCK * BOX_LANES;

/// Which search to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchMethod {
    BruteForce,
    BoundingBoxes,
}

/// What one search is asked: the normalized query, the row the character would play if it kept
/// going (kept unless something is strictly better) and the rows excluded around it (inclusive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchInput {
    pub query: Row,
    pub current: Option<usize>,
    pub exclude: Option<(usize, usize)>,
}

impl Default for SearchInput {
    fn default() -> Self {
        SearchInput {
            query: [0.0; PADDED_DIM],
            current: None,
            exclude: None,
        }
    }
}

/// The search result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Match {
    /// Row of the index.
    pub row: usize,
    /// Database frame of that row.
    pub frame: usize,
    pub cost: f32,
}

/// The searchable, normalized matching database.
#[derive(Debug, Clone)]
pub struct SearchIndex {
    rows: Vec<AlignedRow>,
    row_frame: Vec<u32>,
    /// Row of each database frame (`u32::MAX` = not a candidate).
    frame_row: Vec<u32>,
    /// Candidate rows of each database range: `start..end`.
    range_rows: Vec<(u32, u32)>,
    /// Box `b` of `small` is rows `SMALL_BLOCK * b ..`; box `b` of `large` is small group `b`.
    small: BoxLevel,
    large: BoxLevel,
    scaling: FeatureScaling,
}

/// The same sum as [`cost`], abandoned (None) as soon as a partial sum reaches `best` (tested
/// after every 8 dimensions: most rows a box lets through are rejected by their first 16).
#[inline]
fn cost_below(q: &Row, x: &Row, best: f32) -> Option<f32> {
    let mut acc = [0f32; LANES];
    for c in 0..PADDED_DIM / LANES - 1 {
        accumulate(&mut acc, q, x, c);
        if reduce(&acc) >= best {
            return None;
        }
    }
    accumulate(&mut acc, q, x, PADDED_DIM / LANES - 1);
    Some(reduce(&acc))
}

impl SearchIndex {
    /// Index the database rows whose frame has at least `min_future` frames after it inside its
    /// range (the blended horizon and the next search must not run off the clip).
    pub fn new(db: &MotionDatabase, scaling: FeatureScaling, min_future: usize) -> SearchIndex {
        let mut rows = Vec::with_capacity(db.features.len());
        let mut row_frame = Vec::with_capacity(db.features.len());
        let mut frame_row = vec![u32::MAX; db.num_frames()];
        let mut range_rows = vec![(0u32, 0u32); db.ranges.len()];
        let mut raw = [0f64; FEATURE_DIM];
        let mut current_range = usize::MAX;
        // The rows come range by range: look the range up (a binary search) only on a change.
        let mut r = 0;
        for (f, &frame) in db.features.iter().zip(&db.feature_frames) {
            let range = &db.ranges[r];
            if !(range.start..range.end).contains(&frame) {
                r = db.range_of(frame as usize);
            }
            let end = db.ranges[r].end as usize;
            if frame as usize + min_future >= end {
                continue;
            }
            if r != current_range {
                current_range = r;
                range_rows[r] = (rows.len() as u32, rows.len() as u32);
            }
            for i in 0..FEATURE_DIM {
                raw[i] = f[i] as f64;
            }
            let mut row = AlignedRow([0f32; PADDED_DIM]);
            scaling.apply(&raw, &mut row.0[..FEATURE_DIM]);
            frame_row[frame as usize] = rows.len() as u32;
            rows.push(row);
            row_frame.push(frame);
            range_rows[r].1 = rows.len() as u32;
        }
        let small = BoxLevel::new(&rows, SMALL_BLOCK);
        let large = BoxLevel::coarser(&small, BOX_LANES);
        SearchIndex {
            rows,
            row_frame,
            frame_row,
            range_rows,
            small,
            large,
            scaling,
        }
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }
    pub fn scaling(&self) -> &FeatureScaling {
        &self.scaling
    }
    pub fn row(&self, row: usize) -> &Row {
        &self.rows[row].0
    }
    pub fn frame_of_row(&self, row: usize) -> usize {
        self.row_frame[row] as usize
    }
    /// The row of a database frame, if it is a candidate.
    pub fn row_of_frame(&self, frame: usize) -> Option<usize> {
        match self.frame_row.get(frame) {
            Some(&r) if r != u32::MAX => Some(r as usize),
            _ => None,
        }
    }

    /// Normalize a raw query into a padded row.
    pub fn normalize(&self, raw: &[f64; FEATURE_DIM], out: &mut Row) {
        out.fill(0.0);
        self.scaling.apply(raw, &mut out[..FEATURE_DIM]);
    }

    /// Rows excluded around `current` (a row): those within `ignore` frames of it in its range.
    pub fn exclusion(&self, db: &MotionDatabase, current: usize, ignore: usize) -> (usize, usize) {
        let r = db.range_of(self.frame_of_row(current));
        let (s, e) = self.range_rows[r];
        (
            current.saturating_sub(ignore).max(s as usize),
            (current + ignore).min(e as usize - 1),
        )
    }

    /// The best row for `input.query`, starting from `input.current` (kept unless something is
    /// strictly better) and skipping the rows in `input.exclude` (inclusive bounds).
    pub fn search(&self, input: &SearchInput, method: SearchMethod) -> Match {
        let SearchInput {
            query,
            current,
            exclude,
        } = input;
        let (query, current, exclude) = (query, *current, *exclude);
        let (mut best, mut best_row) = match current {
            Some(r) => (cost(query, &self.rows[r].0), r),
            None => (f32::INFINITY, usize::MAX),
        };
        let (lo, hi) = exclude.unwrap_or((usize::MAX, 0));
        match method {
            SearchMethod::BruteForce => {
                for (r, x) in self.rows.iter().enumerate() {
                    if r >= lo && r <= hi {
                        continue;
                    }
                    let c = cost(query, &x.0);
                    if c < best {
                        best = c;
                        best_row = r;
                    }
                }
            }
            SearchMethod::BoundingBoxes => {
                // Large group g holds large boxes 8g.. ; large box b is small group b, whose
                // box k is small box 8b + k: the rows are visited in index order.
                for g in 0..self.large.groups() {
                    let Some(large) = self.large.lower_bounds(query, g, prune_threshold(best))
                    else {
                        continue;
                    };
                    for (lane, &bound) in large.iter().enumerate() {
                        let b = g * BOX_LANES + lane;
                        if b >= self.large.boxes() {
                            break;
                        }
                        // `best` may have dropped since the group's bounds were summed.
                        if bound > prune_threshold(best) {
                            continue;
                        }
                        let Some(small) = self.small.lower_bounds(query, b, prune_threshold(best))
                        else {
                            continue;
                        };
                        for (k, &bound) in small.iter().enumerate() {
                            if bound > prune_threshold(best) {
                                continue;
                            }
                            let r0 = (b * BOX_LANES + k) * SMALL_BLOCK;
                            if r0 >= self.rows.len() {
                                break; // the empty lanes after the last small box
                            }
                            let r1 = (r0 + SMALL_BLOCK).min(self.rows.len());
                            for r in r0..r1 {
                                if r >= lo && r <= hi {
                                    continue;
                                }
                                if let Some(c) = cost_below(query, &self.rows[r].0, best) {
                                    if c < best {
                                        best = c;
                                        best_row = r;
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        if best_row == usize::MAX {
            // Only possible with an empty index and no current row; the constructor of the
            // gait source rejects an empty index, so this is a programming error.
            best_row = 0;
        }
        Match {
            row: best_row,
            frame: self.row_frame[best_row] as usize,
            cost: best,
        }
    }
}
