//! The Co-Simulation state machine of the standard: the states an instance can be in and the
//! allowed-call table ([`Call::allowed_states`], FMI 2.0.4 section 4.2.4). Data only: the
//! transitions are made by the instance.

/// The states of the Co-Simulation state machine that this FMU can be in. *stepInProgress*,
/// *stepFailed* and *stepCanceled* are never entered: `fmi2DoStep` is synchronous and never
/// returns `fmi2Discard` or `fmi2Pending` (they still appear in the table, [`StateSet`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
    Fatal,
}

impl State {
    pub const ALL: [State; 6] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];
}

/// A set of the standard's Co-Simulation states (one bit each), for the allowed-call table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateSet(u16);

impl StateSet {
    pub const INSTANTIATED: StateSet = StateSet(1 << 0);
    pub const INITIALIZATION_MODE: StateSet = StateSet(1 << 1);
    pub const STEP_COMPLETE: StateSet = StateSet(1 << 2);
    pub const STEP_IN_PROGRESS: StateSet = StateSet(1 << 3);
    pub const STEP_FAILED: StateSet = StateSet(1 << 4);
    pub const STEP_CANCELED: StateSet = StateSet(1 << 5);
    pub const TERMINATED: StateSet = StateSet(1 << 6);
    pub const ERROR: StateSet = StateSet(1 << 7);
    pub const FATAL: StateSet = StateSet(1 << 8);

    const fn or(self, other: StateSet) -> StateSet {
        StateSet(self.0 | other.0)
    }

    pub const fn of(state: State) -> StateSet {
        match state {
            State::Instantiated => StateSet::INSTANTIATED,
            State::InitializationMode => StateSet::INITIALIZATION_MODE,
            State::StepComplete => StateSet::STEP_COMPLETE,
            State::Terminated => StateSet::TERMINATED,
            State::Error => StateSet::ERROR,
            State::Fatal => StateSet::FATAL,
        }
    }

    pub const fn contains(self, state: State) -> bool {
        self.0 & StateSet::of(state).0 != 0
    }
}

/// The fmi2 functions that take an instance (the other three, `fmi2GetTypesPlatform`,
/// `fmi2GetVersion` and `fmi2Instantiate`, are allowed without one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Call {
    pub fn name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::FreeInstance => "fmi2FreeInstance",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetReal => "fmi2GetReal",
            Call::GetInteger => "fmi2GetInteger",
            Call::GetBoolean => "fmi2GetBoolean",
            Call::GetString => "fmi2GetString",
            Call::SetReal => "fmi2SetReal",
            Call::SetInteger => "fmi2SetInteger",
            Call::SetBoolean => "fmi2SetBoolean",
            Call::SetString => "fmi2SetString",
            Call::GetFMUstate => "fmi2GetFMUstate",
            Call::SetFMUstate => "fmi2SetFMUstate",
            Call::FreeFMUstate => "fmi2FreeFMUstate",
            Call::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFMUstate => "fmi2SerializeFMUstate",
            Call::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::GetRealStatus => "fmi2GetRealStatus",
            Call::GetIntegerStatus => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus => "fmi2GetBooleanStatus",
            Call::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states in which the call is allowed: the Co-Simulation column of the standard's
    /// table, row by row. Per-variable conditions of the get/set rows are checked separately.
    pub const fn allowed_states(self) -> StateSet {
        const I: StateSet = StateSet::INSTANTIATED;
        const M: StateSet = StateSet::INITIALIZATION_MODE;
        const C: StateSet = StateSet::STEP_COMPLETE;
        const P: StateSet = StateSet::STEP_IN_PROGRESS;
        const F: StateSet = StateSet::STEP_FAILED;
        const X: StateSet = StateSet::STEP_CANCELED;
        const T: StateSet = StateSet::TERMINATED;
        const E: StateSet = StateSet::ERROR;
        match self {
            Call::SetDebugLogging => I.or(M).or(C).or(P).or(F).or(X).or(T).or(E),
            Call::FreeInstance | Call::Reset => I.or(M).or(C).or(F).or(X).or(T).or(E),
            Call::SetupExperiment | Call::EnterInitializationMode => I,
            Call::ExitInitializationMode => M,
            Call::Terminate => C.or(F),
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => {
                M.or(C).or(F).or(X).or(T).or(E)
            }
            Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString => I.or(M).or(C),
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::SerializedFMUstateSize
            | Call::SerializeFMUstate
            | Call::DeSerializeFMUstate => I.or(M).or(C).or(F).or(X).or(T).or(E),
            Call::GetDirectionalDerivative => M.or(C).or(F).or(X).or(T).or(E),
            Call::SetRealInputDerivatives => I.or(M).or(C),
            Call::GetRealOutputDerivatives => C.or(F).or(X).or(T).or(E),
            Call::DoStep => C,
            Call::CancelStep => P,
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => C.or(P).or(F).or(T),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_rows_match_the_standard() {
        use State::*;
        let allowed = |c: Call| -> Vec<State> {
            State::ALL
                .into_iter()
                .filter(|s| c.allowed_states().contains(*s))
                .collect()
        };
        assert_eq!(allowed(Call::DoStep), [StepComplete]);
        assert_eq!(allowed(Call::SetupExperiment), [Instantiated]);
        assert_eq!(allowed(Call::ExitInitializationMode), [InitializationMode]);
        assert_eq!(allowed(Call::Terminate), [StepComplete]);
        assert_eq!(
            allowed(Call::Reset),
            [
                Instantiated,
                InitializationMode,
                StepComplete,
                Terminated,
                Error
            ]
        );
        assert_eq!(
            allowed(Call::GetReal),
            [InitializationMode, StepComplete, Terminated, Error]
        );
        assert_eq!(
            allowed(Call::SetReal),
            [Instantiated, InitializationMode, StepComplete]
        );
        assert_eq!(allowed(Call::GetStatus), [StepComplete, Terminated]);
        assert!(allowed(Call::CancelStep).is_empty());
        for c in [Call::FreeInstance, Call::SetDebugLogging, Call::GetFMUstate] {
            assert!(!c.allowed_states().contains(Fatal), "{c:?}");
        }
    }
}
