//! The motion-matching gait source (the paper's §IV): every N = 30 frames (0.5 s) the planner
//! searches the dog database for the frame whose feature best matches the query (the simulated
//! character's current state plus the commanded future trajectory), blends it in by
//! inertialization, and extracts the contact schedule, speed profile and base height for the
//! N_h = 60 frames starting t_shift = 0.5 s ahead.
//!
//! There are no gait names and no transition rules here: which footfall pattern comes out at
//! which speed is whatever the matched dog motion does.
//!
//! **Timing.** The first `update(t0, ·)` starts the character standing (the database frame that
//! best matches a still, all-stance query) and replans at t0; replan n happens at
//! t_n = t0 + n·N·dt and plans [t_n + t_shift, t_n + t_shift + N_h·dt). The plan it publishes is
//! the previous plan's frames for [t_n, t_n + t_shift) followed by the new N_h frames, so it
//! always covers at least N_h·dt + t_shift − N·dt = 1 s ahead of every later tick until the next
//! replan. The character's state at t_n + t_shift is therefore already known when the search
//! runs (it is the previous blended motion at that time).
//!
//! **Blended motion.** The planner keeps the inertialized character motion in a buffer of
//! `context + N_h + margin` frames: played frames before the plan start (for the filters and
//! the finite differences), the horizon, and a margin after it. At a transition the matched
//! clip is re-anchored (its character frame moved onto the current one: ground position and
//! heading), then the root position, the root orientation and every joint's local rotation are
//! inertialized from the current pose and velocity with Bollo's quintic over `blend_time`.
//!
//! **Allocation.** Everything is allocated in [`MotionMatching::new`]; `update` allocates nothing.

use super::extract::{ExtractionSettings, Extractor};
use super::inertialization::{RotationOffset, VectorOffset};
use super::matching::{Match, SearchIndex, SearchInput, SearchMethod};
use super::plan::{GaitPlan, GaitSource, PlanFrame, PLAN_CAPACITY, PLAN_RATE_HZ};
use super::support::{ensure_support, MIN_FLOWN_SWING_TIME, MIN_SUPPORT_FEET, MIN_SWING_TIME};
use super::transfer::GaitTransfer;
use crate::command::Command;
use crate::mocap::features::{
    character_state, command_trajectory, state_features, trajectory_features, CharacterFrame,
    CharacterState, ContactRule, FeatureGroup, FeatureScaling, FeatureWeights, Normalization,
    FEATURE_DIM,
};
use crate::mocap::skeleton::{FkScratch, KeyPoints};
use crate::mocap::MotionDatabase;
use crate::robot::config::RobotConfig;
use crate::robot::NUM_LEGS;
use crate::snapshot::{expect_same, snapshot_fields, Reader, Snapshot, SnapshotError};
use nalgebra::{UnitQuaternion, Vector3};
use std::sync::Arc;

/// Settings of the motion-matching planner, with the paper's values as defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionMatchingSettings {
    /// N: frames between searches. Paper: 30 (0.5 s at 60 Hz).
    pub search_interval: usize,
    /// N_h: frames planned per search. Paper: 60 (1 s).
    pub horizon: usize,
    /// t_shift in frames: how far ahead of the search time the new plan starts. Paper: 0.5 s = 30.
    /// Must not exceed `search_interval`.
    pub time_shift: usize,
    /// t1 of the quintic inertialization (s). 0.4 s as in the authors' demo code.
    pub blend_time: f64,
    /// Search method; both give the same match.
    pub search: SearchMethod,
    pub normalization: Normalization,
    pub weights: FeatureWeights,
    /// Frames around the "keep playing" frame that are not searched (Holden: 20).
    pub ignore_surrounding: usize,
    /// Contact rule of the extracted footfalls (dog units). The query's contact bits use the
    /// database's rule, so they compare like with like.
    pub contact_rule: ContactRule,
    /// Debouncing: shortest stance or swing run (frames). 3 as in the notes.
    pub min_run: usize,
    /// Gaussian σ (frames) on forward and sideways speed and on height. 7 frames (0.12 s):
    /// the paper's "width 7" read as σ; keeps the stride-frequency surge partly (2 Hz ripple × 0.34).
    pub speed_sigma: f64,
    /// Median window (frames) on the yaw rate: the paper's width 5.
    pub turn_median: usize,
    /// Gaussian σ (frames) on the yaw rate after the median: 7 frames, as for the speeds.
    pub turn_sigma: f64,
    /// Fewest feet on the ground in the published plan, the shortest swing (s) that may be
    /// ended early to get there, and the shortest swing (s) flown at all (see `support.rs`).
    /// 0 feet and 0 s publish the dog's footfalls as they are.
    pub min_support_feet: usize,
    pub min_swing_time: f64,
    pub min_flown_swing_time: f64,
}

