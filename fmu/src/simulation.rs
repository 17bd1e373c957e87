//! The values of one instance that an FMU state captures: the state machine's state, every
//! variable, the experiment, the time and the controller.

use crate::state_machine::State;
use crate::variables::{self, vr};
use animal_gaits::Controller;
use std::ffi::CString;

/// `fmi2SetupExperiment`'s arguments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Experiment {
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
}

/// Everything an FMU state (`fmi2GetFMUstate`) captures: the whole model-side state of the
/// instance. The logger, the resource location and the saved states themselves are not part of it.
#[derive(Debug, Clone)]
pub(crate) struct Simulation {
    pub(crate) state: State,
    /// Real values indexed by value reference.
    pub(crate) reals: [f64; vr::N_REALS],
    /// Integer values (outputs) indexed by value reference.
    pub(crate) integers: [i32; vr::N_INTEGERS],
    /// Boolean values (parameters) indexed by value reference.
    pub(crate) booleans: [bool; vr::N_BOOLEANS],
    /// A tunable parameter was set since the controller last took them.
    pub(crate) tunables_changed: bool,
    /// String values indexed by value reference (robot, gait, joint_output, qp_dump_dir, mocap_dir).
    pub(crate) strings: [CString; vr::N_STRINGS],
    pub(crate) experiment: Option<Experiment>,
    /// The time the next fmi2DoStep must start at.
    pub(crate) time: f64,
    /// An fmi2SetXXX happened in stepComplete since the last fmi2DoStep (then fmi2GetXXX is illegal).
    pub(crate) set_since_step: bool,
    /// Built in fmi2ExitInitializationMode from the parameters.
    pub(crate) controller: Option<Controller>,
}

impl Simulation {
    pub(crate) fn new() -> Self {
        Simulation {
            state: State::Instantiated,
            reals: variables::real_start_values(),
            integers: variables::INTEGER_VARIABLES.map(|v| v.initial_value),
            booleans: variables::BOOLEAN_VARIABLES.map(|v| v.start),
            tunables_changed: false,
            strings: variables::STRING_VARIABLES.map(|v| CString::new(v.start).unwrap_or_default()),
            experiment: None,
            time: 0.0,
            set_since_step: false,
            controller: None,
        }
    }

    /// The value of String variable `vr` (empty if it is not UTF-8, which no setter lets in).
    pub(crate) fn string(&self, vr: u32) -> &str {
        self.strings[vr as usize].to_str().unwrap_or("")
    }
}
