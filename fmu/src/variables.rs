//! The one variable table. It drives `fmi2Get/Set*` (value reference -> slot and the rules of the
//! standard's state table), the generated `modelDescription.xml` and so the GUID.
//!
//! Reals are stored in one flat array indexed by value reference, so get and set are an index
//! and a check: nothing is looked up by name or allocated at run time. The rows are groups of
//! scalars (`q` is `q[1]` .. `q[12]`); the value-reference constants in [`vr`] say where each
//! group starts, and a compile-time check below proves that the groups tile `0..N_REALS`.
//!
//! Numbers that have a home elsewhere are taken from there: the parameters' and commands'
//! start, min, max, unit and description from `animal_gaits::params`, the joint names from the
//! leg and part names of `animal_gaits::robot`.

use animal_gaits::locomotion::JointOutput;
use animal_gaits::mpc::MpcSolver;
use animal_gaits::params::{self, RealParam};
use animal_gaits::robot::{LEG_JOINT_PARTS, LEG_NAMES, NUM_JOINTS};
use animal_gaits::wbc::WbcSolver;
use animal_gaits::GaitChoice;

/// `causality` of the standard. This FMU has no `local`, `calculatedParameter` or `independent`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// `variability` of the standard. Most parameters are `fixed`: they choose what the controller
/// is built from in `fmi2ExitInitializationMode` (robot, gait, solvers, data, the rise's timing)
/// and cannot change afterwards. `tunable` ones may be set between steps and act from the next
/// step: gains and weights that enter the control law afresh at every evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// `initial` as written in the XML: parameters `exact`, outputs `calculated`, inputs none (the
/// standard forbids `initial` on inputs and requires a `start`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
    None,
}

impl Initial {
    pub fn of(causality: Causality) -> Initial {
        match causality {
            Causality::Parameter => Initial::Exact,
            Causality::Output => Initial::Calculated,
            Causality::Input => Initial::None,
        }
    }

    pub fn as_str(self) -> Option<&'static str> {
        match self {
            Initial::Exact => Some("exact"),
            Initial::Calculated => Some("calculated"),
            Initial::None => None,
        }
    }
}

/// What the elements of a group are called in their descriptions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Labels {
    Scalar,
    Xyz,
    Wxyz,
    /// The 12 joints, FR, FL, RR, RL x hip, thigh, calf: `FR_hip_joint` ...
    Joints,
    /// The 4 feet, FR, FL, RR, RL.
    Feet,
    /// The 4 feet × (x, y, z): `FR x`, `FR y`, ...
    FeetXyz,
    /// vx, vy, wz of a velocity command or plan (units m/s, m/s, rad/s: see [`TWIST_UNITS`]).
    Twist,
}

/// The units of a [`Labels::Twist`] group's elements.
pub const TWIST_UNITS: [&str; 3] = ["m/s", "m/s", "rad/s"];

/// Start values of a group's elements. Outputs have none (`initial="calculated"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    Calculated,
    All(f64),
    Each(&'static [f64]),
    /// A part of the default robot's operating point ([`OperatingPoint`]).
    OperatingPoint(OperatingPointPart),
}

/// Which inputs of the [`OperatingPoint`] a group takes its start values from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OperatingPointPart {
    BasePosition,
    JointAngles,
}

/// The default robot's files, compiled in: the input start values are its crouch, the pose a
/// robot lies in before it rises, so a master that leaves every input unconnected feeds the
/// controller a state it can control (it holds the crouch, within the joint limits).
const DEFAULT_ROBOT_TOML: &str = include_str!("../../robots/a1.toml");

/// The input start values that describe a state: the default robot crouched on flat ground,
/// trunk level at the origin, at rest.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    pub base_position_world: [f64; 3],
    pub joint_angles: [f64; NUM_JOINTS],
}

