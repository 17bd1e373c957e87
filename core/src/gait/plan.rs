//! The gait plan: a per-foot contact schedule, a base speed profile and a base height profile,
//! sampled once per frame over the horizon (a motion-capture frame, 1/60 s, which motion matching
//! time-scales for the robot: [`super::transfer::GaitTransfer::robot_seconds_per_dog_second`]); and the trait that
//! every gait source implements.

use crate::command::Command;
use crate::robot::NUM_LEGS;
use crate::snapshot::{snapshot_fields, Reader, Snapshot, SnapshotError};

/// Frame rate of gait plans in the dog's time base (the motion-capture rate); the default
/// spacing of a plan's frames.
pub const PLAN_RATE_HZ: f64 = 60.0;
/// Frames a plan can hold: 2 s, enough for the 1 s planning horizon planned 0.5 s ahead plus
/// the part of the previous plan still running.
pub const PLAN_CAPACITY: usize = 120;

/// One frame of a plan.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanFrame {
    /// Stance (true) or swing (false), legs FR, FL, RR, RL.
    pub contact: [bool; NUM_LEGS],
    /// Base forward and sideways speed (m/s) and yaw rate (rad/s), base (heading) frame.
    pub speed: [f64; 3],
    /// Base (trunk-origin) height above the ground (m).
    pub base_height: f64,
}

/// Frames at fixed spacing `frame_time` from `start_time`. Fixed capacity, no allocation.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitPlan {
    /// Time of frame 0 (s).
    pub start_time: f64,
    /// Spacing of the frames (s, robot time): 1 / PLAN_RATE_HZ unless a gait source time-scales
    /// its frames (motion matching on a robot whose `robot_seconds_per_dog_second` is not 1).
    pub frame_time: f64,
    frames: [PlanFrame; PLAN_CAPACITY],
    len: usize,
}

impl Default for GaitPlan {
    fn default() -> Self {
        GaitPlan {
            start_time: 0.0,
            frame_time: Self::DT,
            frames: [PlanFrame::default(); PLAN_CAPACITY],
            len: 0,
        }
    }
}

snapshot_fields!(PlanFrame {
    contact,
    speed,
    base_height,
});

/// The frames in use only (those past `len` are never read).
impl Snapshot for GaitPlan {
    fn save(&self, out: &mut Vec<u8>) {
        let GaitPlan {
            start_time,
            frame_time,
            frames: _,
            len: _,
        } = self;
        start_time.save(out);
        frame_time.save(out);
        self.frames().to_vec().save(out);
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        self.start_time.restore(input)?;
        self.frame_time.restore(input)?;
        let mut frames: Vec<PlanFrame> = Vec::new();
        frames.restore(input)?;
        if frames.len() > PLAN_CAPACITY {
            return Err(SnapshotError::Invalid {
                what: "gait plan length",
                value: frames.len() as u64,
            });
        }
        self.frames[..frames.len()].copy_from_slice(&frames);
        self.len = frames.len();
        Ok(())
    }
}

/// When one foot's current or next swing happens.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingWindow {
    /// Lift-off time (s); in the past if the foot is swinging now.
    pub lift_off: f64,
    /// Touch-down time (s); the plan's end if the swing runs past it.
    pub touch_down: f64,
}

/// What decides whether a stance becomes a stand (`GaitPlan::stand_tail`, read once per plan).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandTail {
    /// The plan's last frame with each leg in swing, if it has one.
    last_swing: [Option<usize>; NUM_LEGS],
    /// Seconds at the plan's end with all four feet down.
    four_down: f64,
    /// The longest complete stance (swing, stance, swing) of any leg in the plan (s).
    stepping_stance: Option<f64>,
}

