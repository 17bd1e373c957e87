//! The two searches return the same match: brute force and Holden-style bounding boxes, with and
//! without a "keep playing" candidate and its exclusion window, on the synthetic and the MANN
//! databases.

#[path = "mocap_support.rs"]
mod support;

use animal_gaits::gait::matching::{Row, SearchIndex, SearchInput, SearchMethod, PADDED_DIM};
use animal_gaits::gait::motion_matching::{MotionMatching, MotionMatchingSettings};
use animal_gaits::gait::plan::GaitSource;
use animal_gaits::mocap::features::{FeatureScaling, FeatureWeights, Normalization, FEATURE_DIM};
use animal_gaits::mocap::MotionDatabase;
use animal_gaits::Command;
use std::time::Instant;

/// xorshift64*: a small deterministic generator for the test queries.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.next().max(1e-12), self.next());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

fn index(db: &MotionDatabase, mode: Normalization) -> SearchIndex {
    let scaling = FeatureScaling::new(
        &db.feature_mean,
        &db.feature_std,
        mode,
        &FeatureWeights::default(),
    );
    SearchIndex::new(db, scaling, 61)
}

/// Queries: database rows with noise of several sizes (from none, where exact duplicates tie,
/// to far outside the data), and midpoints of two rows (near-ties between two parts of the
/// database).
fn queries(db: &MotionDatabase, idx: &SearchIndex, n: usize) -> Vec<Row> {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut out = Vec::with_capacity(n);
    let pick = |rng: &mut Rng| (rng.next() * db.features.len() as f64) as usize % db.features.len();
    for k in 0..n {
        let (i, j) = (pick(&mut rng), pick(&mut rng));
        let noise = [0.0, 0.05, 0.3, 1.0, 4.0, 0.0][k % 6];
        let mix = if k % 6 == 5 { 0.5 } else { 0.0 };
        let mut raw = [0.0; FEATURE_DIM];
        for (d, x) in raw.iter_mut().enumerate() {
            let base = (1.0 - mix) * db.features[i][d] as f64 + mix * db.features[j][d] as f64;
            *x = base + noise * db.feature_std[d] * rng.normal();
        }
        let mut q = [0.0f32; PADDED_DIM];
        idx.normalize(&raw, &mut q);
        out.push(q);
    }
    out
}

fn check_same(db: &MotionDatabase, label: &str) {
    for mode in [Normalization::GroupWise, Normalization::PerDimension] {
        let idx = index(db, mode);
        let qs = queries(db, &idx, 600);
        let mut rng = Rng(7);
        let (mut t_brute, mut t_boxes) = (0.0, 0.0);
        for (k, q) in qs.iter().enumerate() {
            // Half the searches with a current row and its exclusion window, as in the planner.
            let current =
                (k % 2 == 1).then(|| (rng.next() * idx.len() as f64) as usize % idx.len());
            let exclude = current.map(|r| idx.exclusion(db, r, 20));
            let input = SearchInput {
                query: *q,
                current,
                exclude,
            };
            let t = Instant::now();
            let a = idx.search(&input, SearchMethod::BruteForce);
            t_brute += t.elapsed().as_secs_f64();
            let t = Instant::now();
            let b = idx.search(&input, SearchMethod::BoundingBoxes);
            t_boxes += t.elapsed().as_secs_f64();
            assert_eq!(a.row, b.row, "{label} {mode:?} query {k}");
            assert_eq!(
                a.cost.to_bits(),
                b.cost.to_bits(),
                "{label} {mode:?} query {k}"
            );
            assert_eq!(a.frame, idx.frame_of_row(a.row));
            if let (Some(c), Some((lo, hi))) = (current, exclude) {
                assert!(
                    a.row == c || a.row < lo || a.row > hi,
                    "excluded row returned"
                );
            }
        }
        println!(
            "{label} {mode:?}: {} rows, mean search brute force {:.3} ms, bounding boxes {:.3} ms",
            idx.len(),
            1e3 * t_brute / qs.len() as f64,
            1e3 * t_boxes / qs.len() as f64
        );
    }
}

#[test]
fn brute_force_and_bounding_boxes_agree_on_synthetic_data() {
    check_same(&support::synthetic_db(), "synthetic");
}

#[test]
fn brute_force_and_bounding_boxes_agree_on_mann_data() {
    let Some(db) = support::mann_db() else {
        return;
    };
    check_same(&db, "MANN");
}

#[test]
fn a_database_row_finds_itself() {
    let db = support::synthetic_db();
    let idx = index(&db, Normalization::GroupWise);
    for r in (0..idx.len()).step_by(97) {
        let input = SearchInput {
            query: *idx.row(r),
            ..Default::default()
        };
        for m in [SearchMethod::BruteForce, SearchMethod::BoundingBoxes] {
            let hit = idx.search(&input, m);
            assert_eq!(hit.cost, 0.0);
            // Exact duplicates may exist (standing frames): the first of them wins.
            assert!(hit.row <= r);
        }
    }
}

/// The planner's own searches along a varied command (speed ramps up and down, turns, sideways
/// and backwards steps): both methods must agree on every search input it asks.
fn check_planner_queries(db: std::sync::Arc<MotionDatabase>, label: &str) {
    let mut mm = MotionMatching::new(
        db,
        &support::robot("aliengo"),
        MotionMatchingSettings::default(),
    )
    .unwrap();
    let mut with_current = 0;
    let searches = 400;
    for n in 0..searches {
        let s = n as f64;
        let cmd = Command {
            vx: 0.9 * (0.5 - 0.5 * (s * 0.07).cos()) - if n % 97 < 8 { 0.4 } else { 0.0 },
            vy: if n % 53 < 6 { 0.2 } else { 0.0 },
            wz: 0.8 * (s * 0.031).sin(),
        };
        mm.update(0.5 * s, &cmd);
        let input = *mm.last_search_input();
        with_current += usize::from(input.current.is_some());
        let a = mm.search_index().search(&input, SearchMethod::BruteForce);
        let b = mm
            .search_index()
            .search(&input, SearchMethod::BoundingBoxes);
        assert_eq!(
            (a.row, a.cost.to_bits()),
            (b.row, b.cost.to_bits()),
            "{label} search {n}"
        );
    }
    // Both kinds of search happened: with a "keep playing" row and without (range ends).
    assert!(
        with_current > searches / 2,
        "{label}: {with_current} searches with a current row"
    );
}

#[test]
fn the_planners_searches_agree_on_synthetic_data() {
    check_planner_queries(support::synthetic_db(), "synthetic");
}

#[test]
fn the_planners_searches_agree_on_mann_data() {
    let Some(db) = support::mann_db() else {
        return;
    };
    check_planner_queries(db, "MANN");
}