impl OperatingPoint {
    /// Parsed once from the compiled-in TOML (a unit test checks it names the default robot).
    /// It holds no heap memory: a static that did would be lost when the importer unloads the
    /// library (valgrind counts it as a leak).
    pub fn get() -> &'static OperatingPoint {
        static POINT: std::sync::OnceLock<OperatingPoint> = std::sync::OnceLock::new();
        POINT.get_or_init(|| {
            let config: animal_gaits::RobotConfig = animal_gaits::RobotConfig::from_toml(
                DEFAULT_ROBOT_TOML,
                std::path::Path::new("robots/a1.toml (compiled in)"),
            )
            .expect("the compiled-in robots/a1.toml parses (its own tests check it)");
            OperatingPoint {
                base_position_world: [0.0, 0.0, config.stand.crouch_base_height],
                joint_angles: config.stand.crouch_joint_angles,
            }
        })
    }

    pub fn part(&self, part: OperatingPointPart) -> &[f64] {
        match part {
            OperatingPointPart::BasePosition => &self.base_position_world,
            OperatingPointPart::JointAngles => &self.joint_angles,
        }
    }
}

/// A group of Real scalars with the same causality, unit and description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealGroup {
    /// Structured name; a group of more than one element is an array `name[1]`, `name[2]`, ...
    pub name: &'static str,
    pub first_vr: u32,
    pub len: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: &'static str,
    pub description: &'static str,
    pub labels: Labels,
    pub start: Start,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// Value references. Reals and Strings have separate value-reference spaces.
pub mod vr {
    pub const CMD_VX: u32 = 0;
    pub const CMD_VY: u32 = 1;
    pub const CMD_WZ: u32 = 2;
    pub const BASE_P: u32 = 3;
    pub const BASE_QUAT: u32 = 6;
    pub const BASE_V: u32 = 10;
    pub const BASE_W: u32 = 13;
    pub const Q: u32 = 16;
    pub const QD: u32 = 28;
    pub const TAU: u32 = 40;
    pub const STAND_BANDWIDTH: u32 = 52;
    pub const STAND_DAMPING_RATIO: u32 = 53;
    pub const STAND_RISE_TIME: u32 = 54;
    pub const CONTACT: u32 = 55;
    pub const F_MPC: u32 = 59;
    pub const REF_P: u32 = 71;
    pub const REF_V: u32 = 74;
    pub const MPC_SOLVE_TIME: u32 = 77;
    pub const WBC_SOLVE_TIME: u32 = 78;
    pub const MM_V: u32 = 79;
    pub const LOCOMOTION_START_DELAY: u32 = 82;
    pub const WBC_WEIGHT_BASE: u32 = 83;
    pub const WBC_WEIGHT_SWING: u32 = 84;
    pub const WBC_WEIGHT_FORCE: u32 = 85;
    pub const LOAD_FORCE: u32 = 86;
    pub const LOAD_TORQUE: u32 = 89;
    pub const VELOCITY_BIAS: u32 = 92;
    /// Number of Real value references (0 .. N_REALS - 1).
    pub const N_REALS: usize = 95;

    /// String value references.
    pub const ROBOT: u32 = 0;
    pub const GAIT: u32 = 1;
    pub const JOINT_OUTPUT: u32 = 2;
    pub const QP_DUMP_DIR: u32 = 3;
    pub const MOCAP_DIR: u32 = 4;
    pub const WBC_SOLVER: u32 = 5;
    pub const MOCAP_MANIFEST: u32 = 6;
    pub const MPC_SOLVER: u32 = 7;
    pub const N_STRINGS: usize = 8;

    // Integer value references (their own space).
    pub const MPC_STATUS: u32 = 0;
    pub const MPC_ITERATIONS: u32 = 1;
    pub const WBC_STATUS: u32 = 2;
    pub const WBC_ITERATIONS: u32 = 3;
    pub const FALLBACKS: u32 = 4;
    pub const FAULT: u32 = 5;
    pub const N_INTEGERS: usize = 6;

    // Boolean value references.
    pub const REPORT_SOLVE_TIMES: u32 = 0;
    pub const N_BOOLEANS: usize = 1;
}

const fn from_param(
    p: &RealParam,
    first_vr: u32,
    causality: Causality,
    variability: Variability,
) -> RealGroup {
    RealGroup {
        name: p.name,
        first_vr,
        len: 1,
        causality,
        variability,
        unit: p.unit,
        description: p.description,
        labels: Labels::Scalar,
        start: Start::All(p.default),
        min: Some(p.min),
        max: Some(p.max),
    }
}

const fn sensor(
    name: &'static str,
    first_vr: u32,
    len: u32,
    unit: &'static str,
    description: &'static str,
    labels: Labels,
    start: Start,
) -> RealGroup {
    RealGroup {
        name,
        first_vr,
        len,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit,
        description,
        labels,
        start,
        min: None,
        max: None,
    }
}

