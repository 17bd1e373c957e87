//! Locomotion: the multi-rate pipeline gait source -> references -> MPC -> WBC -> joint output.
//!
//! Rates are counted in 480 Hz ticks, never inferred from floating-point time: the WBC runs every
//! 4 ticks (120 Hz) and the MPC every 16 (30 Hz); the gait source is updated every tick and
//! replans when it chooses. After construction nothing here allocates (QP dumping aside).

use crate::command::{Command, Sensors};
use crate::gait::plan::{GaitPlan, GaitSource, StandTail, SwingWindow};
use crate::gait::trot::TrotGait;
use crate::leg_odometry::{mean_planted_velocity, VelocityBias};
use crate::mpc::disturbance::{DisturbanceBounds, DisturbanceEstimate};
use crate::mpc::model::{roll_pitch_yaw, unwrap_angle, yaw_rotation, RigidBody};
use crate::mpc::{Mpc, MpcInputs, MpcSolver, MpcState, HORIZON};
use crate::params;
use crate::qp::dump::QpDumper;
use crate::qp::SolveSummary;
use crate::reference::base::{integrate_base_reference, BaseReferencePoint};
use crate::reference::foothold::{raibert_foothold, FootholdInput};
use crate::reference::ground::GroundPlane;
use crate::reference::lateral_sway::lip_lateral_sway;
use crate::robot::config::RobotConfig;
use crate::robot::dynamics::{composite_body, DynamicsWorkspace};
use crate::robot::kinematics::{ConfigVector, VelocityVector};
use crate::robot::model::RobotModel;
use crate::robot::{NUM_JOINTS, NUM_LEGS};
use crate::snapshot::{read_tag, snapshot_fields, Reader, Snapshot, SnapshotError};
use crate::wbc::qp::WbcWeights;
use crate::wbc::targets::{base_target, swing_foot_acceleration, BaseTargetInput, SwingFootInput};
use crate::wbc::{Wbc, WbcInputs};
use nalgebra::Vector3;

/// Ticks of the plant rate per WBC and per MPC update.
pub const TICKS_PER_WBC: u64 = (params::PLANT_RATE_HZ / params::WBC_RATE_HZ) as u64;
pub const TICKS_PER_MPC: u64 = (params::PLANT_RATE_HZ / params::MPC_RATE_HZ) as u64;

/// How the 120 Hz WBC torque becomes the 480 Hz joint command.
///
/// Measured (Aliengo, trot 0.5 m/s, 10 s in MuJoCo, window after start-up): forward-velocity RMS
/// error 0.0208 m/s held vs 0.0203 m/s pd, trunk height RMS error against the reference 0.2 mm
/// vs 0.3 mm, planar position 1.9 mm both. No difference that matters, so `Held`, which has no
/// extra gains, is the default.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointOutput {
    /// Hold the WBC torque until the next WBC solve.
    Held,
    /// The WBC torque plus a joint PD towards the WBC's accelerations integrated from the state
    /// measured at the WBC tick.
    IntegratedPd,
}

crate::choice::named_choices!(JointOutput {
    Held => "held",
    IntegratedPd => "pd",
});

/// The selectable gait sources.
#[derive(Debug, Clone)]
pub enum Gait {
    Trot(Box<TrotGait>),
    MotionMatching(Box<crate::gait::motion_matching::MotionMatching>),
}

impl Gait {
    fn source(&mut self) -> &mut dyn GaitSource {
        match self {
            Gait::Trot(g) => g.as_mut(),
            Gait::MotionMatching(g) => g.as_mut(),
        }
    }
    fn plan(&self) -> &GaitPlan {
        match self {
            Gait::Trot(g) => g.plan(),
            Gait::MotionMatching(g) => g.plan(),
        }
    }
    fn stance_half_width(&self) -> Option<f64> {
        match self {
            Gait::Trot(g) => g.stance_half_width(),
            Gait::MotionMatching(g) => g.stance_half_width(),
        }
    }
}

/// A tag byte (0 trot, 1 motion matching), then the source's state. The variant is fixed by the
/// settings: a blob of the other one is refused.
impl Snapshot for Gait {
    fn save(&self, out: &mut Vec<u8>) {
        match self {
            Gait::Trot(g) => {
                0u8.save(out);
                g.save(out);
            }
            Gait::MotionMatching(g) => {
                1u8.save(out);
                g.save(out);
            }
        }
    }
    fn restore(&mut self, input: &mut Reader<'_>) -> Result<(), SnapshotError> {
        const NAMES: [&str; 2] = [
            crate::gait::GaitChoice::Trot.name(),
            crate::gait::GaitChoice::MotionMatching.name(),
        ];
        let tag = read_tag(input, "gait source tag", 2)?;
        match (tag, self) {
            (0, Gait::Trot(g)) => g.restore(input),
            (1, Gait::MotionMatching(g)) => g.restore(input),
            (_, this) => Err(SnapshotError::Mismatch {
                what: "gait source",
                saved: NAMES[tag as usize].into(),
                current: NAMES[matches!(this, Gait::MotionMatching(_)) as usize].into(),
            }),
        }
    }
}

