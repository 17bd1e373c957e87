//! The frame classifier (`mocap/usable.rs`) that the database builder uses without a manifest:
//! it keeps every frame of the synthetic set (so the FMU's default database is bit-identical to
//! the whole-clip build), it agrees with the manifest on the MANN clips within stated margins,
//! and it drops the sitting, lying and rearing frames.
//!
//! Agreement figures measured on the 42 MANN clips (manifest `usable_ranges` against the
//! classifier's ranges; IoU = intersection over union of the usable frames):
//!
//! | clips | IoU | usable s, classifier / manifest |
//! |---|---|---|
//! | all 42 | 0.944 | 899.0 / 881.7 (+2.0 %) |
//! | locomotion (17) | 0.963 | 579.0 / 579.4 |
//! | mixed (7) | 0.964 | 123.8 / 119.4 |
//! | non-locomotion (8: sitting, lying, rearing) | 0.872 | 78.4 / 73.8 (of 266.3 s) |
//! | special (9: spins, jumps, platform, obstacles) | 0.849 | 92.3 / 83.6 |
//! | idle (1: standing) | 1.000 | 25.5 / 25.5 |
//! | folds 0-3 (clip index mod 4) | 0.961, 0.943, 0.934, 0.933 | |
//!
//! Locomotion seconds (smoothed Hips ground speed ≥ 0.15 m/s, the notes' A.5 measure) inside
//! the usable frames: classifier 539.5 s, manifest ranges 523.6 s (+3.0 %; the manifest's own
//! `usable_loco_s` column sums to 523.8 s). Dropped (s): lying 210.6, sitting 166.0, rearing
//! 21.7, off the ground 72.2, tilted 4.7, crouched 18.8, foot astray 0 (on these clips the
//! other rules catch such postures first), short runs 13.8. The classifier keeps a little more
//! than the manifest, which trims 0.25 s at the ends of its ranges and drops 0.5 s around jumps
//! and rears; the largest disagreements are the obstacle-course clips (the manifest drops raised
//! walking the classifier keeps below a quarter leg) and the spins of D1_049.
//!
//! The bounds below sit 0.03-0.07 under the measured figures: loose enough for a change that
//! moves a few seconds of transitions, tight enough that losing a rule fails. Measured: without
//! the off-the-ground rule the platform clip keeps 62 s more, the IoU falls to 0.881 (special
//! 0.501) and the usable seconds rise by 9.4 %; keeping every frame gives an IoU of 0.627.
//!
//! **Held out.** The classifier's bounds come from the skeleton's leg lengths, the standing
//! heights it measures and round physical constants (`usable.rs`); none was fit to the manifest.
//! They were fixed before this test first compared with it, and only one rule changed after a
//! look at the classifier's own output (not the manifest's): the foot-reach bound went from
//! `sin 40°·L` to the reach of a leg from walking height, which had dropped gallop strides and
//! kept 21 frames of the synthetic trots only through the hysteresis. Measured afterwards, that
//! first version agreed as well (IoU 0.942, folds 0.933-0.951), so the change is not a fit to
//! the manifest. To show that the agreement is not carried by a few clips, it is also measured
//! on 4 folds of the clips (clip index mod 4), each of which must meet the overall bound less
//! its margin.

#[path = "mocap_support.rs"]
mod support;

use animal_gaits::mocap::bvh::read_bvh;
use animal_gaits::mocap::database::{BuildReport, Selection};
use animal_gaits::mocap::manifest::{csv_fields, read_manifest};
use animal_gaits::mocap::skeleton::Skeleton;
use animal_gaits::mocap::usable::{
    classify, DropReason, Posture, Thresholds, BRIDGE_SECONDS, CLEARANCE_LEG_FRACTION,
};
use animal_gaits::mocap::{DatabaseOptions, MotionDatabase};
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::time::Instant;

