//! The motion database: build, features, binary save/load (identical round trip), the time of
//! both paths, and the feature statistics on the MANN clips against the notes' reference values.

#[path = "mocap_support.rs"]
mod support;

use animal_gaits::mocap::features::{FeatureGroup, FEATURE_DIM};
use animal_gaits::mocap::{DatabaseOptions, MotionDatabase};
use nalgebra::Vector3;
use std::time::Instant;

#[test]
fn synthetic_database_round_trips_through_the_binary_format() {
    let dir = support::data_dir();
    let t = Instant::now();
    let (db, report) = MotionDatabase::build(&dir, None, &DatabaseOptions::default()).unwrap();
    let build_s = t.elapsed().as_secs_f64();
    assert_eq!(report.clips_used, 5);
    assert_eq!(db.clip_names.len(), 5);
    // Every clip, plus its mirror image.
    assert_eq!(db.ranges.len(), 10);
    assert_eq!(db.ranges.iter().filter(|r| r.mirrored).count(), 5);
    let file = support::scratch_dir("db_roundtrip").join("synthetic.agmm");
    db.save(&file).unwrap();
    let t = Instant::now();
    let loaded = MotionDatabase::load(&file).unwrap();
    let load_s = t.elapsed().as_secs_f64();
    assert_eq!(loaded, db, "a loaded database must equal the built one");
    let size = std::fs::metadata(&file).unwrap().len();
    println!(
        "synthetic data/: parse+build {build_s:.3} s, load {load_s:.4} s, {} frames, {} feature rows, file {:.1} MB",
        db.num_frames(),
        db.features.len(),
        size as f64 / 1e6
    );
}

#[test]
fn features_have_the_documented_layout() {
    let db = support::synthetic_db();
    assert_eq!(FEATURE_DIM, 43);
    let sizes: Vec<usize> = FeatureGroup::ALL.iter().map(|g| g.range().len()).collect();
    assert_eq!(sizes, [6, 6, 12, 12, 3, 4]);
    assert_eq!(sizes.iter().sum::<usize>(), 43);
    // Every row has 60 frames of future in its range, and the first frame of a range (which has
    // no central difference) is never a row.
    for &f in &db.feature_frames {
        let r = db.ranges[db.range_of(f as usize)];
        assert!(f > r.start && f as usize + 60 < r.end as usize);
    }
    // Contacts are 0/1, trajectory directions unit vectors.
    for f in &db.features {
        for c in &f[39..43] {
            assert!(*c == 0.0 || *c == 1.0);
        }
        for k in 0..3 {
            let n = (f[6 + 2 * k].powi(2) + f[7 + 2 * k].powi(2)).sqrt();
            assert!((n - 1.0).abs() < 1e-5);
        }
    }
    // A mirrored row is the reflection of its original: lateral components change sign and
    // left/right feet swap (FR <-> FL, RR <-> RL).
    let r0 = db.ranges[0];
    let m0 = db
        .ranges
        .iter()
        .find(|r| r.mirrored && r.clip == r0.clip && r.source_start == r0.source_start)
        .unwrap();
    let row = |frame: u32| {
        db.feature_frames
            .iter()
            .position(|&f| f == frame)
            .map(|i| db.features[i])
            .unwrap()
    };
    let (a, b) = (row(r0.start + 100), row(m0.start + 100));
    assert!((a[0] - b[0]).abs() < 1e-4 && (a[1] + b[1]).abs() < 1e-4);
    // Feet positions: FR (12..15) of the original is FL (15..18) of the mirror, y negated.
    assert!((a[12] - b[15]).abs() < 1e-4 && (a[13] + b[16]).abs() < 1e-4);
    assert!((a[14] - b[17]).abs() < 1e-4);
    assert_eq!(a[39], b[40]);
}