/// Diagnostics of the locomotion pipeline (FMU outputs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Diagnostics {
    pub contact: [bool; NUM_LEGS],
    /// MPC forces in force now, world frame (N).
    pub f_mpc: [f64; 12],
    /// Base (trunk origin) reference position and velocity, world.
    pub ref_position: [f64; 3],
    pub ref_velocity: [f64; 3],
    /// Planner speed (vx, vy, wz) in force now.
    pub planned_speed: [f64; 3],
    /// The external load the MPC estimates its model misses (mpc/disturbance.rs): force (N) at
    /// the COM, then torque (N·m) about it, world frame.
    pub load: [f64; 6],
    /// The measured base velocity's estimated error (m/s, world; leg_odometry.rs).
    pub velocity_bias: [f64; 3],
    pub mpc: SolveSummary,
    pub wbc: SolveSummary,
    /// MPC and WBC failures that used the fallback.
    pub fallbacks: u64,
}

snapshot_fields!(Diagnostics {
    contact,
    f_mpc,
    ref_position,
    ref_velocity,
    planned_speed,
    load,
    velocity_bias,
    mpc,
    wbc,
    fallbacks,
});

/// Per-foot swing bookkeeping.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct FootState {
    in_contact: bool,
    lift_off_position: Vector3<f64>,
    /// When the current swing began (s). The plan cannot tell once the swing is under way: a
    /// motion-matching replan publishes a plan that starts at the replan time, so a swing
    /// that began before it seems to begin then, and its curve would restart from the top.
    lift_off_time: f64,
    /// The lowest point the foot reached in its current or last stance: a point of the ground,
    /// which the ground plane is fitted to. Not where the foot is later in the stance, nor where
    /// it was when the plan put it down: a planned stance foot that loses its load rises with
    /// the leg, and one that the plan puts down before it lands is still in the air; a plane
    /// through either would raise the trunk's reference, unload the feet further and lift them
    /// more. The lowest point is where the ground stopped the foot.
    ground_point: Vector3<f64>,
    foothold: Vector3<f64>,
}

snapshot_fields!(FootState {
    in_contact,
    lift_off_position,
    lift_off_time,
    ground_point,
    foothold,
});

pub struct Locomotion {
    gait: Gait,
    mpc: Mpc,
    wbc: Wbc,
    joint_output: JointOutput,
    lift_height: f64,
    nominal_height: f64,
    /// Foot positions in the trunk frame at the standing pose (the "hip" of eq. 1, on the ground).
    nominal_feet: [Vector3<f64>; NUM_LEGS],
    torque_limit: [f64; NUM_JOINTS],
    feet: [FootState; NUM_LEGS],
    ticks: u64,
    base_ref: [BaseReferencePoint; HORIZON + 1],
    mpc_inputs: MpcInputs,
    wbc_inputs: WbcInputs,
    tau: [f64; NUM_JOINTS],
    tau_out: [f64; NUM_JOINTS],
    q_des: [f64; NUM_JOINTS],
    qd_des: [f64; NUM_JOINTS],
    qdd_des: [f64; NUM_JOINTS],
    com_offset_body: Vector3<f64>,
    /// What the MPC's model misses, fed back into it (mpc/disturbance.rs), and the load that
    /// would cause it on the MPC's body: force (N) at the COM and torque (N·m) about it, world,
    /// as of the last MPC tick.
    disturbance: DisturbanceEstimate,
    disturbance_load: [f64; 6],
    disturbance_bounds: DisturbanceBounds,
    /// The measured base velocity's error, by the planted feet (leg_odometry.rs), and the feet's
    /// contact sphere radius (m; 0 without one in the URDF: the foot point is then the contact).
    velocity_bias: VelocityBias,
    foot_radius: f64,
    pub diagnostics: Diagnostics,
    dumper: Option<QpDumper>,
    robot_name: String,
    fallback_tau: [f64; NUM_JOINTS],
}

snapshot_fields!(Locomotion {
    gait,
    mpc,
    wbc,
    feet,
    ticks,
    tau,
    q_des,
    qd_des,
    qdd_des,
    com_offset_body,
    disturbance,
    disturbance_load,
    velocity_bias,
    diagnostics,
    fallback_tau,
    // Its task weights (the rest is rewritten at every WBC tick).
    wbc_inputs;
    skip:
    // Settings and robot data, as built.
    joint_output,
    lift_height,
    nominal_height,
    nominal_feet,
    torque_limit,
    robot_name,
    disturbance_bounds,
    foot_radius,
    // Written at every MPC tick before they are read (the body mass the WBC also reads is the
    // model's, the same at every tick).
    base_ref,
    mpc_inputs,
    // Written at every tick before it is returned.
    tau_out,
    // A file handle; a restored controller writes to its own.
    dumper,
});

