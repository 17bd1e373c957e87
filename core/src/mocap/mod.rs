//! Motion capture: the BVH reader, the skeleton and its forward kinematics, the 43-D matching
//! feature, and the motion database (animation frames Y plus matching features Z) with its
//! binary file format.
//!
//! Data flow: `bvh::read_bvh` -> `skeleton::Skeleton::pose_from_row` (cm, Y-up -> m, z-up) ->
//! `database::MotionDatabase::build` (clips, usable ranges from an optional `manifest` or else
//! from the frame classifier of `usable`, features)
//! -> `save`/`load` (the little-endian binary `format`) -> the motion-matching gait source in
//! `crate::gait::motion_matching`.

pub mod bvh;
pub mod database;
pub mod features;
pub mod format;
pub mod manifest;
pub mod section;
pub mod skeleton;
pub mod usable;

use std::path::PathBuf;

pub use bvh::BvhError;
pub use database::{DatabaseOptions, MotionDatabase};

/// Errors of the motion-capture pipeline. Each names the file (and where possible the line).
#[derive(Debug, thiserror::Error)]
pub enum MocapError {
    #[error(transparent)]
    Bvh(#[from] BvhError),
    #[error("{}: {message}", file.display())]
    Skeleton { file: PathBuf, message: String },
    #[error("{}: skeleton differs from that of {}: {message}", file.display(), reference.display())]
    SkeletonMismatch {
        file: PathBuf,
        reference: PathBuf,
        message: String,
    },
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: no .bvh files in this directory", dir.display())]
    EmptyDirectory { dir: PathBuf },
    #[error("{}:{line}: {message}", file.display())]
    Manifest {
        file: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{}:{line}: clip '{clip}' is not in {} (expected the file {})", manifest.display(), dir.display(), dir.join(clip).display())]
    ManifestMissingClip {
        manifest: PathBuf,
        line: usize,
        clip: String,
        dir: PathBuf,
    },
    #[error("{}: {message}", file.display())]
    Clip { file: PathBuf, message: String },
    #[error("{}: no usable frames: {message}", dir.display())]
    NoUsableFrames { dir: PathBuf, message: String },
    #[error("{}: not a valid motion database: {message}", file.display())]
    Database { file: PathBuf, message: String },
}

/// Central difference at sample `i` of a quantity sampled `n` times at spacing `dt`, with
/// `x(k)` giving sample k (one-sided differences at the ends). The one finite-difference formula
/// used for every velocity (database and planner).
pub fn finite_difference<T>(n: usize, i: usize, dt: f64, x: impl Fn(usize) -> T) -> T
where
    T: Copy + std::ops::Sub<Output = T> + std::ops::Mul<f64, Output = T>,
{
    if n < 2 {
        return x(i) - x(i);
    }
    let (a, b) = if i == 0 {
        (0, 1)
    } else if i + 1 >= n {
        (n - 2, n - 1)
    } else {
        (i - 1, i + 1)
    };
    (x(b) - x(a)) * (1.0 / ((b - a) as f64 * dt))
}
