//! Which contact rule? Measured on the MANN clips (the recommended locomotion + mixed ranges,
//! unmirrored): the frame agreement of each rule with robust reference contacts and the duty
//! factors they give, per body-speed band.
//!
//! Reference contacts (the notes' A.5 method, independent of the two thresholds): per clip range
//! and foot, the ground level g = 2nd percentile of the End Site height; swing if
//! (speed > 0.4 m/s and height > g + 0.012 m) or height > g + 0.04 m; runs shorter than 3 frames
//! removed. Rules compared, both with 0.055 m and 0.8 m/s and the same 3-frame debouncing:
//! - HighOrFast  (swing if high OR fast, i.e. contact ⇔ low ∧ slow: the authors' code);
//! - HighAndFast (swing only if high AND fast: the paper's wording).
//!
//! Result (printed; asserted): HighOrFast agrees with the reference on > 90 % of frames at every
//! speed, HighAndFast on far fewer at walking speeds, where it misses hind swings (the hind feet
//! lift only 5.5–7 cm) and inflates the duty factors. Hence the default.

#[path = "mocap_support.rs"]
mod support;

use animal_gaits::gait::extract::debounce;
use animal_gaits::mocap::features::{ContactRule, SwingWhen};
use animal_gaits::mocap::finite_difference;
use animal_gaits::mocap::skeleton::{FkScratch, KeyPoints};
use nalgebra::{UnitQuaternion, Vector3};

const BANDS: [(f64, f64); 6] = [
    (0.15, 0.4),
    (0.4, 0.7),
    (0.7, 1.0),
    (1.0, 1.4),
    (1.4, 2.0),
    (2.0, 10.0),
];

#[derive(Default, Clone, Copy)]
struct Tally {
    frames: usize,
    agree: [usize; 2],
    /// Stance frames: [reference, or, and] × [fore, hind].
    stance: [[usize; 2]; 3],
    foot_frames: [usize; 2],
}

#[test]
fn contact_rule_by_measurement() {
    let Some(db) = support::mann_db() else {
        return;
    };
    let rules = [
        ContactRule::default(),
        ContactRule {
            swing_when: SwingWhen::HighAndFast,
            ..ContactRule::default()
        },
    ];
    assert_eq!(rules[0].swing_when, SwingWhen::HighOrFast);
    let dt = db.frame_time;
    let nj = db.num_joints();
    let mut fk = FkScratch::new(nj);
    let mut rot = vec![UnitQuaternion::identity(); nj];
    let mut root = Vector3::zeros();
    let mut tally = [Tally::default(); BANDS.len()];
    for r in db.ranges.iter().filter(|r| !r.mirrored) {
        let (s, e) = (r.start as usize, r.end as usize);
        let keys: Vec<KeyPoints> = (s..e)
            .map(|f| {
                db.pose(f, &mut root, &mut rot);
                fk.key_points(&db.skeleton, &root, &rot)
            })
            .collect();
        let n = keys.len();
        // Body speed: trunk-centre displacement over ±8 frames.
        let speed: Vec<f64> = (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(8), (i + 8).min(n - 1));
                (keys[b].trunk_centre - keys[a].trunk_centre).xy().norm() / ((b - a) as f64 * dt)
            })
            .collect();
        for leg in 0..4 {
            let height: Vec<f64> = keys.iter().map(|k| k.feet[leg].z).collect();
            let foot_speed: Vec<f64> = (0..n)
                .map(|i| finite_difference(n, i, dt, |j| keys[j].feet[leg]).norm())
                .collect();
            let mut sorted = height.clone();
            sorted.sort_by(f64::total_cmp);
            let ground = sorted[n / 50];
            let mut reference: Vec<bool> = (0..n)
                .map(|i| {
                    let h = height[i] - ground;
                    !((foot_speed[i] > 0.4 && h > 0.012) || h > 0.04)
                })
                .collect();
            debounce(&mut reference, 3);
            let mut by_rule: Vec<Vec<bool>> = rules
                .iter()
                .map(|rule| {
                    (0..n)
                        .map(|i| rule.contact(height[i], foot_speed[i]))
                        .collect()
                })
                .collect();
            for c in &mut by_rule {
                debounce(c, 3);
            }
            let pair = usize::from(leg >= 2); // 0 fore, 1 hind
            for i in 0..n {
                let Some(b) = BANDS
                    .iter()
                    .position(|&(lo, hi)| speed[i] >= lo && speed[i] < hi)
                else {
                    continue;
                };
                let t = &mut tally[b];
                t.frames += 1;
                t.foot_frames[pair] += 1;
                t.stance[0][pair] += reference[i] as usize;
                for (k, c) in by_rule.iter().enumerate() {
                    t.agree[k] += (c[i] == reference[i]) as usize;
                    t.stance[k + 1][pair] += c[i] as usize;
                }
            }
        }
    }
    println!(
        "body speed | foot-frames | agreement or / and | DF fore ref/or/and | DF hind ref/or/and"
    );
    for (b, t) in BANDS.iter().zip(&tally) {
        let a = |k: usize| t.agree[k] as f64 / t.frames as f64;
        let df = |k: usize, p: usize| t.stance[k][p] as f64 / t.foot_frames[p] as f64;
        println!(
            "{:.2}-{:<5.2} | {:>6} | {:.3} / {:.3} | {:.2} / {:.2} / {:.2} | {:.2} / {:.2} / {:.2}",
            b.0,
            b.1.min(9.99),
            t.frames,
            a(0),
            a(1),
            df(0, 0),
            df(1, 0),
            df(2, 0),
            df(0, 1),
            df(1, 1),
            df(2, 1)
        );
        assert!(a(0) > 0.9, "HighOrFast agreement {} in band {b:?}", a(0));
        assert!(a(0) > a(1), "HighOrFast must agree better in band {b:?}");
        // Duty factors: "or" within 0.08 of the reference.
        for p in 0..2 {
            assert!((df(1, p) - df(0, p)).abs() < 0.08, "band {b:?}");
        }
    }
    // At walking speeds the "and" rule loses many swings: hind duty factor inflated.
    let t = &tally[0];
    let df = |k: usize| t.stance[k][1] as f64 / t.foot_frames[1] as f64;
    assert!(
        df(2) > df(0) + 0.08,
        "hind DF and-rule {} vs reference {}",
        df(2),
        df(0)
    );
}