impl StandTail {
    /// Whether `leg`, touching down at `touch_down` after a swing of `swing_duration` seconds, is
    /// standing support as far as `plan` (the plan this was read from) knows: it stays down to
    /// the plan's end, and the plan ends with all four feet down for longer than the gait keeps a
    /// foot down while it steps (the longest complete stance of any leg in the plan, or without
    /// one the swing). In a gait that steps, every stretch with all four feet down lies inside
    /// each leg's stance, so it is shorter than their stances and this never holds; a stance
    /// that merely runs to the plan's end says nothing, since the plan reaches only a little
    /// beyond the reference horizon and in a steady walk the stances touching down late in it
    /// all do.
    pub fn stance_becomes_a_stand(
        &self,
        plan: &GaitPlan,
        leg: usize,
        touch_down: f64,
        swing_duration: f64,
    ) -> bool {
        let i_td = plan.index_at(touch_down + 1e-9);
        let down_to_the_end = i_td < plan.len() && self.last_swing[leg].is_none_or(|i| i < i_td);
        down_to_the_end && self.four_down > self.stepping_stance.unwrap_or(swing_duration)
    }
}

impl GaitPlan {
    pub const DT: f64 = 1.0 / PLAN_RATE_HZ;

    pub fn clear(&mut self, start_time: f64) {
        self.start_time = start_time;
        self.len = 0;
    }
    /// Append a frame; returns false (and drops it) when the plan is full.
    pub fn push(&mut self, frame: PlanFrame) -> bool {
        if self.len == PLAN_CAPACITY {
            return false;
        }
        self.frames[self.len] = frame;
        self.len += 1;
        true
    }
    pub fn len(&self) -> usize {
        self.len
    }
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    pub fn frames(&self) -> &[PlanFrame] {
        &self.frames[..self.len]
    }
    pub fn end_time(&self) -> f64 {
        self.start_time + self.len as f64 * self.frame_time
    }
    /// Index of the frame in force at time t (clamped to the plan).
    pub fn index_at(&self, t: f64) -> usize {
        let i = ((t - self.start_time) / self.frame_time).floor();
        if i <= 0.0 || self.len == 0 {
            0
        } else {
            (i as usize).min(self.len - 1)
        }
    }
    /// The frame in force at time t (zero-order hold; the last frame beyond the horizon).
    pub fn at(&self, t: f64) -> PlanFrame {
        if self.len == 0 {
            return PlanFrame::default();
        }
        self.frames[self.index_at(t)]
    }
    /// Drop the frames before time t (so the plan starts at the frame in force at t).
    pub fn drop_before(&mut self, t: f64) {
        let k = self.index_at(t);
        if k > 0 {
            self.frames.copy_within(k..self.len, 0);
            self.len -= k;
            self.start_time += k as f64 * self.frame_time;
        }
    }
    /// The swing of `leg` that is under way at t, or else the next one, if the plan has one.
    pub fn swing_window(&self, leg: usize, t: f64) -> Option<SwingWindow> {
        let i0 = self.index_at(t);
        let frames = self.frames();
        let time = |i: usize| self.start_time + i as f64 * self.frame_time;
        let lift = if !frames.get(i0)?.contact[leg] {
            // Swinging now: walk back to the lift-off.
            let mut i = i0;
            while i > 0 && !frames[i - 1].contact[leg] {
                i -= 1;
            }
            i
        } else {
            (i0..frames.len()).find(|&i| !frames[i].contact[leg])?
        };
        let touch = (lift..frames.len())
            .find(|&i| frames[i].contact[leg])
            .unwrap_or(frames.len());
        Some(SwingWindow {
            lift_off: time(lift),
            touch_down: time(touch),
        })
    }
}

