//! The controller's envelope and its safe behaviour outside it.
//!
//! A controller in a real toolchain meets states that are physically possible but that its
//! plans do not cover: a joint pushed past its limit (simulators' limits are soft), a trunk
//! tilted beyond the MPC's roll/pitch bound, a robot with no foot on the ground (lifted, or
//! falling). Walking on from such a state drives the legs with forces planned for feet that
//! carry no load. Instead the controller holds: a damped joint hold towards the pose it was in
//! (clamped into the joint limits), within the torque limits. When the state has been back
//! inside the envelope for [`RECOVERY_TIME`], it rises again from where it is and walks on.
//!
//! Detection uses only what the controller measures (joint angles, the trunk's orientation, the
//! feet's forward kinematics), never the plant's contact forces.

use crate::params;
use crate::robot::model::RobotModel;
use crate::robot::{NUM_JOINTS, NUM_LEGS};
use crate::stand_impedance::JointImpedance;
use nalgebra::Vector3;

/// Why the controller holds instead of walking: the FMU's Integer output `fault`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Fault {
    /// Inside the envelope.
    #[default]
    None,
    /// A joint angle is outside its URDF limits by more than [`params::JOINT_LIMIT_TOLERANCE`].
    JointBeyondLimit,
    /// The trunk's tilt (angle between its z axis and the world's) exceeds the MPC's roll and
    /// pitch bound [`params::MPC_ROLL_PITCH_LIMIT`]: the MPC's plans start outside their bounds.
    TrunkTilted,
    /// No foot has been on the ground for [`NO_FOOT_LOADED_TIME`].
    NoFootLoaded,
}

impl Fault {
    /// Every fault, in code order.
    pub const ALL: [Fault; 4] = [
        Fault::None,
        Fault::JointBeyondLimit,
        Fault::TrunkTilted,
        Fault::NoFootLoaded,
    ];

    pub const fn code(self) -> i32 {
        match self {
            Fault::None => 0,
            Fault::JointBeyondLimit => 1,
            Fault::TrunkTilted => 2,
            Fault::NoFootLoaded => 3,
        }
    }

    pub fn from_code(code: i32) -> Option<Fault> {
        Fault::ALL.into_iter().find(|f| f.code() == code)
    }

    pub const fn description(self) -> &'static str {
        match self {
            Fault::None => "none: inside the controller's envelope",
            Fault::JointBeyondLimit => {
                "a joint is outside its URDF limits by more than 0.2 rad: damped hold, then rise again"
            }
            Fault::TrunkTilted => {
                "the trunk is tilted beyond the MPC's 30 degree roll/pitch bound: damped hold, then rise again"
            }
            Fault::NoFootLoaded => {
                "no foot has been on the ground for 0.5 s (lifted or falling): damped hold, then rise again"
            }
        }
    }
}

/// How long a state must stay back inside the envelope before the controller rises again. Half a
/// second is about three of the A1's sqrt(h/g) fall times (0.165 s): a trunk that is still
/// tipping over shows it within that time, so the rise does not start on a fall.
pub const RECOVERY_TIME: f64 = 0.5;

/// How long no foot may be on the ground before the controller holds. The dog's longest flight
/// phases (a gallop's) last about 0.1 s; five times that is no gait's flight but a lifted or
/// falling robot.
pub const NO_FOOT_LOADED_TIME: f64 = 0.5;

/// Speed (m/s) below which a foot is still, and so on the ground. A foot at rest in the world
/// frame is supported by something: a robot with no foot loaded is in free fall (or thrown), and
/// then every foot moves with the trunk, at g t after t seconds (0.15 m/s after 15 ms). A planted
/// foot of a walking robot moves a few cm/s in soft contact; a swing foot tenths of m/s and more.
/// What kinematics cannot tell is a robot lifted and held still in the air: its feet are still.
/// Its legs then push against nothing, extend to their limits and give
/// [`Fault::JointBeyondLimit`] instead.
pub const STILL_FOOT_SPEED: f64 = 0.15;

/// Tilt (rad) below which a tilted trunk is back inside the envelope: half the MPC's bound, so a
/// trunk oscillating around the bound does not toggle the hold.
pub const RECOVERY_TILT: f64 = 0.5 * params::MPC_ROLL_PITCH_LIMIT;

/// The trunk's tilt (rad) from a unit quaternion (w, x, y, z): the angle between its z axis and
/// the world's, acos(1 - 2 (x^2 + y^2)).
pub fn tilt(quat_wxyz: &[f64; 4]) -> f64 {
    let [_, x, y, _] = *quat_wxyz;
    (1.0 - 2.0 * (x * x + y * y)).clamp(-1.0, 1.0).acos()
}

/// The worst joint-limit violation: the joint, and how far outside its limits it is (rad).
pub fn worst_joint_excess(model: &RobotModel, q: &[f64; NUM_JOINTS]) -> (usize, f64) {
    let mut worst = (0, f64::NEG_INFINITY);
    for (j, &x) in q.iter().enumerate() {
        let l = &model.limits[j];
        let excess = (l.lower - x).max(x - l.upper);
        if excess > worst.1 {
            worst = (j, excess);
        }
    }
    worst
}