const N: u32 = NUM_JOINTS as u32;

/// An output group (diagnostics are discrete: they change at the controller's update instants).
const fn output(
    name: &'static str,
    first_vr: u32,
    len: u32,
    variability: Variability,
    unit: &'static str,
    description: &'static str,
    labels: Labels,
) -> RealGroup {
    RealGroup {
        name,
        first_vr,
        len,
        causality: Causality::Output,
        variability,
        unit,
        description,
        labels,
        start: Start::Calculated,
        min: None,
        max: None,
    }
}

/// The Real variables, in `<ModelVariables>` order.
pub const REAL_GROUPS: [RealGroup; 27] = [
    from_param(&params::COMMAND_VX, vr::CMD_VX, Causality::Input, Variability::Continuous),
    from_param(&params::COMMAND_VY, vr::CMD_VY, Causality::Input, Variability::Continuous),
    from_param(&params::COMMAND_WZ, vr::CMD_WZ, Causality::Input, Variability::Continuous),
    sensor(
        "base.p",
        vr::BASE_P,
        3,
        "m",
        "Trunk origin position, world frame",
        Labels::Xyz,
        Start::OperatingPoint(OperatingPointPart::BasePosition),
    ),
    sensor(
        "base.quat",
        vr::BASE_QUAT,
        4,
        "1",
        "Trunk orientation as a unit quaternion (w, x, y, z), rotating base to world",
        Labels::Wxyz,
        // The start is the identity rotation, so the default inputs are a unit quaternion.
        Start::Each(&[1.0, 0.0, 0.0, 0.0]),
    ),
    sensor("base.v", vr::BASE_V, 3, "m/s", "Trunk origin linear velocity, world frame", Labels::Xyz, Start::All(0.0)),
    sensor(
        "base.w",
        vr::BASE_W,
        3,
        "rad/s",
        "Trunk angular velocity, body (trunk) frame, as a gyro measures it",
        Labels::Xyz,
        Start::All(0.0),
    ),
    sensor(
        "q",
        vr::Q,
        N,
        "rad",
        "Measured joint angle",
        Labels::Joints,
        Start::OperatingPoint(OperatingPointPart::JointAngles),
    ),
    sensor("qd", vr::QD, N, "rad/s", "Measured joint rate", Labels::Joints, Start::All(0.0)),
    RealGroup {
        name: "tau",
        first_vr: vr::TAU,
        len: N,
        causality: Causality::Output,
        variability: Variability::Continuous,
        unit: "N.m",
        description: "Joint torque command (computed in fmi2DoStep from the inputs at its currentCommunicationPoint)",
        labels: Labels::Joints,
        start: Start::Calculated,
        min: None,
        max: None,
    },
    from_param(&params::STAND_BANDWIDTH, vr::STAND_BANDWIDTH, Causality::Parameter, Variability::Tunable),
    from_param(&params::STAND_DAMPING_RATIO, vr::STAND_DAMPING_RATIO, Causality::Parameter, Variability::Tunable),
    from_param(&params::STAND_RISE_TIME, vr::STAND_RISE_TIME, Causality::Parameter, Variability::Fixed),
    output("contact", vr::CONTACT, 4, Variability::Discrete, "1", "Planned contact (1 stance, 0 swing) in force now", Labels::Feet),
    output("f_mpc", vr::F_MPC, 12, Variability::Discrete, "N", "MPC ground reaction force in force now, world frame", Labels::FeetXyz),
    output("ref.p", vr::REF_P, 3, Variability::Discrete, "m", "Base (trunk origin) reference position from the MPC plan, world frame", Labels::Xyz),
    output("ref.v", vr::REF_V, 3, Variability::Discrete, "m/s", "Base (trunk origin) reference velocity from the MPC plan, world frame", Labels::Xyz),
    output("mpc.solve_time", vr::MPC_SOLVE_TIME, 1, Variability::Discrete, "s", "Wall-clock time of the last MPC solve; 0 unless report_solve_times is true (wall-clock times differ between identical runs)", Labels::Scalar),
    output("wbc.solve_time", vr::WBC_SOLVE_TIME, 1, Variability::Discrete, "s", "Wall-clock time of the last WBC solve; 0 unless report_solve_times is true", Labels::Scalar),
    output("mm.v", vr::MM_V, 3, Variability::Discrete, "m/s", "Planner speed in force now, base frame", Labels::Twist),
    from_param(&params::LOCOMOTION_START_DELAY, vr::LOCOMOTION_START_DELAY, Causality::Parameter, Variability::Fixed),
    from_param(&params::WBC_WEIGHT_BASE, vr::WBC_WEIGHT_BASE, Causality::Parameter, Variability::Tunable),
    from_param(&params::WBC_WEIGHT_SWING, vr::WBC_WEIGHT_SWING, Causality::Parameter, Variability::Tunable),
    from_param(&params::WBC_WEIGHT_FORCE, vr::WBC_WEIGHT_FORCE, Causality::Parameter, Variability::Tunable),
    output("load.force", vr::LOAD_FORCE, 3, Variability::Discrete, "N", "External force on the trunk that the MPC estimates its model misses, at the COM, world frame (a payload shows as its weight, a constant push as itself; 0 while standing up)", Labels::Xyz),
    output("load.torque", vr::LOAD_TORQUE, 3, Variability::Discrete, "N.m", "External torque about the COM that the MPC estimates its model misses, world frame (a payload off the COM shows as its weight's moment)", Labels::Xyz),
    output("velocity.bias", vr::VELOCITY_BIAS, 3, Variability::Discrete, "m/s", "Error of the input base.v that the planted feet's kinematics show (leg odometry), taken off base.v before the controller reads it, world frame (0 while standing up)", Labels::Xyz),
];

