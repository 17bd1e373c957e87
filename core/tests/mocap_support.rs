//! Helpers shared by the mocap_* and planner_* tests (included with `#[path]`; as a test
//! target of its own it has no tests).
//!
//! The MANN clips are read from `../shared/mocap/` beside the repository (research-only licence:
//! never copied into the repo). When they are missing, tests that need them are skipped, except
//! when the environment variable `CI` is set: then they fail.
#![allow(dead_code)]

use animal_gaits::mocap::{DatabaseOptions, MotionDatabase};
use animal_gaits::robot::config::RobotConfig;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The product's synthetic motion set.
pub fn data_dir() -> PathBuf {
    repo_root().join("data")
}

pub fn robot(name: &str) -> RobotConfig {
    RobotConfig::from_file(&repo_root().join("robots").join(format!("{name}.toml"))).unwrap()
}

/// `../shared/mocap/mann-dog` and its manifest, or None (skip) when absent and CI is not set.
pub fn mann() -> Option<(PathBuf, PathBuf)> {
    let base = repo_root().join("../shared/mocap");
    let dir = base.join("mann-dog");
    let manifest = base.join("manifest.csv");
    let present = manifest.is_file()
        && std::fs::read_dir(&dir).is_ok_and(|mut d| {
            d.any(|e| e.is_ok_and(|e| e.path().extension().is_some_and(|x| x == "bvh")))
        });
    if present {
        return Some((dir, manifest));
    }
    let msg = format!(
        "MANN clips not found at {} (with manifest.csv beside it)",
        dir.display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{msg}; CI is set, so a missing prerequisite is a failure, not a skip");
    }
    eprintln!("SKIPPED: {msg}");
    None
}

/// The database of the MANN clips with the default options (built once per test binary).
pub fn mann_db() -> Option<Arc<MotionDatabase>> {
    static DB: OnceLock<Arc<MotionDatabase>> = OnceLock::new();
    let (dir, manifest) = mann()?;
    Some(
        DB.get_or_init(|| {
            let (db, _) =
                MotionDatabase::build(&dir, Some(&manifest), &DatabaseOptions::default()).unwrap();
            Arc::new(db)
        })
        .clone(),
    )
}

/// The database of data/ (built once per test binary).
pub fn synthetic_db() -> Arc<MotionDatabase> {
    static DB: OnceLock<Arc<MotionDatabase>> = OnceLock::new();
    DB.get_or_init(|| {
        let (db, _) =
            MotionDatabase::build(&data_dir(), None, &DatabaseOptions::default()).unwrap();
        Arc::new(db)
    })
    .clone()
}

/// A fresh, empty scratch directory under the target directory.
pub fn scratch_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The first synthetic clip's text (a valid BVH in the MANN layout).
pub fn synthetic_clip_text() -> String {
    std::fs::read_to_string(data_dir().join("synthetic_walk_01.bvh")).unwrap()
}