/// The envelope check and the hold, with their timers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FaultMonitor {
    /// The fault the controller is holding for (None while inside the envelope).
    pub active: Fault,
    /// Since when the state has been back inside the envelope, while holding.
    clear_since: Option<f64>,
    /// Since when no foot has been on the ground.
    no_foot_since: Option<f64>,
    /// The joint pose the hold damps towards (inside the limits).
    hold_pose: [f64; NUM_JOINTS],
    /// Holds entered since the start.
    pub holds: u64,
}

/// What [`FaultMonitor::check`] decided this step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Inside the envelope: control as usual.
    Control,
    /// Holding for this fault (`entered`: the hold began at this step).
    Hold { fault: Fault, entered: bool },
    /// Back inside the envelope long enough: rise again from the current pose.
    Recover,
}

impl FaultMonitor {
    /// Which fault the measured state shows now (joint limits first: a joint past its limit is
    /// the most direct sign of a leg driven against nothing). `hysteresis` widens the envelope's
    /// way back in: while holding, the tilt must fall below [`RECOVERY_TILT`] and the joints
    /// inside their limits proper.
    fn fault_now(
        &self,
        model: &RobotModel,
        q: &[f64; NUM_JOINTS],
        quat: &[f64; 4],
        t: f64,
    ) -> Fault {
        let holding = self.active != Fault::None;
        let (joint_tolerance, tilt_limit) = if holding {
            (0.0, RECOVERY_TILT)
        } else {
            (params::JOINT_LIMIT_TOLERANCE, params::MPC_ROLL_PITCH_LIMIT)
        };
        if worst_joint_excess(model, q).1 > joint_tolerance {
            return Fault::JointBeyondLimit;
        }
        if tilt(quat) > tilt_limit {
            return Fault::TrunkTilted;
        }
        let no_foot_for = self.no_foot_since.map_or(0.0, |since| t - since);
        if no_foot_for >= NO_FOOT_LOADED_TIME {
            return Fault::NoFootLoaded;
        }
        Fault::None
    }

    /// The state check at the start of a step.
    pub fn check(
        &mut self,
        model: &RobotModel,
        q: &[f64; NUM_JOINTS],
        quat: &[f64; 4],
        t: f64,
    ) -> Verdict {
        let now = self.fault_now(model, q, quat, t);
        if self.active == Fault::None {
            if now == Fault::None {
                return Verdict::Control;
            }
            self.active = now;
            self.clear_since = None;
            self.holds += 1;
            for j in 0..NUM_JOINTS {
                let l = &model.limits[j];
                self.hold_pose[j] = q[j].clamp(l.lower, l.upper);
            }
            return Verdict::Hold {
                fault: now,
                entered: true,
            };
        }
        if now != Fault::None {
            self.clear_since = None;
            // The most recent cause is the one to report.
            self.active = now;
            return Verdict::Hold {
                fault: now,
                entered: false,
            };
        }
        let since = *self.clear_since.get_or_insert(t);
        if t - since >= RECOVERY_TIME {
            self.active = Fault::None;
            self.clear_since = None;
            self.no_foot_since = None;
            return Verdict::Recover;
        }
        Verdict::Hold {
            fault: self.active,
            entered: false,
        }
    }

    /// Track whether any foot is on the ground (still, see [`STILL_FOOT_SPEED`]), from the feet's
    /// world velocities of this step's forward kinematics.
    pub fn observe_feet(&mut self, t: f64, velocity: &[Vector3<f64>; NUM_LEGS]) {
        if velocity.iter().any(|v| v.norm() < STILL_FOOT_SPEED) {
            self.no_foot_since = None;
        } else {
            self.no_foot_since.get_or_insert(t);
        }
    }

    /// The hold's torques: a joint PD towards the hold pose with zero rate, clamped to the
    /// torque limits. `impedance`: the standing controller's.
    pub fn hold_torques(
        &self,
        model: &RobotModel,
        q: &[f64; NUM_JOINTS],
        qd: &[f64; NUM_JOINTS],
        impedance: &JointImpedance,
    ) -> [f64; NUM_JOINTS] {
        let error: [f64; NUM_JOINTS] = std::array::from_fn(|j| self.hold_pose[j] - q[j]);
        let error_rate: [f64; NUM_JOINTS] = std::array::from_fn(|j| -qd[j]);
        let tau = impedance.torques(&error, &error_rate);
        std::array::from_fn(|j| {
            let effort = model.limits[j].effort;
            tau[j].clamp(-effort, effort)
        })
    }
}

/// As its [`Fault::code`].
impl crate::snapshot::Snapshot for Fault {
    fn save(&self, out: &mut Vec<u8>) {
        i64::from(self.code()).save(out);
    }
    fn restore(
        &mut self,
        input: &mut crate::snapshot::Reader<'_>,
    ) -> Result<(), crate::snapshot::SnapshotError> {
        let mut code = 0i64;
        code.restore(input)?;
        *self = i32::try_from(code).ok().and_then(Fault::from_code).ok_or(
            crate::snapshot::SnapshotError::Invalid {
                what: "fault code",
                value: code as u64,
            },
        )?;
        Ok(())
    }
}

crate::snapshot::snapshot_fields!(FaultMonitor {
    active,
    clear_since,
    no_foot_since,
    hold_pose,
    holds,
});