/// For each Real value reference, the index of its group in [`REAL_GROUPS`]. Building it proves
/// at compile time that the groups tile `0..N_REALS` with no gap and no overlap.
const GROUP_OF_VR: [u8; vr::N_REALS] = {
    let mut table = [u8::MAX; vr::N_REALS];
    let mut g = 0;
    while g < REAL_GROUPS.len() {
        let group = &REAL_GROUPS[g];
        let mut k = 0;
        while k < group.len {
            let v = (group.first_vr + k) as usize;
            assert!(v < vr::N_REALS, "a Real value reference is >= N_REALS");
            assert!(
                table[v] == u8::MAX,
                "two Real variables share a value reference"
            );
            table[v] = g as u8;
            k += 1;
        }
        g += 1;
    }
    let mut v = 0;
    while v < vr::N_REALS {
        assert!(
            table[v] != u8::MAX,
            "a Real value reference below N_REALS has no variable"
        );
        v += 1;
    }
    table
};

/// One Real scalar: its group and its 0-based element within the group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealScalar {
    pub group: &'static RealGroup,
    pub element: u32,
}

impl RealScalar {
    pub fn vr(&self) -> u32 {
        self.group.first_vr + self.element
    }

    pub fn start(&self) -> Option<f64> {
        match self.group.start {
            Start::Calculated => None,
            Start::All(x) => Some(x),
            Start::Each(values) => Some(values[self.element as usize]),
            Start::OperatingPoint(part) => {
                Some(OperatingPoint::get().part(part)[self.element as usize])
            }
        }
    }

    /// The element's unit (a twist's elements differ: m/s, m/s, rad/s).
    pub fn unit(&self) -> &'static str {
        match self.group.labels {
            Labels::Twist => TWIST_UNITS[self.element as usize],
            _ => self.group.unit,
        }
    }

    /// `cmd.vx`, `q[3]`, ...
    pub fn name(&self) -> String {
        if self.group.len == 1 {
            self.group.name.to_string()
        } else {
            format!("{}[{}]", self.group.name, self.element + 1)
        }
    }

    pub fn description(&self) -> String {
        let e = self.element as usize;
        let label = match self.group.labels {
            Labels::Scalar => return self.group.description.to_string(),
            Labels::Xyz => ["x", "y", "z"][e].to_string(),
            Labels::Wxyz => ["w", "x", "y", "z"][e].to_string(),
            Labels::Joints => joint_name(e),
            Labels::Feet => LEG_NAMES[e].to_string(),
            Labels::FeetXyz => format!("{} {}", LEG_NAMES[e / 3], ["x", "y", "z"][e % 3]),
            Labels::Twist => ["vx", "vy", "wz"][e].to_string(),
        };
        format!("{}: {label}", self.group.description)
    }

    /// Whether `value` is allowed: finite, and inside the declared [min, max] if there is one.
    pub fn check(&self, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err(format!(
                "{} = {value} rejected: not a finite number",
                self.name()
            ));
        }
        let (min, max) = (
            self.group.min.unwrap_or(f64::NEG_INFINITY),
            self.group.max.unwrap_or(f64::INFINITY),
        );
        if value < min || value > max {
            return Err(format!(
                "{} = {value} rejected: outside its declared range [{min}, {max}] {}",
                self.name(),
                self.group.unit
            ));
        }
        Ok(())
    }
}