impl Default for MotionMatchingSettings {
    fn default() -> Self {
        MotionMatchingSettings {
            search_interval: 30,
            horizon: 60,
            time_shift: 30,
            blend_time: 0.4,
            search: SearchMethod::BoundingBoxes,
            normalization: Normalization::GroupWise,
            weights: FeatureWeights::default(),
            ignore_surrounding: 20,
            contact_rule: ContactRule::default(),
            min_run: 3,
            speed_sigma: 7.0,
            turn_median: 5,
            turn_sigma: 7.0,
            min_support_feet: MIN_SUPPORT_FEET,
            min_swing_time: MIN_SWING_TIME,
            min_flown_swing_time: MIN_FLOWN_SWING_TIME,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum MotionMatchingError {
    #[error("motion-matching setting {name} = {value} rejected: {reason}")]
    Setting {
        name: &'static str,
        value: String,
        reason: String,
    },
    #[error("motion database unusable for planning: {0}")]
    Database(String),
}

impl MotionMatchingSettings {
    /// `min_swing_time` in plan frames (rounded up).
    pub fn min_swing_frames(&self) -> usize {
        (self.min_swing_time * PLAN_RATE_HZ - 1e-9).ceil() as usize
    }
    /// `min_flown_swing_time` in plan frames (rounded up).
    pub fn min_flown_swing_frames(&self) -> usize {
        (self.min_flown_swing_time * PLAN_RATE_HZ - 1e-9).ceil() as usize
    }

    pub fn validate(&self) -> Result<(), MotionMatchingError> {
        let bad = |name: &'static str, value: String, reason: &str| {
            Err(MotionMatchingError::Setting {
                name,
                value,
                reason: reason.to_string(),
            })
        };
        if !(1..=600).contains(&self.search_interval) {
            return bad(
                "search_interval",
                self.search_interval.to_string(),
                "expected 1..=600 frames",
            );
        }
        if self.horizon < self.search_interval {
            return bad(
                "horizon",
                self.horizon.to_string(),
                "must be at least search_interval (the next search starts inside this plan)",
            );
        }
        if self.time_shift > self.search_interval {
            return bad(
                "time_shift",
                self.time_shift.to_string(),
                "must not exceed search_interval (the plan would have a gap)",
            );
        }
        if self.time_shift + self.horizon > PLAN_CAPACITY {
            return bad(
                "horizon",
                self.horizon.to_string(),
                "time_shift + horizon exceeds the plan capacity (120 frames)",
            );
        }
        if !(self.blend_time > 0.0 && self.blend_time <= 2.0) {
            return bad(
                "blend_time",
                self.blend_time.to_string(),
                "expected (0, 2] s",
            );
        }
        let w = &self.weights;
        for (name, v) in [
            ("weights.trajectory_position", w.trajectory_position),
            ("weights.trajectory_direction", w.trajectory_direction),
            ("weights.feet_position", w.feet_position),
            ("weights.feet_velocity", w.feet_velocity),
            ("weights.base_velocity", w.base_velocity),
            ("weights.contacts", w.contacts),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v.to_string(), "expected a finite weight >= 0");
            }
        }
        if self.ignore_surrounding > 600 {
            return bad(
                "ignore_surrounding",
                self.ignore_surrounding.to_string(),
                "expected <= 600 frames",
            );
        }
        let c = &self.contact_rule;
        if !(c.height > 0.0 && c.height.is_finite() && c.speed > 0.0 && c.speed.is_finite()) {
            return bad(
                "contact_rule",
                format!("{c:?}"),
                "thresholds must be positive and finite",
            );
        }
        if !(1..=30).contains(&self.min_run) {
            return bad(
                "min_run",
                self.min_run.to_string(),
                "expected 1..=30 frames",
            );
        }
        if self.min_support_feet > NUM_LEGS {
            return bad(
                "min_support_feet",
                self.min_support_feet.to_string(),
                "expected 0..=4 feet",
            );
        }
        for (name, v) in [
            ("min_swing_time", self.min_swing_time),
            ("min_flown_swing_time", self.min_flown_swing_time),
        ] {
            if !(0.0..=2.0).contains(&v) {
                return bad(name, v.to_string(), "expected [0, 2] s");
            }
        }
        if !(self.speed_sigma >= 0.0 && self.speed_sigma <= 30.0) {
            return bad(
                "speed_sigma",
                self.speed_sigma.to_string(),
                "expected [0, 30] frames",
            );
        }
        if !(self.turn_sigma >= 0.0 && self.turn_sigma <= 30.0) {
            return bad(
                "turn_sigma",
                self.turn_sigma.to_string(),
                "expected [0, 30] frames",
            );
        }
        if self.turn_median.is_multiple_of(2) || self.turn_median > 31 {
            return bad(
                "turn_median",
                self.turn_median.to_string(),
                "expected an odd window of 1..=31 frames",
            );
        }
        Ok(())
    }