impl Clone for Locomotion {
    fn clone(&self) -> Self {
        Locomotion {
            gait: self.gait.clone(),
            mpc: self.mpc.clone(),
            wbc: self.wbc.clone(),
            dumper: self.dumper.clone(),
            robot_name: self.robot_name.clone(),
            mpc_inputs: self.mpc_inputs.clone(),
            wbc_inputs: self.wbc_inputs.clone(),
            ..*self
        }
    }
}

fn vec3(a: &[f64]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// The QP solvers of the MPC and the WBC (each: a fast path, default, and Clarabel).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QpSolvers {
    pub mpc: MpcSolver,
    pub wbc: crate::wbc::WbcSolver,
}

impl Locomotion {
    pub fn new(
        model: &RobotModel,
        config: &RobotConfig,
        gait: Gait,
        joint_output: JointOutput,
        solvers: QpSolvers,
        dump_dir: Option<&std::path::Path>,
        ws: &mut DynamicsWorkspace,
    ) -> std::io::Result<Self> {
        // Nominal feet from FK at the standing pose.
        let mut q = ConfigVector::zeros();
        q[3] = 1.0;
        q.fixed_rows_mut::<12>(7)
            .copy_from_slice(&config.stand.joint_angles);
        ws.kinematics.update(model, &q, &VelocityVector::zeros());
        ws.compute_feet(model);
        let nominal_feet = ws.foot_position;
        let body = composite_body(model, &ws.kinematics);
        let mpc_inputs = MpcInputs {
            dt: 1.0 / params::MPC_RATE_HZ,
            x0: [0.0; 12],
            x_ref: [[0.0; 12]; HORIZON],
            contact: [[true; 4]; HORIZON],
            foot_from_com: [nominal_feet.map(|p| [p.x, p.y, p.z]); HORIZON],
            yaw: [0.0; HORIZON],
            body: RigidBody {
                mass: body.mass,
                inertia_body: std::array::from_fn(|r| {
                    std::array::from_fn(|c| body.inertia_body[(r, c)])
                }),
            },
            gravity: [model.gravity.x, model.gravity.y, model.gravity.z],
            disturbance: [0.0; 6],
            state_weights: params::MPC_STATE_WEIGHTS,
            force_weight: params::MPC_FORCE_WEIGHT,
            friction_coefficient: config.contact.friction_coefficient,
            force_min: config.contact.force_min,
            force_max: config.contact.force_max,
            roll_pitch_limit: params::MPC_ROLL_PITCH_LIMIT,
        };
        let torque_limit = std::array::from_fn(|j| model.limits[j].effort);
        let com_standing = body.com_world - ws.kinematics.position[0];
        let lever_arm = nominal_feet
            .iter()
            .map(|p| (p - com_standing).xy().norm())
            .sum::<f64>()
            / NUM_LEGS as f64;
        let disturbance_bounds = DisturbanceBounds::from_body(
            body.mass,
            std::array::from_fn(|a| body.inertia_body[(a, a)]),
            lever_arm,
            model.gravity.norm(),
        );
        let wbc_inputs = WbcInputs {
            q: [0.0; 19],
            v: [0.0; 18],
            contact: [true; 4],
            base_linear_acceleration: [0.0; 3],
            base_angular_acceleration: [0.0; 3],
            foot_acceleration: [[0.0; 3]; 4],
            force_reference: [0.0; 12],
            base_wrench: [0.0; 6],
            friction_coefficient: config.contact.friction_coefficient,
            force_min: config.contact.force_min,
            force_max: config.contact.force_max,
            torque_limit,
            weights: WbcWeights::default(),
        };
        ws.update_all(model, &q, &VelocityVector::zeros());
        let dumper = dump_dir.map(QpDumper::new).transpose()?;
        Ok(Locomotion {
            gait,
            mpc: Mpc::with_solver(&mpc_inputs, solvers.mpc),
            wbc: Wbc::with_solver(&wbc_inputs, ws, solvers.wbc),
            joint_output,
            lift_height: config.swing.lift_height,
            nominal_height: config.stand.base_height,
            nominal_feet,
            torque_limit,
            feet: [FootState::default(); NUM_LEGS],
            ticks: 0,
            base_ref: [BaseReferencePoint::default(); HORIZON + 1],
            mpc_inputs,
            wbc_inputs,
            tau: [0.0; NUM_JOINTS],
            tau_out: [0.0; NUM_JOINTS],
            q_des: [0.0; NUM_JOINTS],
            qd_des: [0.0; NUM_JOINTS],
            qdd_des: [0.0; NUM_JOINTS],
            com_offset_body: com_standing,
            disturbance: DisturbanceEstimate::default(),
            disturbance_load: [0.0; 6],
            disturbance_bounds,
            velocity_bias: VelocityBias::default(),
            foot_radius: model.foot_radius.unwrap_or(0.0),
            diagnostics: Diagnostics::default(),
            dumper,
            robot_name: model.name.clone(),
            fallback_tau: [0.0; NUM_JOINTS],
        })
    }

