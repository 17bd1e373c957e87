//! The motion database: the animation frames Y (root position, joint rotations, character frame
//! per frame) and the matching database Z (one raw 43-D feature per frame that has 60 frames of
//! future in its range), built from a directory of BVH clips and an optional manifest, and saved
//! to / loaded from a compact little-endian binary file.
//!
//! **Mirroring.** With [`DatabaseOptions::mirror`] every range is also added mirrored left/right
//! (reflection y -> -y of the world, `Left*` and `Right*` joints swapped), as Holden's database
//! builder does: it doubles the scarce fast data and balances the data's slight right-turn bias.
//! The skeleton must be left/right symmetric (offsets within 1 cm), else the build fails.
//!
//! **Clip selection.** Without a manifest every `*.bvh` of the directory is used whole. With a
//! manifest (the format of `../shared/mocap/manifest.csv`: a CSV with at least the columns `clip`,
//! `category` and `usable_ranges`, ranges written `a-b;c-d`, 0-based, end exclusive) every row
//! must name a clip of the directory; the rows whose category is in
//! [`DatabaseOptions::categories`] contribute their usable ranges; clips not named are ignored.
//!
//! **Binary format, version 1** (all little-endian):
//! ```text
//! magic "AGMMDB\0\0" | u32 version | f64 frame_time | u32 joints, frames, ranges, clips, rows, feature_dim
//! contact rule: f64 height, f64 speed, u8 swing_when | f64 reference_base_height
//! skeleton: u32 channels | u8 has_root_pos (+3×u32) | 3×f64 root_rest | per joint: str name,
//!           i32 parent, 3×f64 offset, u32 n (+n × (u32 channel index, u8 axis)), u8 has_site (+3×f64)
//! clips: str name each | ranges: 5×u32 (clip, source_start, start, end, mirrored) each
//! frames: 3×f32 root position each | 4×f32 (w,x,y,z) per joint per frame | 3×f32 (x, y, yaw) each
//! rows: u32 frame each | 43×f32 raw feature each | 43×f64 mean | 43×f64 std | magic "AGMMEND\0"
//! ```
//! (`str` = u32 byte length + UTF-8.) Loading checks the magic, the version, the feature size, the
//! counts against the file length, index bounds and finiteness, and names what is wrong.

use super::bvh::{read_bvh, Channel};
use super::features::{
    character_state, state_features, trajectory_features, CharacterFrame, ContactRule,
    FeatureGroup, SwingWhen, FEATURE_DIM, FEATURE_LOOKAHEAD, TRAJECTORY_FRAMES,
};
use super::finite_difference;
use super::skeleton::{FkScratch, KeyPoints, Skeleton, SkeletonJoint};
use super::MocapError;
use crate::robot::NUM_LEGS;
use nalgebra::{Quaternion, UnitQuaternion, Vector2, Vector3};
use std::path::{Path, PathBuf};

pub const MAGIC: &[u8; 8] = b"AGMMDB\0\0";
pub const END_MAGIC: &[u8; 8] = b"AGMMEND\0";
pub const FORMAT_VERSION: u32 = 1;

/// How a database is built.
#[derive(Debug, Clone, PartialEq)]
pub struct DatabaseOptions {
    /// Rule for the contact bits of the features (dog units).
    pub contact_rule: ContactRule,
    /// Manifest categories whose usable ranges are used.
    pub categories: Vec<String>,
    /// Also add every range mirrored left/right.
    pub mirror: bool,
}

