//! Which frames of a clip folder go into a motion database: the options `gaits database` and
//! `gaits plan` share.

use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ClipSelection {
    /// Optional manifest CSV (format of ../shared/mocap/manifest.csv: columns clip, category,
    /// usable_ranges) selecting clips and frame ranges; only the "locomotion" and "mixed"
    /// categories are used. Without one, a frame classifier keeps the usable locomotion frames
    /// (upright, at walking height, feet under the trunk; no lying, sitting, rearing or jumping).
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    /// Without a manifest, use every frame of every clip (no frame classifier).
    #[arg(long, conflicts_with = "manifest")]
    pub all_frames: bool,
}