    /// Start (or restart) locomotion from the current state.
    pub fn reset(&mut self, fallback_tau: [f64; NUM_JOINTS]) {
        self.gait.source().reset();
        self.ticks = 0;
        self.feet = [FootState::default(); NUM_LEGS];
        self.fallback_tau = fallback_tau;
        self.tau = fallback_tau;
        self.mpc.plan.valid = false;
        self.disturbance.reset();
        self.disturbance_load = [0.0; 6];
        self.velocity_bias = VelocityBias::default();
        self.wbc.has_solution = false;
        self.diagnostics = Diagnostics::default();
    }

    pub fn step(
        &mut self,
        model: &RobotModel,
        ws: &mut DynamicsWorkspace,
        t: f64,
        sensors: &Sensors,
        command: &Command,
    ) -> &[f64; NUM_JOINTS] {
        self.gait.source().update(t, command);
        let wbc_tick = self.ticks.is_multiple_of(TICKS_PER_WBC);
        let mpc_tick = self.ticks.is_multiple_of(TICKS_PER_MPC);
        self.ticks += 1;
        if wbc_tick {
            // Everything below reads the base velocity with its estimated error taken off.
            let corrected = Sensors {
                base_velocity_world: self.velocity_bias.corrected(&sensors.base_velocity_world),
                ..*sensors
            };
            let sensors = &corrected;
            let (q, v) = sensors.state_vectors();
            ws.update_all(model, &q, &v);
            let contact = self.gait.plan().at(t).contact;
            self.update_velocity_bias(model, ws, &contact);
            if self.ticks == 1 {
                // Locomotion starts from standing: every foot is on the ground where it is.
                for (f, p) in self.feet.iter_mut().zip(&ws.foot_position) {
                    *f = FootState {
                        in_contact: true,
                        lift_off_position: *p,
                        lift_off_time: t,
                        ground_point: *p,
                        foothold: *p,
                    };
                }
            }
            self.update_feet(t, ws, &contact);
            if mpc_tick {
                self.solve_mpc(model, ws, t, sensors);
            }
            self.solve_wbc(ws, t, &q, &v);
        }
        let dt = 1.0 / params::PLANT_RATE_HZ;
        for j in 0..NUM_JOINTS {
            self.qd_des[j] += dt * self.qdd_des[j];
            self.q_des[j] += dt * self.qd_des[j];
        }
        let mut out = self.tau;
        if self.joint_output == JointOutput::IntegratedPd && self.wbc.has_solution {
            for j in 0..NUM_JOINTS {
                let pd = params::JOINT_OUTPUT_KP * (self.q_des[j] - sensors.q[j])
                    + params::JOINT_OUTPUT_KD * (self.qd_des[j] - sensors.qd[j]);
                out[j] += pd;
            }
        }
        // The WBC bounds its torques by the limits as QP constraints, which hold to the solver's
        // round-off (4e-14 N·m over the A1's calf limit measured): the output holds them exactly.
        for j in 0..NUM_JOINTS {
            out[j] = out[j].clamp(-self.torque_limit[j], self.torque_limit[j]);
        }
        self.tau_out = out;
        &self.tau_out
    }

    /// Whether the last [`Self::step`] updated the workspace's kinematics and feet (a WBC tick).
    pub fn kinematics_updated_this_tick(&self) -> bool {
        self.ticks >= 1 && (self.ticks - 1).is_multiple_of(TICKS_PER_WBC)
    }

    /// The WBC's task weights, from the next solve on.
    pub fn set_wbc_weights(&mut self, weights: crate::wbc::WbcWeights) {
        self.wbc_inputs.weights = weights;
    }

    /// The residual velocity error seen by the feet planted since the last WBC tick, into the
    /// estimate (leg_odometry.rs); `ws` holds the corrected state.
    fn update_velocity_bias(
        &mut self,
        model: &RobotModel,
        ws: &DynamicsWorkspace,
        contact: &[bool; NUM_LEGS],
    ) {
        if self.ticks <= 1 {
            return;
        }
        let planted: [bool; NUM_LEGS] =
            std::array::from_fn(|leg| contact[leg] && self.feet[leg].in_contact);
        if let Some(mean) = mean_planted_velocity(model, ws, &planted, self.foot_radius) {
            self.velocity_bias
                .update(&mean, 1.0 / params::WBC_RATE_HZ, params::REFERENCE_HORIZON);
        }
    }

    /// Each foot's contact state from the plan's `contact` now (the WBC tick at time `t`).
    fn update_feet(&mut self, t: f64, ws: &DynamicsWorkspace, contact: &[bool; NUM_LEGS]) {
        let plan = self.gait.plan();
        for leg in 0..NUM_LEGS {
            let f = &mut self.feet[leg];
            let p = ws.foot_position[leg];
            if contact[leg] {
                if !f.in_contact {
                    f.in_contact = true;
                    f.ground_point = p;
                } else if p.z < f.ground_point.z {
                    f.ground_point = p;
                }
                f.lift_off_position = p;
            } else if f.in_contact {
                f.in_contact = false;
                f.lift_off_position = p;
                // The plan's lift-off frame (at most one WBC tick ago).
                f.lift_off_time = plan.swing_window(leg, t).map_or(t, |w| w.lift_off);
            }
        }
    }