impl GaitPlan {
    /// How long `leg` stays on the ground after touching down at `touch_down`, read from the
    /// plan's contact schedule: until its next lift-off. When the plan ends before that lift-off,
    /// the leg's previous complete stance in the plan (the same gait, one stride earlier) is the
    /// estimate, and the part to the plan's end only without one: the tail of a plan is the
    /// least settled part (the next replan redoes it, and a clip that ends inside the horizon
    /// holds its last frame there). `None` if the leg is not in stance at `touch_down`.
    pub fn stance_duration(&self, leg: usize, touch_down: f64) -> Option<f64> {
        let frames = self.frames();
        let time = |i: usize| self.start_time + i as f64 * self.frame_time;
        let i_td = self.index_at(touch_down + 1e-9);
        if !frames.get(i_td)?.contact[leg] {
            return None;
        }
        if let Some(i_lo) = (i_td..frames.len()).find(|&i| !frames[i].contact[leg]) {
            return Some(time(i_lo) - touch_down);
        }
        let known = self.end_time() - touch_down;
        let previous = self.complete_stance_before(leg, i_td);
        Some(previous.unwrap_or(known))
    }

    /// What decides whether a stance becomes a stand, read from the plan once.
    pub fn stand_tail(&self) -> StandTail {
        let frames = self.frames();
        let four_down = frames
            .iter()
            .rev()
            .take_while(|f| f.contact.iter().all(|&c| c))
            .count();
        StandTail {
            last_swing: std::array::from_fn(|leg| frames.iter().rposition(|f| !f.contact[leg])),
            four_down: four_down as f64 * self.frame_time,
            stepping_stance: (0..NUM_LEGS)
                .filter_map(|leg| self.last_stance_duration(leg))
                .reduce(f64::max),
        }
    }

    /// The duration of the last complete stance (swing, stance run, swing) of `leg` in the plan.
    pub fn last_stance_duration(&self, leg: usize) -> Option<f64> {
        self.complete_stance_before(leg, self.len)
    }

    /// The last stance run of `leg` that ends (lifts off) before frame `end`, if the plan also
    /// holds the swing before it.
    fn complete_stance_before(&self, leg: usize, end: usize) -> Option<f64> {
        let before = &self.frames()[..end];
        let lift_off = before.iter().rposition(|f| !f.contact[leg])?;
        let last_stance = before[..lift_off].iter().rposition(|f| f.contact[leg])?;
        let first = before[..=last_stance]
            .iter()
            .rposition(|f| !f.contact[leg])?
            + 1;
        Some((last_stance + 1 - first) as f64 * self.frame_time)
    }
}

/// A source of gait plans. It is told the time and the command at every control tick and may
/// replan when it chooses (the motion-matching source every 0.5 s); `plan()` must always cover
/// at least from the last `update` time to 0.7 s beyond it (the reference horizon).
pub trait GaitSource {
    fn update(&mut self, t: f64, command: &Command);
    fn plan(&self) -> &GaitPlan;
    /// How far out to the side the feet go (m, from the trunk's midline), if the source sets it
    /// (motion matching: the dog's stance width); `None`: the robot's standing pose.
    fn stance_half_width(&self) -> Option<f64> {
        None
    }
    /// Back to the state after construction.
    fn reset(&mut self);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan_with(contacts: &[bool]) -> GaitPlan {
        let mut p = GaitPlan::default();
        p.clear(1.0);
        for &c in contacts {
            p.push(PlanFrame {
                contact: [c, true, true, true],
                ..Default::default()
            });
        }
        p
    }

    #[test]
    fn swing_window_finds_current_and_next_swing() {
        let p = plan_with(&[true, true, false, false, false, true, true]);
        let dt = GaitPlan::DT;
        let w = p.swing_window(0, 1.0).unwrap();
        assert!(
            (w.lift_off - (1.0 + 2.0 * dt)).abs() < 1e-12
                && (w.touch_down - (1.0 + 5.0 * dt)).abs() < 1e-12
        );
        let w_now = p.swing_window(0, 1.0 + 3.5 * dt).unwrap();
        assert_eq!(w, w_now);
        assert!(p.swing_window(1, 1.0).is_none());
    }

