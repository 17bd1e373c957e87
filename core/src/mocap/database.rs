//! The motion database: the animation frames Y (root position, joint rotations, character frame
//! per frame) and the matching database Z (one raw 43-D feature per frame that has 60 frames of
//! future in its range), built from a directory of BVH clips and an optional manifest (read by
//! `manifest.rs`); saved and loaded in the binary format of `format.rs`.
//!
//! **Mirroring.** With [`DatabaseOptions::mirror`] every range is also added mirrored left/right
//! (reflection y -> -y of the world, `Left*` and `Right*` joints swapped), as Holden's database
//! builder does: it doubles the scarce fast data and balances the data's slight right-turn bias.
//! The skeleton must be left/right symmetric (offsets within 1 cm), else the build fails.
//!
//! **Clip selection.** With a manifest (`manifest.rs`) every row must name a clip of the
//! directory; the rows whose category is in [`DatabaseOptions::categories`] contribute their
//! usable ranges; clips not named are ignored. Without a manifest every `*.bvh` of the directory
//! is read and the frame classifier of `usable.rs` keeps its usable locomotion frames (standing
//! heights measured over all the directory's clips); with [`DatabaseOptions::all_frames`] every
//! clip is used whole instead. The [`BuildReport`] says, per clip, what was kept and why the rest
//! was dropped.

use super::bvh::read_bvh;
use super::features::{
    character_state, state_features, trajectory_features, CharacterFrame, ContactRule,
    FeatureGroup, FEATURE_DIM, FEATURE_LOOKAHEAD, TRAJECTORY_FRAMES,
};
use super::finite_difference;
use super::manifest::read_manifest;
use super::section::Section;
use super::skeleton::{FkScratch, KeyPoints, Skeleton};
use super::usable::{classify, clip_postures, leg_lengths, DropReason, Geometry, Thresholds};
use super::MocapError;
use crate::robot::NUM_LEGS;
use nalgebra::{Quaternion, UnitQuaternion, Vector2, Vector3};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// How a database is built.
#[derive(Debug, Clone, PartialEq)]
pub struct DatabaseOptions {
    /// Rule for the contact bits of the features (dog units).
    pub contact_rule: ContactRule,
    /// Manifest categories whose usable ranges are used.
    pub categories: Vec<String>,
    /// Also add every range mirrored left/right.
    pub mirror: bool,
    /// Without a manifest, use every frame of every clip instead of the frames the classifier
    /// of `usable.rs` finds usable.
    pub all_frames: bool,
}

impl Default for DatabaseOptions {
    /// The notes' recommended database: the `locomotion` and `mixed` clips, restricted to their
    /// usable ranges (no spins, jumps, platforms, lying or sitting).
    fn default() -> Self {
        DatabaseOptions {
            contact_rule: ContactRule::default(),
            categories: vec!["locomotion".into(), "mixed".into()],
            mirror: true,
            all_frames: false,
        }
    }
}

/// A run of consecutive database frames from one clip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange {
    pub clip: u32,
    /// First frame of the range in the clip file (0-based).
    pub source_start: u32,
    /// Database frames `start..end`.
    pub start: u32,
    pub end: u32,
    /// Mirrored left/right copy of the clip frames.
    pub mirrored: bool,
}

/// How the frames of the clips were chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Selection {
    /// The manifest's usable ranges.
    #[default]
    Manifest,
    /// The frame classifier of `usable.rs`.
    Classifier,
    /// Every frame of every clip.
    AllFrames,
}

/// Frames of one clip dropped for one reason.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Dropped {
    pub reason: &'static str,
    pub frames: usize,
    pub seconds: f64,
}

/// What a build kept of one clip.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClipReport {
    pub clip: String,
    pub frames: usize,
    pub kept_frames: usize,
    pub kept_seconds: f64,
    /// Dropped frames the classifier kept because their run was short (marker jitter).
    pub bridged_frames: usize,
    /// Frame ranges kept (start, end exclusive).
    pub ranges: Vec<(u32, u32)>,
    /// Dropped frames by reason (reasons with no frame are left out).
    pub dropped: Vec<Dropped>,
}

