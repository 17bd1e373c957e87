//! One FMU instance: the transitions of the Co-Simulation state machine, the variable values and
//! the controller.
//!
//! Every call goes through [`Instance::begin`], which checks the current state against the
//! call's row of the standard's allowed-call table ([`Call::allowed_states`], FMI 2.0.4
//! section 4.2.4), and [`Instance::finish`], which logs a failure and moves to the *error*
//! state whenever a call returns `fmi2Error`. The per-variable conditions of the table (which
//! variables may be set or read in which state) are checked by `check_set` / `check_get`.
//!
//! Strict where it matters, lenient where it is harmless: three call orders that the standard
//! forbids but many importers make cannot give a wrong result here, because no output depends
//! directly on an input (every output is computed by fmi2DoStep). They are accepted with
//! fmi2OK and a warning logged the first time each occurs ([`Leniency`]): inputs set in
//! *instantiated* (kept and used), inputs and parameters read in *initialization mode*, and a
//! get after a set without a step in between (the last step's outputs, the values just set).
//! Whatever could lose data or give a wrong result stays fmi2Error.

use crate::fmu_state;
use crate::logging::Logger;
use crate::model_description::CAPABILITIES;
use crate::saved_states::{FmuStateId, SavedStates};
use crate::settings;
use crate::simulation::{Experiment, Simulation};
use crate::state_machine::{Call, State};
use crate::status::{CallResult, Failure, Status, StatusKind};
use crate::variables::{self, vr, Causality, Initial, RealScalar, Variability};
use animal_gaits::controller::StepHealth;
use animal_gaits::{Command, Controller, Sensors};
use std::ffi::{CStr, CString};
use std::path::PathBuf;

/// Relative tolerance for comparing communication points: masters compute `t0 + n h` or
/// accumulate `t += h`, which differ from the FMU's `tc + h` by a few ulp (fmpy steps of
/// 0.009999999999999998 for 0.01), never by 1e-9 of the time.
const TIME_TOLERANCE: f64 = 1e-9;

/// Whether two finite times are equal up to [`TIME_TOLERANCE`] (never true for a non-finite one:
/// |inf - inf| is NaN, and inf is within any relative tolerance of itself).
fn times_match(a: f64, b: f64) -> bool {
    a.is_finite()
        && b.is_finite()
        && (a - b).abs() <= TIME_TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

/// The harmless call orders that are accepted (see the module doc), each warned about once per
/// instance. Not part of the FMU state: it is about the importer, not the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct Leniency {
    input_set_when_instantiated: bool,
    read_in_initialization_mode: bool,
    get_after_set: bool,
}

/// Commands set out of their range, warned about once per variable (then silently clamped).
const N_COMMANDS: usize = 3;

pub struct Instance {
    logger: Logger,
    /// The unpacked `resources` folder; None if the importer passed no location and none was
    /// found next to the binary (then fmi2ExitInitializationMode fails with that reason).
    resources: Option<PathBuf>,
    sim: Simulation,
    /// FMU states handed out by fmi2GetFMUstate and not freed yet (freed with the instance).
    saved_states: SavedStates,
    leniency: Leniency,
    command_clamp_warned: [bool; N_COMMANDS],
    /// A normalised quaternion was logged (a master feeding a slightly off-unit quaternion would
    /// otherwise log, and format a message, at every step).
    quaternion_normalised_warned: bool,
    /// The fault last reported, so entering and leaving a hold are logged once each.
    reported_fault: animal_gaits::fault::Fault,
}

impl Instance {
    pub fn new(logger: Logger, resources: Option<PathBuf>) -> Self {
        let instance = Instance {
            logger,
            resources,
            sim: Simulation::new(),
            saved_states: SavedStates::default(),
            leniency: Leniency::default(),
            command_clamp_warned: [false; N_COMMANDS],
            quaternion_normalised_warned: false,
            reported_fault: animal_gaits::fault::Fault::None,
        };
        match &instance.resources {
            Some(dir) => {
                instance.log_event(&format!("instantiated; resources at {}", dir.display()))
            }
            None => instance.log_event("instantiated without a resource location"),
        }
        instance
    }

    pub fn state(&self) -> State {
        self.sim.state
    }

    pub fn logger(&self) -> &Logger {
        &self.logger
    }

