//! The controller behind the FMU: sensors and command in, joint torques out.
//!
//! It first stands the robot up: a joint PD to the standing pose of `robots/<name>.toml`, reached
//! along a smooth (quintic, zero velocity and acceleration at both ends) path from the pose
//! measured at the first step, plus gravity compensation from the Rust dynamics with the weight
//! shared by the four stance feet. Then the locomotion pipeline (`locomotion.rs`) walks.
//!
//! Inputs are admitted in three grades: non-finite numbers and quaternions that are no rotation
//! are errors; commands outside their range are clamped and quaternions slightly off unit norm
//! are normalised (both reported in [`StepHealth`]); physically possible states outside the
//! controller's envelope put it in the safe hold of `fault.rs`, from which it rises again.

use crate::command::{Command, Sensors};
use crate::fault::{Fault, FaultMonitor, Verdict};
use crate::gait::trot::TrotGait;
use crate::locomotion::{Diagnostics, Gait, JointOutput, Locomotion};
use crate::params::{self, RealParam};
use crate::reference::swing::quintic_smoothstep;
use crate::robot::config::{RobotConfig, RobotFiles};
use crate::robot::dynamics::DynamicsWorkspace;
use crate::robot::error::RobotError;
use crate::robot::model::RobotModel;
use crate::robot::NUM_JOINTS;
use crate::snapshot::{Reader, Snapshot, SnapshotError};
use crate::stand_impedance::{
    stance_torques, trunk_above_feet, trunk_bandwidth, trunk_impedance_wrench, JointImpedance,
};
use std::path::Path;

/// Settings of the standing controller; defaults and ranges are in [`crate::params`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandSettings {
    /// Closed-loop bandwidth of every joint mode (rad/s) of the impedance of `stand_impedance.rs`.
    pub bandwidth: f64,
    /// Damping ratio of every joint mode and of the rise's trunk loop.
    pub damping_ratio: f64,
    pub rise_time: f64,
    /// Locomotion starts this long after the rise ends.
    pub start_delay: f64,
}

impl Default for StandSettings {
    fn default() -> Self {
        StandSettings {
            bandwidth: params::STAND_BANDWIDTH.default,
            damping_ratio: params::STAND_DAMPING_RATIO.default,
            rise_time: params::STAND_RISE_TIME.default,
            start_delay: params::LOCOMOTION_START_DELAY.default,
        }
    }
}

pub use crate::gait::GaitChoice;

/// Where the motion-matching planner's motion comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum MotionData {
    /// A folder of BVH clips (parsed and built at load), with an optional manifest of usable
    /// frame ranges (the format of `../shared/mocap/manifest.csv`).
    Clips {
        dir: std::path::PathBuf,
        manifest: Option<std::path::PathBuf>,
    },
    /// A database saved by `gaits database` (loaded, not rebuilt).
    Database(std::path::PathBuf),
}

impl MotionData {
    pub fn load(&self) -> Result<crate::mocap::database::MotionDatabase, ControllerError> {
        use crate::mocap::database::{DatabaseOptions, MotionDatabase};
        match self {
            MotionData::Clips { dir, manifest } => {
                Ok(MotionDatabase::build(dir, manifest.as_deref(), &DatabaseOptions::default())?.0)
            }
            MotionData::Database(path) => Ok(MotionDatabase::load(path)?),
        }
    }
}

/// Everything configurable about the controller.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSettings {
    pub stand: StandSettings,
    pub gait: GaitChoice,
    pub joint_output: JointOutput,
    /// The WBC's QP solver: the dense active set (default) or Clarabel (the reference path).
    pub wbc_solver: crate::wbc::WbcSolver,
    /// The MPC's QP solver: the dual active set on the Riccati recursion (default), the Riccati
    /// interior point, or Clarabel (the reference path).
    pub mpc_solver: crate::mpc::MpcSolver,
    /// Write every MPC and WBC QP to this folder (diagnostic; allocates while writing).
    pub qp_dump_dir: Option<std::path::PathBuf>,
    /// Motion for the motion-matching gait (required by it, ignored by the others).
    pub motion: Option<MotionData>,
}