    fn extraction(&self) -> ExtractionSettings {
        ExtractionSettings {
            contact_rule: self.contact_rule,
            min_run: self.min_run,
            speed_sigma: self.speed_sigma,
            turn_median: self.turn_median,
            turn_sigma: self.turn_sigma,
        }
    }
}

/// What the last search did (diagnostics).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MatchInfo {
    /// Search time t_n (s); the matched motion plays from t_n + t_shift.
    pub time: f64,
    /// Matched database frame and its clip (index into `MotionDatabase::clip_names`).
    pub frame: usize,
    pub clip: usize,
    pub cost: f32,
    /// False when the search kept playing the current clip.
    pub transition: bool,
    /// The query's dog-unit command: forward, sideways (m/s), yaw rate (rad/s).
    pub dog_command: [f64; 3],
}

snapshot_fields!(MatchInfo {
    time,
    frame,
    clip,
    cost,
    transition,
    dog_command,
});

/// The inertialized character motion over one planning buffer.
#[derive(Debug, Clone)]
struct Blended {
    root: Vec<Vector3<f64>>,
    rotations: Vec<UnitQuaternion<f64>>,
    keys: Vec<KeyPoints>,
}

snapshot_fields!(Blended {
    root,
    rotations,
    keys,
});

impl Blended {
    fn new(len: usize, joints: usize) -> Self {
        Blended {
            root: vec![Vector3::zeros(); len],
            rotations: vec![UnitQuaternion::identity(); len * joints],
            keys: vec![KeyPoints::default(); len],
        }
    }
}

/// The gait source.
#[derive(Debug, Clone)]
pub struct MotionMatching {
    db: Arc<MotionDatabase>,
    index: SearchIndex,
    settings: MotionMatchingSettings,
    transfer: GaitTransfer,
    extractor: Extractor,
    dt: f64,
    /// Played frames kept before the plan start in each buffer.
    context: usize,
    /// Buffer length: context + horizon + margin.
    len: usize,
    buffers: [Blended; 2],
    current: usize,
    fk: FkScratch,
    target_rotations: Vec<UnitQuaternion<f64>>,
    rotation_offsets: Vec<RotationOffset>,
    segment: [PlanFrame; PLAN_CAPACITY],
    new_segment: [PlanFrame; PLAN_CAPACITY],
    plan: GaitPlan,
    initial_frame: usize,
    /// Database frame at index `context` of the current buffer.
    playing: usize,
    started: bool,
    t0: f64,
    last_time: f64,
    replans: usize,
    raw_query: [f64; FEATURE_DIM],
    /// The last search's query and "keep playing" candidate.
    search_input: SearchInput,
    last_match: Option<MatchInfo>,
}