    pub fn log_event(&self, message: &str) {
        self.logger.log(Status::Ok, message);
    }

    /// The state check of every call: `Err` with the reason if `call` is not allowed now.
    pub fn begin(&self, call: Call) -> CallResult {
        let state = self.sim.state;
        if call.allowed_states().contains(state) {
            Ok(())
        } else {
            Err(Failure::error(format!(
                "illegal call sequence: not allowed in state {state:?}"
            )))
        }
    }

    /// Map a call's result to its status. A failure is logged, prefixed with the function name,
    /// and an fmi2Error moves the instance to the *error* state (the standard: the instance
    /// cannot continue; fmi2Reset, fmi2SetFMUstate and fmi2FreeInstance are still allowed).
    pub fn finish(&mut self, call: Call, result: CallResult<Status>) -> Status {
        match result {
            Ok(status) => status,
            Err(failure) => {
                self.logger.log(
                    failure.status,
                    &format!("{}: {}", call.name(), failure.message),
                );
                match failure.status {
                    Status::Error if self.sim.state != State::Fatal => {
                        self.sim.state = State::Error
                    }
                    Status::Fatal => self.sim.state = State::Fatal,
                    _ => {}
                }
                failure.status
            }
        }
    }

    /// A panic was caught in a call: log it and enter the *fatal* state.
    pub fn fatal(&mut self, call: Call, what: &str) {
        self.sim.state = State::Fatal;
        self.logger.log(
            Status::Fatal,
            &format!(
                "{}: internal error (panic: {what}); the instance is unusable",
                call.name()
            ),
        );
    }

    // ---- logging -------------------------------------------------------------------------------

