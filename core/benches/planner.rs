//! One motion-matching planner update (query, search, inertialized blend, extraction), with the
//! brute-force search and with the bounding-box search, in one run (target: p50 ≤ 1 ms).
//!
//! Data: the MANN clips from ../shared/mocap (research-only, read in place) when present, else
//! the synthetic data/ set. Besides the criterion estimates, a direct measurement of 1000
//! replans per method (the command cycling along a 0 -> 0.9 m/s ramp, so the queries vary as in
//! use) prints p50/p90/p99 and writes them to target/criterion/planner_percentiles.json.

use animal_gaits::gait::matching::SearchMethod;
use animal_gaits::gait::motion_matching::{MotionMatching, MotionMatchingSettings};
use animal_gaits::gait::plan::GaitSource;
use animal_gaits::mocap::{DatabaseOptions, MotionDatabase};
use animal_gaits::robot::config::RobotConfig;
use animal_gaits::Command;
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn database() -> (Arc<MotionDatabase>, &'static str) {
    let mann = root().join("../shared/mocap");
    let opts = DatabaseOptions::default();
    if mann.join("manifest.csv").is_file() {
        let (db, _) = MotionDatabase::build(
            &mann.join("mann-dog"),
            Some(&mann.join("manifest.csv")),
            &opts,
        )
        .expect("MANN database");
        (Arc::new(db), "MANN")
    } else {
        eprintln!("MANN clips not found beside the repository: benchmarking the synthetic data/");
        let (db, _) = MotionDatabase::build(&root().join("data"), None, &opts).expect("data/");
        (Arc::new(db), "synthetic")
    }
}

/// The command at search n: a 0 -> 0.9 m/s ramp over 60 searches (30 s), repeated, with a slow
/// turn, so the planner visits walk, pace and trot.
fn command(n: usize) -> Command {
    let s = (n % 60) as f64 / 60.0;
    Command {
        vx: 0.9 * s,
        vy: 0.0,
        wz: 0.3 * (n as f64 * 0.05).sin(),
    }
}

struct Driver {
    mm: MotionMatching,
    n: usize,
}

impl Driver {
    fn new(db: &Arc<MotionDatabase>, robot: &RobotConfig, search: SearchMethod) -> Self {
        let settings = MotionMatchingSettings {
            search,
            ..Default::default()
        };
        let mut mm = MotionMatching::new(db.clone(), robot, settings).expect("planner");
        mm.update(0.0, &command(0));
        Driver { mm, n: 0 }
    }
    /// One update that triggers exactly one replan.
    fn replan(&mut self) {
        self.n += 1;
        let t = 0.5 * self.n as f64;
        self.mm.update(t, &command(self.n));
    }
}

fn percentiles(mut x: Vec<f64>) -> [f64; 3] {
    x.sort_by(f64::total_cmp);
    let p = |q: f64| x[((x.len() - 1) as f64 * q).round() as usize];
    [p(0.5), p(0.9), p(0.99)]
}

fn bench(c: &mut Criterion) {
    let (db, label) = database();
    let robot = RobotConfig::from_file(&root().join("robots/aliengo.toml")).expect("aliengo.toml");
    let methods = [
        ("brute_force", SearchMethod::BruteForce),
        ("bounding_boxes", SearchMethod::BoundingBoxes),
    ];

    // Direct percentiles, both methods interleaved so machine load affects them alike.
    let mut drivers: Vec<Driver> = methods
        .iter()
        .map(|&(_, m)| Driver::new(&db, &robot, m))
        .collect();
    let mut times = vec![Vec::with_capacity(1000); methods.len()];
    for _ in 0..1000 {
        for (d, t) in drivers.iter_mut().zip(times.iter_mut()) {
            let s = Instant::now();
            d.replan();
            t.push(s.elapsed().as_secs_f64() * 1e3);
        }
    }
    let mut json = format!(
        "{{\"database\": \"{label}\", \"frames\": {}, \"searchable_rows\": {}, \"unit\": \"ms\"",
        db.num_frames(),
        drivers[0].mm.search_index().len()
    );
    for ((name, _), t) in methods.iter().zip(times) {
        let [p50, p90, p99] = percentiles(t);
        println!(
            "planner update ({label}, {name}): p50 {p50:.3} ms, p90 {p90:.3} ms, p99 {p99:.3} ms"
        );
        json +=
            &format!(", \"{name}\": {{\"p50\": {p50:.4}, \"p90\": {p90:.4}, \"p99\": {p99:.4}}}");
    }
    json += "}\n";
    let out = root().join("target/criterion");
    let _ = std::fs::create_dir_all(&out);
    let _ = std::fs::write(out.join("planner_percentiles.json"), json);

    let mut g = c.benchmark_group(format!("planner_update_{label}"));
    g.warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sample_size(50);
    for &(name, m) in &methods {
        let mut d = Driver::new(&db, &robot, m);
        g.bench_function(name, |b| b.iter(|| d.replan()));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