/// Re-anchoring of a database clip: the planar rigid motion that puts the clip's character
/// frame `from` onto `to` (heights unchanged).
#[derive(Debug, Clone, Copy)]
struct Anchor {
    from: CharacterFrame,
    to: CharacterFrame,
    yaw: UnitQuaternion<f64>,
    sin: f64,
    cos: f64,
}

impl Anchor {
    fn new(from: CharacterFrame, to: CharacterFrame) -> Self {
        let a = to.yaw - from.yaw;
        Anchor {
            from,
            to,
            yaw: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a),
            sin: a.sin(),
            cos: a.cos(),
        }
    }
    fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let (dx, dy) = (p.x - self.from.origin.x, p.y - self.from.origin.y);
        Vector3::new(
            self.to.origin.x + self.cos * dx - self.sin * dy,
            self.to.origin.y + self.sin * dx + self.cos * dy,
            p.z,
        )
    }
}

impl MotionMatching {
    /// A planner over `db` for the robot `robot`. Builds the search index (normalization and
    /// weights from `settings`) and every buffer.
    pub fn new(
        db: Arc<MotionDatabase>,
        robot: &RobotConfig,
        settings: MotionMatchingSettings,
    ) -> Result<Self, MotionMatchingError> {
        settings.validate()?;
        if (db.frame_time * PLAN_RATE_HZ - 1.0).abs() > 1e-3 {
            return Err(MotionMatchingError::Database(format!(
                "frame time {} s; the planner needs {} Hz motion",
                db.frame_time, PLAN_RATE_HZ
            )));
        }
        if db.reference_base_height.is_nan() || db.reference_base_height <= 0.05 {
            return Err(MotionMatchingError::Database(format!(
                "reference trunk height {} m is not plausible",
                db.reference_base_height
            )));
        }
        let stance_half_width = db.stance_half_width();
        if !(stance_half_width.is_finite() && stance_half_width < db.reference_base_height) {
            return Err(MotionMatchingError::Database(format!(
                "half stance width {stance_half_width} m is not plausible"
            )));
        }
        let margin = Extractor::margin(&settings.extraction());
        let context = margin.max(2);
        let len = context + settings.horizon + margin;
        let scaling = FeatureScaling::new(
            &db.feature_mean,
            &db.feature_std,
            settings.normalization,
            &settings.weights,
        );
        // A candidate needs its whole horizon inside its clip range; the filter margin after
        // it may hold the range's last frame (it only shapes the uncommitted tail of the plan).
        let index = SearchIndex::new(&db, scaling, settings.horizon + 1);
        if index.is_empty() {
            return Err(MotionMatchingError::Database(format!(
                "no frame has the {} frames of future a plan needs",
                settings.horizon + 1
            )));
        }
        let nj = db.num_joints();
        let mut mm = MotionMatching {
            index,
            settings,
            transfer: GaitTransfer::new(robot, db.reference_base_height, stance_half_width),
            extractor: Extractor::new(len, settings.extraction()),
            dt: db.frame_time,
            context,
            len,
            buffers: [Blended::new(len, nj), Blended::new(len, nj)],
            current: 0,
            fk: FkScratch::new(nj),
            target_rotations: vec![UnitQuaternion::identity(); nj],
            rotation_offsets: vec![RotationOffset::default(); nj],
            segment: [PlanFrame::default(); PLAN_CAPACITY],
            new_segment: [PlanFrame::default(); PLAN_CAPACITY],
            plan: GaitPlan::default(),
            initial_frame: 0,
            playing: 0,
            started: false,
            t0: 0.0,
            last_time: 0.0,
            replans: 0,
            raw_query: [0.0; FEATURE_DIM],
            search_input: SearchInput::default(),
            last_match: None,
            db,
        };
        mm.initial_frame = mm.standing_frame();
        Ok(mm)
    }

    /// The database frame that best matches standing still: no motion ahead, zero velocities,
    /// all four feet in stance, feet where they are on average.
    fn standing_frame(&mut self) -> usize {
        let mut raw = [0.0; FEATURE_DIM];
        for k in 0..3 {
            raw[6 + 2 * k] = 1.0; // heading straight ahead
        }
        raw[FeatureGroup::FeetPosition.range()]
            .copy_from_slice(&self.db.feature_mean[FeatureGroup::FeetPosition.range()]);
        for c in &mut raw[FeatureGroup::Contacts.range()] {
            *c = 1.0;
        }
        self.search_input = SearchInput::default();
        self.index.normalize(&raw, &mut self.search_input.query);
        // Both methods give this match; the boxes are the faster one.
        self.index
            .search(&self.search_input, SearchMethod::BoundingBoxes)
            .frame
    }

