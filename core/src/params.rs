//! Tunable pipeline parameters and input ranges: name, unit, documented default and bounds.
//! This is the one place these numbers are written; the FMU's variable table and the
//! modelDescription.xml take their start values and min/max from here.

/// A real-valued parameter or input with its documented default and allowed range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealParam {
    /// Structured FMI name, e.g. "stand.bandwidth".
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    pub default: f64,
    pub min: f64,
    pub max: f64,
}

impl RealParam {
    /// Whether `value` is finite and inside [min, max].
    pub fn accepts(&self, value: f64) -> bool {
        value.is_finite() && value >= self.min && value <= self.max
    }
}

/// Closed-loop bandwidth ω of every joint mode of the standing law and the fault hold: the
/// impedance is scaled by the robot's own inertia (`stand_impedance.rs`), so every mode of every
/// robot responds alike. (The trunk's loop in the rise takes the WBC's trunk-height bandwidth.)
///
/// The default keeps a 30° phase margin with 10 ms of sensing latency. A mode of the law,
/// ẍ = ω² e + 2 ζ ω ė delayed by T, has the loop L(s) = ω (ω + 2ζ s) e^(−sT) / s²; at ζ = 1 it
/// crosses |L| = 1 at Ω = ω √(2 + √5) = 2.058 ω with a margin of atan(2 Ω / ω) − Ω T =
/// 76.3° − Ω T. A 30° margin leaves 46.3° = 0.808 rad, so ω ≤ 0.808 / (2.058 T) = 0.393 / T. With
/// T = 10 ms of latency plus half a 480 Hz plant step of zero-order hold (11.04 ms),
/// ω = 35.6 rad/s. The inertia is the smallest the joints show (with the trunk free);
/// contacts only add inertia, which slows a mode down with no smaller a margin. One pair of joint
/// gains for all (80 N·m/rad, 2 N·m·s/rad) crossed over at about 400 rad/s on the A1's crouched hip
/// and fell it with 10 ms of latency.
pub const STAND_BANDWIDTH: RealParam = RealParam {
    name: "stand.bandwidth",
    unit: "rad/s",
    description: "Standing controller and fault hold: closed-loop bandwidth of every joint mode (the impedance is scaled by the robot's inertia)",
    default: 35.6,
    min: 0.0,
    max: 300.0,
};

/// Damping ratio ζ of every joint of the standing law and the fault hold (critical by default).
pub const STAND_DAMPING_RATIO: RealParam = RealParam {
    name: "stand.damping_ratio",
    unit: "1",
    description: "Standing controller and fault hold: damping ratio of every joint and trunk mode",
    default: 1.0,
    min: 0.0,
    max: 5.0,
};

/// Duration of the rise from the crouched pose to the standing pose.
pub const STAND_RISE_TIME: RealParam = RealParam {
    name: "stand.rise_time",
    unit: "s",
    description: "Standing controller: duration of the smooth rise from the measured start pose to the standing pose",
    default: 1.5,
    min: 0.1,
    max: 10.0,
};

/// Commanded forward speed, base frame. The range covers the paper's 0 to 0.9 m/s ramps with margin.
pub const COMMAND_VX: RealParam = RealParam {
    name: "cmd.vx",
    unit: "m/s",
    description: "Commanded forward speed, base frame",
    default: 0.0,
    min: -1.5,
    max: 1.5,
};

/// Commanded sideways speed, base frame (positive to the left).
pub const COMMAND_VY: RealParam = RealParam {
    name: "cmd.vy",
    unit: "m/s",
    description: "Commanded sideways speed, base frame (positive left)",
    default: 0.0,
    min: -1.0,
    max: 1.0,
};

/// Commanded yaw rate, base frame (positive counter-clockwise seen from above).
pub const COMMAND_WZ: RealParam = RealParam {
    name: "cmd.wz",
    unit: "rad/s",
    description: "Commanded turning rate about the base z axis (positive counter-clockwise)",
    default: 0.0,
    min: -2.0,
    max: 2.0,
};

/// How far (rad) a measured joint angle may lie outside its URDF limits before the input is
/// rejected as out of range: simulators let joints overshoot their limits slightly.
pub const JOINT_LIMIT_TOLERANCE: f64 = 0.2;

/// How far the measured base quaternion's norm may be from 1 and still be taken for a rotation
/// (it is then normalised, with a warning). 1 % covers single-precision sensors and filters
/// that normalise loosely; a quaternion further off is not a measured orientation but a wrong
/// input (unconnected, wrong order or units), and is rejected.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-2;

/// Bounds on the measured state beyond which a value is no measurement of a legged robot but a
/// wrong input (an unscaled or uninitialised signal): such inputs are rejected like NaN, because
/// the controller's arithmetic on them overflows. Each bound is orders of magnitude beyond any
/// state the robots reach: a base 1000 km from the origin, moving at 100 m/s or turning at
/// 1000 rad/s, a joint 100 rad from zero or turning at 10,000 rad/s.
pub const BASE_POSITION_BOUND: f64 = 1e6;
pub const BASE_VELOCITY_BOUND: f64 = 100.0;
pub const BASE_ANGULAR_VELOCITY_BOUND: f64 = 1e3;
pub const JOINT_ANGLE_BOUND: f64 = 100.0;
pub const JOINT_RATE_BOUND: f64 = 1e4;

/// Norm error of a unit quaternion that is rounding, not a fault worth a warning: a
/// single-precision quaternion is unit to about 1e-7.
pub const QUATERNION_ROUNDING: f64 = 1e-6;

// ---------------------------------------------------------------------------------------------
// Locomotion: the paper's Table I values and our controller tuning, each written once.
// ---------------------------------------------------------------------------------------------

