//! Which frames of a clip are usable locomotion, found from the skeleton's own geometry when no
//! manifest says so: the frame classifier the database builder uses without a manifest.
//!
//! Everything is in the project's world frame (z up, metres, radians), i.e. after the BVH
//! centimetre and Y-up -> z-up conversion of `skeleton.rs`; the floor is the plane z = 0 (the BVH
//! floor y = 0 of the MANN clips and of `data/`).
//!
//! **Per frame** ([`Posture`]): the heights of the hip-joint midpoint (`LeftUpLeg`, `RightUpLeg`)
//! and the shoulder-joint midpoint (`LeftArm`, `RightArm`) above the floor, the pitch of the spine
//! line between them, the roll of the girdle lines (right -> left joint), each foot's height and its
//! horizontal distance from its own girdle joint (hind feet from their hip joint, fore feet from
//! their shoulder joint).
//!
//! **What is measured, not assumed** ([`Geometry`]): each leg's length `L` is the sum of its bone
//! offsets from the girdle joint down to the foot's End Site (MANN: hind 0.448 m, fore 0.402 m);
//! the standing heights `H_hip`, `H_shoulder` and the spine length `B` are medians over the clip
//! set's standing frames (all four feet on the ground, both girdles above half their leg length;
//! MANN: 0.388, 0.350 and 0.474 m).
//!
//! **The rules** ([`Thresholds::from_geometry`] derives each bound; the doc comment of each field
//! says why). A frame is dropped for the first reason that applies, in the order of
//! [`DropReason::ALL`]:
//! lying (trunk under half its standing height), sitting (hips below walking height, trunk pitched
//! up beyond what two legs in their walking range allow), rearing (pitched up with the hips at
//! walking height, or both fore feet off the ground for longer than a flight), off the ground (all
//! four feet high for longer than a flight: a jump or a raised surface), tilted (pitched down or
//! rolled beyond the bounds), crouched (a girdle below walking height) and a foot astray (a foot
//! further from its girdle joint than a leg can reach at walking height).
//!
//! **Frames to ranges** ([`classify`]): a take-off and a landing belong to their jump, so the
//! frames within one flight time of an off-ground or rearing run are dropped with it; dropped
//! runs of at most [`BRIDGE_SECONDS`] between usable frames are kept (marker jitter, a stumble),
//! so that a single bad frame does not split a walk; usable runs shorter than `min_run` frames
//! (the database builder needs [`super::features::FEATURE_LOOKAHEAD`] + 2 for one feature row) are
//! dropped as too short.

use super::bvh::Bvh;
use super::skeleton::{FkScratch, Skeleton};
use crate::robot::NUM_LEGS;
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

/// Standard gravity (m/s²), for the ballistic flight time.
const GRAVITY: f64 = 9.81;

/// The largest angle from the vertical a leg sweeps to in locomotion (rad): 40°. Dogs' limbs
/// sweep about ±30° about the vertical in a walk and trot and up to about ±40° in a gallop, where
/// the reach is longest. A straight leg swept this far holds its girdle at `cos 40° = 0.77` of its
/// standing height: the lowest walking height.
pub const LEG_SWEEP_MAX: f64 = 40.0 * std::f64::consts::PI / 180.0;

/// Fraction of the standing trunk height below which the trunk rests on the ground (lying): one
/// half. A leg folded to half its standing height has its knee or elbow bent past a right angle,
/// which no gait's stance does; a dog in sternal or lateral recumbency has its trunk centre at
/// about half its trunk depth (0.1-0.15 m), well under half its standing height (0.37 m).
pub const LYING_HEIGHT_FRACTION: f64 = 0.5;

/// Fraction of the shorter leg length a foot must rise above the floor to count as off the
/// ground for the jump and rearing rules: a quarter. The highest swing in a walk or trot lifts a
/// foot by about 0.15 leg lengths (MANN: 5.5-8 cm); a quarter is above any swing and below any
/// jump or step onto a raised surface.
pub const CLEARANCE_LEG_FRACTION: f64 = 0.25;

/// The longest run of dropped frames that is kept between usable frames (s): 0.1 s. Longer than
/// the 2-5-frame marker jitters in the MANN clips, shorter than any real posture change (sitting
/// down, lying down or rearing take about a second).
pub const BRIDGE_SECONDS: f64 = 0.1;

