//! Tunable pipeline parameters and input ranges: name, unit, documented default and bounds.
//! This is the one place these numbers are written; the FMU's variable table and the
//! modelDescription.xml take their start values and min/max from here.

/// A real-valued parameter or input with its documented default and allowed range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealParam {
    /// Structured FMI name, e.g. "stand.kp".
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

/// Joint stiffness of the standing controller. 80 N·m/rad holds A1, Aliengo and Laikago within
/// millimetres once gravity is compensated, and stays far from the torque limits during the rise.
pub const STAND_KP: RealParam = RealParam {
    name: "stand.kp",
    unit: "N.m/rad",
    description: "Standing controller: joint PD stiffness",
    default: 80.0,
    min: 0.0,
    max: 500.0,
};

/// Joint damping of the standing controller (about critical for the legs' reflected inertia).
pub const STAND_KD: RealParam = RealParam {
    name: "stand.kd",
    unit: "N.m.s/rad",
    description: "Standing controller: joint PD damping",
    default: 2.0,
    min: 0.0,
    max: 50.0,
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

/// How far the measured base quaternion's norm may be from 1 before it is rejected.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;