/// The classifier's measured geometry and derived bounds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassifierReport {
    pub geometry: Geometry,
    pub thresholds: Thresholds,
}

/// What a build used.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct BuildReport {
    pub selection: Selection,
    pub clips_used: usize,
    pub clips_skipped: Vec<String>,
    pub frames: usize,
    pub feature_rows: usize,
    /// Seconds per frame of the clips.
    pub frame_time: f64,
    /// One entry per clip read, in the order of the database's clips.
    pub clips: Vec<ClipReport>,
    /// With [`Selection::Classifier`]: what it measured and the bounds it used.
    pub classifier: Option<ClassifierReport>,
}

impl BuildReport {
    /// Frames kept over all clips.
    pub fn kept_frames(&self) -> usize {
        self.clips.iter().map(|c| c.kept_frames).sum()
    }

    /// Frames read over all clips.
    pub fn clip_frames(&self) -> usize {
        self.clips.iter().map(|c| c.frames).sum()
    }
}

/// Reason of the frames a manifest build leaves out of a clip it reads.
const OUTSIDE_MANIFEST_RANGES: &str = "outside_manifest_ranges";

#[derive(Debug, Clone, PartialEq)]
pub struct MotionDatabase {
    pub skeleton: Skeleton,
    /// Seconds per frame.
    pub frame_time: f64,
    /// The rule the contact features were computed with.
    pub contact_rule: ContactRule,
    pub clip_names: Vec<String>,
    pub ranges: Vec<FrameRange>,
    /// Root position per frame (world, m), clip coordinates.
    pub root_positions: Section<[f32; 3]>,
    /// Local joint rotations (w, x, y, z), `num_joints` per frame; joint 0 is the root orientation.
    pub rotations: Section<[f32; 4]>,
    /// Character frame per frame: (x, y, yaw).
    pub character: Section<[f32; 3]>,
    /// Database frame of each feature row.
    pub feature_frames: Section<u32>,
    /// Raw (unnormalized) features.
    pub features: Section<[f32; FEATURE_DIM]>,
    pub feature_mean: [f64; FEATURE_DIM],
    pub feature_std: [f64; FEATURE_DIM],
    /// Median trunk-centre height over all frames (m): the dog's nominal base height.
    pub reference_base_height: f64,
}

/// A clip to read: its file, its ranges (None: the whole clip), its manifest line, and for the
/// classifier, the clip already read and why each dropped frame was dropped.
struct ClipPlan {
    path: PathBuf,
    ranges: Option<Vec<(u32, u32)>>,
    manifest_line: usize,
    bvh: Option<super::bvh::Bvh>,
    classified: Option<super::usable::Classification>,
}

impl ClipPlan {
    fn whole(path: PathBuf) -> ClipPlan {
        ClipPlan {
            path,
            ranges: None,
            manifest_line: 0,
            bvh: None,
            classified: None,
        }
    }
}