/// Why a frame is not usable locomotion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DropReason {
    Lying,
    Sitting,
    Rearing,
    OffGround,
    Tilted,
    Crouched,
    FootAstray,
    /// Usable frames in a run shorter than the minimum.
    ShortRun,
}

impl DropReason {
    /// Every reason, in the order the rules are tried.
    pub const ALL: [DropReason; 8] = [
        DropReason::Lying,
        DropReason::Sitting,
        DropReason::Rearing,
        DropReason::OffGround,
        DropReason::Tilted,
        DropReason::Crouched,
        DropReason::FootAstray,
        DropReason::ShortRun,
    ];

    pub fn name(self) -> &'static str {
        match self {
            DropReason::Lying => "lying",
            DropReason::Sitting => "sitting",
            DropReason::Rearing => "rearing",
            DropReason::OffGround => "off_ground",
            DropReason::Tilted => "tilted",
            DropReason::Crouched => "crouched",
            DropReason::FootAstray => "foot_astray",
            DropReason::ShortRun => "short_run",
        }
    }

    /// Position in [`Self::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The posture measures of one frame (world z-up, m, rad; floor z = 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Posture {
    /// Height of the hip-joint midpoint.
    pub hip_height: f64,
    /// Height of the shoulder-joint midpoint.
    pub shoulder_height: f64,
    /// Distance from the hip-joint midpoint to the shoulder-joint midpoint.
    pub spine_length: f64,
    /// Elevation of the spine line hip midpoint -> shoulder midpoint; positive: shoulders higher.
    pub pitch: f64,
    /// Elevation of the mean girdle line right joint -> left joint; positive: left side higher.
    pub roll: f64,
    /// Foot (End Site) heights, FR, FL, RR, RL.
    pub foot_height: [f64; NUM_LEGS],
    /// Horizontal distance of each foot from its girdle joint (fore: shoulder, hind: hip).
    pub foot_reach: [f64; NUM_LEGS],
}

/// Elevation angle of a vector above the horizontal plane (rad, in [-π/2, π/2]).
fn elevation(v: &Vector3<f64>) -> f64 {
    v.z.atan2(v.x.hypot(v.y))
}

/// Joint index of each leg's girdle joint (FR, FL: shoulder joints; RR, RL: hip joints); the
/// skeleton's key joints are ordered (right, left).
fn girdle_joints(skeleton: &Skeleton) -> [usize; NUM_LEGS] {
    let k = &skeleton.key;
    [k.shoulders[0], k.shoulders[1], k.hips[0], k.hips[1]]
}

impl Posture {
    /// The posture from global joint positions and the feet (End Sites) of one pose, as computed
    /// by [`Skeleton::forward_kinematics`] and [`Skeleton::key_points`].
    pub fn from_joints(
        skeleton: &Skeleton,
        positions: &[Vector3<f64>],
        feet: &[Vector3<f64>; NUM_LEGS],
    ) -> Posture {
        let k = &skeleton.key;
        let (hr, hl) = (positions[k.hips[0]], positions[k.hips[1]]);
        let (sr, sl) = (positions[k.shoulders[0]], positions[k.shoulders[1]]);
        let hip_mid = 0.5 * (hr + hl);
        let shoulder_mid = 0.5 * (sr + sl);
        let spine = shoulder_mid - hip_mid;
        let lateral = 0.5 * ((hl - hr) + (sl - sr));
        let girdle = girdle_joints(skeleton);
        let mut p = Posture {
            hip_height: hip_mid.z,
            shoulder_height: shoulder_mid.z,
            spine_length: spine.norm(),
            pitch: elevation(&spine),
            roll: elevation(&lateral),
            ..Default::default()
        };
        for leg in 0..NUM_LEGS {
            let d = feet[leg] - positions[girdle[leg]];
            p.foot_height[leg] = feet[leg].z;
            p.foot_reach[leg] = d.x.hypot(d.y);
        }
        p
    }

    /// Whether every measure is a finite number.
    pub fn is_finite(&self) -> bool {
        [
            self.hip_height,
            self.shoulder_height,
            self.spine_length,
            self.pitch,
            self.roll,
        ]
        .iter()
        .chain(&self.foot_height)
        .chain(&self.foot_reach)
        .all(|x| x.is_finite())
    }

    /// Mean height of the two girdles: the trunk centre's height.
    pub fn trunk_height(&self) -> f64 {
        0.5 * (self.hip_height + self.shoulder_height)
    }
}