/// Usable-frame IoU over all MANN clips must reach this (measured: see the module comment).
const MIN_IOU_ALL: f64 = 0.90;
/// Per manifest category (measured 0.963, 0.964, 0.872, 0.849).
const MIN_IOU_CATEGORY: [(&str, f64); 4] = [
    ("locomotion", 0.93),
    ("mixed", 0.92),
    ("non-locomotion", 0.80),
    ("special", 0.78),
];
/// Each of the 4 folds must reach the overall bound less this (measured: all ≥ 0.933).
const FOLD_MARGIN: f64 = 0.05;
/// Total usable seconds and usable locomotion seconds within this fraction of the manifest's
/// (measured +2.0 % and +3.0 %).
const MAX_SECONDS_DEVIATION: f64 = 0.06;
/// The non-locomotion (sitting, lying, rearing) clips keep at most this fraction of their
/// frames (measured 0.29; the manifest keeps 0.28: their standing and getting-up stretches).
const MAX_NON_LOCOMOTION_KEPT: f64 = 0.33;
/// Ground speed (m/s) from which a frame counts as locomotion, as in the notes' A.5.
const LOCOMOTION_SPEED: f64 = 0.15;
/// Gaussian smoothing (frames) of the ground speed, as in the notes' A.5.
const SPEED_SIGMA_FRAMES: f64 = 8.0;

fn build(dir: &std::path::Path, all_frames: bool) -> (MotionDatabase, BuildReport) {
    let options = DatabaseOptions {
        all_frames,
        ..Default::default()
    };
    MotionDatabase::build(dir, None, &options).unwrap()
}

#[test]
fn synthetic_set_is_kept_whole_and_its_database_unchanged() {
    let dir = support::data_dir();
    let (db, report) = build(&dir, false);
    let (whole, whole_report) = build(&dir, true);
    assert_eq!(report.selection, Selection::Classifier);
    assert_eq!(whole_report.selection, Selection::AllFrames);
    assert_eq!(report.clips.len(), 5);
    for c in &report.clips {
        assert_eq!(c.kept_frames, c.frames, "{}: {:?}", c.clip, c.dropped);
        assert_eq!(c.ranges, [(0, c.frames as u32)], "{}", c.clip);
        assert!(c.dropped.is_empty(), "{}: {:?}", c.clip, c.dropped);
    }
    assert!(
        db.to_bytes() == whole.to_bytes(),
        "the classifier must leave the data/ database byte for byte as the whole-clip build"
    );
    // No frame is kept by the hysteresis alone: every frame passes every rule (the bridged
    // count would hide a synthetic stride that breaks a bound).
    assert!(
        report.clips.iter().all(|c| c.bridged_frames == 0),
        "{:?}",
        report
            .clips
            .iter()
            .map(|c| (&c.clip, c.bridged_frames))
            .collect::<Vec<_>>()
    );
}

#[test]
fn a_folder_where_no_frame_stands_is_an_error_naming_it_not_a_panic() {
    // The synthetic walk lowered by 30 cm: the girdles sit under half a leg length in every
    // frame, so no standing height can be measured.
    let text = support::synthetic_clip_text();
    let motion = text.find("Frame Time:").unwrap();
    let rows_start = motion + text[motion..].find('\n').unwrap() + 1;
    let mut lowered = text[..rows_start].to_string();
    for row in text[rows_start..].lines() {
        let mut v: Vec<String> = row.split_whitespace().map(String::from).collect();
        if v.len() > 1 {
            v[1] = format!("{}", v[1].parse::<f64>().unwrap() - 30.0);
        }
        lowered += &v.join(" ");
        lowered += "\r\n";
    }
    let dir = support::scratch_dir("usable_no_standing");
    std::fs::write(dir.join("low.bvh"), lowered).unwrap();
    let e = MotionDatabase::build(&dir, None, &DatabaseOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("usable_no_standing"), "{e}");
    assert!(e.contains("standing height"), "{e}");
    // The whole-clip build still takes it.
    let (_, report) = build(&dir, true);
    assert_eq!(report.kept_frames(), 1081);
}

/// A standing posture of the MANN dog's proportions, for the single-rule checks below.
fn standing() -> Posture {
    Posture {
        hip_height: 0.39,
        shoulder_height: 0.35,
        spine_length: 0.47,
        pitch: (-0.04f64 / 0.47).asin(),
        roll: 0.0,
        foot_height: [0.02, 0.02, 0.0, 0.0],
        foot_reach: [0.05; 4],
    }
}