impl Default for DatabaseOptions {
    /// The notes' recommended database: the `locomotion` and `mixed` clips, restricted to their
    /// usable ranges (no spins, jumps, platforms, lying or sitting).
    fn default() -> Self {
        DatabaseOptions {
            contact_rule: ContactRule::default(),
            categories: vec!["locomotion".into(), "mixed".into()],
            mirror: true,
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

/// What a build used.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BuildReport {
    pub clips_used: usize,
    pub clips_skipped: Vec<String>,
    pub frames: usize,
    pub feature_rows: usize,
}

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
    pub root_positions: Vec<[f32; 3]>,
    /// Local joint rotations (w, x, y, z), `num_joints` per frame; joint 0 is the root orientation.
    pub rotations: Vec<[f32; 4]>,
    /// Character frame per frame: (x, y, yaw).
    pub character: Vec<[f32; 3]>,
    /// Database frame of each feature row.
    pub feature_frames: Vec<u32>,
    /// Raw (unnormalized) features.
    pub features: Vec<[f32; FEATURE_DIM]>,
    pub feature_mean: [f64; FEATURE_DIM],
    pub feature_std: [f64; FEATURE_DIM],
    /// Median trunk-centre height over all frames (m): the dog's nominal base height.
    pub reference_base_height: f64,
}

/// A clip to read: its file, its ranges (None: the whole clip) and its manifest line.
type ClipPlan = (PathBuf, Option<Vec<(u32, u32)>>, usize);

struct ManifestRow {
    line: usize,
    clip: String,
    category: String,
    ranges: Vec<(u32, u32)>,
}

/// Split one CSV line into fields (double quotes, "" escapes).
fn csv_fields(line: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => out.push(std::mem::take(&mut field)),
            (_, c) => field.push(c),
        }
    }
    if quoted {
        return Err("unterminated quoted field".into());
    }
    out.push(field);
    Ok(out)
}