    /// Robot time per plan frame: one motion-capture frame, time-scaled for the robot.
    fn robot_frame_time(&self) -> f64 {
        self.transfer.frame_time_to_robot(1.0 / PLAN_RATE_HZ)
    }

    pub fn settings(&self) -> &MotionMatchingSettings {
        &self.settings
    }
    pub fn database(&self) -> &MotionDatabase {
        &self.db
    }
    pub fn transfer(&self) -> &GaitTransfer {
        &self.transfer
    }
    pub fn search_index(&self) -> &SearchIndex {
        &self.index
    }
    /// The last search, if any.
    pub fn last_match(&self) -> Option<&MatchInfo> {
        self.last_match.as_ref()
    }
    /// The key points (feet, trunk centre, heading; dog units, planner world) of the blended
    /// motion of the last search, and the index in it of the new plan's first frame
    /// (t_n + t_shift). For diagnostics and tests.
    pub fn blended_key_points(&self) -> (&[KeyPoints], usize) {
        (&self.buffers[self.current].keys, self.context)
    }
    /// What the last search was asked (for benchmarks and diagnostics).
    pub fn last_search_input(&self) -> &SearchInput {
        &self.search_input
    }
    /// Use another search method from now on (both return the same matches).
    pub fn set_search_method(&mut self, method: SearchMethod) {
        self.settings.search = method;
    }

    /// The pose of database frame `frame`, re-anchored, into `root`, `self.target_rotations`.
    fn anchored_pose(&mut self, frame: usize, anchor: &Anchor, root: &mut Vector3<f64>) {
        self.db.pose(frame, root, &mut self.target_rotations);
        *root = anchor.point(root);
        self.target_rotations[0] = anchor.yaw * self.target_rotations[0];
    }

    /// Forward kinematics of buffer entries `from..len`.
    fn update_keys(&mut self, buffer: usize, from: usize) {
        let nj = self.db.num_joints();
        let b = &mut self.buffers[buffer];
        for i in from..self.len {
            b.keys[i] = self.fk.key_points(
                &self.db.skeleton,
                &b.root[i],
                &b.rotations[i * nj..(i + 1) * nj],
            );
        }
    }

    /// Start standing at time t: the initial buffer plays the standing frame's clip, anchored
    /// at the origin with heading 0, as if matched N frames before t.
    fn start(&mut self, t: f64) {
        self.started = true;
        self.t0 = t;
        self.last_time = t;
        self.replans = 0;
        self.last_match = None;
        self.current = 0;
        let i0 = self.initial_frame;
        let range = self.db.ranges[self.db.range_of(i0)];
        let anchor = Anchor::new(self.db.character_frame(i0), CharacterFrame::default());
        let nj = self.db.num_joints();
        let mut root = Vector3::zeros();
        for i in 0..self.len {
            let f = (i0 as i64 + i as i64 - self.context as i64)
                .clamp(range.start as i64, range.end as i64 - 1) as usize;
            self.anchored_pose(f, &anchor, &mut root);
            let b = &mut self.buffers[0];
            b.root[i] = root;
            b.rotations[i * nj..(i + 1) * nj].copy_from_slice(&self.target_rotations);
        }
        self.update_keys(0, 0);
        self.playing = i0;
        let h = self.settings.horizon;
        self.extractor.extract(
            &self.buffers[0].keys,
            self.dt,
            self.context,
            &self.transfer,
            &mut self.segment[..h],
        );
        ensure_support(
            &[],
            &mut self.segment[..h],
            self.settings.min_support_feet,
            self.settings.min_swing_frames(),
            self.settings.min_flown_swing_frames(),
        );
    }