/// The skeleton's leg lengths (from its bone offsets) and its standing posture (measured).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Geometry {
    /// Each leg's length from its girdle joint to its foot's End Site along the bones (m), FR,
    /// FL, RR, RL: the foot's farthest possible distance from the girdle joint.
    pub leg_length: [f64; NUM_LEGS],
    /// Median hip-joint midpoint height of the standing frames (m).
    pub standing_hip_height: f64,
    /// Median shoulder-joint midpoint height of the standing frames (m).
    pub standing_shoulder_height: f64,
    /// Median spine length of the standing frames (m).
    pub spine_length: f64,
    /// Number of standing frames measured.
    pub standing_frames: usize,
}

/// Each leg's length along its bones, girdle joint to foot End Site (m), FR, FL, RR, RL. Err
/// names the leg whose foot joint does not hang below its girdle joint.
pub fn leg_lengths(skeleton: &Skeleton) -> Result<[f64; NUM_LEGS], String> {
    let girdle = girdle_joints(skeleton);
    let mut out = [0.0; NUM_LEGS];
    for leg in 0..NUM_LEGS {
        let foot = skeleton.key.feet[leg];
        let mut length = skeleton.joints[foot].end_site.map_or(0.0, |s| s.norm());
        let mut j = foot;
        while j != girdle[leg] {
            length += skeleton.joints[j].offset.norm();
            j = skeleton.joints[j].parent.ok_or_else(|| {
                format!(
                    "foot joint '{}' is not below its girdle joint '{}'",
                    skeleton.joints[foot].name, skeleton.joints[girdle[leg]].name
                )
            })?;
        }
        out[leg] = length;
    }
    Ok(out)
}

/// The posture of every frame of a clip (forward kinematics of each motion row).
pub fn clip_postures(skeleton: &Skeleton, bvh: &Bvh) -> Vec<Posture> {
    let nj = skeleton.num_joints();
    let mut fk = FkScratch::new(nj);
    let mut rotations = vec![UnitQuaternion::identity(); nj];
    let mut root = Vector3::zeros();
    (0..bvh.num_frames)
        .map(|f| {
            skeleton.pose_from_row(bvh.frame(f), &mut root, &mut rotations);
            let k = fk.key_points(skeleton, &root, &rotations);
            Posture::from_joints(skeleton, &fk.positions, &k.feet)
        })
        .collect()
}