fn read_manifest(path: &Path) -> Result<Vec<ManifestRow>, MocapError> {
    let text = std::fs::read_to_string(path).map_err(|source| MocapError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let err = |line: usize, message: String| MocapError::Manifest {
        file: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate();
    let header = loop {
        match lines.next() {
            Some((_, l)) if l.trim().is_empty() => continue,
            Some((i, l)) => break (i + 1, csv_fields(l.trim_end()).map_err(|m| err(i + 1, m))?),
            None => return Err(err(1, "empty manifest: expected a CSV header line".into())),
        }
    };
    let col = |name: &str| {
        header
            .1
            .iter()
            .position(|h| h.trim() == name)
            .ok_or_else(|| {
                err(
                    header.0,
                    format!("expected a column named '{name}' in the header (columns clip, category, usable_ranges are needed)"),
                )
            })
    };
    let (c_clip, c_cat, c_ranges) = (col("clip")?, col("category")?, col("usable_ranges")?);
    let mut rows = Vec::new();
    for (i, l) in lines {
        let line = i + 1;
        if l.trim().is_empty() {
            continue;
        }
        let f = csv_fields(l.trim_end()).map_err(|m| err(line, m))?;
        let get = |c: usize| {
            f.get(c).map(|s| s.trim().to_string()).ok_or_else(|| {
                err(
                    line,
                    format!("expected at least {} fields, found {}", c + 1, f.len()),
                )
            })
        };
        let clip = get(c_clip)?;
        if clip.is_empty() {
            return Err(err(line, "empty clip name".into()));
        }
        let mut ranges = Vec::new();
        for part in get(c_ranges)?
            .split(';')
            .map(str::trim)
            .filter(|p| !p.is_empty())
        {
            let bad = || {
                err(
                    line,
                    format!("expected a frame range 'a-b' (0-based, end exclusive, a < b), found '{part}'"),
                )
            };
            let (a, b) = part.split_once('-').ok_or_else(bad)?;
            let a: u32 = a.trim().parse().map_err(|_| bad())?;
            let b: u32 = b.trim().parse().map_err(|_| bad())?;
            if a >= b {
                return Err(bad());
            }
            ranges.push((a, b));
        }
        rows.push(ManifestRow {
            line,
            clip,
            category: get(c_cat)?,
            ranges,
        });
    }
    Ok(rows)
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

impl MotionDatabase {
    /// Build from the clips of `dir`, using `manifest` (if given) to select clips and ranges.
    pub fn build(
        dir: &Path,
        manifest: Option<&Path>,
        options: &DatabaseOptions,
    ) -> Result<(MotionDatabase, BuildReport), MocapError> {
        let files = list_clips(dir)?;
        // (file, Some(ranges)) or (file, None) = whole clip.
        let mut plan: Vec<ClipPlan> = Vec::new();
        let mut report = BuildReport::default();
        match manifest {
            None => plan.extend(files.iter().map(|f| (f.clone(), None, 0))),
            Some(m) => {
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
                        plan.push((path, Some(r.ranges.clone()), r.line));
                    } else {
                        report.clips_skipped.push(r.clip.clone());
                    }
                }
                plan.sort_by(|a, b| a.0.cmp(&b.0));
            }
        }
        let mut db: Option<MotionDatabase> = None;
        let mut reference_file = PathBuf::new();
        let mut trunk_heights: Vec<f64> = Vec::new();
        let mut mirror_pairs: Option<Vec<usize>> = None;
        for (path, ranges, manifest_line) in &plan {
            let bvh = read_bvh(path)?;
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
            let ranges = match ranges {
                Some(r) => r.clone(),
                None => vec![(0, bvh.num_frames as u32)],
            };
            let clip = db.clip_names.len() as u32;
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut used = false;
            for (a, b) in ranges {
                if b as usize > bvh.num_frames {
                    return Err(MocapError::Manifest {
                        file: manifest.map(Path::to_path_buf).unwrap_or_default(),
                        line: *manifest_line,
                        message: format!(
                            "range {a}-{b} of '{name}' goes past its {} frames",
                            bvh.num_frames
                        ),
                    });
                }
                used |= db.add_range(&bvh, clip, a, b, None, &mut trunk_heights);
                if let Some(pairs) = &mirror_pairs {
                    db.add_range(&bvh, clip, a, b, Some(pairs), &mut trunk_heights);
                }
            }
            if used {
                db.clip_names.push(name);
                report.clips_used += 1;
            } else {
                report.clips_skipped.push(name);
            }
        }
        let mut db = match db {
            Some(d) if !d.features.is_empty() => d,
            _ => {
                return Err(MocapError::NoUsableFrames {
                    dir: dir.to_path_buf(),
                    message: format!(
                    "no selected range has the {} frames a feature needs (categories used: {:?})",
                    FEATURE_LOOKAHEAD + 2,
                    options.categories
                ),
                })
            }
        };
        db.finish_statistics(&mut trunk_heights);
        report.frames = db.num_frames();
        report.feature_rows = db.features.len();
        Ok((db, report))
    }

    fn empty(skeleton: Skeleton, frame_time: f64, options: &DatabaseOptions) -> Self {
        MotionDatabase {
            skeleton,
            frame_time,
            contact_rule: options.contact_rule,
            clip_names: Vec::new(),
            ranges: Vec::new(),
            root_positions: Vec::new(),
            rotations: Vec::new(),
            character: Vec::new(),
            feature_frames: Vec::new(),
            features: Vec::new(),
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
            self.root_positions.push(rp);
            let root64 = Vector3::new(rp[0] as f64, rp[1] as f64, rp[2] as f64);
            for q in rotations.iter_mut() {
                let r = round_quat(q);
                self.rotations.push(r);
                *q = quat_from(&r);
            }
            let k = fk.key_points(&self.skeleton, &root64, &rotations);
            trunk_heights.push(k.trunk_centre.z);
            self.character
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
            self.features.push(raw.map(|x| x as f32));
            self.feature_frames.push(start + k as u32);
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

    /// Save to the binary format (see the module documentation).
    pub fn save(&self, path: &Path) -> Result<(), MocapError> {
        std::fs::write(path, self.to_bytes()).map_err(|source| MocapError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Load a database written by [`Self::save`].
    pub fn load(path: &Path) -> Result<MotionDatabase, MocapError> {
        let bytes = std::fs::read(path).map_err(|source| MocapError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        let nj = self.num_joints();
        let mut w = Vec::with_capacity(
            128 + self.num_frames() * (24 + 16 * nj) + self.features.len() * (4 + 4 * FEATURE_DIM),
        );
        w.extend_from_slice(MAGIC);
        put_u32(&mut w, FORMAT_VERSION);
        put_f64(&mut w, self.frame_time);
        for n in [
            nj,
            self.num_frames(),
            self.ranges.len(),
            self.clip_names.len(),
            self.features.len(),
            FEATURE_DIM,
        ] {
            put_u32(&mut w, n as u32);
        }
        put_f64(&mut w, self.contact_rule.height);
        put_f64(&mut w, self.contact_rule.speed);
        w.push(match self.contact_rule.swing_when {
            SwingWhen::HighOrFast => 0,
            SwingWhen::HighAndFast => 1,
        });
        put_f64(&mut w, self.reference_base_height);
        let sk = &self.skeleton;
        put_u32(&mut w, sk.num_channels as u32);
        match sk.root_position_channels {
            Some(c) => {
                w.push(1);
                c.iter().for_each(|&i| put_u32(&mut w, i as u32));
            }
            None => w.push(0),
        }
        sk.root_rest_position
            .iter()
            .for_each(|&x| put_f64(&mut w, x));
        for j in &sk.joints {
            put_str(&mut w, &j.name);
            w.extend_from_slice(&j.parent.map_or(-1, |p| p as i32).to_le_bytes());
            j.offset.iter().for_each(|&x| put_f64(&mut w, x));
            put_u32(&mut w, j.rotation_channels.len() as u32);
            for &(i, c) in &j.rotation_channels {
                put_u32(&mut w, i as u32);
                w.push(c.axis() as u8);
            }
            match j.end_site {
                Some(s) => {
                    w.push(1);
                    s.iter().for_each(|&x| put_f64(&mut w, x));
                }
                None => w.push(0),
            }
        }
        self.clip_names.iter().for_each(|c| put_str(&mut w, c));
        for r in &self.ranges {
            for x in [r.clip, r.source_start, r.start, r.end, r.mirrored as u32] {
                put_u32(&mut w, x);
            }
        }
        let f32s = |w: &mut Vec<u8>, xs: &[f32]| {
            xs.iter()
                .for_each(|x| w.extend_from_slice(&x.to_le_bytes()))
        };
        self.root_positions.iter().for_each(|p| f32s(&mut w, p));
        self.rotations.iter().for_each(|q| f32s(&mut w, q));
        self.character.iter().for_each(|c| f32s(&mut w, c));
        self.feature_frames.iter().for_each(|&f| put_u32(&mut w, f));
        self.features.iter().for_each(|f| f32s(&mut w, f));
        self.feature_mean.iter().for_each(|&x| put_f64(&mut w, x));
        self.feature_std.iter().for_each(|&x| put_f64(&mut w, x));
        w.extend_from_slice(END_MAGIC);
        w
    }

    /// Parse the binary format; `file` names the source in errors.
    pub fn from_bytes(bytes: &[u8], file: &Path) -> Result<MotionDatabase, MocapError> {
        let mut r = Reader {
            bytes,
            pos: 0,
            file,
        };
        if bytes.len() < 8 || &bytes[..8] != MAGIC {
            return Err(r.err("wrong magic: expected a file written by MotionDatabase::save (starts with \"AGMMDB\")".into()));
        }
        r.pos = 8;
        let version = r.u32("format version")?;
        if version != FORMAT_VERSION {
            return Err(r.err(format!(
                "format version {version}, expected {FORMAT_VERSION}: rebuild the database from the BVH clips"
            )));
        }
        let frame_time = r.finite("frame time")?;
        let nj = r.u32("joint count")? as usize;
        let nf = r.u32("frame count")? as usize;
        let nr = r.u32("range count")? as usize;
        let nc = r.u32("clip count")? as usize;
        let nrows = r.u32("feature row count")? as usize;
        let dim = r.u32("feature dimension")? as usize;
        if dim != FEATURE_DIM {
            return Err(r.err(format!("feature dimension {dim}, expected {FEATURE_DIM}")));
        }
        if nj == 0 || nf == 0 || nr == 0 || nrows == 0 || frame_time <= 0.0 {
            return Err(r.err(format!("empty database (joints {nj}, frames {nf}, ranges {nr}, rows {nrows}) or bad frame time {frame_time}")));
        }
        // The frame and row sections alone must fit: reject absurd counts before allocating.
        let needed = nf * (12 + 16 * nj + 12) + nrows * (4 + 4 * FEATURE_DIM);
        if needed > bytes.len() {
            return Err(r.err(format!(
                "the counts need at least {needed} bytes, but the file has {} (truncated?)",
                bytes.len()
            )));
        }
        let contact_rule = ContactRule {
            height: r.finite("contact height")?,
            speed: r.finite("contact speed")?,
            swing_when: match r.u8("contact rule kind")? {
                0 => SwingWhen::HighOrFast,
                1 => SwingWhen::HighAndFast,
                k => return Err(r.err(format!("unknown contact rule kind {k}"))),
            },
        };
        let reference_base_height = r.finite("reference base height")?;
        let num_channels = r.u32("channel count")? as usize;
        let root_position_channels = match r.u8("root position flag")? {
            0 => None,
            1 => Some([
                r.index("root channel", num_channels)?,
                r.index("root channel", num_channels)?,
                r.index("root channel", num_channels)?,
            ]),
            k => return Err(r.err(format!("bad root position flag {k}"))),
        };
        let root_rest_position = r.vec3("root rest position")?;
        let mut joints = Vec::with_capacity(nj);
        for j in 0..nj {
            let name = r.string("joint name")?;
            let parent = i32::from_le_bytes(r.take::<4>("joint parent")?);
            let parent = match parent {
                -1 if j == 0 => None,
                p if p >= 0 && (p as usize) < j => Some(p as usize),
                p => return Err(r.err(format!("joint {j} has bad parent {p}"))),
            };
            let offset = r.vec3("joint offset")?;
            let n = r.u32("rotation channel count")? as usize;
            if n > 3 {
                return Err(r.err(format!("joint '{name}' has {n} rotation channels")));
            }
            let mut rotation_channels = Vec::with_capacity(n);
            for _ in 0..n {
                let i = r.index("rotation channel", num_channels)?;
                let c = match r.u8("rotation axis")? {
                    0 => Channel::Xrotation,
                    1 => Channel::Yrotation,
                    2 => Channel::Zrotation,
                    a => return Err(r.err(format!("bad rotation axis {a}"))),
                };
                rotation_channels.push((i, c));
            }
            let end_site = match r.u8("end site flag")? {
                0 => None,
                1 => Some(r.vec3("end site")?),
                k => return Err(r.err(format!("bad end site flag {k}"))),
            };
            joints.push(SkeletonJoint {
                name,
                parent,
                offset,
                rotation_channels,
                end_site,
            });
        }
        let skeleton = Skeleton::new(
            joints,
            root_position_channels,
            root_rest_position,
            num_channels,
            file,
        )?;
        let mut clip_names = Vec::with_capacity(nc);
        for _ in 0..nc {
            clip_names.push(r.string("clip name")?);
        }
        let mut ranges = Vec::with_capacity(nr);
        let mut expect_start = 0u32;
        for _ in 0..nr {
            let fr = FrameRange {
                clip: r.u32("range clip")?,
                source_start: r.u32("range source start")?,
                start: r.u32("range start")?,
                end: r.u32("range end")?,
                mirrored: match r.u32("range mirrored flag")? {
                    0 => false,
                    1 => true,
                    k => return Err(r.err(format!("bad mirrored flag {k}"))),
                },
            };
            if fr.clip as usize >= nc || fr.start != expect_start || fr.end <= fr.start {
                return Err(r.err(format!("bad frame range {fr:?}")));
            }
            expect_start = fr.end;
            ranges.push(fr);
        }
        if expect_start as usize != nf {
            return Err(r.err(format!("ranges cover {expect_start} frames, expected {nf}")));
        }
        let root_positions = r.f32_arrays::<3>(nf, "root positions")?;
        let rotations = r.f32_arrays::<4>(nf * nj, "rotations")?;
        if rotations.iter().any(|q| {
            let n2: f32 = q.iter().map(|x| x * x).sum();
            (n2 - 1.0).abs() > 1e-3
        }) {
            return Err(r.err("a stored rotation is not a unit quaternion".into()));
        }
        let character = r.f32_arrays::<3>(nf, "character frames")?;
        let mut feature_frames = Vec::with_capacity(nrows);
        for _ in 0..nrows {
            feature_frames.push(r.index("feature frame", nf)? as u32);
        }
        let features = r.f32_arrays::<FEATURE_DIM>(nrows, "features")?;
        let mut feature_mean = [0.0; FEATURE_DIM];
        let mut feature_std = [0.0; FEATURE_DIM];
        for m in feature_mean.iter_mut() {
            *m = r.finite("feature mean")?;
        }
        for s in feature_std.iter_mut() {
            *s = r.finite("feature std")?;
        }
        if r.take::<8>("end marker")? != *END_MAGIC {
            return Err(r.err("missing end marker (corrupt or truncated file)".into()));
        }
        if r.pos != bytes.len() {
            return Err(r.err(format!(
                "{} unexpected bytes after the end marker",
                bytes.len() - r.pos
            )));
        }
        Ok(MotionDatabase {
            skeleton,
            frame_time,
            contact_rule,
            clip_names,
            ranges,
            root_positions,
            rotations,
            character,
            feature_frames,
            features,
            feature_mean,
            feature_std,
            reference_base_height,
        })
    }
}

fn put_u32(w: &mut Vec<u8>, x: u32) {
    w.extend_from_slice(&x.to_le_bytes());
}
fn put_f64(w: &mut Vec<u8>, x: f64) {
    w.extend_from_slice(&x.to_le_bytes());
}
fn put_str(w: &mut Vec<u8>, s: &str) {
    put_u32(w, s.len() as u32);
    w.extend_from_slice(s.as_bytes());
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    file: &'a Path,
}

impl Reader<'_> {
    fn err(&self, message: String) -> MocapError {
        MocapError::Database {
            file: self.file.to_path_buf(),
            message: format!("at byte {}: {message}", self.pos),
        }
    }
    fn take<const N: usize>(&mut self, what: &str) -> Result<[u8; N], MocapError> {
        let end = self.pos + N;
        if end > self.bytes.len() {
            return Err(self.err(format!("file ends early: expected {what} (truncated?)")));
        }
        let mut b = [0u8; N];
        b.copy_from_slice(&self.bytes[self.pos..end]);
        self.pos = end;
        Ok(b)
    }
    fn u8(&mut self, what: &str) -> Result<u8, MocapError> {
        Ok(self.take::<1>(what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, MocapError> {
        Ok(u32::from_le_bytes(self.take(what)?))
    }
    fn index(&mut self, what: &str, bound: usize) -> Result<usize, MocapError> {
        let i = self.u32(what)? as usize;
        if i >= bound {
            return Err(self.err(format!("{what} {i} out of range (< {bound} expected)")));
        }
        Ok(i)
    }
    fn finite(&mut self, what: &str) -> Result<f64, MocapError> {
        let x = f64::from_le_bytes(self.take(what)?);
        if !x.is_finite() {
            return Err(self.err(format!("{what} is not finite")));
        }
        Ok(x)
    }
    fn vec3(&mut self, what: &str) -> Result<Vector3<f64>, MocapError> {
        Ok(Vector3::new(
            self.finite(what)?,
            self.finite(what)?,
            self.finite(what)?,
        ))
    }
    fn string(&mut self, what: &str) -> Result<String, MocapError> {
        let n = self.u32(what)? as usize;
        if n > 4096 || self.pos + n > self.bytes.len() {
            return Err(self.err(format!("bad {what} length {n}")));
        }
        let s = std::str::from_utf8(&self.bytes[self.pos..self.pos + n])
            .map_err(|_| self.err(format!("{what} is not UTF-8")))?
            .to_string();
        self.pos += n;
        Ok(s)
    }
    fn f32_arrays<const N: usize>(
        &mut self,
        count: usize,
        what: &str,
    ) -> Result<Vec<[f32; N]>, MocapError> {
        let len = count * N * 4;
        if self.pos + len > self.bytes.len() {
            return Err(self.err(format!(
                "file ends early: expected {count} {what} (truncated?)"
            )));
        }
        let mut out = Vec::with_capacity(count);
        for chunk in self.bytes[self.pos..self.pos + len].chunks_exact(N * 4) {
            let mut a = [0f32; N];
            for (x, b) in a.iter_mut().zip(chunk.chunks_exact(4)) {
                *x = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            }
            if a.iter().any(|x| !x.is_finite()) {
                return Err(self.err(format!("non-finite value in {what}")));
            }
            out.push(a);
        }
        self.pos += len;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes() {
        let f = csv_fields("a.bvh,1,\"x, y\",\"say \"\"hi\"\"\",").unwrap();
        assert_eq!(f, ["a.bvh", "1", "x, y", "say \"hi\"", ""]);
    }
}