    fn solve_mpc(&mut self, model: &RobotModel, ws: &DynamicsWorkspace, t: f64, sensors: &Sensors) {
        let k = &ws.kinematics;
        let r = k.rotation[0];
        let rpy = roll_pitch_yaw(&r);
        let body = composite_body(model, k);
        self.com_offset_body = r.transpose() * (body.com_world - k.position[0]);
        let omega_w = r * vec3(&sensors.base_angular_velocity_body);
        let v_com =
            vec3(&sensors.base_velocity_world) + omega_w.cross(&(body.com_world - k.position[0]));
        let dt = 1.0 / params::MPC_RATE_HZ;
        let plan = self.gait.plan();
        let stand_tail = plan.stand_tail();
        integrate_base_reference(
            plan,
            t,
            dt,
            k.position[0].x,
            k.position[0].y,
            rpy.z,
            self.nominal_height,
            &mut self.base_ref,
        );
        // Heights are above the ground the feet stand on, not above z = 0 (reference/ground.rs).
        let ground = self.ground_plane();
        let flat = self.flat_ground_foot_height();
        for point in self.base_ref.iter_mut() {
            point.position.z += ground.height_at(point.position.x, point.position.y) - flat;
        }
        // Footholds of each foot's current or next swing.
        let mut windows = [None; NUM_LEGS];
        // And the same without eq. (1)'s velocity feedback, for the sway's support below.
        let mut feedforward = [Vector3::zeros(); NUM_LEGS];
        for (leg, window) in windows.iter_mut().enumerate() {
            *window = plan.swing_window(leg, t);
            let (foothold, without_feedback) = match *window {
                Some(w) => self.foothold(plan, &stand_tail, leg, &w, t, sensors, &ground),
                None => (ws.foot_position[leg], ws.foot_position[leg]),
            };
            self.feet[leg].foothold = foothold;
            feedforward[leg] = without_feedback;
        }
        let inputs = &mut self.mpc_inputs;
        let measured = MpcState::from_parts(&rpy, &body.com_world, &omega_w, &v_com);
        // The last solve's prediction for now, if it was one MPC step ago (after a failed solve
        // the plan in force is older, and its error would count several steps as one).
        let plan_age = t - self.mpc.plan.start_time;
        if self.mpc.plan.valid && (plan_age - dt).abs() < 0.5 * dt {
            self.disturbance.update(
                &self.mpc.plan.state_at(t),
                &measured,
                HORIZON as f64 * dt,
                &self.disturbance_bounds,
            );
        }
        inputs.x0 = measured.0;
        inputs.disturbance = self.disturbance.acceleration;
        // The load that causes it on the MPC's body: m a_lin at the COM and I_world a_ang.
        let a = &self.disturbance.acceleration;
        let force = body.mass * vec3(&a[..3]);
        let torque = body.inertia_world * vec3(&a[3..]);
        self.disturbance_load = [force.x, force.y, force.z, torque.x, torque.y, torque.z];
        inputs.body.mass = body.mass;
        inputs.body.inertia_body =
            std::array::from_fn(|a| std::array::from_fn(|b| body.inertia_body[(a, b)]));
        let c_b = self.com_offset_body;
        let time = |step: usize| t + step as f64 * dt;
        for step in 0..HORIZON {
            inputs.contact[step] = plan.at(time(step)).contact;
        }
        // Each foot's position at each step: its foothold once landed from its swing, else where
        // it is. (Landed: in stance at this step, after the swing's lift-off. Comparing the step's
        // time with the touch-down time instead misses the step that falls on the touch-down
        // frame whenever rounding puts it a hair before: the MPC then saw that first stance step
        // on the old foot position, a stride behind.)
        let mut feet_at = [[Vector3::zeros(); NUM_LEGS]; HORIZON];
        for (step, feet) in feet_at.iter_mut().enumerate() {
            for (leg, p) in feet.iter_mut().enumerate() {
                let landed = |w: crate::gait::plan::SwingWindow| {
                    inputs.contact[step][leg] && time(step) > w.lift_off
                };
                *p = match windows[leg] {
                    Some(w) if landed(w) => self.feet[leg].foothold,
                    _ => ws.foot_position[leg],
                };
            }
        }
        // The COM path, and the sway about it that the planned support can carry
        // (reference/lateral_sway.rs): the stance feet's mean offset from the path is the CoP.
        // A stance that begins after the leg's next swing has no foothold yet (`feet_at` holds the
        // last one, left behind by the path): it is where eq. (1) will place it without feedback,
        // the gait's stance half width (or the standing pose's) beside the trunk plus half the
        // stance's lateral travel ahead, from which the path then moves on. Taking the stale
        // foothold instead put the CoP behind a path that moves sideways, and the sway reference
        // then held the trunk back (a 0.2 m/s sideways trot made 0.05 m/s; 0.15 m/s without
        // the lead).
        let com_path = |b: &BaseReferencePoint| b.position + yaw_rotation(b.yaw) * c_b;
        let lateral = |b: &BaseReferencePoint| Vector3::new(-b.yaw.sin(), b.yaw.cos(), 0.0);
        let stance_half_width = self.gait.stance_half_width();
        let placed_offset = |leg: usize, standing: bool| {
            foot_lateral_place(self.nominal_feet[leg].y, stance_half_width, standing) - c_b.y
        };
        let mut landings = [0usize; NUM_LEGS];
        let mut touch_down = [0usize; NUM_LEGS];
        let mut lift_off = [0usize; NUM_LEGS];
        let mut support = [0.0; HORIZON];
        for (step, d) in support.iter_mut().enumerate() {
            let b = &self.base_ref[step];
            let (mut sum, mut count) = (0.0, 0);
            for leg in 0..NUM_LEGS {
                let stance = inputs.contact[step][leg];
                if stance && step > 0 && !inputs.contact[step - 1][leg] {
                    landings[leg] += 1;
                    touch_down[leg] = step;
                }
                if !stance && step > 0 && inputs.contact[step - 1][leg] {
                    lift_off[leg] = step;
                }
                if stance {
                    // A landed foothold counts without its velocity feedback: the feedback
                    // steps behind a trunk that is too slow so that it falls forward, and
                    // the pendulum's bounded solution would instead hold it back over the foot.
                    sum += match landings[leg] {
                        0 => lateral(b).dot(&(feet_at[step][leg] - com_path(b))),
                        1 => lateral(b).dot(&(feedforward[leg] - com_path(b))),
                        _ => {
                            let td = touch_down[leg];
                            let lead = plan
                                .stance_duration(leg, time(td))
                                .map_or(0.0, |stance| 0.5 * stance - (step - td) as f64 * dt);
                            let swing = (td - lift_off[leg]) as f64 * dt;
                            let standing =
                                stand_tail.stance_becomes_a_stand(plan, leg, time(td), swing);
                            placed_offset(leg, standing) + lead * lateral(b).dot(&b.velocity)
                        }
                    };
                    count += 1;
                }
            }
            // In flight there is no CoP: the path's own.
            if count > 0 {
                *d = sum / count as f64;
            }
        }
        let (mut sway, mut sway_rate) = ([0.0; HORIZON + 1], [0.0; HORIZON + 1]);
        let omega = (-inputs.gravity[2] / self.nominal_height).sqrt();
        // Beyond the horizon: the footholds' own support, about the path.
        let beyond = (0..NUM_LEGS)
            .map(|leg| placed_offset(leg, false))
            .sum::<f64>()
            / NUM_LEGS as f64;
        lip_lateral_sway(&support, beyond, dt, omega, &mut sway, &mut sway_rate);
        let com_ref = |step: usize| {
            let b = &self.base_ref[step];
            (
                com_path(b) + lateral(b) * sway[step],
                b.velocity + lateral(b) * sway_rate[step],
            )
        };
        for step in 0..HORIZON {
            let b = &self.base_ref[step + 1];
            let (com, velocity) = com_ref(step + 1);
            let yaw = unwrap_angle(b.yaw, rpy.z);
            inputs.x_ref[step] = MpcState::from_parts(
                &Vector3::new(0.0, 0.0, yaw),
                &com,
                &Vector3::new(0.0, 0.0, b.yaw_rate),
                &velocity,
            )
            .0;
            inputs.yaw[step] = unwrap_angle(self.base_ref[step].yaw, rpy.z);
            let (com_k, _) = com_ref(step);
            for leg in 0..NUM_LEGS {
                let p = feet_at[step][leg];
                inputs.foot_from_com[step][leg] = [p.x - com_k.x, p.y - com_k.y, p.z - com_k.z];
            }
        }
        let summary = self.mpc.solve(t, inputs);
        if !summary.status.is_ok() {
            self.diagnostics.fallbacks += 1;
        }
        self.diagnostics.mpc = summary;
        // A rejected formulation was never assembled, and a failed solve has no solution: only
        // solved QPs are dumped.
        if let Some(d) = self.dumper.as_mut().filter(|_| summary.status.is_ok()) {
            self.mpc.assemble_standard_form(&self.mpc_inputs);
            let _ = d.write("mpc", t, &self.robot_name, &self.mpc_inputs, self.mpc.qp());
        }
    }

