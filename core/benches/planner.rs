//! The motion-matching planner, in one run:
//! - **load**: the packed database (`MotionDatabase::load`, which maps the file and checks its
//!   sections in place; and, apart, the copying path: reading the whole file and decoding it
//!   from memory) and the planner construction (`MotionMatching::new`: the search index) that
//!   the FMU does at instantiation, on the database the FMU packs (`gaits database --mocap
//!   data`, written under target/) and on the MANN one. First in fresh processes (this bench
//!   run again as a child that loads once: what an FMU instantiation pays, page faults
//!   included), then repeated in this process;
//! - **update**: one planner update that replans (query, search, inertialized blend,
//!   extraction), brute force vs bounding boxes, p50/p90/p99 over 1000 replans (the command
//!   cycling along a 0 -> 0.9 m/s ramp, so the queries vary as in use);
//! - **search**: the search alone on the inputs the planner asked in those 1000 replans, both
//!   methods on each input (checked to agree), and the ratio brute / bounding boxes.
//!
//! Data: the synthetic data/ set always, and the MANN clips from ../shared/mocap (research-only,
//! read in place; the packed copy stays under target/) when present. Criterion then times the
//! update on MANN if present, else on data/. The figures go to
//! target/criterion/planner_percentiles.json as well.

use animal_gaits::gait::matching::{SearchInput, SearchMethod};
use animal_gaits::gait::motion_matching::{MotionMatching, MotionMatchingSettings};
use animal_gaits::gait::plan::GaitSource;
use animal_gaits::mocap::{DatabaseOptions, MotionDatabase};
use animal_gaits::robot::config::RobotConfig;
use animal_gaits::Command;
use criterion::{criterion_group, Criterion};
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