fn thresholds() -> Thresholds {
    let geometry = animal_gaits::mocap::usable::Geometry {
        leg_length: [0.402, 0.402, 0.448, 0.448],
        standing_hip_height: 0.39,
        standing_shoulder_height: 0.35,
        spine_length: 0.47,
        standing_frames: 1,
    };
    Thresholds::from_geometry(&geometry, 1.0 / 60.0, 62)
}

#[test]
fn each_rule_names_its_reason() {
    let th = thresholds();
    assert_eq!(th.frame_reason(&standing()), None);
    let lying = Posture {
        hip_height: 0.12,
        shoulder_height: 0.15,
        pitch: 0.05,
        ..standing()
    };
    assert_eq!(th.frame_reason(&lying), Some(DropReason::Lying));
    let sitting = Posture {
        hip_height: 0.15,
        shoulder_height: 0.34,
        pitch: 0.45,
        ..standing()
    };
    assert_eq!(th.frame_reason(&sitting), Some(DropReason::Sitting));
    let rearing = Posture {
        shoulder_height: 0.75,
        pitch: 0.8,
        ..standing()
    };
    assert_eq!(th.frame_reason(&rearing), Some(DropReason::Rearing));
    let rolled = Posture {
        roll: 1.0,
        ..standing()
    };
    assert_eq!(th.frame_reason(&rolled), Some(DropReason::Tilted));
    let crouched = Posture {
        hip_height: 0.27,
        shoulder_height: 0.25,
        ..standing()
    };
    assert_eq!(th.frame_reason(&crouched), Some(DropReason::Crouched));
    let mut astray = standing();
    astray.foot_reach[2] = 0.9 * 0.448;
    assert_eq!(th.frame_reason(&astray), Some(DropReason::FootAstray));
    let nan = Posture {
        pitch: f64::NAN,
        ..standing()
    };
    assert!(
        th.frame_reason(&nan).is_some(),
        "a NaN posture is not usable"
    );
}

#[test]
fn runs_become_ranges_with_hysteresis_jumps_and_a_minimum_length() {
    let th = thresholds();
    assert_eq!(th.bridge_frames, (BRIDGE_SECONDS * 60.0).round() as usize);
    let n = 600;
    let mut p = vec![standing(); n];
    // A 3-frame jitter at 100 (bridged), a sitting second at 200..260 (splits), a jump of twice
    // the flight time at 400 (dropped with a flight time either side), and a too-short run at
    // the end after lying from 540.
    for x in &mut p[100..103] {
        x.pitch = 1.0;
    }
    for x in &mut p[200..260] {
        *x = Posture {
            hip_height: 0.15,
            pitch: 0.45,
            ..standing()
        };
    }
    let flight = th.flight_frames;
    let clear = CLEARANCE_LEG_FRACTION * 0.402 + 0.05;
    for x in &mut p[400..400 + 2 * flight] {
        x.foot_height = [clear; 4];
    }
    for x in &mut p[540..580] {
        x.hip_height = 0.1;
        x.shoulder_height = 0.1;
    }
    let c = classify(&p, &th);
    assert_eq!(c.bridged, 3);
    let jump = (400 - flight) as u32..(400 + 3 * flight) as u32;
    assert_eq!(
        c.ranges,
        [(0, 200), (260, jump.start), (jump.end, 540)],
        "flight {flight} frames"
    );
    assert_eq!(c.reasons[230], Some(DropReason::Sitting));
    assert_eq!(c.reasons[jump.start as usize], Some(DropReason::OffGround));
    assert_eq!(c.reasons[590], Some(DropReason::ShortRun));
    // A flight as long as a trot's (a tenth of a second) is locomotion.
    let mut trot = vec![standing(); 200];
    for x in &mut trot[100..106] {
        x.foot_height = [clear; 4];
    }
    assert_eq!(classify(&trot, &th).ranges, [(0, 200)]);
}