    /// Unknown category names are ignored with fmi2Warning (the known ones still apply).
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[&CStr],
    ) -> CallResult<Status> {
        let unknown = self.logger.set_debug_logging(logging_on, categories);
        if unknown.is_empty() {
            return Ok(Status::Ok);
        }
        self.logger.log(
            Status::Warning,
            &format!(
                "fmi2SetDebugLogging: unknown log categor{} {} ignored (declared: {})",
                if unknown.len() == 1 { "y" } else { "ies" },
                unknown
                    .iter()
                    .map(|n| format!("\"{n}\""))
                    .collect::<Vec<_>>()
                    .join(", "),
                Logger::declared_categories()
            ),
        );
        Ok(Status::Warning)
    }

    // ---- life cycle -----------------------------------------------------------------------------

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> CallResult {
        if !start_time.is_finite() {
            return Err(Failure::error(format!(
                "startTime = {start_time} is not finite"
            )));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() {
                return Err(Failure::error(format!(
                    "stopTime = {stop} is not finite (pass stopTimeDefined = fmi2False for an open end)"
                )));
            }
            if stop < start_time {
                return Err(Failure::error(format!(
                    "stopTime = {stop} is before startTime = {start_time}"
                )));
            }
        }
        // A co-simulation FMU may ignore the tolerance (the controller has no error control),
        // but a tolerance that is no number is a wrong call.
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol >= 0.0) {
                return Err(Failure::error(format!(
                    "tolerance = {tol}: must be finite and not negative"
                )));
            }
        }
        self.sim.experiment = Some(Experiment {
            start_time,
            stop_time,
        });
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        if self.sim.experiment.is_none() {
            return Err(Failure::error(
                "fmi2SetupExperiment must be called before fmi2EnterInitializationMode",
            ));
        }
        self.sim.state = State::InitializationMode;
        Ok(())
    }

    /// Reads the robot files and builds the controller from the parameters.
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        let controller = self.build_controller(&self.sim)?;
        let robot = self.sim.string(vr::ROBOT);
        let robots_dir = settings::robots_dir(self.resources.as_deref())?;
        self.log_event(&format!(
            "robot {robot} loaded from {}",
            robots_dir.display()
        ));
        let experiment = self.sim.experiment.unwrap_or(Experiment {
            start_time: 0.0,
            stop_time: None,
        });
        self.sim.controller = Some(controller);
        self.sim.time = experiment.start_time;
        self.sim.set_since_step = false;
        self.sim.tunables_changed = false;
        self.sim.state = State::StepComplete;
        Ok(())
    }

    /// The controller the parameters of `sim` describe (robot files from the resources).
    pub(crate) fn build_controller(&self, sim: &Simulation) -> CallResult<Controller> {
        settings::build_controller(sim, self.resources.as_deref())
    }

    pub fn terminate(&mut self) -> CallResult {
        self.sim.state = State::Terminated;
        self.log_event("terminated");
        Ok(())
    }

    /// Back to the state right after fmi2Instantiate: every variable at its start value, no
    /// controller, no experiment. Saved FMU states stay valid.
    pub fn reset(&mut self) -> CallResult {
        self.sim = Simulation::new();
        self.log_event("reset");
        Ok(())
    }

    // ---- values ---------------------------------------------------------------------------------

    /// The table's per-variable condition for fmi2SetXXX in the current state, with the
    /// lenient exception for inputs in *instantiated*.
    fn check_set(
        &mut self,
        name: &dyn Fn() -> String,
        causality: Causality,
        variability: Variability,
    ) -> CallResult {
        let initial = Initial::of(causality);
        let allowed = match self.sim.state {
            // (1) variability != constant and initial exact or approx: the parameters. Inputs
            // too (leniently): they are kept and are the inputs of the first step.
            State::Instantiated => {
                if causality == Causality::Input {
                    self.warn_once_input_set_when_instantiated(&name());
                }
                initial == Initial::Exact || causality == Causality::Input
            }
            // (3) initial exact, or causality input.
            State::InitializationMode => initial == Initial::Exact || causality == Causality::Input,
            // (6) causality input, or a tunable parameter.
            State::StepComplete => {
                causality == Causality::Input
                    || (causality == Causality::Parameter && variability == Variability::Tunable)
            }
            _ => false,
        };
        if allowed {
            Ok(())
        } else {
            let why = if self.sim.state == State::StepComplete && causality == Causality::Parameter
            {
                " (a fixed parameter: it chose what the controller was built from)"
            } else {
                ""
            };
            Err(Failure::error(format!(
                "{} ({}) cannot be set in state {:?}{why}",
                name(),
                causality.as_str(),
                self.sim.state
            )))
        }
    }

    fn warn_once_input_set_when_instantiated(&mut self, name: &str) {
        if !self.leniency.input_set_when_instantiated {
            self.leniency.input_set_when_instantiated = true;
            self.logger.log(
                Status::Warning,
                &format!(
                    "input {name} set in state Instantiated (FMI 2.0 allows it from Initialization Mode on): \
                     accepted, the value is kept and used (warned once)"
                ),
            );
        }
    }

    /// The table's per-variable condition for fmi2GetXXX in the current state. Two exceptions
    /// are lenient: inputs and parameters read in initialization mode (their values are what
    /// was set), and a get after a set without fmi2DoStep (no output depends directly on an
    /// input, so the last step's outputs are still right).
    fn check_get(&mut self, name: &dyn Fn() -> String, causality: Causality) {
        match self.sim.state {
            State::InitializationMode
                if causality != Causality::Output && !self.leniency.read_in_initialization_mode =>
            {
                self.leniency.read_in_initialization_mode = true;
                self.logger.log(
                        Status::Warning,
                        &format!(
                            "{} ({}) read in Initialization Mode (FMI 2.0 allows outputs only): accepted, \
                             the value is the one set (warned once)",
                            name(),
                            causality.as_str()
                        ),
                    );
            }
            State::StepComplete if self.sim.set_since_step && !self.leniency.get_after_set => {
                self.leniency.get_after_set = true;
                self.logger.log(
                    Status::Warning,
                    "fmi2GetXXX after fmi2SetXXX without fmi2DoStep in between (FMI 2.0 Co-Simulation forbids it): \
                     accepted, outputs are the last step's (none depends directly on an input), inputs the values \
                     just set (warned once)",
                );
            }
            _ => {}
        }
    }

    fn mark_set(&mut self) {
        if self.sim.state == State::StepComplete {
            self.sim.set_since_step = true;
        }
    }

    fn real_scalar(vr: u32) -> CallResult<RealScalar> {
        known(variables::real(vr), "Real", vr)
    }

    /// Every reference is checked (and the get condition of its variable) before any value is
    /// written; the values are those of `table`, indexed by value reference.
    fn get_values<T: Copy, V>(
        &mut self,
        vrs: &[u32],
        values: &mut [T],
        variable: impl Fn(u32) -> CallResult<(V, Causality)>,
        name: impl Fn(&V) -> String,
        table: impl Fn(&Simulation) -> &[T],
    ) -> CallResult {
        for &vr in vrs {
            let (v, causality) = variable(vr)?;
            self.check_get(&|| name(&v), causality);
        }
        let table = table(&self.sim);
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            *value = table[vr as usize];
        }
        Ok(())
    }

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> CallResult {
        let variable = |vr| Self::real_scalar(vr).map(|s| (s, s.group.causality));
        self.get_values(vrs, values, variable, RealScalar::name, |sim| &sim.reals)
    }

    /// All values are checked before any is stored, so a rejected call changes nothing.
    /// Non-finite values and parameters outside their range are errors; commands (inputs with
    /// a declared range) outside it are clamped into it, with fmi2Warning.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult<Status> {
        for (&vr, &value) in vrs.iter().zip(values) {
            let s = Self::real_scalar(vr)?;
            self.check_set(&|| s.name(), s.group.causality, s.group.variability)?;
            match s.check(value) {
                Ok(()) => {}
                Err(_) if value.is_finite() && s.group.causality == Causality::Input => {}
                Err(why) => return Err(Failure::error(why)),
            }
        }
        let mut status = Status::Ok;
        for (&vr, &value) in vrs.iter().zip(values) {
            let Some(s) = variables::real(vr) else {
                continue;
            };
            let (min, max) = (
                s.group.min.unwrap_or(f64::NEG_INFINITY),
                s.group.max.unwrap_or(f64::INFINITY),
            );
            let clamped = value.clamp(min, max);
            if clamped != value {
                status = Status::Warning;
                let k = (vr - vr::CMD_VX) as usize;
                if k < N_COMMANDS && !self.command_clamp_warned[k] {
                    self.command_clamp_warned[k] = true;
                    self.logger.log(
                        Status::Warning,
                        &format!(
                            "fmi2SetReal: {} = {value} is outside its declared range [{min}, {max}] {}: clamped to \
                             {clamped} (warned once for this input; every clamp returns fmi2Warning)",
                            s.name(),
                            s.unit()
                        ),
                    );
                }
            }
            self.sim.reals[vr as usize] = clamped;
            if s.group.variability == Variability::Tunable {
                self.sim.tunables_changed = true;
            }
        }
        self.mark_set();
        Ok(status)
    }

    /// The Integer outputs (status codes, counters, `fault`).
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> CallResult {
        self.get_values(vrs, values, integer_output, owned, |s| &s.integers)
    }

    /// Every Integer variable is an output: none can be set.
    pub fn set_integer(&mut self, vrs: &[u32]) -> CallResult {
        match vrs.first() {
            None => Ok(()),
            Some(&vr) => {
                let v = known(variables::integer(vr), "Integer", vr)?;
                Err(Failure::error(format!("{} (output) cannot be set", v.name)))
            }
        }
    }

    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> CallResult {
        self.get_values(vrs, values, boolean_parameter, owned, |s| &s.booleans)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> CallResult {
        for &vr in vrs {
            let v = known(variables::boolean(vr), "Boolean", vr)?;
            self.check_set(
                &|| v.name.to_string(),
                Causality::Parameter,
                Variability::Fixed,
            )?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.sim.booleans[vr as usize] = value;
        }
        self.mark_set();
        Ok(())
    }

    /// The String values, indexed by value reference, once every reference in `vrs` is checked.
    /// They stay where they are until the string is set again (or the instance freed).
    pub fn get_string(&mut self, vrs: &[u32]) -> CallResult<&[CString; vr::N_STRINGS]> {
        self.check_string_references(vrs)?;
        for &vr in vrs {
            if let Some(s) = variables::string(vr) {
                self.check_get(&|| s.name.to_string(), s.causality);
            }
        }
        Ok(&self.sim.strings)
    }

    /// Every reference is a String variable (checked before any value is touched).
    pub fn check_string_references(&self, vrs: &[u32]) -> CallResult {
        for &vr in vrs {
            known(variables::string(vr), "String", vr)?;
        }
        Ok(())
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&CStr]) -> CallResult {
        for (&vr, value) in vrs.iter().zip(values) {
            let s = known(variables::string(vr), "String", vr)?;
            self.check_set(&|| s.name.to_string(), s.causality, s.variability)?;
            if vr == vr::ROBOT {
                settings::check_robot(value, self.resources.as_deref())?;
            }
        }
        for (&vr, value) in vrs.iter().zip(values) {
            self.sim.strings[vr as usize] = (*value).to_owned();
        }
        self.mark_set();
        Ok(())
    }

    // ---- stepping -------------------------------------------------------------------------------

    /// One communication step: the controller runs once on the inputs of
    /// `current_communication_point`, and its torques are the outputs at `tc + h`. fmi2Warning
    /// while the controller holds for a fault, or when it normalised the quaternion.
    /// Allocates nothing unless it logs or fails.
    pub fn do_step(
        &mut self,
        current_communication_point: f64,
        communication_step_size: f64,
    ) -> CallResult<Status> {
        let (tc, h) = (current_communication_point, communication_step_size);
        if !tc.is_finite() {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {tc}: must be finite"
            )));
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(Failure::error(format!(
                "communicationStepSize = {h}: must be positive and finite"
            )));
        }
        let end = tc + h;
        if !end.is_finite() {
            return Err(Failure::error(format!(
                "currentCommunicationPoint + communicationStepSize = {tc} + {h} is not finite"
            )));
        }
        if !times_match(tc, self.sim.time) {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {tc} is not the FMU's current time {} (the previous step's end, or \
                 startTime before the first step)",
                self.sim.time
            )));
        }
        if let Some(stop) = self.sim.experiment.and_then(|e| e.stop_time) {
            if end > stop && !times_match(end, stop) {
                return Err(Failure::error(format!(
                    "the step to t = {end} goes past stopTime = {stop} set in fmi2SetupExperiment"
                )));
            }
        }
        let r = &self.sim.reals;
        let take3 =
            |at: u32| -> [f64; 3] { [r[at as usize], r[at as usize + 1], r[at as usize + 2]] };
        let mut sensors = Sensors {
            base_position_world: take3(vr::BASE_P),
            base_quat_wxyz: [0.0; 4],
            base_velocity_world: take3(vr::BASE_V),
            base_angular_velocity_body: take3(vr::BASE_W),
            q: [0.0; 12],
            qd: [0.0; 12],
        };
        sensors
            .base_quat_wxyz
            .copy_from_slice(&r[vr::BASE_QUAT as usize..vr::BASE_QUAT as usize + 4]);
        sensors
            .q
            .copy_from_slice(&r[vr::Q as usize..vr::Q as usize + 12]);
        sensors
            .qd
            .copy_from_slice(&r[vr::QD as usize..vr::QD as usize + 12]);
        let command = Command {
            vx: r[vr::CMD_VX as usize],
            vy: r[vr::CMD_VY as usize],
            wz: r[vr::CMD_WZ as usize],
        };
        let Some(controller) = self.sim.controller.as_mut() else {
            return Err(Failure::error(
                "no controller (fmi2ExitInitializationMode did not succeed)",
            ));
        };
        if self.sim.tunables_changed {
            settings::apply_tunables(controller, &self.sim.reals)?;
            self.sim.tunables_changed = false;
        }
        let tau = controller
            .step(tc, &sensors, &command)
            .map_err(|e| Failure::error(format!("step at t = {tc}: {e}")))?;
        // The controller never emits a non-finite torque; if it ever did, refuse the step
        // rather than hand it to a plant.
        if let Some(j) = tau.iter().position(|x| !x.is_finite()) {
            return Err(Failure::error(format!(
                "step at t = {tc}: internal error, torque {} is not finite; outputs unchanged",
                j + 1
            )));
        }
        self.sim.reals[vr::TAU as usize..vr::TAU as usize + 12].copy_from_slice(tau);
        let d = controller.diagnostics();
        let health = *controller.health();
        let report_times = self.sim.booleans[vr::REPORT_SOLVE_TIMES as usize];
        let out = &mut self.sim.reals;
        for (k, &c) in d.contact.iter().enumerate() {
            out[vr::CONTACT as usize + k] = if c { 1.0 } else { 0.0 };
        }
        out[vr::F_MPC as usize..vr::F_MPC as usize + 12].copy_from_slice(&d.f_mpc);
        out[vr::REF_P as usize..vr::REF_P as usize + 3].copy_from_slice(&d.ref_position);
        out[vr::REF_V as usize..vr::REF_V as usize + 3].copy_from_slice(&d.ref_velocity);
        out[vr::MPC_SOLVE_TIME as usize] = if report_times { d.mpc.solve_time } else { 0.0 };
        out[vr::WBC_SOLVE_TIME as usize] = if report_times { d.wbc.solve_time } else { 0.0 };
        out[vr::MM_V as usize..vr::MM_V as usize + 3].copy_from_slice(&d.planned_speed);
        out[vr::LOAD_FORCE as usize..vr::LOAD_FORCE as usize + 3].copy_from_slice(&d.load[..3]);
        out[vr::LOAD_TORQUE as usize..vr::LOAD_TORQUE as usize + 3].copy_from_slice(&d.load[3..]);
        out[vr::VELOCITY_BIAS as usize..vr::VELOCITY_BIAS as usize + 3]
            .copy_from_slice(&d.velocity_bias);
        let ints = &mut self.sim.integers;
        ints[vr::MPC_STATUS as usize] = d.mpc.status.code();
        ints[vr::MPC_ITERATIONS as usize] = saturating_i32(u64::from(d.mpc.iterations));
        ints[vr::WBC_STATUS as usize] = d.wbc.status.code();
        ints[vr::WBC_ITERATIONS as usize] = saturating_i32(u64::from(d.wbc.iterations));
        ints[vr::FALLBACKS as usize] = saturating_i32(d.fallbacks);
        ints[vr::FAULT as usize] = health.fault.code();
        // Anchor on the master's time, never accumulate: no drift over long runs.
        self.sim.time = end;
        self.sim.set_since_step = false;
        Ok(self.report_health(tc, &health))
    }

    /// Log what the step admitted short of an error: a hold entered or left, a normalised
    /// quaternion. The status is fmi2Warning while holding or normalising.
    fn report_health(&mut self, t: f64, health: &StepHealth) -> Status {
        use animal_gaits::fault::Fault;
        let mut status = Status::Ok;
        if health.fault != self.reported_fault && health.fault != Fault::None {
            self.logger.log(
                Status::Warning,
                &format!(
                    "fmi2DoStep at t = {t}: fault {} ({}); the torques are the hold's until the state is back inside \
                     the envelope for {} s",
                    health.fault.code(),
                    health.fault.description(),
                    animal_gaits::fault::RECOVERY_TIME
                ),
            );
        }
        if health.recovered {
            self.logger.log(
                Status::Ok,
                &format!("fmi2DoStep at t = {t}: back inside the envelope; rising again from the current pose"),
            );
        }
        if health.fault != Fault::None {
            status = Status::Warning;
        }
        self.reported_fault = health.fault;
        if let Some(norm) = health.quaternion_normalised {
            status = Status::Warning;
            if !self.quaternion_normalised_warned {
                self.quaternion_normalised_warned = true;
                self.logger.log(
                    Status::Warning,
                    &format!(
                        "fmi2DoStep at t = {t}: base.quat has norm {norm}; normalised (warned once; every \
                         normalisation returns fmi2Warning)"
                    ),
                );
            }
        }
        status
    }

    pub fn cancel_step(&mut self) -> CallResult {
        // Only allowed in stepInProgress, which this FMU never enters (begin() refuses first).
        Err(Failure::error(
            "no asynchronous step to cancel (canRunAsynchronuously=\"false\")",
        ))
    }

    pub fn get_status(&self, kind: StatusKind) -> CallResult<Status> {
        Err(Failure::discard(format!(
            "status kind {} is not available: fmi2DoStep never returns fmi2Pending (canRunAsynchronuously=\"false\")",
            kind.code()
        )))
    }

    pub fn get_real_status(&self, kind: StatusKind) -> CallResult<f64> {
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.sim.time),
            _ => Err(Failure::discard(format!(
                "Real status kind {} is not available (only fmi2LastSuccessfulTime)",
                kind.code()
            ))),
        }
    }

    pub fn get_integer_status(&self, kind: StatusKind) -> CallResult<i32> {
        Err(Failure::discard(format!(
            "Integer status kind {} is not available (FMI 2.0 defines none)",
            kind.code()
        )))
    }

    pub fn get_boolean_status(&self, kind: StatusKind) -> CallResult<bool> {
        match kind {
            // This FMU never asks the master to stop.
            StatusKind::Terminated => Ok(false),
            _ => Err(Failure::discard(format!(
                "Boolean status kind {} is not available (only fmi2Terminated)",
                kind.code()
            ))),
        }
    }

    pub fn get_string_status(&self, kind: StatusKind) -> CallResult<&'static CStr> {
        Err(Failure::discard(format!(
            "String status kind {} is not available: fmi2DoStep never returns fmi2Pending",
            kind.code()
        )))
    }

    // ---- capability-gated functions that this FMU does not provide ------------------------------

    pub fn not_provided(&self, capability: &str, declared: bool) -> CallResult {
        debug_assert!(!declared, "a declared capability must be implemented");
        Err(Failure::error(format!(
            "not supported: the modelDescription declares {capability}=\"{declared}\""
        )))
    }

    pub fn set_real_input_derivatives(&self) -> CallResult {
        self.not_provided("canInterpolateInputs", CAPABILITIES.can_interpolate_inputs)
    }

    pub fn get_real_output_derivatives(&self) -> CallResult {
        Err(Failure::error(format!(
            "not supported: the modelDescription declares maxOutputDerivativeOrder=\"{}\"",
            CAPABILITIES.max_output_derivative_order
        )))
    }

    pub fn get_directional_derivative(&self) -> CallResult {
        self.not_provided(
            "providesDirectionalDerivative",
            CAPABILITIES.provides_directional_derivative,
        )
    }

    // ---- FMU states -----------------------------------------------------------------------------

    /// The size of the bytes of a saved FMU state.
    pub fn serialized_fmu_state_size(&self, state: FmuStateId) -> CallResult<usize> {
        Ok(fmu_state::serialize(self.saved_states.get(state)?).len())
    }

    /// The bytes of a saved FMU state into `out` (at least as long as the size said).
    pub fn serialize_fmu_state(&self, state: FmuStateId, out: &mut [u8]) -> CallResult {
        let bytes = fmu_state::serialize(self.saved_states.get(state)?);
        if out.len() < bytes.len() {
            return Err(Failure::error(format!(
                "size = {}: the state needs {} bytes (fmi2SerializedFMUstateSize)",
                out.len(),
                bytes.len()
            )));
        }
        out[..bytes.len()].copy_from_slice(&bytes);
        Ok(())
    }

    /// A new FMU state of this instance from serialized bytes (of this or another instance or
    /// process); its controller is rebuilt from the parameters it holds.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> CallResult<FmuStateId> {
        let sim = fmu_state::deserialize(bytes, |sim| {
            self.build_controller(sim).map_err(|f| f.message)
        })
        .map_err(Failure::error)?;
        Ok(self.saved_states.insert(sim))
    }

    /// A copy of the model state. `existing`, if given, must be a state of this instance; it is
    /// overwritten and returned (the standard's reuse of `*FMUstate`).
    pub fn get_fmu_state(&mut self, existing: Option<FmuStateId>) -> CallResult<FmuStateId> {
        match existing {
            None => Ok(self.saved_states.insert(self.sim.clone())),
            Some(id) => {
                *self.saved_states.get_mut(id)? = self.sim.clone();
                Ok(id)
            }
        }
    }

    pub fn set_fmu_state(&mut self, state: FmuStateId) -> CallResult {
        self.sim = self.saved_states.get(state)?.clone();
        Ok(())
    }

    /// `None` (NULL) is no state: nothing to free.
    pub fn free_fmu_state(&mut self, state: Option<FmuStateId>) -> CallResult {
        match state {
            None => Ok(()),
            Some(id) => self.saved_states.remove(id),
        }
    }
}