/// Median of a list (NaN if empty).
fn median(x: &mut [f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let mid = x.len() / 2;
    *x.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The height a foot must exceed to be off the ground (m): a quarter of the shorter leg.
fn clearance(leg_length: &[f64; NUM_LEGS]) -> f64 {
    CLEARANCE_LEG_FRACTION * leg_length.iter().copied().fold(f64::INFINITY, f64::min)
}

impl Geometry {
    /// Measure the standing posture over every frame of every clip (`clips`, one slice of
    /// postures per clip). A standing frame has all four feet on the ground (below the
    /// clearance) and both girdles above half their leg length, which excludes lying and
    /// sitting but not the crouches and strides of locomotion, whose medians are the standing
    /// heights to within a centimetre. None if no frame stands.
    pub fn measure(leg_length: [f64; NUM_LEGS], clips: &[&[Posture]]) -> Option<Geometry> {
        let c = clearance(&leg_length);
        let (mut hips, mut shoulders, mut spines) = (Vec::new(), Vec::new(), Vec::new());
        for p in clips.iter().flat_map(|c| c.iter()) {
            let on_ground = p.foot_height.iter().all(|&h| h < c);
            let upright = p.hip_height > 0.5 * leg_length[2].min(leg_length[3])
                && p.shoulder_height > 0.5 * leg_length[0].min(leg_length[1]);
            if on_ground && upright {
                hips.push(p.hip_height);
                shoulders.push(p.shoulder_height);
                spines.push(p.spine_length);
            }
        }
        if hips.is_empty() {
            return None;
        }
        Some(Geometry {
            leg_length,
            standing_hip_height: median(&mut hips),
            standing_shoulder_height: median(&mut shoulders),
            spine_length: median(&mut spines),
            standing_frames: hips.len(),
        })
    }
}

/// The classifier's bounds, each derived from the [`Geometry`] by [`Thresholds::from_geometry`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thresholds {
    /// Lowest hip-midpoint height of locomotion (m): `cos(LEG_SWEEP_MAX)·H_hip`, the height of a
    /// straight leg swept to the largest locomotion angle.
    pub walking_hip_height: f64,
    /// Lowest shoulder-midpoint height of locomotion (m): `cos(LEG_SWEEP_MAX)·H_shoulder`.
    pub walking_shoulder_height: f64,
    /// Trunk height below which the dog lies (m): `LYING_HEIGHT_FRACTION·(H_hip + H_shoulder)/2`.
    pub lying_trunk_height: f64,
    /// Steepest spine pitch up (rad): both girdles in their walking range, the shoulders at
    /// most a straight fore leg high and the hips at least at walking height:
    /// `asin((L_fore − walking_hip_height)/B)`.
    pub pitch_up_max: f64,
    /// Steepest spine pitch down (rad): `asin((L_hind − walking_shoulder_height)/B)`.
    pub pitch_down_max: f64,
    /// Largest girdle roll (rad): 45°, half way from upright to lying on the side. The legs give
    /// no tighter bound for a trunk as narrow as a dog's: its hip joints are about 0.1 m apart, so
    /// a difference of a few centimetres between the left and right legs, which any stride
    /// makes, rolls the girdle line by tens of degrees.
    pub roll_max: f64,
    /// Farthest horizontal distance of each foot from its girdle joint (m), FR, FL, RR, RL: the
    /// reach of a straight leg from its girdle at the lowest walking height `h`,
    /// `sqrt(L² − h²)` (fore legs from `walking_shoulder_height`, hind legs from
    /// `walking_hip_height`). A foot beyond it is not under the trunk: stretched out (lying on the
    /// side), planted ahead (sitting up) or up on something (rearing).
    pub foot_reach_max: [f64; NUM_LEGS],
    /// Height above which a foot is off the ground (m): `CLEARANCE_LEG_FRACTION·min L`.
    pub ground_clearance: f64,
    /// Longest run (frames) of all four feet, or both fore feet, above the clearance that is
    /// still locomotion: the ballistic time for the trunk to rise and fall by the clearance,
    /// `2·sqrt(2·clearance/g)`. A trot's or gallop's flight lifts the trunk by a few centimetres
    /// and lasts about 0.1 s; a flight long enough to clear the ground by a quarter leg is a jump.
    /// Also the margin dropped on either side of such a run (take-off and landing).
    pub flight_frames: usize,
    /// Longest dropped run kept between usable frames: `BRIDGE_SECONDS` in frames.
    pub bridge_frames: usize,
    /// Shortest usable run (frames).
    pub min_run_frames: usize,
}

impl Thresholds {
    /// The bounds of a skeleton's geometry at `frame_time` seconds per frame; usable runs must
    /// have at least `min_run_frames` frames.
    pub fn from_geometry(g: &Geometry, frame_time: f64, min_run_frames: usize) -> Thresholds {
        let cos_sweep = LEG_SWEEP_MAX.cos();
        let walking_hip_height = cos_sweep * g.standing_hip_height;
        let walking_shoulder_height = cos_sweep * g.standing_shoulder_height;
        let fore = g.leg_length[0].max(g.leg_length[1]);
        let hind = g.leg_length[2].max(g.leg_length[3]);
        let pitch_bound = |rise: f64| (rise / g.spine_length).clamp(-1.0, 1.0).asin();
        let ground_clearance = clearance(&g.leg_length);
        let flight_s = 2.0 * (2.0 * ground_clearance / GRAVITY).sqrt();
        Thresholds {
            walking_hip_height,
            walking_shoulder_height,
            lying_trunk_height: LYING_HEIGHT_FRACTION
                * 0.5
                * (g.standing_hip_height + g.standing_shoulder_height),
            pitch_up_max: pitch_bound(fore - walking_hip_height),
            pitch_down_max: pitch_bound(hind - walking_shoulder_height),
            roll_max: std::f64::consts::FRAC_PI_4,
            foot_reach_max: [0, 1, 2, 3].map(|leg| {
                let h = if leg < 2 {
                    walking_shoulder_height
                } else {
                    walking_hip_height
                };
                (g.leg_length[leg].powi(2) - h * h).max(0.0).sqrt()
            }),
            ground_clearance,
            flight_frames: (flight_s / frame_time).round() as usize,
            bridge_frames: (BRIDGE_SECONDS / frame_time).round() as usize,
            min_run_frames,
        }
    }

    /// The reason a single frame is not usable, from its posture alone (the rules that need no
    /// neighbouring frames), or None. A posture with a non-finite measure (which the finite
    /// values of a BVH file cannot give) has no orientation to trust and counts as tilted.
    pub fn frame_reason(&self, p: &Posture) -> Option<DropReason> {
        if !p.is_finite() {
            return Some(DropReason::Tilted);
        }
        let hips_low = p.hip_height < self.walking_hip_height;
        let shoulders_low = p.shoulder_height < self.walking_shoulder_height;
        let pitched_up = p.pitch > self.pitch_up_max;
        if p.trunk_height() < self.lying_trunk_height {
            Some(DropReason::Lying)
        } else if pitched_up && hips_low {
            Some(DropReason::Sitting)
        } else if pitched_up {
            Some(DropReason::Rearing)
        } else if p.pitch < -self.pitch_down_max || p.roll.abs() > self.roll_max {
            Some(DropReason::Tilted)
        } else if hips_low || shoulders_low {
            Some(DropReason::Crouched)
        } else if (0..NUM_LEGS).any(|leg| p.foot_reach[leg] > self.foot_reach_max[leg]) {
            Some(DropReason::FootAstray)
        } else {
            None
        }
    }
}

/// The classifier's verdict on one clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Classification {
    /// Per frame: None if usable, else why not.
    pub reasons: Vec<Option<DropReason>>,
    /// Dropped frames kept because their run was at most `bridge_frames` long.
    pub bridged: usize,
    /// Usable frame ranges (start, end exclusive).
    pub ranges: Vec<(u32, u32)>,
}

