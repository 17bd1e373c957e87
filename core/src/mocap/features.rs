//! The matching feature z ∈ R^43 of the paper's eq. (6), the character frame it is expressed in,
//! the contact rule and the normalization.
//!
//! Layout (all in the character frame of the current frame, see [`CharacterFrame`]):
//!
//! | dims | count | group | content |
//! |---|---|---|---|
//! | 0..6   | 6  | trajectory position  | ground position (forward, left) at +20, +40, +60 frames |
//! | 6..12  | 6  | trajectory direction | heading unit vector (forward, left) at +20, +40, +60 frames |
//! | 12..24 | 12 | feet position        | FR, FL, RR, RL end sites (forward, left, up); up = world height |
//! | 24..36 | 12 | feet velocity        | FR, FL, RR, RL (forward, left, up), central differences |
//! | 36..39 | 3  | base velocity        | root (Hips) velocity (forward, left, up) |
//! | 39..43 | 4  | contacts             | FR, FL, RR, RL, 1 = stance by [`ContactRule`] |
//!
//! 6 + 6 + 12 + 12 + 3 + 4 = 43 (checked by a test below).

use super::finite_difference;
use super::skeleton::KeyPoints;
use crate::robot::NUM_LEGS;
use nalgebra::{Vector2, Vector3};

pub const FEATURE_DIM: usize = 43;
/// Future samples of the trajectory features, in frames.
pub const TRAJECTORY_FRAMES: [usize; 3] = [20, 40, 60];
/// Frames of future a frame needs for its trajectory features.
pub const FEATURE_LOOKAHEAD: usize = 60;

/// The feature groups, each a contiguous block of dimensions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeatureGroup {
    TrajectoryPosition,
    TrajectoryDirection,
    FeetPosition,
    FeetVelocity,
    BaseVelocity,
    Contacts,
}

impl FeatureGroup {
    pub const ALL: [FeatureGroup; 6] = [
        FeatureGroup::TrajectoryPosition,
        FeatureGroup::TrajectoryDirection,
        FeatureGroup::FeetPosition,
        FeatureGroup::FeetVelocity,
        FeatureGroup::BaseVelocity,
        FeatureGroup::Contacts,
    ];
    /// Dimensions of the group.
    pub fn range(self) -> std::ops::Range<usize> {
        match self {
            FeatureGroup::TrajectoryPosition => 0..6,
            FeatureGroup::TrajectoryDirection => 6..12,
            FeatureGroup::FeetPosition => 12..24,
            FeatureGroup::FeetVelocity => 24..36,
            FeatureGroup::BaseVelocity => 36..39,
            FeatureGroup::Contacts => 39..43,
        }
    }
}

/// Where the "current state" part of the feature starts (everything but the trajectory).
pub const STATE_START: usize = 12;

/// The character frame: origin at the ground projection of the root (Hips) joint, x along the
/// heading (the spine-vector yaw), y to the left, z up (heights stay world heights).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CharacterFrame {
    pub origin: Vector2<f64>,
    pub yaw: f64,
}

impl CharacterFrame {
    pub fn from_key_points(k: &KeyPoints) -> Self {
        CharacterFrame {
            origin: Vector2::new(k.root.x, k.root.y),
            yaw: k.heading,
        }
    }
    /// A world vector in this frame's axes (a rotation about z only).
    pub fn vector_to_local(&self, v: &Vector3<f64>) -> Vector3<f64> {
        let (s, c) = self.yaw.sin_cos();
        Vector3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z)
    }
    /// A world point in this frame (its z stays the world height).
    pub fn point_to_local(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.vector_to_local(&Vector3::new(p.x - self.origin.x, p.y - self.origin.y, p.z))
    }
    /// Another frame relative to this one: (position in this frame, yaw difference).
    pub fn relative(&self, other: &CharacterFrame) -> (Vector2<f64>, f64) {
        let d = other.origin - self.origin;
        let l = self.vector_to_local(&Vector3::new(d.x, d.y, 0.0));
        (Vector2::new(l.x, l.y), wrap_angle(other.yaw - self.yaw))
    }
}

/// An angle wrapped to (-π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// How the two thresholds of the contact rule combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SwingWhen {
    /// Swing if the foot is high **or** fast, i.e. contact ⇔ low ∧ slow. The rule of the
    /// authors' code; 91–95 % frame agreement with robust reference contacts on the MANN data.
    HighOrFast,
    /// Swing only if the foot is high **and** fast (the paper's wording). Misses 30–60 % of the
    /// hind swings below 0.4 m/s on the MANN data, whose hind feet lift only 5.5–7 cm.
    HighAndFast,
}

/// Contact detection on a dog foot (End Site): world height above the floor and speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRule {
    /// Height threshold (m), dog units.
    pub height: f64,
    /// Speed threshold (m/s), dog units.
    pub speed: f64,
    pub swing_when: SwingWhen,
}