    /// The foothold of `leg`'s swing `window` with and without eq. (1)'s velocity feedback;
    /// `stand_tail` is `plan`'s.
    #[allow(clippy::too_many_arguments)]
    fn foothold(
        &self,
        plan: &GaitPlan,
        stand_tail: &StandTail,
        leg: usize,
        window: &SwingWindow,
        t: f64,
        sensors: &Sensors,
        ground: &GroundPlane,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let touch_down = window.touch_down;
        // Forward, the hip at touch-down is extrapolated with the MEASURED velocity (and the
        // reference yaw rate): predicting it with the reference would place the foot ahead of
        // where the body will really be whenever the body lags the command, and that brakes it.
        // Sideways, the trunk's position and velocity at touch-down are the MPC's own prediction
        // (its last plan, held at the horizon's end beyond it). With lateral pairs in stance
        // (walk, pace) the trunk sways from side to side; no extrapolation of a measured velocity,
        // instant or averaged, follows the sway, and a foothold that chases it moves late in the
        // swing, where the foot can no longer follow: the A1's feet then landed 2 cm inside their
        // footholds and it fell at 3.8 s of the 0.8 m/s scenario. The plan integrates the sway
        // with the forces the MPC will apply. Before the first MPC solve: the measured velocity.
        let lead = (touch_down - t).max(0.0);
        let b0 = &self.base_ref[0];
        let yaw = b0.yaw + b0.yaw_rate * lead;
        let heading = yaw_rotation(b0.yaw);
        let v_meas = heading.transpose() * vec3(&sensors.base_velocity_world);
        let mut hip_heading =
            heading.transpose() * vec3(&sensors.base_position_world) + lead * v_meas;
        let mut v_touch_down = v_meas;
        if self.mpc.plan.valid {
            let x = self.mpc.plan.state_at(touch_down);
            let trunk =
                heading.transpose() * (x.com() - yaw_rotation(x.yaw()) * self.com_offset_body);
            hip_heading.y = trunk.y;
            v_touch_down.y = (heading.transpose() * x.com_velocity()).y;
        }
        let mut hip_base = heading * hip_heading;
        let v_touch_down = heading * v_touch_down;
        hip_base.z = b0.position.z;
        let nominal = self.nominal_feet[leg];
        // A foot that the plan keeps down to its end is standing support: the trunk will not be
        // caught by its next step, so it goes where the standing pose has it, not to the gait's
        // narrow track. On a dog's track the trunk turning over planted feet crosses them (0.27
        // rad of yaw moves a Laikago front foot 7 cm sideways, against a 2.6 cm half width), and
        // the stand that follows rests on a sliver.
        let standing =
            stand_tail.stance_becomes_a_stand(plan, leg, touch_down, touch_down - window.lift_off);
        let lateral = foot_lateral_place(nominal.y, self.gait.stance_half_width(), standing);
        let hip = hip_base + yaw_rotation(yaw) * Vector3::new(nominal.x, lateral, 0.0);
        // Stance after touch-down, from the plan's contact schedule (whatever the gait source).
        // A swing that ends at the plan's end has no stance in the plan yet: then the stance
        // of the swing just before (the plan's last complete one) is the estimate.
        let stance = plan
            .stance_duration(leg, touch_down)
            .or_else(|| plan.last_stance_duration(leg))
            .unwrap_or(0.0);
        // Eq. (1) uses the hip's velocity: the base's plus the turning term ω × r_hip, which
        // for turning in place is the whole of it.
        let r_hip = hip - hip_base;
        let omega_meas = Vector3::new(0.0, 0.0, sensors.base_angular_velocity_body[2]);
        let omega_ref = Vector3::new(0.0, 0.0, b0.yaw_rate);
        let input = FootholdInput {
            hip_at_touchdown: hip,
            stance_duration: stance,
            velocity: v_touch_down + omega_meas.cross(&r_hip),
            velocity_ref: b0.velocity + omega_ref.cross(&r_hip),
            yaw_rate_ref: b0.yaw_rate,
            height: self.nominal_height,
            gravity: -self.mpc_inputs.gravity[2],
            // The foot sphere's centre where the estimated ground is under the hip.
            ground_height: ground.height_at(hip.x, hip.y),
        };
        // For the sway's preview: the feedback across the commanded motion only (a push to be
        // caught), not along it (a trunk slower or faster than commanded, which the feedback
        // corrects by letting it fall over the foot, and the preview would hold back).
        let error = input.velocity - input.velocity_ref;
        let along = match b0.velocity.xy().try_normalize(1e-3) {
            Some(u) => u.dot(&error.xy()) * Vector3::new(u.x, u.y, 0.0),
            None => Vector3::zeros(),
        };
        let without_feedback = FootholdInput {
            velocity: input.velocity - along,
            ..input
        };
        (
            raibert_foothold(&input),
            raibert_foothold(&without_feedback),
        )
    }