/// The name of Integer variable `vr` (every one is an output).
fn integer_output(vr: u32) -> CallResult<(&'static str, Causality)> {
    let name = known(variables::integer(vr), "Integer", vr)?.name;
    Ok((name, Causality::Output))
}

/// The name of Boolean variable `vr` (every one is a parameter).
fn boolean_parameter(vr: u32) -> CallResult<(&'static str, Causality)> {
    let name = known(variables::boolean(vr), "Boolean", vr)?.name;
    Ok((name, Causality::Parameter))
}

fn owned(name: &&'static str) -> String {
    name.to_string()
}

/// The variable found for a value reference, or the error that names the unknown reference.
fn known<V>(variable: Option<V>, type_name: &str, vr: u32) -> CallResult<V> {
    variable.ok_or_else(|| Failure::error(format!("unknown {type_name} value reference {vr}")))
}

fn saturating_i32(x: u64) -> i32 {
    i32::try_from(x).unwrap_or(i32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn communication_points_compare_with_a_relative_tolerance() {
        assert!(times_match(0.1 + 0.2, 0.3));
        assert!(times_match(11958.34, 11958.34 + 1e-9));
        assert!(!times_match(11958.34, 11958.35));
        assert!(!times_match(0.0, 1e-6));
    }

    fn instance() -> Instance {
        let resources = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
        // The repository root has robots/, just like the packed resources/ folder.
        Instance::new(
            Logger::new(None, c"test".to_owned(), false),
            Some(resources),
        )
    }

    fn run(i: &mut Instance, call: Call, f: impl FnOnce(&mut Instance) -> CallResult) -> Status {
        let r = i.begin(call).and_then(|_| f(i)).map(|_| Status::Ok);
        i.finish(call, r)
    }

    #[test]
    fn a_full_run_and_the_error_state() {
        let mut i = instance();
        assert_eq!(
            run(&mut i, Call::DoStep, |i| i.do_step(0.0, 0.01).map(drop)),
            Status::Error,
            "doStep before init"
        );
        assert_eq!(i.state(), State::Error);
        assert_eq!(run(&mut i, Call::Reset, |i| i.reset()), Status::Ok);
        assert_eq!(i.state(), State::Instantiated);
        assert_eq!(
            run(&mut i, Call::EnterInitializationMode, |i| i
                .enter_initialization_mode()),
            Status::Error,
            "setup first"
        );
        run(&mut i, Call::Reset, |i| i.reset());
        assert_eq!(
            run(&mut i, Call::SetupExperiment, |i| i.setup_experiment(
                None,
                0.0,
                Some(0.05)
            )),
            Status::Ok
        );
        // The default gait (motion matching) needs motion: the repository's synthetic clips
        // (the packed default database is built from them by `make fmu`, not in the repo).
        let data = std::ffi::CString::new(
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../data")
                .to_str()
                .unwrap(),
        )
        .unwrap();
        assert_eq!(
            run(&mut i, Call::SetString, |i| i
                .set_string(&[vr::MOCAP_DIR], &[data.as_c_str()])),
            Status::Ok
        );
        assert_eq!(
            run(&mut i, Call::EnterInitializationMode, |i| i
                .enter_initialization_mode()),
            Status::Ok
        );
        let stand = animal_gaits::RobotConfig::from_file(
            &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/a1.toml"),
        )
        .unwrap()
        .stand
        .crouch_joint_angles;
        let q_vrs: Vec<u32> = (vr::Q..vr::Q + 12).collect();
        assert_eq!(
            run(&mut i, Call::SetReal, |i| i
                .set_real(&q_vrs, &stand)
                .map(drop)),
            Status::Ok
        );
        assert_eq!(
            run(&mut i, Call::ExitInitializationMode, |i| i
                .exit_initialization_mode()),
            Status::Ok
        );
        for n in 0..5 {
            let t = n as f64 * 0.01;
            assert_eq!(
                run(&mut i, Call::DoStep, |i| i.do_step(t, 0.01).map(drop)),
                Status::Ok,
                "step {n}"
            );
        }
        let mut tau = [0.0; 12];
        let tau_vrs: Vec<u32> = (vr::TAU..vr::TAU + 12).collect();
        assert_eq!(
            run(&mut i, Call::GetReal, |i| i.get_real(&tau_vrs, &mut tau)),
            Status::Ok
        );
        assert!(tau.iter().any(|&t| t != 0.0));
        assert_eq!(
            run(&mut i, Call::DoStep, |i| i.do_step(0.05, 0.01).map(drop)),
            Status::Error,
            "past stopTime"
        );
        assert_eq!(
            run(&mut i, Call::Terminate, |i| i.terminate()),
            Status::Error,
            "no terminate after error"
        );
    }
}