impl Default for ContactRule {
    /// 0.055 m and 0.8 m/s as in the paper, combined as "swing if high or fast" (measured choice:
    /// see `core/tests/mocap_contact_rule.rs` and the planner README section).
    fn default() -> Self {
        ContactRule {
            height: 0.055,
            speed: 0.8,
            swing_when: SwingWhen::HighOrFast,
        }
    }
}

impl ContactRule {
    /// Stance (true) or swing for a foot at `height` (m) moving at `speed` (m/s).
    pub fn contact(&self, height: f64, speed: f64) -> bool {
        let high = height >= self.height;
        let fast = speed >= self.speed;
        match self.swing_when {
            SwingWhen::HighOrFast => !(high || fast),
            SwingWhen::HighAndFast => !(high && fast),
        }
    }
}

/// The kinematic state of the character at one frame, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CharacterState {
    pub frame: CharacterFrame,
    pub feet: [Vector3<f64>; NUM_LEGS],
    pub feet_velocity: [Vector3<f64>; NUM_LEGS],
    /// Root (Hips) linear velocity.
    pub base_velocity: Vector3<f64>,
    pub contacts: [bool; NUM_LEGS],
}

/// The character state at sample `i` of a run of consecutive key points (velocities by
/// [`super::finite_difference`], contacts by `rule` on the world height and speed of each foot).
pub fn character_state(
    keys: &[KeyPoints],
    i: usize,
    dt: f64,
    rule: &ContactRule,
) -> CharacterState {
    let n = keys.len();
    let k = &keys[i];
    let mut s = CharacterState {
        frame: CharacterFrame::from_key_points(k),
        feet: k.feet,
        base_velocity: finite_difference(n, i, dt, |j| keys[j].root),
        ..Default::default()
    };
    for leg in 0..NUM_LEGS {
        let v = finite_difference(n, i, dt, |j| keys[j].feet[leg]);
        s.feet_velocity[leg] = v;
        s.contacts[leg] = rule.contact(k.feet[leg].z, v.norm());
    }
    s
}

/// Dimensions 12..43: the current-state part of the feature.
pub fn state_features(s: &CharacterState, out: &mut [f64]) {
    let f = &s.frame;
    for leg in 0..NUM_LEGS {
        let p = f.point_to_local(&s.feet[leg]);
        let v = f.vector_to_local(&s.feet_velocity[leg]);
        out[12 + 3 * leg..15 + 3 * leg].copy_from_slice(p.as_slice());
        out[24 + 3 * leg..27 + 3 * leg].copy_from_slice(v.as_slice());
        out[39 + leg] = if s.contacts[leg] { 1.0 } else { 0.0 };
    }
    let b = f.vector_to_local(&s.base_velocity);
    out[36..39].copy_from_slice(b.as_slice());
}

/// Dimensions 0..12: the future ground positions and headings, relative to `now`.
pub fn trajectory_features(now: &CharacterFrame, future: &[CharacterFrame; 3], out: &mut [f64]) {
    for (k, fut) in future.iter().enumerate() {
        let (p, dyaw) = now.relative(fut);
        out[2 * k] = p.x;
        out[2 * k + 1] = p.y;
        out[6 + 2 * k] = dyaw.cos();
        out[7 + 2 * k] = dyaw.sin();
    }
}

/// The future character frames (relative to the current one, i.e. `now` = origin, yaw 0) at
/// [`TRAJECTORY_FRAMES`] under a constant velocity command (forward, left in m/s, yaw rate in
/// rad/s, dog units), integrated frame by frame at `dt`. This is the query's trajectory part.
pub fn command_trajectory(velocity: [f64; 2], yaw_rate: f64, dt: f64) -> [CharacterFrame; 3] {
    let mut out = [CharacterFrame::default(); 3];
    let (mut x, mut y, mut yaw) = (0.0, 0.0, 0.0);
    let mut k = 0;
    for step in 1..=FEATURE_LOOKAHEAD {
        // Midpoint rule on the heading within the step.
        let mid = yaw + 0.5 * yaw_rate * dt;
        let (s, c) = f64::sin_cos(mid);
        x += (c * velocity[0] - s * velocity[1]) * dt;
        y += (s * velocity[0] + c * velocity[1]) * dt;
        yaw += yaw_rate * dt;
        if step == TRAJECTORY_FRAMES[k] {
            out[k] = CharacterFrame {
                origin: Vector2::new(x, y),
                yaw,
            };
            k += 1;
            if k == 3 {
                break;
            }
        }
    }
    out
}

/// How feature dimensions are scaled before the Euclidean distance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Normalization {
    /// Holden's scheme: subtract the per-dimension mean, divide by the group's mean std and
    /// multiply by the group weight. Keeps the relative scale inside a group (e.g. forward vs
    /// sideways trajectory offsets), so noise in a nearly constant dimension is not amplified.
    GroupWise,
    /// Per-dimension z-scores times the group weight (the CRL demo's scheme, with weights).
    PerDimension,
}