#[test]
fn generalized_velocities_by_finite_differences() {
    let db = support::synthetic_db();
    let nj = db.num_joints();
    let mut v = vec![Vector3::zeros(); nj + 1];
    let r = db.ranges[1];
    let f = r.start as usize + 300;
    db.generalized_velocity(f, &mut v);
    let p = |i: usize| {
        let x = db.root_positions[i];
        Vector3::new(x[0] as f64, x[1] as f64, x[2] as f64)
    };
    let expect = (p(f + 1) - p(f - 1)) / (2.0 * db.frame_time);
    assert!((v[0] - expect).norm() < 1e-9);
    // At the first frame of a range: the forward difference.
    db.generalized_velocity(r.start as usize, &mut v);
    let expect = (p(r.start as usize + 1) - p(r.start as usize)) / db.frame_time;
    assert!((v[0] - expect).norm() < 1e-9);
    assert!(v.iter().all(|x| x.iter().all(|c| c.is_finite())));
}

/// Build and load times of the MANN database, and its feature statistics against the notes
/// (A.10: the same conventions on 27 clips, unmirrored; here 25 clips, mirrored, so lateral
/// means are zero and the rest agree within a few hundredths).
#[test]
fn mann_database_build_load_and_statistics() {
    let Some((dir, manifest)) = support::mann() else {
        return;
    };
    let t = Instant::now();
    let (db, report) =
        MotionDatabase::build(&dir, Some(&manifest), &DatabaseOptions::default()).unwrap();
    let build_s = t.elapsed().as_secs_f64();
    let file = support::scratch_dir("db_mann").join("mann.agmm");
    db.save(&file).unwrap();
    let t = Instant::now();
    let loaded = MotionDatabase::load(&file).unwrap();
    let load_s = t.elapsed().as_secs_f64();
    assert_eq!(loaded, db);
    let size = std::fs::metadata(&file).unwrap().len();
    println!(
        "MANN: parse+build {build_s:.3} s, load {load_s:.4} s; {} clips used, {} skipped; {} frames ({:.0} s, half mirrored), {} feature rows; file {:.1} MB; reference trunk height {:.3} m",
        report.clips_used,
        report.clips_skipped.len(),
        db.num_frames(),
        db.duration(),
        db.features.len(),
        size as f64 / 1e6,
        db.reference_base_height
    );
    assert!(load_s < build_s, "loading must be faster than parsing");
    // 25 locomotion/mixed clips of the 42 have usable ranges.
    assert_eq!(report.clips_used, 25);

    let m = &db.feature_mean;
    let s = &db.feature_std;
    // (index, notes mean, notes std) for dimensions unaffected by mirroring; the notes' feet
    // order is LF, RF, LH, RH, ours FR, FL, RR, RL.
    let reference = [
        (0, 0.137, 0.195),   // traj pos 20 forward
        (4, 0.389, 0.560),   // traj pos 60 forward
        (6, 0.972, 0.069),   // traj dir 20 forward
        (12, 0.396, 0.095),  // FR/FL forward (0.388 / 0.405)
        (14, 0.035, 0.026),  // FR/FL height
        (18, -0.073, 0.090), // RR/RL forward (-0.080 / -0.066)
        (20, 0.027, 0.021),  // RR/RL height
        (36, 0.405, 0.595),  // base velocity forward
        (39, 0.761, 0.427),  // FR contact
        (41, 0.797, 0.403),  // RR contact
    ];
    for (i, mean, std) in reference {
        println!(
            "  dim {i:2}: mean {:.3} (notes {mean:.3}), std {:.3} (notes {std:.3})",
            m[i], s[i]
        );
        assert!(
            (m[i] - mean).abs() < 0.06,
            "dim {i}: mean {} vs {mean}",
            m[i]
        );
        assert!(
            (s[i] / std - 1.0).abs() < 0.25,
            "dim {i}: std {} vs {std}",
            s[i]
        );
    }
    // Mirroring: lateral means vanish.
    for i in [1, 3, 5, 7, 9, 11, 37] {
        assert!(m[i].abs() < 1e-3, "dim {i}: {}", m[i]);
    }
    // Left/right feet have the same statistics after mirroring (FR height vs FL height).
    assert!((m[14] - m[17]).abs() < 1e-4);
}