const REPLANS: usize = 1000;
const LOADS: usize = 15;
/// Fresh processes that each load once.
const FRESH_LOADS: usize = 7;
/// Set in a child process of this bench: the packed file to load once (see `fresh_load`).
const FRESH_LOAD_VAR: &str = "PLANNER_BENCH_FRESH_LOAD";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The databases: (label, database, packed file under target/).
fn databases() -> Vec<(&'static str, Arc<MotionDatabase>, PathBuf)> {
    let out = root().join("target/bench_planner");
    std::fs::create_dir_all(&out).expect("target/bench_planner");
    let opts = DatabaseOptions::default();
    // What the Makefile's fmu target packs: `gaits database --mocap data` (default options).
    let (db, _) = MotionDatabase::build(&root().join("data"), None, &opts).expect("data/");
    let mut dbs = vec![("data", Arc::new(db), out.join("default.agdb"))];
    let mann = root().join("../shared/mocap");
    if mann.join("manifest.csv").is_file() {
        let (db, _) = MotionDatabase::build(
            &mann.join("mann-dog"),
            Some(&mann.join("manifest.csv")),
            &opts,
        )
        .expect("MANN database");
        dbs.push(("MANN", Arc::new(db), out.join("mann.agdb")));
    } else {
        eprintln!("MANN clips not found beside the repository: data/ only");
    }
    for (_, db, file) in &dbs {
        db.save(file).expect("save the packed database");
    }
    dbs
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

fn planner(db: &Arc<MotionDatabase>, robot: &RobotConfig, search: SearchMethod) -> MotionMatching {
    let settings = MotionMatchingSettings {
        search,
        ..Default::default()
    };
    MotionMatching::new(db.clone(), robot, settings).expect("planner")
}

struct Driver {
    mm: MotionMatching,
    n: usize,
}

impl Driver {
    fn new(db: &Arc<MotionDatabase>, robot: &RobotConfig, search: SearchMethod) -> Self {
        let mut mm = planner(db, robot, search);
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

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// In a child process: load `file` once, build the planner on it, print both times (ms).
fn fresh_load(file: &Path) {
    let robot = RobotConfig::from_file(&root().join("robots/aliengo.toml")).expect("aliengo.toml");
    let t = Instant::now();
    let db = Arc::new(MotionDatabase::load(file).expect("load"));
    let load = ms(t);
    let t = Instant::now();
    black_box(planner(&db, &robot, SearchMethod::BoundingBoxes));
    println!("{load} {}", ms(t));
}

/// The load and construction times (ms) of `FRESH_LOADS` child processes loading `file`.
fn fresh_loads(file: &Path) -> (Vec<f64>, Vec<f64>) {
    let exe = std::env::current_exe().expect("this bench's path");
    let (mut load, mut build) = (vec![], vec![]);
    for _ in 0..FRESH_LOADS {
        let out = std::process::Command::new(&exe)
            .env(FRESH_LOAD_VAR, file)
            .output()
            .expect("run the bench as a fresh-load child");
        let text = String::from_utf8_lossy(&out.stdout);
        let mut times = text.split_whitespace().map(|x| x.parse::<f64>());
        match (out.status.success(), times.next(), times.next()) {
            (true, Some(Ok(l)), Some(Ok(b))) => {
                load.push(l);
                build.push(b);
            }
            _ => panic!(
                "fresh-load child failed ({}): {text}{}",
                out.status,
                String::from_utf8_lossy(&out.stderr)
            ),
        }
    }
    (load, build)
}

/// Load the packed file: once in each of `FRESH_LOADS` fresh processes, then `LOADS` times in
/// this one (whole load, and the copying path's file read and decode), with the planner
/// construction on the loaded database.
fn bench_load(label: &str, file: &Path, robot: &RobotConfig, json: &mut String) {
    let size = std::fs::metadata(file).map_or(0, |m| m.len());
    let (fresh, fresh_build) = fresh_loads(file);
    let min = |x: &[f64]| x.iter().copied().fold(f64::INFINITY, f64::min);
    let max = |x: &[f64]| x.iter().copied().fold(0.0, f64::max);
    let (fresh_min, fresh_max) = (min(&fresh), max(&fresh));
    let [fresh50, ..] = percentiles(fresh);
    let [fresh_build50, ..] = percentiles(fresh_build);
    println!(
        "database load in a fresh process ({label}, {:.1} MB, {FRESH_LOADS} processes): p50 \
         {fresh50:.2} ms (min {fresh_min:.2}, max {fresh_max:.2}); planner construction there p50 \
         {fresh_build50:.2} ms",
        size as f64 / 1e6
    );
    let _ = write!(
        json,
        ", \"fresh_load_{label}\": {{\"load_p50\": {fresh50:.4}, \"load_min\": {fresh_min:.4}, \
         \"load_max\": {fresh_max:.4}, \"construction_p50\": {fresh_build50:.4}}}"
    );
    let (mut load, mut read, mut decode, mut build) = (vec![], vec![], vec![], vec![]);
    for _ in 0..LOADS {
        let t = Instant::now();
        let db = MotionDatabase::load(file).expect("load");
        load.push(ms(t));
        let t = Instant::now();
        let bytes = std::fs::read(file).expect("read");
        read.push(ms(t));
        let t = Instant::now();
        black_box(MotionDatabase::from_bytes(&bytes, file).expect("decode"));
        decode.push(ms(t));
        let db = Arc::new(db);
        let t = Instant::now();
        black_box(planner(&db, robot, SearchMethod::BoundingBoxes));
        build.push(ms(t));
    }
    // The fastest of the loads too: on a shared machine it is the least disturbed one.
    let (load_min, read_min, decode_min, build_min) =
        (min(&load), min(&read), min(&decode), min(&build));
    let [load50, _, load_max] = percentiles(load);
    let [read50, ..] = percentiles(read);
    let [decode50, ..] = percentiles(decode);
    let [build50, ..] = percentiles(build);
    println!(
        "database load in this process ({label}, {:.1} MB, mapped): p50 {load50:.2} ms (min \
         {load_min:.2}, max {load_max:.2}); the copying path: reading the whole file {read50:.2} \
         (min {read_min:.2}), decoding it from memory {decode50:.2} (min {decode_min:.2}); planner \
         construction p50 \
         {build50:.2} ms (min {build_min:.2}); instantiation (load + construction) p50 {:.2} ms, \
         min {:.2} ms",
        size as f64 / 1e6,
        load50 + build50,
        load_min + build_min
    );
    let _ = write!(
        json,
        ", \"load_{label}\": {{\"bytes\": {size}, \"load_p50\": {load50:.4}, \"load_min\": \
         {load_min:.4}, \"load_max\": {load_max:.4}, \"read_p50\": {read50:.4}, \"decode_p50\": \
         {decode50:.4}, \"construction_p50\": {build50:.4}, \"construction_min\": {build_min:.4}}}"
    );
}

/// The update percentiles of both methods, and the search alone on the inputs the planner asked.
fn bench_update(label: &str, db: &Arc<MotionDatabase>, robot: &RobotConfig, json: &mut String) {
    let methods = [
        ("brute_force", SearchMethod::BruteForce),
        ("bounding_boxes", SearchMethod::BoundingBoxes),
    ];
    // Both methods interleaved so machine load affects them alike.
    let mut drivers: Vec<Driver> = methods
        .iter()
        .map(|&(_, m)| Driver::new(db, robot, m))
        .collect();
    let mut times = vec![Vec::with_capacity(REPLANS); methods.len()];
    let mut inputs: Vec<SearchInput> = Vec::with_capacity(REPLANS);
    for _ in 0..REPLANS {
        for (d, t) in drivers.iter_mut().zip(times.iter_mut()) {
            let s = Instant::now();
            d.replan();
            t.push(ms(s));
        }
        inputs.push(*drivers[1].mm.last_search_input());
    }
    let index = drivers[0].mm.search_index();
    let _ = write!(
        json,
        ", \"{label}\": {{\"frames\": {}, \"searchable_rows\": {}",
        db.num_frames(),
        index.len()
    );
    let mut update_p50 = [0.0; 2];
    for (k, ((name, _), t)) in methods.iter().zip(times).enumerate() {
        let [p50, p90, p99] = percentiles(t);
        update_p50[k] = p50;
        println!(
            "planner update ({label}, {name}): p50 {p50:.3} ms, p90 {p90:.3} ms, p99 {p99:.3} ms"
        );
        let _ = write!(
            json,
            ", \"update_{name}\": {{\"p50\": {p50:.4}, \"p90\": {p90:.4}, \"p99\": {p99:.4}}}"
        );
    }

    let mut search = vec![Vec::with_capacity(REPLANS); methods.len()];
    let mut total = [0.0; 2];
    for input in &inputs {
        let mut found = [None; 2];
        for (k, &(_, m)) in methods.iter().enumerate() {
            let s = Instant::now();
            let hit = black_box(index.search(black_box(input), m));
            let t = ms(s);
            search[k].push(t);
            total[k] += t;
            found[k] = Some((hit.row, hit.cost.to_bits()));
        }
        assert_eq!(found[0], found[1], "{label}: the searches disagree");
    }
    let mut search_p50 = [0.0; 2];
    for (k, ((name, _), t)) in methods.iter().zip(search).enumerate() {
        let [p50, p90, p99] = percentiles(t);
        search_p50[k] = p50;
        println!(
            "search only ({label}, {name}): p50 {p50:.4} ms, p90 {p90:.4} ms, p99 {p99:.4} ms; \
             rest of the update (query, blend, extraction) p50 ~{:.3} ms",
            update_p50[k] - p50
        );
        let _ = write!(
            json,
            ", \"search_{name}\": {{\"p50\": {p50:.5}, \"p90\": {p90:.5}, \"p99\": {p99:.5}}}"
        );
    }
    let (ratio_p50, ratio_mean) = (search_p50[0] / search_p50[1], total[0] / total[1]);
    let ratio_update = update_p50[0] / update_p50[1];
    println!(
        "search brute / bounding boxes ({label}): {ratio_p50:.1}x at p50, {ratio_mean:.1}x in the \
         mean; whole update {ratio_update:.1}x at p50 ({} identical matches)",
        inputs.len()
    );
    let _ = write!(
        json,
        ", \"search_ratio_p50\": {ratio_p50:.3}, \"search_ratio_mean\": {ratio_mean:.3}, \
         \"update_ratio_p50\": {ratio_update:.3}}}"
    );
}

fn bench(c: &mut Criterion) {
    let robot = RobotConfig::from_file(&root().join("robots/aliengo.toml")).expect("aliengo.toml");
    let dbs = databases();
    let mut json = String::from("{\"unit\": \"ms\"");
    for (label, _, file) in &dbs {
        bench_load(label, file, &robot, &mut json);
    }
    for (label, db, _) in &dbs {
        bench_update(label, db, &robot, &mut json);
    }
    json += "}\n";
    let out = root().join("target/criterion");
    let _ = std::fs::create_dir_all(&out);
    let _ = std::fs::write(out.join("planner_percentiles.json"), json);

    let (label, db, _) = dbs.last().expect("a database");
    let mut g = c.benchmark_group(format!("planner_update_{label}"));
    g.warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sample_size(50);
    for (name, m) in [
        ("brute_force", SearchMethod::BruteForce),
        ("bounding_boxes", SearchMethod::BoundingBoxes),
    ] {
        let mut d = Driver::new(db, &robot, m);
        g.bench_function(name, |b| b.iter(|| d.replan()));
    }
    g.finish();
}

criterion_group!(benches, bench);

fn main() {
    if let Some(file) = std::env::var_os(FRESH_LOAD_VAR) {
        fresh_load(Path::new(&file));
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