impl Default for ControllerSettings {
    fn default() -> Self {
        ControllerSettings {
            stand: StandSettings::default(),
            gait: GaitChoice::Stand,
            joint_output: JointOutput::Held,
            wbc_solver: crate::wbc::WbcSolver::ActiveSet,
            mpc_solver: crate::mpc::MpcSolver::ActiveSet,
            qp_dump_dir: None,
            motion: None,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ControllerError {
    #[error(transparent)]
    Robot(#[from] RobotError),
    #[error("setting {name} = {value} is out of range [{min}, {max}]")]
    SettingOutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("input {name} = {value} rejected: {reason}")]
    BadInput {
        name: String,
        value: f64,
        reason: String,
    },
    #[error("motion data: {0}")]
    Motion(#[from] crate::mocap::MocapError),
    #[error(transparent)]
    MotionMatching(#[from] crate::gait::motion_matching::MotionMatchingError),
    #[error("gait motion_matching needs motion data (mocap_dir or the packed default)")]
    NoMotionData,
    #[error("cannot write QP dumps: {0}")]
    Dump(#[from] std::io::Error),
    #[error("time {t} is not after the previous step's time {previous}")]
    TimeWentBack { t: f64, previous: f64 },
}

#[derive(Clone)]
pub struct Controller {
    model: RobotModel,
    config: RobotConfig,
    settings: StandSettings,
    full_settings: ControllerSettings,
    locomotion: Option<Locomotion>,
    locomotion_started: bool,
    workspace: DynamicsWorkspace,
    /// Scratch for the forward kinematics of the rise's joint reference.
    reference_workspace: DynamicsWorkspace,
    /// Time and joint angles at the first step: the start of the rise.
    start: Option<(f64, [f64; NUM_JOINTS])>,
    last_time: Option<f64>,
    tau: [f64; NUM_JOINTS],
    fault: FaultMonitor,
    health: StepHealth,
}

/// What the last [`Controller::step`] admitted short of an error, and the controller's fault.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepHealth {
    /// The fault the controller holds for ([`Fault::None`] while it controls as usual).
    pub fault: Fault,
    /// The hold began at this step.
    pub fault_entered: bool,
    /// The controller left a hold at this step and rises again.
    pub recovered: bool,
    /// The commands that were clamped into their range (vx, vy, wz).
    pub command_clamped: [bool; 3],
    /// The measured quaternion's norm, when it was normalised (off unit by more than rounding).
    pub quaternion_normalised: Option<f64>,
}

fn check_setting(p: &RealParam, value: f64) -> Result<(), ControllerError> {
    if p.accepts(value) {
        Ok(())
    } else {
        Err(ControllerError::SettingOutOfRange {
            name: p.name,
            value,
            min: p.min,
            max: p.max,
        })
    }
}

/// A finite command inside its range, clamped into it if outside (`None`: it was inside).
fn clamp_command(p: &RealParam, value: f64) -> Result<(f64, bool), ControllerError> {
    if !value.is_finite() {
        return Err(ControllerError::BadInput {
            name: p.name.to_string(),
            value,
            reason: "not a finite number".into(),
        });
    }
    let clamped = value.clamp(p.min, p.max);
    Ok((clamped, clamped != value))
}

impl Controller {
    pub fn new(
        model: RobotModel,
        config: RobotConfig,
        settings: StandSettings,
    ) -> Result<Self, ControllerError> {
        Self::with_settings(
            model,
            config,
            ControllerSettings {
                stand: settings,
                ..Default::default()
            },
        )
    }

    pub fn with_settings(
        model: RobotModel,
        config: RobotConfig,
        full: ControllerSettings,
    ) -> Result<Self, ControllerError> {
        let settings = full.stand;
        check_setting(&params::STAND_BANDWIDTH, settings.bandwidth)?;
        check_setting(&params::STAND_DAMPING_RATIO, settings.damping_ratio)?;
        check_setting(&params::STAND_RISE_TIME, settings.rise_time)?;
        let mut workspace = DynamicsWorkspace::new();
        let locomotion = Self::build_locomotion(&model, &config, &full, &mut workspace)?;
        Ok(Controller {
            model,
            config,
            settings,
            full_settings: full,
            locomotion,
            locomotion_started: false,
            workspace,
            reference_workspace: DynamicsWorkspace::new(),
            start: None,
            last_time: None,
            tau: [0.0; NUM_JOINTS],
            fault: FaultMonitor::default(),
            health: StepHealth::default(),
        })
    }

    fn build_locomotion(
        model: &RobotModel,
        config: &RobotConfig,
        full: &ControllerSettings,
        ws: &mut DynamicsWorkspace,
    ) -> Result<Option<Locomotion>, ControllerError> {
        let gait = match full.gait {
            GaitChoice::Stand => return Ok(None),
            GaitChoice::MotionMatching => {
                let data = full.motion.as_ref().ok_or(ControllerError::NoMotionData)?;
                let db = std::sync::Arc::new(data.load()?);
                let mm = crate::gait::motion_matching::MotionMatching::new(
                    db,
                    config,
                    Default::default(),
                )?;
                Gait::MotionMatching(Box::new(mm))
            }
            GaitChoice::Trot => Gait::Trot(Box::new(TrotGait::new(
                config.trot.period,
                params::TROT_DUTY_FACTOR,
                config.stand.base_height,
            ))),
        };
        Ok(Some(Locomotion::new(
            model,
            config,
            gait,
            full.joint_output,
            crate::locomotion::QpSolvers {
                mpc: full.mpc_solver,
                wbc: full.wbc_solver,
            },
            full.qp_dump_dir.as_deref(),
            ws,
        )?))
    }

    /// Load `<robots_dir>/<name>.toml` and its URDF.
    pub fn load(
        robots_dir: &Path,
        name: &str,
        settings: StandSettings,
    ) -> Result<Self, ControllerError> {
        Self::load_with_settings(
            robots_dir,
            name,
            ControllerSettings {
                stand: settings,
                ..Default::default()
            },
        )
    }

    /// Load with the full settings (gait source, joint output, QP dumps).
    pub fn load_with_settings(
        robots_dir: &Path,
        name: &str,
        settings: ControllerSettings,
    ) -> Result<Self, ControllerError> {
        let files = RobotFiles::in_dir(robots_dir, name)?;
        let config = RobotConfig::from_file(&files.config)?;
        let model = RobotModel::from_urdf_file(&files.urdf)?;
        Self::with_settings(model, config, settings)
    }

    /// Diagnostics of the locomotion pipeline (all zero while standing).
    pub fn diagnostics(&self) -> Diagnostics {
        self.locomotion
            .as_ref()
            .map(|l| l.diagnostics)
            .unwrap_or_default()
    }

    pub fn controller_settings(&self) -> &ControllerSettings {
        &self.full_settings
    }

    pub fn model(&self) -> &RobotModel {
        &self.model
    }
    pub fn config(&self) -> &RobotConfig {
        &self.config
    }
    pub fn settings(&self) -> &StandSettings {
        &self.settings
    }
    /// The most recent torques.
    pub fn torques(&self) -> &[f64; NUM_JOINTS] {
        &self.tau
    }

    /// Back to the state right after construction.
    pub fn reset(&mut self) {
        self.start = None;
        self.last_time = None;
        self.tau = [0.0; NUM_JOINTS];
        self.locomotion_started = false;
        self.fault = FaultMonitor::default();
        self.health = StepHealth::default();
        // Fresh solvers, so a run after a reset repeats the first bit for bit.
        if let Ok(l) = Self::build_locomotion(
            &self.model,
            &self.config,
            &self.full_settings,
            &mut self.workspace,
        ) {
            self.locomotion = l;
        }
    }

    /// The admitted inputs: non-finite values and quaternions that are no rotation are errors
    /// (naming the input); commands are clamped into their ranges and the quaternion normalised,
    /// each recorded in `health`. Joint angles outside their limits are admitted: they are a
    /// state ([`Fault::JointBeyondLimit`]), not a wrong input.
    pub fn admit(
        &self,
        sensors: &Sensors,
        command: &Command,
        health: &mut StepHealth,
    ) -> Result<(Sensors, Command), ControllerError> {
        let (vx, cx) = clamp_command(&params::COMMAND_VX, command.vx)?;
        let (vy, cy) = clamp_command(&params::COMMAND_VY, command.vy)?;
        let (wz, cz) = clamp_command(&params::COMMAND_WZ, command.wz)?;
        health.command_clamped = [cx, cy, cz];
        let groups: [(&str, &[f64], f64); 6] = [
            (
                "base.p",
                &sensors.base_position_world,
                params::BASE_POSITION_BOUND,
            ),
            ("base.quat", &sensors.base_quat_wxyz, 2.0),
            (
                "base.v",
                &sensors.base_velocity_world,
                params::BASE_VELOCITY_BOUND,
            ),
            (
                "base.w",
                &sensors.base_angular_velocity_body,
                params::BASE_ANGULAR_VELOCITY_BOUND,
            ),
            ("q", &sensors.q, params::JOINT_ANGLE_BOUND),
            ("qd", &sensors.qd, params::JOINT_RATE_BOUND),
        ];
        for (name, values, bound) in groups {
            for (i, &x) in values.iter().enumerate() {
                if !x.is_finite() {
                    return Err(ControllerError::BadInput {
                        name: format!("{name}[{}]", i + 1),
                        value: x,
                        reason: "not a finite number".into(),
                    });
                }
                if x.abs() > bound {
                    return Err(ControllerError::BadInput {
                        name: format!("{name}[{}]", i + 1),
                        value: x,
                        reason: format!("beyond {bound}, no measurement of a legged robot"),
                    });
                }
            }
        }
        let n = sensors
            .base_quat_wxyz
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        if (n - 1.0).abs() > params::QUATERNION_NORM_TOLERANCE {
            return Err(ControllerError::BadInput {
                name: "base.quat".into(),
                value: n,
                reason: format!(
                    "expected a unit quaternion (w, x, y, z); its norm is off by more than {} and \
                     it is not taken for a rotation",
                    params::QUATERNION_NORM_TOLERANCE
                ),
            });
        }
        let mut admitted = *sensors;
        // A quaternion unit to rounding is used as it is (dividing by its norm would change its
        // last bits, and every result after them).
        if (n - 1.0).abs() > params::QUATERNION_ROUNDING {
            health.quaternion_normalised = Some(n);
            for x in admitted.base_quat_wxyz.iter_mut() {
                *x /= n;
            }
        }
        Ok((admitted, Command { vx, vy, wz }))
    }

    /// What the last step admitted short of an error, and the fault the controller holds for.
    pub fn health(&self) -> &StepHealth {
        &self.health
    }

    /// The standing law's and the hold's bandwidth and damping ratio: tunable during a run (they
    /// act from the next step).
    pub fn set_stand_gains(
        &mut self,
        bandwidth: f64,
        damping_ratio: f64,
    ) -> Result<(), ControllerError> {
        check_setting(&params::STAND_BANDWIDTH, bandwidth)?;
        check_setting(&params::STAND_DAMPING_RATIO, damping_ratio)?;
        self.settings.bandwidth = bandwidth;
        self.settings.damping_ratio = damping_ratio;
        self.full_settings.stand = self.settings;
        Ok(())
    }

    /// The WBC's task weights: tunable during a run (they act from the next WBC solve).
    pub fn set_wbc_weights(
        &mut self,
        weights: crate::wbc::WbcWeights,
    ) -> Result<(), ControllerError> {
        check_setting(&params::WBC_WEIGHT_BASE, weights.base)?;
        check_setting(&params::WBC_WEIGHT_SWING, weights.swing)?;
        check_setting(&params::WBC_WEIGHT_FORCE, weights.force)?;
        if let Some(l) = self.locomotion.as_mut() {
            l.set_wbc_weights(weights);
        }
        Ok(())
    }

    /// One control step at time `t` (s). Allocates nothing.
    pub fn step(
        &mut self,
        t: f64,
        sensors: &Sensors,
        command: &Command,
    ) -> Result<&[f64; NUM_JOINTS], ControllerError> {
        if !t.is_finite() {
            return Err(ControllerError::BadInput {
                name: "time".into(),
                value: t,
                reason: "not a finite number".into(),
            });
        }
        let mut health = StepHealth::default();
        let (admitted, command) = self.admit(sensors, command, &mut health)?;
        let sensors = &admitted;
        let command = &command;
        if let Some(previous) = self.last_time {
            if t < previous {
                return Err(ControllerError::TimeWentBack { t, previous });
            }
        }
        self.last_time = Some(t);
        match self
            .fault
            .check(&self.model, &sensors.q, &sensors.base_quat_wxyz, t)
        {
            Verdict::Control => {}
            Verdict::Hold { fault, entered } => {
                health.fault = fault;
                health.fault_entered = entered;
                self.health = health;
                self.hold(sensors);
                return Ok(&self.tau);
            }
            Verdict::Recover => {
                // Rise again from where the robot is, then walk after the usual delay.
                health.recovered = true;
                self.start = Some((t, sensors.q));
                self.locomotion_started = false;
            }
        }
        self.health = health;
        let (t0, q0) = *self.start.get_or_insert((t, sensors.q));
        // Once walking, the standing law is not needed: skip its dynamics (hot path).
        if self.locomotion_started {
            if let Some(loco) = self.locomotion.as_mut() {
                self.tau = *loco.step(&self.model, &mut self.workspace, t, sensors, command);
                if loco.kinematics_updated_this_tick() {
                    self.observe_feet(t, sensors);
                }
                return Ok(&self.tau);
            }
        }
        // The rise's progress along the quintic smoothstep, and its rate per second.
        let (s, ds_dx, _) =
            quintic_smoothstep(((t - t0) / self.settings.rise_time).clamp(0.0, 1.0));
        let stand = &self.config.stand.joint_angles;
        let (q, v) = sensors.state_vectors();
        self.workspace.kinematics.update(&self.model, &q, &v);
        self.workspace.compute_mass_matrix(&self.model);
        self.workspace.compute_gravity(&self.model);
        self.workspace.compute_feet(&self.model);
        let impedance = self.stand_impedance();

        let mut stand_tau = [0.0; NUM_JOINTS];
        let ds = if self.settings.rise_time > 0.0 {
            ds_dx / self.settings.rise_time
        } else {
            0.0
        };
        let q_reference: [f64; NUM_JOINTS] =
            std::array::from_fn(|j| q0[j] + s * (stand[j] - q0[j]));
        let error: [f64; NUM_JOINTS] = std::array::from_fn(|j| q_reference[j] - sensors.q[j]);
        let error_rate: [f64; NUM_JOINTS] =
            std::array::from_fn(|j| ds * (stand[j] - q0[j]) - sensors.qd[j]);
        let tau_joints = impedance.torques(&error, &error_rate);
        // The trunk where the joint reference puts it above the measured feet.
        let above_feet = trunk_above_feet(&self.model, &mut self.reference_workspace, &q_reference);
        let trunk_force = trunk_impedance_wrench(
            &self.workspace,
            &v,
            &above_feet,
            trunk_bandwidth(),
            self.settings.damping_ratio,
        );
        let tau_stance = stance_torques(&self.workspace, &trunk_force);
        for j in 0..NUM_JOINTS {
            let effort = self.model.limits[j].effort;
            stand_tau[j] = (tau_joints[j] + tau_stance[j]).clamp(-effort, effort);
        }
        self.tau = stand_tau;
        self.observe_feet(t, sensors);
        if let Some(loco) = self.locomotion.as_mut() {
            if t - t0 >= self.settings.rise_time + self.settings.start_delay {
                loco.reset(stand_tau);
                self.locomotion_started = true;
                self.tau = *loco.step(&self.model, &mut self.workspace, t, sensors, command);
            }
        }
        Ok(&self.tau)
    }

    /// The safe hold of `fault.rs`. Walking stops; it restarts after the next rise.
    fn hold(&mut self, sensors: &Sensors) {
        self.locomotion_started = false;
        let (q, v) = sensors.state_vectors();
        self.workspace.kinematics.update(&self.model, &q, &v);
        self.workspace.compute_mass_matrix(&self.model);
        self.workspace.compute_feet(&self.model);
        self.observe_feet(self.last_time.unwrap_or(0.0), sensors);
        let impedance = self.stand_impedance();
        self.tau = self
            .fault
            .hold_torques(&self.model, &sensors.q, &sensors.qd, &impedance);
    }

    /// The standing law's and the hold's joint impedance at this step (the mass matrix up to date).
    fn stand_impedance(&self) -> JointImpedance {
        JointImpedance::new(
            &self.workspace,
            self.settings.bandwidth,
            self.settings.damping_ratio,
        )
    }

    /// Feed the feet of this step's forward kinematics (the workspace is up to date) to the
    /// fault monitor.
    fn observe_feet(&mut self, t: f64, sensors: &Sensors) {
        let (_, v) = sensors.state_vectors();
        let ws = &self.workspace;
        let velocity = std::array::from_fn(|l| ws.foot_jacobian[l] * v);
        self.fault.observe_feet(t, &velocity);
    }
}

impl std::fmt::Debug for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Controller")
            .field("robot", &self.model.name)
            .field("settings", &self.full_settings)
            .field("locomotion_started", &self.locomotion_started)
            .field("tau", &self.tau)
            .finish()
    }
}

// -------------------------------------------------------------------------------------------------
// Run-time state as bytes (fmi2SerializeFMUstate / fmi2DeSerializeFMUstate); see `snapshot.rs`.
// -------------------------------------------------------------------------------------------------

crate::snapshot::snapshot_fields!(StepHealth {
    fault,
    fault_entered,
    recovered,
    command_clamped,
    quaternion_normalised,
});

impl Controller {
    /// The run-time state as a blob, into `out` (replacing its contents). Allocates.
    pub fn save_state(&self, out: &mut Vec<u8>) {
        crate::snapshot::write_blob(out, |out| {
            self.save_identity(out);
            self.save_fields(out);
        });
    }

    /// Continue from a state saved by [`Self::save_state`] of a controller with the same robot
    /// and settings: afterwards this controller steps bit for bit as that one would have (the
    /// tunable settings, the standing gains and the WBC weights, come from the state). A blob
    /// that is truncated, corrupted, of another format version or made for another robot or
    /// other settings is refused, and this controller is left as it was.
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<(), SnapshotError> {
        let mut input = crate::snapshot::open_blob(bytes)?;
        self.check_identity(&mut input)?;
        let mut backup = Vec::new();
        self.save_fields(&mut backup);
        let restored = self.restore_fields(&mut input).and_then(|_| input.finish());
        if restored.is_err() {
            // Cannot fail: the backup is this controller's own state.
            let _ = self.restore_fields(&mut Reader::new(&backup));
        }
        restored
    }

    /// The choices the state only fits: robot, gait source, solvers, joint output.
    fn identity_names(&self) -> [(&'static str, String); 5] {
        let s = &self.full_settings;
        let gait = GaitChoice::NAMES[match s.gait {
            GaitChoice::Stand => 0,
            GaitChoice::Trot => 1,
            GaitChoice::MotionMatching => 2,
        }];
        [
            ("robot", self.model.name.clone()),
            ("gait", gait.to_string()),
            ("MPC solver", format!("{:?}", s.mpc_solver)),
            ("WBC solver", format!("{:?}", s.wbc_solver)),
            ("joint output", format!("{:?}", s.joint_output)),
        ]
    }

    /// The timing of the rise and the start, which the state also only fits.
    fn identity_values(&self) -> [(&'static str, f64); 2] {
        let s = &self.settings;
        [("rise time", s.rise_time), ("start delay", s.start_delay)]
    }

    fn save_identity(&self, out: &mut Vec<u8>) {
        for (_, name) in &self.identity_names() {
            crate::snapshot::write_str(out, name);
        }
        for (_, value) in &self.identity_values() {
            value.save(out);
        }
    }

    fn check_identity(&self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        use crate::snapshot::expect_same;
        for (what, name) in &self.identity_names() {
            expect_same(what, input.str()?, name.as_str())?;
        }
        for (what, value) in self.identity_values() {
            let mut saved = 0.0;
            saved.restore(input)?;
            expect_same(what, saved, value)?;
        }
        Ok(())
    }

    fn save_fields(&self, out: &mut Vec<u8>) {
        let Controller {
            locomotion,
            locomotion_started,
            start,
            last_time,
            tau,
            fault,
            health,
            // The standing gains are saved (they may be tuned while running); the rest of the
            // settings and the robot are as built (checked by the identity).
            settings,
            model: _,
            config: _,
            full_settings: _,
            // Recomputed from the sensors at every tick before it is read.
            workspace: _,
            reference_workspace: _,
        } = self;
        locomotion.is_some().save(out);
        if let Some(l) = locomotion {
            l.save(out);
        }
        locomotion_started.save(out);
        start.save(out);
        last_time.save(out);
        tau.save(out);
        fault.save(out);
        health.save(out);
        settings.bandwidth.save(out);
        settings.damping_ratio.save(out);
    }

    fn restore_fields(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        let mut has_locomotion = false;
        has_locomotion.restore(input)?;
        crate::snapshot::expect_same("locomotion", has_locomotion, self.locomotion.is_some())?;
        if let Some(l) = self.locomotion.as_mut() {
            l.restore(input)?;
        }
        self.locomotion_started.restore(input)?;
        self.start.restore(input)?;
        self.last_time.restore(input)?;
        self.tau.restore(input)?;
        self.fault.restore(input)?;
        self.health.restore(input)?;
        self.settings.bandwidth.restore(input)?;
        self.settings.damping_ratio.restore(input)?;
        self.full_settings.stand = self.settings;
        Ok(())
    }
}