/// `FR_hip_joint`, ..., `RL_calf_joint`: the URDF joint of controller joint `j` (0-based).
pub fn joint_name(j: usize) -> String {
    let parts = LEG_JOINT_PARTS.len();
    format!(
        "{}_{}_joint",
        LEG_NAMES[j / parts],
        LEG_JOINT_PARTS[j % parts]
    )
}

/// The Real scalar with value reference `vr`, if there is one. No allocation.
pub fn real(vr: u32) -> Option<RealScalar> {
    let g = *GROUP_OF_VR.get(vr as usize)? as usize;
    let group = &REAL_GROUPS[g];
    Some(RealScalar {
        group,
        element: vr - group.first_vr,
    })
}

/// Every Real scalar, in `<ModelVariables>` order.
pub fn real_scalars() -> impl Iterator<Item = RealScalar> {
    REAL_GROUPS
        .iter()
        .flat_map(|group| (0..group.len).map(move |element| RealScalar { group, element }))
}

/// The start values of all Reals, indexed by value reference (0 for outputs, which have none).
pub fn real_start_values() -> [f64; vr::N_REALS] {
    let mut values = [0.0; vr::N_REALS];
    for s in real_scalars() {
        values[s.vr() as usize] = s.start().unwrap_or(0.0);
    }
    values
}

/// A String variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StringVariable {
    pub name: &'static str,
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    /// What the variable sets; for a choice, followed by its [`Self::choices`].
    pub description: &'static str,
    /// For a choice among a core enum's names: each name (from the enum) and what it selects, in
    /// the order the description lists them. Empty for free text.
    pub choices: &'static [(&'static str, &'static str)],
    pub start: &'static str,
}

impl StringVariable {
    /// The description of the model description: for a choice, `what: a (does x), b (does y) or
    /// c (does z)`, the form tools read the allowed names from.
    pub fn full_description(&self) -> String {
        if self.choices.is_empty() {
            return self.description.to_string();
        }
        let items: Vec<String> = self
            .choices
            .iter()
            .map(|(name, what)| format!("{name} ({what})"))
            .collect();
        format!("{}: {}", self.description, alternatives(&items))
    }

    /// The names a choice accepts, in the description's order.
    pub fn choice_names(&self) -> Vec<&'static str> {
        self.choices.iter().map(|&(name, _)| name).collect()
    }
}

/// `a`, `a or b`, `a, b or c`.
pub fn alternatives<S: AsRef<str>>(items: &[S]) -> String {
    match items {
        [] => String::new(),
        [one] => one.as_ref().to_string(),
        [rest @ .., last] => {
            let rest: Vec<&str> = rest.iter().map(AsRef::as_ref).collect();
            format!("{} or {}", rest.join(", "), last.as_ref())
        }
    }
}

/// The robot whose `resources/robots/<robot>.{toml,urdf}` the controller is built from.
pub const ROBOT: StringVariable = StringVariable {
    name: "robot",
    vr: vr::ROBOT,
    causality: Causality::Parameter,
    variability: Variability::Fixed,
    description: "Robot to control: a1, aliengo or laikago (its files are packed in resources/robots/<robot>.toml and .urdf)",
    choices: &[],
    start: "a1",
};

/// The gait source after the rise.
pub const GAIT: StringVariable = StringVariable {
    name: "gait",
    vr: vr::GAIT,
    causality: Causality::Parameter,
    variability: Variability::Fixed,
    description: "Gait source after the rise",
    choices: &[
        (
            GaitChoice::MotionMatching.name(),
            "gaits from dog motion capture, the default",
        ),
        (GaitChoice::Trot.name(), "fixed-period trot"),
        (GaitChoice::Stand.name(), "hold the standing pose"),
    ],
    start: GaitChoice::MotionMatching.name(),
};

