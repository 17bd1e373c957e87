//! A fixed-period trot: diagonal pairs (FR + RL, then FL + RR) alternate with duty factor 0.5.
//! The speed profile is the command held over the horizon; the height is the nominal one.

use super::plan::{GaitPlan, GaitSource, PlanFrame, PLAN_CAPACITY, PLAN_RATE_HZ};

/// Plan history kept behind the current time (s) and horizon ahead of it (s).
const PLAN_HISTORY: f64 = 0.5;
const PLAN_HORIZON: f64 = 1.0;
use crate::command::Command;
use crate::params;
use crate::snapshot::snapshot_fields;

#[derive(Debug, Clone)]
pub struct TrotGait {
    period: f64,
    duty_factor: f64,
    base_height: f64,
    /// Time the gait started (phase 0).
    start: Option<f64>,
    /// The command after rate limiting, and when it was last updated.
    speed: [f64; 3],
    last_update: Option<f64>,
    plan: GaitPlan,
}

snapshot_fields!(TrotGait {
    start,
    speed,
    last_update,
    plan;
    skip:
    // Settings.
    period,
    duty_factor,
    base_height,
});

impl TrotGait {
    pub fn new(period: f64, duty_factor: f64, base_height: f64) -> Self {
        TrotGait {
            period,
            duty_factor,
            base_height,
            start: None,
            speed: [0.0; 3],
            last_update: None,
            plan: GaitPlan::default(),
        }
    }

    /// Stance flags at time t. Phase offsets: FR and RL at 0, FL and RR at half a period.
    pub fn contacts_at(&self, t: f64, start: f64) -> [bool; 4] {
        let offsets = [0.0, 0.5, 0.5, 0.0];
        let phase = ((t - start) / self.period).rem_euclid(1.0);
        // Each foot swings during the first (1 - duty) of its own phase cycle.
        offsets.map(|o| ((phase - o).rem_euclid(1.0)) >= 1.0 - self.duty_factor)
    }
}

impl GaitSource for TrotGait {
    fn update(&mut self, t: f64, command: &Command) {
        let start = *self.start.get_or_insert(t);
        // The speed profile is the command, rate limited: a step in the command would otherwise
        // ask the MPC for an acceleration the feet cannot give.
        let dt = self.last_update.map_or(0.0, |last| (t - last).max(0.0));
        self.last_update = Some(t);
        let target = [command.vx, command.vy, command.wz];
        let limits = [
            params::COMMAND_ACCELERATION_LIMIT,
            params::COMMAND_ACCELERATION_LIMIT,
            params::COMMAND_YAW_ACCELERATION_LIMIT,
        ];
        for i in 0..3 {
            let step = limits[i] * dt;
            self.speed[i] += (target[i] - self.speed[i]).clamp(-step, step);
        }
        let speed = self.speed;
        // Half a second of history (so a swing under way keeps its lift-off time), then one
        // second ahead, as the motion-matching planner gives.
        let first = ((t - PLAN_HISTORY).max(start) * PLAN_RATE_HZ).floor() / PLAN_RATE_HZ;
        let frames =
            (((t + PLAN_HORIZON - first) * PLAN_RATE_HZ).ceil() as usize).min(PLAN_CAPACITY);
        // The plan is a function of its first frame's time, its length and the speed (the start
        // is fixed): at 480 Hz it changes only every 8th step unless the speed is ramping, so an
        // unchanged plan is kept (read from the plan itself, so a restored state decides alike).
        let unchanged = self.plan.start_time == first
            && self.plan.len() == frames
            && self.plan.frames().first().is_some_and(|f| f.speed == speed);
        if unchanged {
            return;
        }
        self.plan.clear(first);
        for k in 0..frames {
            let tk = first + k as f64 * GaitPlan::DT;
            self.plan.push(PlanFrame {
                contact: self.contacts_at(tk.max(start), start),
                speed,
                base_height: self.base_height,
            });
        }
    }
    fn plan(&self) -> &GaitPlan {
        &self.plan
    }
    fn reset(&mut self) {
        self.start = None;
        self.speed = [0.0; 3];
        self.last_update = None;
        self.plan.clear(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_pairs_alternate_with_half_duty() {
        let g = TrotGait::new(0.5, 0.5, 0.4);
        let n = 1000;
        let mut stance = [0usize; 4];
        for k in 0..n {
            let c = g.contacts_at(k as f64 * 0.5 / n as f64, 0.0);
            assert_eq!(c[0], c[3], "FR and RL move together");
            assert_eq!(c[1], c[2], "FL and RR move together");
            assert_ne!(c[0], c[1], "the pairs alternate");
            for l in 0..4 {
                stance[l] += c[l] as usize;
            }
        }
        for s in stance {
            assert!((s as f64 / n as f64 - 0.5).abs() < 0.01);
        }
    }
}