/// Smoothed ground speed of the Hips per frame (m/s), the notes' A.5 measure.
fn ground_speed(path: &std::path::Path) -> Vec<f64> {
    let bvh = read_bvh(path).unwrap();
    let sk = Skeleton::from_bvh(&bvh).unwrap();
    let mut rotations = vec![nalgebra::UnitQuaternion::identity(); sk.num_joints()];
    let mut root = Vector3::zeros();
    let xy: Vec<[f64; 2]> = (0..bvh.num_frames)
        .map(|f| {
            sk.pose_from_row(bvh.frame(f), &mut root, &mut rotations);
            [root.x, root.y]
        })
        .collect();
    let n = xy.len();
    let half = (3.0 * SPEED_SIGMA_FRAMES) as isize;
    let weights: Vec<f64> = (-half..=half)
        .map(|k| (-0.5 * (k as f64 / SPEED_SIGMA_FRAMES).powi(2)).exp())
        .collect();
    let smooth: Vec<[f64; 2]> = (0..n as isize)
        .map(|i| {
            let (mut s, mut w) = ([0.0; 2], 0.0);
            for (k, wk) in (-half..=half).zip(&weights) {
                let j = (i + k).clamp(0, n as isize - 1) as usize;
                s[0] += wk * xy[j][0];
                s[1] += wk * xy[j][1];
                w += wk;
            }
            [s[0] / w, s[1] / w]
        })
        .collect();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let d = [smooth[b][0] - smooth[a][0], smooth[b][1] - smooth[a][1]];
            d[0].hypot(d[1]) / ((b - a).max(1) as f64 * bvh.frame_time)
        })
        .collect()
}

fn mask(n: usize, ranges: &[(u32, u32)]) -> Vec<bool> {
    let mut m = vec![false; n];
    for &(a, b) in ranges {
        m[a as usize..(b as usize).min(n)]
            .iter_mut()
            .for_each(|x| *x = true);
    }
    m
}

/// Intersection and union of usable frames.
#[derive(Default, Clone, Copy)]
struct Overlap {
    both: usize,
    either: usize,
    manifest: usize,
    classifier: usize,
    manifest_loco: usize,
    classifier_loco: usize,
    frames: usize,
}

impl Overlap {
    fn add(&mut self, o: &Overlap) {
        self.both += o.both;
        self.either += o.either;
        self.manifest += o.manifest;
        self.classifier += o.classifier;
        self.manifest_loco += o.manifest_loco;
        self.classifier_loco += o.classifier_loco;
        self.frames += o.frames;
    }
    fn iou(&self) -> f64 {
        if self.either == 0 {
            1.0
        } else {
            self.both as f64 / self.either as f64
        }
    }
}