/// How the 120 Hz WBC torque becomes the 480 Hz joint command.
pub const JOINT_OUTPUT: StringVariable = StringVariable {
    name: "joint_output",
    vr: vr::JOINT_OUTPUT,
    causality: Causality::Parameter,
    variability: Variability::Fixed,
    description: "Joint command between WBC solves",
    choices: &[
        (JointOutput::Held.name(), "the WBC torque"),
        (
            JointOutput::IntegratedPd.name(),
            "WBC torque plus a joint PD on the WBC's integrated accelerations",
        ),
    ],
    start: JointOutput::Held.name(),
};

/// Where every solved MPC and WBC QP is written (JSON lines); empty for none.
pub const QP_DUMP_DIR: StringVariable = StringVariable {
    name: "qp_dump_dir",
    vr: vr::QP_DUMP_DIR,
    causality: Causality::Parameter,
    variability: Variability::Fixed,
    description: "Folder to write every MPC and WBC QP to (mpc.jsonl, wbc.jsonl; schema animal_gaits.qp_dump.v1); empty: no dumps",
    choices: &[],
    start: "",
};

/// Motion-capture folder for the motion-matching planner; empty for the packed default data.
pub const MOCAP_DIR: StringVariable = StringVariable {
    name: "mocap_dir",
    vr: vr::MOCAP_DIR,
    causality: Causality::Parameter,
    variability: Variability::Fixed,
    description: "BVH clip folder (or a database file saved by gaits database) for the motion-matching gait source; empty: the default synthetic motion packed in resources/motion/",
    choices: &[],
    start: "",
};

/// The WBC's QP solver.
pub const WBC_SOLVER: StringVariable = StringVariable {
    name: "wbc_solver",
    vr: vr::WBC_SOLVER,
    causality: Causality::Parameter,
    variability: Variability::Fixed,
    description: "QP solver of the whole-body controller",
    choices: &[
        (
            WbcSolver::ActiveSet.name(),
            "dense Goldfarb-Idnani, the fast path",
        ),
        (WbcSolver::Clarabel.name(), "the reference path"),
    ],
    start: WbcSolver::ActiveSet.name(),
};

/// The MPC's QP solver.
pub const MPC_SOLVER: StringVariable = StringVariable {
    name: "mpc_solver",
    vr: vr::MPC_SOLVER,
    causality: Causality::Parameter,
    variability: Variability::Fixed,
    description: "QP solver of the MPC",
    choices: &[
        (
            MpcSolver::ActiveSet.name(),
            "dual active set on the Riccati recursion of the LQ problem (the interior point takes the rare QP it cannot finish), the fast path",
        ),
        (
            MpcSolver::Riccati.name(),
            "interior point with a Riccati recursion over the horizon",
        ),
        (MpcSolver::Clarabel.name(), "sparse, the reference path"),
    ],
    start: MpcSolver::ActiveSet.name(),
};

/// Optional manifest of usable frame ranges for the clips of `mocap_dir`.
pub const MOCAP_MANIFEST: StringVariable = StringVariable {
    name: "mocap_manifest",
    vr: vr::MOCAP_MANIFEST,
    causality: Causality::Parameter,
    variability: Variability::Fixed,
    description: "Manifest of usable frame ranges for the clips of mocap_dir (format of the MANN manifest.csv); empty: the usable locomotion frames found by the frame classifier (no lying, sitting, rearing or jumping; gaits database --report lists them)",
    choices: &[],
    start: "",
};

pub const STRING_VARIABLES: [StringVariable; vr::N_STRINGS] = [
    ROBOT,
    GAIT,
    JOINT_OUTPUT,
    QP_DUMP_DIR,
    MOCAP_DIR,
    WBC_SOLVER,
    MOCAP_MANIFEST,
    MPC_SOLVER,
];

pub fn string(vr: u32) -> Option<&'static StringVariable> {
    STRING_VARIABLES.iter().find(|s| s.vr == vr)
}

/// An Integer output: status codes and counters (exact, unlike Reals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegerVariable {
    pub name: &'static str,
    pub vr: u32,
    pub description: &'static str,
    /// The value before the first step (what Initialization Mode reads).
    pub initial_value: i32,
}