/// Group weights of the matching cost (inverse scales).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeatureWeights {
    pub trajectory_position: f64,
    pub trajectory_direction: f64,
    pub feet_position: f64,
    pub feet_velocity: f64,
    pub base_velocity: f64,
    pub contacts: f64,
}

impl Default for FeatureWeights {
    /// Holden's defaults for the five groups he has (1, 1.5, 0.75, 1, 1); contacts 0.5, so the
    /// four binary dimensions act as a phase hint rather than dominate (they are equal-scaled
    /// 0/1 values whose group std is 0.41).
    fn default() -> Self {
        FeatureWeights {
            trajectory_position: 1.0,
            trajectory_direction: 1.5,
            feet_position: 0.75,
            feet_velocity: 1.0,
            base_velocity: 1.0,
            contacts: 0.5,
        }
    }
}

impl FeatureWeights {
    pub fn of(&self, g: FeatureGroup) -> f64 {
        match g {
            FeatureGroup::TrajectoryPosition => self.trajectory_position,
            FeatureGroup::TrajectoryDirection => self.trajectory_direction,
            FeatureGroup::FeetPosition => self.feet_position,
            FeatureGroup::FeetVelocity => self.feet_velocity,
            FeatureGroup::BaseVelocity => self.base_velocity,
            FeatureGroup::Contacts => self.contacts,
        }
    }
}

/// Per-dimension offset and multiplier: `normalized = (raw - offset) * multiplier`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeatureScaling {
    pub offset: [f64; FEATURE_DIM],
    pub multiplier: [f64; FEATURE_DIM],
}

impl FeatureScaling {
    /// From per-dimension means and standard deviations of the database.
    pub fn new(
        mean: &[f64; FEATURE_DIM],
        std: &[f64; FEATURE_DIM],
        mode: Normalization,
        weights: &FeatureWeights,
    ) -> Self {
        let mut multiplier = [0.0; FEATURE_DIM];
        for g in FeatureGroup::ALL {
            let r = g.range();
            let group_std = r.clone().map(|i| std[i]).sum::<f64>() / r.len() as f64;
            for i in r {
                let s = match mode {
                    Normalization::GroupWise => group_std,
                    Normalization::PerDimension => std[i],
                };
                // A constant dimension carries no information: give it no weight.
                multiplier[i] = if s > 1e-9 { weights.of(g) / s } else { 0.0 };
            }
        }
        FeatureScaling {
            offset: *mean,
            multiplier,
        }
    }

    pub fn apply(&self, raw: &[f64; FEATURE_DIM], out: &mut [f32]) {
        for i in 0..FEATURE_DIM {
            out[i] = ((raw[i] - self.offset[i]) * self.multiplier[i]) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_tile_the_43_dimensions() {
        let mut next = 0;
        for g in FeatureGroup::ALL {
            assert_eq!(g.range().start, next);
            next = g.range().end;
        }
        assert_eq!(next, FEATURE_DIM);
        let counts: Vec<usize> = FeatureGroup::ALL.iter().map(|g| g.range().len()).collect();
        assert_eq!(counts, [6, 6, 12, 12, 3, 4]);
        assert_eq!(STATE_START, FeatureGroup::FeetPosition.range().start);
    }

    #[test]
    fn straight_command_trajectory() {
        let t = command_trajectory([1.2, 0.0], 0.0, 1.0 / 60.0);
        for (k, f) in t.iter().enumerate() {
            let expect = 1.2 * TRAJECTORY_FRAMES[k] as f64 / 60.0;
            assert!((f.origin.x - expect).abs() < 1e-9 && f.origin.y.abs() < 1e-12);
        }
        // A turn: the arc of radius v/w.
        let (v, w) = (1.0, 0.8);
        let t = command_trajectory([v, 0.0], w, 1.0 / 60.0);
        let (tt, r) = (1.0, v / w);
        assert!((t[2].origin.x - r * (w * tt).sin()).abs() < 1e-4);
        assert!((t[2].origin.y - r * (1.0 - (w * tt).cos())).abs() < 1e-4);
        assert!((t[2].yaw - w * tt).abs() < 1e-9);
    }

    #[test]
    fn contact_rules() {
        let or = ContactRule::default();
        let and = ContactRule {
            swing_when: SwingWhen::HighAndFast,
            ..or
        };
        // low and slow: stance for both; high but slow: swing only for "or".
        assert!(or.contact(0.01, 0.1) && and.contact(0.01, 0.1));
        assert!(!or.contact(0.07, 0.1) && and.contact(0.07, 0.1));
        assert!(!or.contact(0.07, 2.0) && !and.contact(0.07, 2.0));
    }

    #[test]
    fn frame_relative() {
        let a = CharacterFrame {
            origin: Vector2::new(1.0, 1.0),
            yaw: std::f64::consts::FRAC_PI_2,
        };
        let b = CharacterFrame {
            origin: Vector2::new(1.0, 3.0),
            yaw: std::f64::consts::PI,
        };
        let (p, d) = a.relative(&b);
        assert!((p - Vector2::new(2.0, 0.0)).norm() < 1e-12);
        assert!((d - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