/// Plant and FMU communication rate (Hz), Table I.
pub const PLANT_RATE_HZ: f64 = 480.0;
/// Whole-body controller rate (Hz), Table I.
pub const WBC_RATE_HZ: f64 = 120.0;
/// MPC rate (Hz), Table I.
pub const MPC_RATE_HZ: f64 = 30.0;
/// MPC horizon: steps of 1 / MPC_RATE_HZ, Table I (0.7 s).
pub const MPC_HORIZON_STEPS: usize = 21;
/// Reference (base, footholds, swing) horizon (s), Table I: equal to the MPC horizon.
pub const REFERENCE_HORIZON: f64 = MPC_HORIZON_STEPS as f64 / MPC_RATE_HZ;
/// Roll and pitch bound of the MPC (rad), Table I: ±30°.
pub const MPC_ROLL_PITCH_LIMIT: f64 = 30.0 * std::f64::consts::PI / 180.0;
/// Raibert feedback gain factor: k_raibert = RAIBERT_FEEDBACK_FACTOR · sqrt(h/g), paper eq. (1).
pub const RAIBERT_FEEDBACK_FACTOR: f64 = 1.0;
/// Centrifugal term factor: k_centrifugal = RAIBERT_CENTRIFUGAL_FACTOR · sqrt(h/g), paper eq. (1).
pub const RAIBERT_CENTRIFUGAL_FACTOR: f64 = 0.5;
/// Duty factor of the fixed-period trot source (its period is per robot: `[trot] period` in
/// robots/<name>.toml).
pub const TROT_DUTY_FACTOR: f64 = 0.5;
/// Rate limits of the trot source's speed profile: linear (m/s²) and yaw (rad/s²). 1 m/s² takes
/// the robots from rest to 0.5 m/s in half a second, well inside what the MPC's forces can give.
pub const COMMAND_ACCELERATION_LIMIT: f64 = 1.0;
pub const COMMAND_YAW_ACCELERATION_LIMIT: f64 = 2.0;
/// Time after the rise before locomotion starts: the stand settles first.
pub const LOCOMOTION_START_DELAY: RealParam = RealParam {
    name: "locomotion.start_delay",
    unit: "s",
    description: "Time after the rise (stand.rise_time) before the gait source starts walking",
    default: 0.5,
    min: 0.0,
    max: 10.0,
};

/// MPC state weights Q (diagonal; ½‖x − x_ref‖²_Q per step) for
/// [roll, pitch, yaw, x, y, z, ωx, ωy, ωz, vx, vy, vz] (world frame). Our tuning, on the pattern of
/// MIT's Cheetah weights (orientation and height stiff, planar position soft).
pub const MPC_STATE_WEIGHTS: [f64; 12] = [
    5.0, 5.0, 10.0, 5.0, 5.0, 50.0, 0.2, 0.2, 5.0, 20.0, 20.0, 2.0,
];
/// MPC force weight R (diagonal; ½‖f‖²_R per step and foot), N⁻².
pub const MPC_FORCE_WEIGHT: f64 = 1e-5;

/// Whole-body task gains (implicit PD, eq. 5): base position, base orientation, swing feet.
pub const WBC_BASE_POSITION_KP: [f64; 3] = [50.0, 50.0, 100.0];
pub const WBC_BASE_POSITION_KD: [f64; 3] = [10.0, 10.0, 20.0];
pub const WBC_BASE_ORIENTATION_KP: [f64; 3] = [150.0, 150.0, 100.0];
pub const WBC_BASE_ORIENTATION_KD: [f64; 3] = [20.0, 20.0, 15.0];
pub const WBC_SWING_KP: f64 = 1000.0;
pub const WBC_SWING_KD: f64 = 60.0;
/// Depth below the ground (m) at which the swing trajectory ends (see locomotion.rs).
pub const SWING_LANDING_DEPTH: f64 = 0.01;
/// Whole-body task weights, each the factor of ½‖A x − b‖² (applied once, never squared). The
/// base, swing and force weights are tunable FMU parameters (they enter the QP's cost afresh at
/// every solve); the ranges keep every weight positive, below the stance task's 100, which must
/// win (a stance foot that accelerates slips).
pub const WBC_WEIGHT_BASE: RealParam = RealParam {
    name: "wbc.weight_base",
    unit: "1",
    description: "Whole-body QP: weight of the base (trunk) acceleration task (tunable)",
    default: 1.0,
    min: 1e-3,
    max: 50.0,
};
pub const WBC_WEIGHT_SWING: RealParam = RealParam {
    name: "wbc.weight_swing",
    unit: "1",
    description: "Whole-body QP: weight of the swing-foot acceleration task (tunable)",
    default: 10.0,
    min: 1e-3,
    max: 50.0,
};
pub const WBC_WEIGHT_STANCE: f64 = 100.0;
/// Force tracking weight, (m/s²)²/N²: a newton off the MPC force costs like 1 m/s² of task
/// error. Measured: at 1e-3 the WBC traded the MPC's tangential forces for its own base task and
/// A1 turned at 0.30 of 0.5 rad/s; at 1.0 it turns at 0.42 and steps sideways at 0.178 of 0.2 m/s.
pub const WBC_WEIGHT_FORCE: RealParam = RealParam {
    name: "wbc.weight_force",
    unit: "1/kg2",
    description: "Whole-body QP: weight of tracking the MPC's ground reaction forces (tunable)",
    default: 1.0,
    min: 1e-3,
    max: 50.0,
};
/// Generalized-acceleration regularization.
pub const WBC_WEIGHT_REGULARIZATION: f64 = 1e-4;
/// Joint PD around the WBC's integrated accelerations at the 480 Hz output (joint_output = pd).
pub const JOINT_OUTPUT_KP: f64 = 20.0;
pub const JOINT_OUTPUT_KD: f64 = 1.0;