/// The `fault` output's description: every code with its meaning, from the core's one list.
pub fn fault_description() -> String {
    let codes: Vec<String> = animal_gaits::fault::Fault::ALL
        .iter()
        .map(|f| format!("{} {}", f.code(), f.description()))
        .collect();
    format!(
        "Why the controller holds instead of walking (fmi2DoStep returns fmi2Warning while it is not 0): {}",
        codes.join("; ")
    )
}

/// The codes of `mpc.status` and `wbc.status` (`QpStatus::code`).
const SOLVE_STATUS: &str = "0 solved, 1 almost solved, 2 primal infeasible, 3 dual infeasible, 4 max iterations, \
5 max time, 6 numerical error, 7 insufficient progress, 8 rejected (no stance foot), 9 non-finite, -1 not solved yet";

pub const INTEGER_VARIABLES: [IntegerVariable; vr::N_INTEGERS] = [
    IntegerVariable {
        name: "mpc.status",
        vr: vr::MPC_STATUS,
        description: "Status of the last MPC solve",
        initial_value: -1,
    },
    IntegerVariable {
        name: "mpc.iterations",
        vr: vr::MPC_ITERATIONS,
        description: "Iterations of the last MPC solve: changes of the active set (rows added or removed; 0 when no inequality is active), interior-point iterations on the riccati solver or when the active set hands a QP to it, Clarabel's on clarabel",
        initial_value: 0,
    },
    IntegerVariable {
        name: "wbc.status",
        vr: vr::WBC_STATUS,
        description: "Status of the last WBC solve",
        initial_value: -1,
    },
    IntegerVariable {
        name: "wbc.iterations",
        vr: vr::WBC_ITERATIONS,
        description: "Iterations of the last WBC solve",
        initial_value: 0,
    },
    IntegerVariable {
        name: "fallbacks",
        vr: vr::FALLBACKS,
        description: "MPC and WBC solves that failed and used the fallback (previous plan or torques), since the last rise",
        initial_value: 0,
    },
    IntegerVariable {
        name: "fault",
        vr: vr::FAULT,
        description: "",
        initial_value: 0,
    },
];

pub fn integer(vr: u32) -> Option<&'static IntegerVariable> {
    INTEGER_VARIABLES.get(vr as usize)
}

/// An Integer variable's description, with its codes (the fault codes come from the core).
pub fn integer_description(v: &IntegerVariable) -> String {
    match v.vr {
        vr::FAULT => fault_description(),
        vr::MPC_STATUS | vr::WBC_STATUS => format!("{}: {SOLVE_STATUS}", v.description),
        _ => v.description.to_string(),
    }
}

/// A Boolean parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BooleanVariable {
    pub name: &'static str,
    pub vr: u32,
    pub description: &'static str,
    pub start: bool,
}

pub const BOOLEAN_VARIABLES: [BooleanVariable; vr::N_BOOLEANS] = [BooleanVariable {
    name: "report_solve_times",
    vr: vr::REPORT_SOLVE_TIMES,
    description:
        "Write the MPC's and WBC's wall-clock solve times to mpc.solve_time and wbc.solve_time; \
false (the default) writes 0, so identical runs give bit-identical outputs",
    start: false,
}];

pub fn boolean(vr: u32) -> Option<&'static BooleanVariable> {
    BOOLEAN_VARIABLES.get(vr as usize)
}

/// A unit of `<UnitDefinitions>`: its name and the exponents of its SI base units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnitDefinition {
    pub name: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub rad: i32,
}