    #[test]
    fn stance_duration_reads_the_schedule() {
        let dt = GaitPlan::DT;
        // stance 2, swing 3, stance 2, swing 1, stance to the end (4 frames).
        let p = plan_with(&[
            true, true, false, false, false, true, true, false, true, true, true, true,
        ]);
        let td = 1.0 + 5.0 * dt;
        assert!((p.stance_duration(0, td).unwrap() - 2.0 * dt).abs() < 1e-12);
        // The last stance runs past the plan: the previous complete stance (2 frames) is the
        // estimate, not the 4 frames of the plan's tail.
        let last = 1.0 + 8.0 * dt;
        assert!((p.stance_duration(0, last).unwrap() - 2.0 * dt).abs() < 1e-12);
        // A touch-down in a swing frame has no stance.
        assert!(p.stance_duration(0, 1.0 + 2.0 * dt).is_none());
        // Without a previous complete stance, the tail it is.
        let q = plan_with(&[true, true, false, true, true, true]);
        let td = 1.0 + 3.0 * dt;
        assert!((q.stance_duration(0, td).unwrap() - 3.0 * dt).abs() < 1e-12);
    }

    #[test]
    fn a_stance_becomes_a_stand_when_the_plan_ends_on_four_feet_for_longer_than_a_stance() {
        let dt = GaitPlan::DT;
        let plan = |legs: [&[bool]; NUM_LEGS]| {
            let mut p = GaitPlan::default();
            p.clear(1.0);
            for i in 0..legs[0].len() {
                p.push(PlanFrame {
                    contact: std::array::from_fn(|l| legs[l][i]),
                    ..Default::default()
                });
            }
            p
        };
        let (x, o) = (true, false);
        // Leg 0: stance 2, swing 3, stance 2, swing 1, then down to the end (4 frames); the other
        // legs stay down. Its complete stance (2 frames) is the gait's: 4 frames down is a stand.
        let stop = plan([
            &[x, x, o, o, o, x, x, o, x, x, x, x],
            &[x; 12],
            &[x; 12],
            &[x; 12],
        ]);
        assert!(
            !stop
                .stand_tail()
                .stance_becomes_a_stand(&stop, 0, 1.0 + 5.0 * dt, 3.0 * dt),
            "it lifts off again"
        );
        assert!(
            stop.stand_tail()
                .stance_becomes_a_stand(&stop, 0, 1.0 + 8.0 * dt, 1.0 * dt),
            "4 frames down, 2 before"
        );
        assert!(
            !stop
                .stand_tail()
                .stance_becomes_a_stand(&stop, 0, 1.0 + 2.0 * dt, 0.0),
            "a swing frame"
        );
        // Leg 1 steps with 5-frame stances; four feet down for the last 4 frames is a pause
        // within its stance, not a stand.
        let pause = plan([
            &[x, x, o, o, o, x, x, o, x, x, x, x],
            &[o, x, x, x, x, x, o, x, x, x, x, x],
            &[x; 12],
            &[x; 12],
        ]);
        assert!(!pause
            .stand_tail()
            .stance_becomes_a_stand(&pause, 0, 1.0 + 8.0 * dt, 1.0 * dt));
        // No complete stance in the plan: four feet down for longer than the swing is a stand.
        let first_steps = plan([&[o, o, x, x, x, x], &[x; 6], &[x; 6], &[x; 6]]);
        assert!(first_steps.stand_tail().stance_becomes_a_stand(
            &first_steps,
            0,
            1.0 + 2.0 * dt,
            2.0 * dt
        ));
        assert!(!first_steps.stand_tail().stance_becomes_a_stand(
            &first_steps,
            0,
            1.0 + 2.0 * dt,
            4.0 * dt
        ));
    }

    #[test]
    fn drop_before_keeps_later_frames() {
        let mut p = plan_with(&[true, false, true, false]);
        p.drop_before(1.0 + 2.0 * GaitPlan::DT + 1e-9);
        assert_eq!(p.len(), 2);
        assert!(p.frames()[0].contact[0]);
        assert!((p.start_time - (1.0 + 2.0 * GaitPlan::DT)).abs() < 1e-12);
    }
}