    /// The query from the character state and the (robot-unit) command; returns the dog-unit command.
    fn build_query(&mut self, state: &CharacterState, command: &Command) -> [f64; 3] {
        let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
        let cmd = Command {
            vx: finite(command.vx),
            vy: finite(command.vy),
            wz: finite(command.wz),
        };
        let (v, w) = self.transfer.command_to_dog(&cmd);
        let future = command_trajectory(v, w, self.dt);
        trajectory_features(&CharacterFrame::default(), &future, &mut self.raw_query);
        state_features(state, &mut self.raw_query);
        self.index
            .normalize(&self.raw_query, &mut self.search_input.query);
        [v[0], v[1], w]
    }

    /// One search, blend and extraction; publishes the plan for [t_n, t_n + t_shift + N_h·dt).
    fn replan(&mut self, command: &Command) {
        let s = self.settings;
        let (n_int, n_h, shift) = (s.search_interval, s.horizon, s.time_shift);
        let (prev, next) = (self.current, 1 - self.current);
        let i_now = self.context + n_int;
        let state = character_state(
            &self.buffers[prev].keys,
            i_now,
            self.dt,
            &self.db.contact_rule,
        );
        let dog_command = self.build_query(&state, command);

        // Keep playing, unless something else is strictly better.
        let cont = self.playing + n_int;
        let same_range =
            cont < self.db.num_frames() && self.db.range_of(cont) == self.db.range_of(self.playing);
        let current_row = if same_range {
            self.index.row_of_frame(cont)
        } else {
            None
        };
        let exclude = current_row.map(|r| self.index.exclusion(&self.db, r, s.ignore_surrounding));
        self.search_input.current = current_row;
        self.search_input.exclude = exclude;
        let m: Match = self.index.search(&self.search_input, s.search);

        // Re-anchor the match onto the current character frame, then inertialize from the
        // current pose (buffer index i_now) and its predecessor.
        let anchor = Anchor::new(self.db.character_frame(m.frame), state.frame);
        let mut target_root = Vector3::zeros();
        self.anchored_pose(m.frame, &anchor, &mut target_root);
        let nj = self.db.num_joints();
        let t1 = s.blend_time;
        let dt = self.dt;
        let root_offset = {
            let p = &self.buffers[prev];
            for j in 0..nj {
                self.rotation_offsets[j] = RotationOffset::new(
                    &p.rotations[i_now * nj + j],
                    &p.rotations[(i_now - 1) * nj + j],
                    &self.target_rotations[j],
                    dt,
                    t1,
                );
            }
            VectorOffset::new(&p.root[i_now], &p.root[i_now - 1], &target_root, dt, t1)
        };

        // Context: the played frames before the new plan start.
        let c = self.context;
        {
            let [b0, b1] = &mut self.buffers;
            let (p, q) = if prev == 0 { (&*b0, b1) } else { (&*b1, b0) };
            let src = n_int; // index of (i_now − context) in the previous buffer
            q.root[..c].copy_from_slice(&p.root[src..src + c]);
            q.rotations[..c * nj].copy_from_slice(&p.rotations[src * nj..(src + c) * nj]);
            q.keys[..c].copy_from_slice(&p.keys[src..src + c]);
        }
        let range = self.db.ranges[self.db.range_of(m.frame)];
        let mut root = Vector3::zeros();
        for k in 0..self.len - c {
            let f = (m.frame + k).min(range.end as usize - 1);
            self.anchored_pose(f, &anchor, &mut root);
            let t = k as f64 * dt;
            let i = c + k;
            let b = &mut self.buffers[next];
            b.root[i] = root_offset.apply(t, &root);
            for j in 0..nj {
                b.rotations[i * nj + j] =
                    self.rotation_offsets[j].apply(t, &self.target_rotations[j]);
            }
        }
        self.update_keys(next, c);
        self.extractor.extract(
            &self.buffers[next].keys,
            dt,
            c,
            &self.transfer,
            &mut self.new_segment[..n_h],
        );
        // The frames before the new segment: the previous segment's, up to the replan time.
        ensure_support(
            &self.segment[..n_int],
            &mut self.new_segment[..n_h],
            s.min_support_feet,
            s.min_swing_frames(),
            s.min_flown_swing_frames(),
        );

        let frame_time = self.robot_frame_time();
        let t_n = self.t0 + (self.replans * n_int) as f64 * frame_time;
        self.plan.clear(t_n);
        self.plan.frame_time = frame_time;
        for f in &self.segment[n_int - shift..n_int] {
            self.plan.push(*f);
        }
        for f in &self.new_segment[..n_h] {
            self.plan.push(*f);
        }
        self.segment[..n_h].copy_from_slice(&self.new_segment[..n_h]);
        self.last_match = Some(MatchInfo {
            time: t_n,
            frame: m.frame,
            clip: self.db.ranges[self.db.range_of(m.frame)].clip as usize,
            cost: m.cost,
            transition: Some(m.row) != current_row,
            dog_command,
        });
        self.playing = m.frame;
        self.current = next;
        self.replans += 1;
    }
}