const fn unit(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> UnitDefinition {
    UnitDefinition {
        name,
        kg,
        m,
        s,
        rad,
    }
}

/// Every unit the table uses (a unit test checks that none is missing).
pub const UNITS: [UnitDefinition; 9] = [
    unit("1", 0, 0, 0, 0),
    unit("N", 1, 1, -2, 0),
    unit("m", 0, 1, 0, 0),
    unit("m/s", 0, 1, -1, 0),
    unit("rad", 0, 0, 0, 1),
    unit("rad/s", 0, 0, -1, 1),
    unit("s", 0, 0, 1, 0),
    unit("N.m", 1, 2, -2, 0),
    unit("1/kg2", -2, 0, 0, 0),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_dense_and_in_table_order() {
        let vrs: Vec<u32> = real_scalars().map(|s| s.vr()).collect();
        assert_eq!(vrs, (0..vr::N_REALS as u32).collect::<Vec<_>>());
        for s in real_scalars() {
            assert_eq!(real(s.vr()), Some(s));
        }
        assert_eq!(real(vr::N_REALS as u32), None);
        assert_eq!(real(u32::MAX), None);
    }

    #[test]
    fn names_are_unique_and_structured() {
        let mut names: Vec<String> = real_scalars().map(|s| s.name()).collect();
        names.extend(STRING_VARIABLES.iter().map(|s| s.name.to_string()));
        names.extend(INTEGER_VARIABLES.iter().map(|v| v.name.to_string()));
        names.extend(BOOLEAN_VARIABLES.iter().map(|v| v.name.to_string()));
        for (k, v) in INTEGER_VARIABLES.iter().enumerate() {
            assert_eq!(v.vr as usize, k, "Integer references are dense");
        }
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n);
        assert_eq!(real(vr::BASE_QUAT).unwrap().name(), "base.quat[1]");
        assert_eq!(real(vr::Q + 11).unwrap().name(), "q[12]");
        assert_eq!(
            real(vr::Q + 11).unwrap().description(),
            "Measured joint angle: RL_calf_joint"
        );
        assert_eq!(
            real(vr::STAND_BANDWIDTH).unwrap().name(),
            params::STAND_BANDWIDTH.name
        );
    }

    #[test]
    fn inputs_start_at_the_default_robots_crouch() {
        let compiled_in = animal_gaits::RobotConfig::from_toml(
            DEFAULT_ROBOT_TOML,
            std::path::Path::new("robots/a1.toml"),
        )
        .unwrap();
        assert_eq!(
            compiled_in.name, ROBOT.start,
            "the compiled-in TOML is the default robot's"
        );
        let start = real_start_values();
        let config = animal_gaits::RobotConfig::from_file(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/a1.toml"),
        )
        .unwrap();
        assert_eq!(
            &start[vr::Q as usize..vr::Q as usize + 12],
            &config.stand.crouch_joint_angles
        );
        assert_eq!(
            &start[vr::BASE_P as usize..vr::BASE_P as usize + 3],
            &[0.0, 0.0, config.stand.crouch_base_height]
        );
    }

    #[test]
    fn inputs_start_at_a_valid_quaternion_and_parameters_at_their_defaults() {
        let start = real_start_values();
        assert_eq!(
            &start[vr::BASE_QUAT as usize..vr::BASE_QUAT as usize + 4],
            &[1.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(
            start[vr::STAND_BANDWIDTH as usize],
            params::STAND_BANDWIDTH.default
        );
        assert_eq!(
            start[vr::STAND_RISE_TIME as usize],
            params::STAND_RISE_TIME.default
        );
        for s in real_scalars() {
            assert_eq!(
                s.start().is_none(),
                s.group.causality == Causality::Output,
                "{}",
                s.name()
            );
        }
    }

    #[test]
    fn every_unit_is_declared_and_every_declared_unit_used() {
        for g in &REAL_GROUPS {
            assert!(
                UNITS.iter().any(|u| u.name == g.unit),
                "unit {} of {} is not in UNITS",
                g.unit,
                g.name
            );
        }
        for u in &UNITS {
            assert!(
                REAL_GROUPS.iter().any(|g| g.unit == u.name),
                "unit {} is declared but unused",
                u.name
            );
        }
    }

    #[test]
    fn check_rejects_non_finite_and_out_of_range() {
        let bandwidth = real(vr::STAND_BANDWIDTH).unwrap();
        assert!(bandwidth.check(params::STAND_BANDWIDTH.default).is_ok());
        assert!(bandwidth
            .check(params::STAND_BANDWIDTH.max + 1.0)
            .unwrap_err()
            .contains("outside its declared range"));
        let q1 = real(vr::Q).unwrap();
        assert!(q1
            .check(f64::NAN)
            .unwrap_err()
            .contains("q[1] = NaN rejected: not a finite number"));
        assert!(q1.check(f64::INFINITY).is_err());
        assert!(
            q1.check(123.0).is_ok(),
            "joint ranges depend on the robot and are checked by the controller"
        );
    }

    #[test]
    fn joint_names_follow_the_project_order() {
        assert_eq!(joint_name(0), "FR_hip_joint");
        assert_eq!(joint_name(4), "FL_thigh_joint");
        assert_eq!(joint_name(11), "RL_calf_joint");
    }
}