#[test]
fn mann_classifier_agrees_with_the_manifest() {
    let Some((dir, manifest)) = support::mann() else {
        return;
    };
    let t = Instant::now();
    let (_, report) = build(&dir, false);
    let build_s = t.elapsed().as_secs_f64();
    let rows = read_manifest(&manifest).unwrap();
    let dt = report.frame_time;
    let mut by_category: BTreeMap<String, Overlap> = BTreeMap::new();
    let mut folds = [Overlap::default(); 4];
    let mut all = Overlap::default();
    let mut manifest_loco_column = 0.0;
    let mut reasons = [0usize; DropReason::ALL.len()];
    let text = std::fs::read_to_string(&manifest).unwrap();
    let header = csv_fields(text.lines().next().unwrap()).unwrap();
    let loco_col = header.iter().position(|h| h == "usable_loco_s").unwrap();
    for (i, r) in rows.iter().enumerate() {
        let c = report
            .clips
            .iter()
            .find(|c| c.clip == r.clip)
            .unwrap_or_else(|| panic!("{} not in the build report", r.clip));
        for d in &c.dropped {
            let k = DropReason::ALL
                .iter()
                .position(|x| x.name() == d.reason)
                .unwrap();
            reasons[k] += d.frames;
        }
        let speed = ground_speed(&dir.join(&r.clip));
        let (m, k) = (mask(c.frames, &r.ranges), mask(c.frames, &c.ranges));
        let mut o = Overlap {
            frames: c.frames,
            ..Default::default()
        };
        for f in 0..c.frames {
            let loco = speed[f] >= LOCOMOTION_SPEED;
            o.both += (m[f] && k[f]) as usize;
            o.either += (m[f] || k[f]) as usize;
            o.manifest += m[f] as usize;
            o.classifier += k[f] as usize;
            o.manifest_loco += (m[f] && loco) as usize;
            o.classifier_loco += (k[f] && loco) as usize;
        }
        // The manifest's own column (its speed measure), for comparison with ours.
        let line = text.lines().nth(r.line - 1).unwrap();
        manifest_loco_column += csv_fields(line.trim_end()).unwrap()[loco_col]
            .parse::<f64>()
            .unwrap_or(0.0);
        println!(
            "  {:24} {:15} manifest {:6.1} s, classifier {:6.1} s, IoU {:.2}; dropped {:?}",
            r.clip,
            r.category,
            o.manifest as f64 * dt,
            o.classifier as f64 * dt,
            o.iou(),
            c.dropped
                .iter()
                .map(|d| format!("{} {:.1}", d.reason, d.seconds))
                .collect::<Vec<_>>()
        );
        by_category.entry(r.category.clone()).or_default().add(&o);
        folds[i % 4].add(&o);
        all.add(&o);
    }
    println!(
        "MANN ({} clips, build {build_s:.1} s): IoU {:.3}; usable {:.1} s (manifest {:.1} s, {:+.1} %); locomotion (speed >= {LOCOMOTION_SPEED} m/s) {:.1} s (manifest ranges {:.1} s, {:+.1} %; manifest column usable_loco_s {:.1} s)",
        rows.len(),
        all.iou(),
        all.classifier as f64 * dt,
        all.manifest as f64 * dt,
        100.0 * (all.classifier as f64 / all.manifest as f64 - 1.0),
        all.classifier_loco as f64 * dt,
        all.manifest_loco as f64 * dt,
        100.0 * (all.classifier_loco as f64 / all.manifest_loco as f64 - 1.0),
        manifest_loco_column
    );
    for (cat, o) in &by_category {
        println!(
            "  {cat:15} IoU {:.3}; usable {:.1} s (manifest {:.1} s) of {:.1} s",
            o.iou(),
            o.classifier as f64 * dt,
            o.manifest as f64 * dt,
            o.frames as f64 * dt
        );
    }
    for (i, o) in folds.iter().enumerate() {
        println!("  fold {i}: IoU {:.3}", o.iou());
    }
    println!(
        "  dropped by reason (s): {:?}",
        DropReason::ALL
            .iter()
            .zip(reasons)
            .map(|(r, n)| format!("{} {:.1}", r.name(), n as f64 * dt))
            .collect::<Vec<_>>()
    );

    assert!(all.iou() >= MIN_IOU_ALL, "IoU {}", all.iou());
    for (cat, bound) in MIN_IOU_CATEGORY {
        let iou = by_category[cat].iou();
        assert!(iou >= bound, "{cat}: IoU {iou}");
    }
    for (i, o) in folds.iter().enumerate() {
        assert!(
            o.iou() >= MIN_IOU_ALL - FOLD_MARGIN,
            "fold {i}: {}",
            o.iou()
        );
    }
    let deviation = |a: usize, b: usize| (a as f64 / b as f64 - 1.0).abs();
    assert!(deviation(all.classifier, all.manifest) <= MAX_SECONDS_DEVIATION);
    assert!(deviation(all.classifier_loco, all.manifest_loco) <= MAX_SECONDS_DEVIATION);
    let idle = &by_category["non-locomotion"];
    assert!(
        (idle.classifier as f64) <= MAX_NON_LOCOMOTION_KEPT * idle.frames as f64,
        "non-locomotion clips keep {} of {} frames",
        idle.classifier,
        idle.frames
    );
    // The clip that sits throughout gives nothing.
    let sitting = report
        .clips
        .iter()
        .find(|c| c.clip == "D1_003_KAN01_001.bvh")
        .unwrap();
    assert_eq!(sitting.kept_frames, 0, "{:?}", sitting.dropped);
    // Each posture the clips contain is found: lying, sitting, rearing, off the ground.
    for r in [
        DropReason::Lying,
        DropReason::Sitting,
        DropReason::Rearing,
        DropReason::OffGround,
    ] {
        assert!(reasons[r.index()] as f64 * dt > 10.0, "{}", r.name());
    }
}