impl Classification {
    pub fn kept(&self) -> usize {
        self.reasons.iter().filter(|r| r.is_none()).count()
    }
    /// Dropped frames per reason, in the order of [`DropReason::ALL`].
    pub fn dropped(&self) -> [usize; DropReason::ALL.len()] {
        let mut n = [0; DropReason::ALL.len()];
        for r in self.reasons.iter().flatten() {
            n[r.index()] += 1;
        }
        n
    }
}

/// Maximal runs `(start, end)` of indices where `pred` holds.
fn runs(n: usize, pred: impl Fn(usize) -> bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        if pred(i) {
            let s = i;
            while i < n && pred(i) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Classify the frames of one clip.
pub fn classify(postures: &[Posture], th: &Thresholds) -> Classification {
    let n = postures.len();
    let mut reasons: Vec<Option<DropReason>> =
        postures.iter().map(|p| th.frame_reason(p)).collect();
    // Sustained rules: all four feet, or both fore feet (with a hind foot down), above the
    // clearance for longer than a flight; the run and a flight time on either side go.
    let high = |p: &Posture, leg: usize| p.foot_height[leg] >= th.ground_clearance;
    let airborne = |i: usize| (0..NUM_LEGS).all(|leg| high(&postures[i], leg));
    let fore_up = |i: usize| high(&postures[i], 0) && high(&postures[i], 1) && !airborne(i);
    for (pred, reason) in [
        (&airborne as &dyn Fn(usize) -> bool, DropReason::OffGround),
        (&fore_up, DropReason::Rearing),
    ] {
        for (s, e) in runs(n, pred) {
            if e - s > th.flight_frames {
                let (a, b) = (
                    s.saturating_sub(th.flight_frames),
                    (e + th.flight_frames).min(n),
                );
                for r in &mut reasons[a..b] {
                    r.get_or_insert(reason);
                }
                for r in &mut reasons[s..e] {
                    *r = Some(reason);
                }
            }
        }
    }
    // Hysteresis: short dropped runs between usable frames are kept.
    let mut bridged = 0;
    for (s, e) in runs(n, |i| reasons[i].is_some()) {
        if s > 0 && e < n && e - s <= th.bridge_frames {
            reasons[s..e].iter_mut().for_each(|r| *r = None);
            bridged += e - s;
        }
    }
    let mut ranges = Vec::new();
    for (s, e) in runs(n, |i| reasons[i].is_none()) {
        if e - s < th.min_run_frames {
            reasons[s..e]
                .iter_mut()
                .for_each(|r| *r = Some(DropReason::ShortRun));
        } else {
            ranges.push((s as u32, e as u32));
        }
    }
    Classification {
        reasons,
        bridged,
        ranges,
    }
}