/// The `.bvh` files of a directory, sorted by name.
fn list_clips(dir: &Path) -> Result<Vec<PathBuf>, MocapError> {
    let entries = std::fs::read_dir(dir).map_err(|source| MocapError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut clips = Vec::new();
    for e in entries {
        let e = e.map_err(|source| MocapError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let p = e.path();
        if p.is_file() && p.extension().is_some_and(|x| x.eq_ignore_ascii_case("bvh")) {
            clips.push(p);
        }
    }
    clips.sort();
    if clips.is_empty() {
        return Err(MocapError::EmptyDirectory {
            dir: dir.to_path_buf(),
        });
    }
    Ok(clips)
}

/// The left/right counterpart of every joint (`Left*` <-> `Right*`, others themselves), after
/// checking that the skeleton is symmetric under y -> -y.
fn mirror_pairs_of(sk: &Skeleton) -> Result<Vec<usize>, String> {
    let mirror = |v: &Vector3<f64>| Vector3::new(v.x, -v.y, v.z);
    let mut pairs = Vec::with_capacity(sk.num_joints());
    for j in &sk.joints {
        let other = if let Some(rest) = j.name.strip_prefix("Left") {
            format!("Right{rest}")
        } else if let Some(rest) = j.name.strip_prefix("Right") {
            format!("Left{rest}")
        } else {
            j.name.clone()
        };
        let k = sk
            .joints
            .iter()
            .position(|x| x.name == other)
            .ok_or_else(|| format!("joint '{}' has no counterpart '{other}'", j.name))?;
        pairs.push(k);
    }
    for (i, j) in sk.joints.iter().enumerate() {
        let o = &sk.joints[pairs[i]];
        let parent_ok = match (j.parent, o.parent) {
            (None, None) => true,
            (Some(p), Some(q)) => pairs[p] == q,
            _ => false,
        };
        let site_ok = match (j.end_site, o.end_site) {
            (None, None) => true,
            (Some(a), Some(b)) => (mirror(&a) - b).norm() < 0.01,
            _ => false,
        };
        if !parent_ok || !site_ok || (mirror(&j.offset) - o.offset).norm() > 0.01 {
            return Err(format!(
                "joints '{}' and '{}' are not mirror images (offsets within 1 cm)",
                j.name, o.name
            ));
        }
    }
    Ok(pairs)
}

/// Reflect a pose through the world plane y = 0: positions (x, −y, z), each rotation
/// M·R·M with M = diag(1, −1, 1) moved to the counterpart joint.
fn mirror_pose(
    pairs: &[usize],
    root: &mut Vector3<f64>,
    rotations: &mut [UnitQuaternion<f64>],
    scratch: &mut [UnitQuaternion<f64>],
) {
    root.y = -root.y;
    scratch.copy_from_slice(rotations);
    for (j, q) in scratch.iter().enumerate() {
        let q = q.quaternion();
        rotations[pairs[j]] = UnitQuaternion::new_unchecked(Quaternion::new(q.w, -q.i, q.j, -q.k));
    }
}

fn round_quat(q: &UnitQuaternion<f64>) -> [f32; 4] {
    // One hemisphere (w >= 0) so that stored rotations are comparable.
    let q = if q.w < 0.0 {
        -q.into_inner()
    } else {
        q.into_inner()
    };
    [q.w as f32, q.i as f32, q.j as f32, q.k as f32]
}

fn quat_from(q: &[f32; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(
        q[0] as f64,
        q[1] as f64,
        q[2] as f64,
        q[3] as f64,
    ))
}

/// Read every clip of `files`, measure the standing geometry over all of them and classify each
/// clip's frames: the plan of the classifier's ranges, and what it measured.
fn classify_clips(
    dir: &Path,
    files: &[PathBuf],
) -> Result<(Vec<ClipPlan>, ClassifierReport), MocapError> {
    let mut read = Vec::with_capacity(files.len());
    let mut legs = None;
    for path in files {
        let bvh = read_bvh(path)?;
        let skeleton = Skeleton::from_bvh(&bvh)?;
        if legs.is_none() {
            legs = Some(
                leg_lengths(&skeleton).map_err(|message| MocapError::Skeleton {
                    file: path.clone(),
                    message,
                })?,
            );
        }
        let postures = clip_postures(&skeleton, &bvh);
        read.push((path.clone(), bvh, postures));
    }
    let legs = legs.ok_or_else(|| MocapError::EmptyDirectory {
        dir: dir.to_path_buf(),
    })?;
    let all: Vec<&[super::usable::Posture]> = read.iter().map(|r| r.2.as_slice()).collect();
    let geometry = Geometry::measure(legs, &all).ok_or_else(|| MocapError::NoUsableFrames {
        dir: dir.to_path_buf(),
        message: "no frame stands on four feet with both girdles above half their leg length, so the frame classifier cannot measure the standing height (the option to use all frames skips it)".into(),
    })?;
    let frame_time = read[0].1.frame_time;
    let thresholds = Thresholds::from_geometry(&geometry, frame_time, FEATURE_LOOKAHEAD + 2);
    let plan = read
        .into_iter()
        .map(|(path, bvh, postures)| {
            let c = classify(&postures, &thresholds);
            ClipPlan {
                ranges: Some(c.ranges.clone()),
                bvh: Some(bvh),
                classified: Some(c),
                ..ClipPlan::whole(path)
            }
        })
        .collect();
    Ok((
        plan,
        ClassifierReport {
            geometry,
            thresholds,
        },
    ))
}

/// The report of one clip of `frames` frames of which the ranges `kept` went into the database;
/// the reasons for the rest come from the classifier's verdict if there is one.
fn clip_report(
    name: &str,
    frames: usize,
    frame_time: f64,
    kept: Vec<(u32, u32)>,
    classified: Option<&super::usable::Classification>,
) -> ClipReport {
    let kept_frames: usize = kept.iter().map(|(a, b)| (b - a) as usize).sum();
    let dropped_entry = |reason: &'static str, frames: usize| Dropped {
        reason,
        frames,
        seconds: frames as f64 * frame_time,
    };
    let dropped = match classified {
        Some(c) => DropReason::ALL
            .iter()
            .zip(c.dropped())
            .filter(|(_, n)| *n > 0)
            .map(|(r, n)| dropped_entry(r.name(), n))
            .collect(),
        None if kept_frames < frames => {
            vec![dropped_entry(OUTSIDE_MANIFEST_RANGES, frames - kept_frames)]
        }
        None => Vec::new(),
    };
    ClipReport {
        clip: name.to_string(),
        frames,
        kept_frames,
        kept_seconds: kept_frames as f64 * frame_time,
        bridged_frames: classified.map_or(0, |c| c.bridged),
        ranges: kept,
        dropped,
    }
}

impl MotionDatabase {
    /// Build from the clips of `dir`, using `manifest` (if given) to select clips and ranges,
    /// else the frame classifier (or every frame, with [`DatabaseOptions::all_frames`]).
    pub fn build(
        dir: &Path,
        manifest: Option<&Path>,
        options: &DatabaseOptions,
    ) -> Result<(MotionDatabase, BuildReport), MocapError> {
        let files = list_clips(dir)?;
        let mut plan: Vec<ClipPlan> = Vec::new();
        let mut report = BuildReport::default();
        match manifest {
            None if options.all_frames => {
                report.selection = Selection::AllFrames;
                plan.extend(files.iter().cloned().map(ClipPlan::whole));
            }
            None => {
                report.selection = Selection::Classifier;
                let (classified, classifier) = classify_clips(dir, &files)?;
                plan = classified;
                report.classifier = Some(classifier);
            }
            Some(m) => {
                report.selection = Selection::Manifest;
                let rows = read_manifest(m)?;
                if rows.is_empty() {
                    return Err(MocapError::Manifest {
                        file: m.to_path_buf(),
                        line: 1,
                        message: "no clip rows".into(),
                    });
                }
                for r in &rows {
                    let path = dir.join(&r.clip);
                    if !files.contains(&path) {
                        return Err(MocapError::ManifestMissingClip {
                            manifest: m.to_path_buf(),
                            line: r.line,
                            clip: r.clip.clone(),
                            dir: dir.to_path_buf(),
                        });
                    }
                    if options.categories.iter().any(|c| c == &r.category) && !r.ranges.is_empty() {
                        plan.push(ClipPlan {
                            ranges: Some(r.ranges.clone()),
                            manifest_line: r.line,
                            ..ClipPlan::whole(path)
                        });
                    } else {
                        report.clips_skipped.push(r.clip.clone());
                    }
                }
                plan.sort_by(|a, b| a.path.cmp(&b.path));
            }
        }
        let mut db: Option<MotionDatabase> = None;
        let mut reference_file = PathBuf::new();
        let mut trunk_heights: Vec<f64> = Vec::new();
        let mut mirror_pairs: Option<Vec<usize>> = None;
        for clip_plan in plan {
            let path = &clip_plan.path;
            let bvh = match clip_plan.bvh {
                Some(b) => b,
                None => read_bvh(path)?,
            };
            let skeleton = Skeleton::from_bvh(&bvh)?;
            let db = match &mut db {
                Some(d) => {
                    d.skeleton.check_same_layout(&skeleton).map_err(|message| {
                        MocapError::SkeletonMismatch {
                            file: path.clone(),
                            reference: reference_file.clone(),
                            message,
                        }
                    })?;
                    if (bvh.frame_time - d.frame_time).abs() > 1e-6 {
                        return Err(MocapError::Clip {
                            file: path.clone(),
                            message: format!(
                                "frame time {} s differs from {} s of {}",
                                bvh.frame_time,
                                d.frame_time,
                                reference_file.display()
                            ),
                        });
                    }
                    d
                }
                None => {
                    reference_file = path.clone();
                    db.insert(MotionDatabase::empty(skeleton, bvh.frame_time, options))
                }
            };
            if options.mirror && mirror_pairs.is_none() {
                mirror_pairs = Some(mirror_pairs_of(&db.skeleton).map_err(|message| {
                    MocapError::Skeleton {
                        file: path.clone(),
                        message: format!("cannot mirror: {message}"),
                    }
                })?);
            }
            let ranges = match clip_plan.ranges {
                Some(r) => r,
                None => vec![(0, bvh.num_frames as u32)],
            };
            let clip = db.clip_names.len() as u32;
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut kept = Vec::new();
            for (a, b) in ranges {
                if b as usize > bvh.num_frames {
                    return Err(MocapError::Manifest {
                        file: manifest.map(Path::to_path_buf).unwrap_or_default(),
                        line: clip_plan.manifest_line,
                        message: format!(
                            "range {a}-{b} of '{name}' goes past its {} frames",
                            bvh.num_frames
                        ),
                    });
                }
                if db.add_range(&bvh, clip, a, b, None, &mut trunk_heights) {
                    kept.push((a, b));
                }
                if let Some(pairs) = &mirror_pairs {
                    db.add_range(&bvh, clip, a, b, Some(pairs), &mut trunk_heights);
                }
            }
            report.clips.push(clip_report(
                &name,
                bvh.num_frames,
                bvh.frame_time,
                kept.clone(),
                clip_plan.classified.as_ref(),
            ));
            if kept.is_empty() {
                report.clips_skipped.push(name);
            } else {
                db.clip_names.push(name);
                report.clips_used += 1;
            }
        }
        let mut db = match db {
            Some(d) if !d.features.is_empty() => d,
            _ => {
                return Err(MocapError::NoUsableFrames {
                    dir: dir.to_path_buf(),
                    message: match report.selection {
                        Selection::Manifest => format!(
                            "no selected range has the {} frames a feature needs (categories used: {:?})",
                            FEATURE_LOOKAHEAD + 2,
                            options.categories
                        ),
                        Selection::Classifier => format!(
                            "the frame classifier found no run of {} usable locomotion frames (kept {} of {} frames; the option to use all frames skips it)",
                            FEATURE_LOOKAHEAD + 2,
                            report.kept_frames(),
                            report.clip_frames()
                        ),
                        Selection::AllFrames => format!(
                            "no clip has the {} frames a feature needs",
                            FEATURE_LOOKAHEAD + 2
                        ),
                    },
                })
            }
        };
        db.finish_statistics(&mut trunk_heights);
        report.frames = db.num_frames();
        report.feature_rows = db.features.len();
        report.frame_time = db.frame_time;
        Ok((db, report))
    }

    fn empty(skeleton: Skeleton, frame_time: f64, options: &DatabaseOptions) -> Self {
        MotionDatabase {
            skeleton,
            frame_time,
            contact_rule: options.contact_rule,
            clip_names: Vec::new(),
            ranges: Vec::new(),
            root_positions: Section::default(),
            rotations: Section::default(),
            character: Section::default(),
            feature_frames: Section::default(),
            features: Section::default(),
            feature_mean: [0.0; FEATURE_DIM],
            feature_std: [0.0; FEATURE_DIM],
            reference_base_height: 0.0,
        }
    }

    /// Append clip frames `a..b` (mirrored with the joint pairing `mirror`, if given); false if
    /// the range is too short to give a feature.
    fn add_range(
        &mut self,
        bvh: &super::bvh::Bvh,
        clip: u32,
        a: u32,
        b: u32,
        mirror: Option<&[usize]>,
        trunk_heights: &mut Vec<f64>,
    ) -> bool {
        let n = (b - a) as usize;
        if n < FEATURE_LOOKAHEAD + 2 {
            return false;
        }
        let nj = self.skeleton.num_joints();
        let start = self.num_frames() as u32;
        let mut fk = FkScratch::new(nj);
        let mut rotations = vec![UnitQuaternion::identity(); nj];
        let mut root = Vector3::zeros();
        let mut keys: Vec<KeyPoints> = Vec::with_capacity(n);
        let mut scratch = rotations.clone();
        for f in a..b {
            self.skeleton
                .pose_from_row(bvh.frame(f as usize), &mut root, &mut rotations);
            if let Some(pairs) = mirror {
                mirror_pose(pairs, &mut root, &mut rotations, &mut scratch);
            }
            // Store in f32, and compute everything from the stored values, so that a loaded
            // database is identical to a built one.
            let rp = [root.x as f32, root.y as f32, root.z as f32];
            self.root_positions.to_mut().push(rp);
            let root64 = Vector3::new(rp[0] as f64, rp[1] as f64, rp[2] as f64);
            for q in rotations.iter_mut() {
                let r = round_quat(q);
                self.rotations.to_mut().push(r);
                *q = quat_from(&r);
            }
            let k = fk.key_points(&self.skeleton, &root64, &rotations);
            trunk_heights.push(k.trunk_centre.z);
            self.character
                .to_mut()
                .push([k.root.x as f32, k.root.y as f32, k.heading as f32]);
            keys.push(k);
        }
        // Character frames as stored (f32), for the trajectory features.
        let frames: Vec<CharacterFrame> = (start as usize..start as usize + n)
            .map(|i| self.character_frame(i))
            .collect();
        let mut raw = [0.0f64; FEATURE_DIM];
        for k in 1..n - FEATURE_LOOKAHEAD {
            let mut s = character_state(&keys, k, self.frame_time, &self.contact_rule);
            s.frame = frames[k];
            let future = TRAJECTORY_FRAMES.map(|d| frames[k + d]);
            trajectory_features(&frames[k], &future, &mut raw);
            state_features(&s, &mut raw);
            self.features.to_mut().push(raw.map(|x| x as f32));
            self.feature_frames.to_mut().push(start + k as u32);
        }
        self.ranges.push(FrameRange {
            clip,
            source_start: a,
            start,
            end: start + n as u32,
            mirrored: mirror.is_some(),
        });
        true
    }

    fn finish_statistics(&mut self, trunk_heights: &mut [f64]) {
        let n = self.features.len() as f64;
        let mut mean = [0.0; FEATURE_DIM];
        for f in &self.features {
            for i in 0..FEATURE_DIM {
                mean[i] += f[i] as f64;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        let mut var = [0.0; FEATURE_DIM];
        for f in &self.features {
            for i in 0..FEATURE_DIM {
                var[i] += (f[i] as f64 - mean[i]).powi(2);
            }
        }
        self.feature_mean = mean;
        self.feature_std = var.map(|v| (v / n).sqrt());
        let mid = trunk_heights.len() / 2;
        let (_, m, _) = trunk_heights.select_nth_unstable_by(mid, f64::total_cmp);
        self.reference_base_height = *m;
    }

    /// The dog's half stance width (m): the median lateral distance of a foot on the ground
    /// from the character frame's origin (the root's ground projection, on the midline), over
    /// every feature row and foot in contact. NaN without any.
    pub fn stance_half_width(&self) -> f64 {
        let feet = FeatureGroup::FeetPosition.range().start;
        let contacts = FeatureGroup::Contacts.range().start;
        let mut widths: Vec<f64> = self
            .features
            .iter()
            .flat_map(|f| {
                (0..NUM_LEGS)
                    .filter(move |&leg| f[contacts + leg] > 0.5)
                    .map(move |leg| (f[feet + 3 * leg + 1] as f64).abs())
            })
            .collect();
        if widths.is_empty() {
            return f64::NAN;
        }
        let mid = widths.len() / 2;
        *widths.select_nth_unstable_by(mid, f64::total_cmp).1
    }

    pub fn num_frames(&self) -> usize {
        self.root_positions.len()
    }
    pub fn num_joints(&self) -> usize {
        self.skeleton.num_joints()
    }
    /// Seconds of animation.
    pub fn duration(&self) -> f64 {
        self.num_frames() as f64 * self.frame_time
    }

    /// The pose of database frame `frame` (root position in clip coordinates).
    pub fn pose(
        &self,
        frame: usize,
        root_position: &mut Vector3<f64>,
        rotations: &mut [UnitQuaternion<f64>],
    ) {
        let p = &self.root_positions[frame];
        *root_position = Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        let nj = self.num_joints();
        for (q, r) in rotations
            .iter_mut()
            .zip(&self.rotations[frame * nj..(frame + 1) * nj])
        {
            *q = quat_from(r);
        }
    }

    pub fn character_frame(&self, frame: usize) -> CharacterFrame {
        let c = &self.character[frame];
        CharacterFrame {
            origin: Vector2::new(c[0] as f64, c[1] as f64),
            yaw: c[2] as f64,
        }
    }

    /// Index of the range holding `frame`.
    pub fn range_of(&self, frame: usize) -> usize {
        self.ranges
            .partition_point(|r| (r.end as usize) <= frame)
            .min(self.ranges.len() - 1)
    }

    /// Generalized velocity of frame `frame` by finite differences inside its range:
    /// `out[0]` = root linear velocity (world), `out[1 + j]` = angular velocity of joint j
    /// relative to its parent, in the parent's axes (the world's for the root). `out` has
    /// `1 + num_joints` entries.
    pub fn generalized_velocity(&self, frame: usize, out: &mut [Vector3<f64>]) {
        let r = self.ranges[self.range_of(frame)];
        let (s, n) = (r.start as usize, (r.end - r.start) as usize);
        let i = frame - s;
        let dt = self.frame_time;
        out[0] = finite_difference(n, i, dt, |k| {
            let p = self.root_positions[s + k];
            Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64)
        });
        let nj = self.num_joints();
        for j in 0..nj {
            let q = |k: usize| quat_from(&self.rotations[(s + k) * nj + j]);
            // Rotation vector of q(b)·q(a)⁻¹ over the span of the same difference formula.
            let (a, b) = match i {
                0 => (0, 1.min(n - 1)),
                _ if i + 1 >= n => (n - 2, n - 1),
                _ => (i - 1, i + 1),
            };
            let d = q(b) * q(a).inverse();
            out[1 + j] = d.scaled_axis() / ((b - a).max(1) as f64 * dt);
        }
    }
}