/// The planner's state: the blended motion, the segment and plan, the clip playing and the
/// replan clock. Saved with the database's sizes, which it only fits.
impl Snapshot for MotionMatching {
    fn save(&self, out: &mut Vec<u8>) {
        let MotionMatching {
            buffers,
            current,
            segment,
            plan,
            playing,
            started,
            t0,
            last_time,
            replans,
            last_match,
            // The database, data derived from it and the settings, as built.
            db: _,
            index: _,
            settings: _,
            transfer: _,
            dt: _,
            context: _,
            len: _,
            initial_frame: _,
            // Scratch, written before it is read at every replan: the extraction buffers, the
            // forward kinematics, the target pose, the offsets, the new segment and the search input.
            extractor: _,
            fk: _,
            target_rotations: _,
            rotation_offsets: _,
            new_segment: _,
            raw_query: _,
            search_input: _,
        } = self;
        self.db.num_frames().save(out);
        self.db.num_joints().save(out);
        self.len.save(out);
        current.save(out);
        // The other buffer is overwritten in full by the next replan before it is read.
        buffers[*current].save(out);
        segment.save(out);
        plan.save(out);
        playing.save(out);
        started.save(out);
        t0.save(out);
        last_time.save(out);
        replans.save(out);
        last_match.save(out);
    }

    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        let nj = self.db.num_joints();
        let mut sizes = [0usize; 3];
        sizes.restore(input)?;
        expect_same("motion database frames", sizes[0], self.db.num_frames())?;
        expect_same("motion database joints", sizes[1], nj)?;
        expect_same("motion-matching buffer length", sizes[2], self.len)?;
        let mut current = 0usize;
        current.restore(input)?;
        if current > 1 {
            return Err(SnapshotError::Invalid {
                what: "motion-matching buffer index",
                value: current as u64,
            });
        }
        self.current = current;
        let b = &mut self.buffers[current];
        b.restore(input)?;
        if b.root.len() != self.len
            || b.keys.len() != self.len
            || b.rotations.len() != self.len * nj
        {
            return Err(SnapshotError::Invalid {
                what: "motion-matching buffer size",
                value: b.rotations.len() as u64,
            });
        }
        self.segment.restore(input)?;
        self.plan.restore(input)?;
        self.playing.restore(input)?;
        if self.playing >= self.db.num_frames() {
            return Err(SnapshotError::Invalid {
                what: "motion database frame",
                value: self.playing as u64,
            });
        }
        self.started.restore(input)?;
        self.t0.restore(input)?;
        self.last_time.restore(input)?;
        self.replans.restore(input)?;
        self.last_match.restore(input)
    }
}

impl GaitSource for MotionMatching {
    fn update(&mut self, t: f64, command: &Command) {
        if !t.is_finite() {
            return;
        }
        // First call, time going back, or a jump of more than 2 s: start standing at t.
        if !self.started || t < self.last_time - 1e-9 || t > self.last_time + 2.0 {
            self.start(t);
        }
        self.last_time = t;
        let frame = ((t - self.t0) / self.robot_frame_time() + 1e-6).floor() as usize;
        while self.replans * self.settings.search_interval <= frame {
            self.replan(command);
        }
    }

    fn plan(&self) -> &GaitPlan {
        &self.plan
    }

    fn stance_half_width(&self) -> Option<f64> {
        Some(self.transfer.stance_half_width)
    }

    fn reset(&mut self) {
        self.started = false;
        self.replans = 0;
        self.last_match = None;
        self.plan = GaitPlan::default();
    }
}