    /// The ground under the robot: the plane through the feet's last ground points (the foot
    /// sphere centres; reference/ground.rs).
    fn ground_plane(&self) -> GroundPlane {
        let points: [Vector3<f64>; NUM_LEGS] =
            std::array::from_fn(|leg| self.feet[leg].ground_point);
        GroundPlane::fit(&points)
    }

    /// Height (m) of the foot sphere centres when the robot stands at its nominal height on flat
    /// ground at z = 0 with the trunk level: the plane that ground_plane() finds there.
    fn flat_ground_foot_height(&self) -> f64 {
        self.nominal_height + self.nominal_feet.iter().map(|p| p.z).sum::<f64>() / NUM_LEGS as f64
    }

    /// The load behind the MPC's estimated disturbance as the generalized force on the WBC's base
    /// coordinates v_base = [ṗ_W, ω_B]: the force (world), and its torque about the trunk origin
    /// (body axes).
    fn disturbance_base_wrench(&self, ws: &DynamicsWorkspace) -> [f64; 6] {
        let r = ws.kinematics.rotation[0];
        let force = vec3(&self.disturbance_load[..3]);
        let torque = vec3(&self.disturbance_load[3..]) + (r * self.com_offset_body).cross(&force);
        let torque_body = r.transpose() * torque;
        [
            force.x,
            force.y,
            force.z,
            torque_body.x,
            torque_body.y,
            torque_body.z,
        ]
    }

    fn solve_wbc(&mut self, ws: &DynamicsWorkspace, t: f64, q: &ConfigVector, v: &VelocityVector) {
        let dt = 1.0 / params::WBC_RATE_HZ;
        let plan = self.gait.plan();
        let frame = plan.at(t);
        let contact = frame.contact;
        let f = if self.mpc.plan.valid {
            self.mpc.plan.force_at(t)
        } else {
            [0.0; 12]
        };
        let base = base_target(&BaseTargetInput {
            plan_state: &self.mpc.plan.state_at(t),
            plan_forces: self.mpc.plan.valid.then_some(&f),
            contact: &contact,
            com_offset_body: &self.com_offset_body,
            mass: self.mpc_inputs.body.mass,
            gravity: &vec3(&self.mpc_inputs.gravity),
            disturbance: &vec3(&self.disturbance.acceleration[..3]),
            kinematics: &ws.kinematics,
            dt,
        });
        let base_wrench = self.disturbance_base_wrench(ws);
        let inputs = &mut self.wbc_inputs;
        inputs.base_wrench = base_wrench;
        inputs.q.copy_from_slice(q.as_slice());
        inputs.v.copy_from_slice(v.as_slice());
        inputs.contact = contact;
        inputs.base_linear_acceleration = base.linear_acceleration.into();
        inputs.base_angular_acceleration = base.angular_acceleration_body.into();
        for leg in 0..NUM_LEGS {
            let fs = &self.feet[leg];
            if contact[leg] {
                inputs.foot_acceleration[leg] = [0.0; 3];
                for a in 0..3 {
                    inputs.force_reference[3 * leg + a] = f[3 * leg + a];
                }
            } else {
                let a = swing_foot_acceleration(
                    &SwingFootInput {
                        lift_off_position: fs.lift_off_position,
                        lift_off_time: fs.lift_off_time,
                        foothold: fs.foothold,
                        window: plan.swing_window(leg, t),
                        lift_height: self.lift_height,
                        position: ws.foot_position[leg],
                        velocity: ws.foot_jacobian[leg] * v,
                    },
                    t,
                    dt,
                );
                inputs.foot_acceleration[leg] = [a.x, a.y, a.z];
                for a in 0..3 {
                    inputs.force_reference[3 * leg + a] = 0.0;
                }
            }
        }
        let summary = self.wbc.solve(inputs, ws);
        if summary.status.is_ok() {
            self.tau = self.wbc.torques;
            for j in 0..NUM_JOINTS {
                self.q_des[j] = q[7 + j];
                self.qd_des[j] = v[6 + j];
                self.qdd_des[j] = self.wbc.accelerations[6 + j];
            }
        } else {
            self.diagnostics.fallbacks += 1;
            // Reuse the last good WBC torques; before any, the standing torques.
            self.tau = if self.wbc.has_solution {
                self.wbc.torques
            } else {
                self.fallback_tau
            };
            self.qdd_des = [0.0; NUM_JOINTS];
        }
        self.diagnostics.wbc = summary;
        self.diagnostics.contact = contact;
        self.diagnostics.f_mpc = if self.mpc.plan.valid { f } else { [0.0; 12] };
        self.diagnostics.ref_position = base.position.into();
        self.diagnostics.ref_velocity = base.velocity.into();
        self.diagnostics.planned_speed = frame.speed;
        self.diagnostics.load = self.disturbance_load;
        self.diagnostics.velocity_bias = self.velocity_bias.velocity;
        if let Some(d) = self.dumper.as_mut().filter(|_| summary.status.is_ok()) {
            self.wbc.assemble_standard_form(&self.wbc_inputs, ws);
            let _ = d.write("wbc", t, &self.robot_name, &self.wbc_inputs, self.wbc.qp());
        }
    }
}

/// A foot's place beside the trunk's origin (m, trunk frame y, positive left) before eq. (1)'s
/// terms: the standing pose's `nominal_y` for a `standing` foot (one the plan keeps down to its
/// end) or when the gait source has no track of its own, else as far out to that side as the
/// gait source asks (`stance_half_width`).
fn foot_lateral_place(nominal_y: f64, stance_half_width: Option<f64>, standing: bool) -> f64 {
    match stance_half_width {
        Some(w) if !standing => w.copysign(nominal_y),
        _ => nominal_y,
    }
}
