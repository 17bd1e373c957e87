//! What an FMI call returns: its [`Status`] (with the `fmi2Status` codes, written once here), and
//! the [`Failure`] that carries why a call did not succeed. The bottom layer of the crate: it
//! imports nothing from it.

/// The status a call returns (`fmi2Status` without `fmi2Pending`, which needs asynchronous steps).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

impl Status {
    /// `fmi2Pending`: part of the C enum, never returned by this FMU (no asynchronous steps).
    pub const PENDING_CODE: u32 = 5;

    /// The `fmi2Status` value (`fmi2OK` .. `fmi2Fatal`, in the header's order).
    pub const fn code(self) -> u32 {
        match self {
            Status::Ok => 0,
            Status::Warning => 1,
            Status::Discard => 2,
            Status::Error => 3,
            Status::Fatal => 4,
        }
    }
}

/// A call that did not succeed: the status to return and why (logged by the instance).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    pub status: Status,
    pub message: String,
}

impl Failure {
    pub fn error(message: impl Into<String>) -> Self {
        Failure {
            status: Status::Error,
            message: message.into(),
        }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        Failure {
            status: Status::Discard,
            message: message.into(),
        }
    }
}

pub type CallResult<T = ()> = Result<T, Failure>;

/// What `fmi2GetXXXStatus` asks for (`fmi2StatusKind`), codes in the header's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
    /// A code the standard does not define.
    Unknown(u32),
}

impl StatusKind {
    const KNOWN: [StatusKind; 4] = [
        StatusKind::DoStepStatus,
        StatusKind::PendingStatus,
        StatusKind::LastSuccessfulTime,
        StatusKind::Terminated,
    ];

    pub fn from_code(code: u32) -> StatusKind {
        Self::KNOWN
            .get(code as usize)
            .copied()
            .unwrap_or(StatusKind::Unknown(code))
    }

    /// The `fmi2StatusKind` value.
    pub const fn code(self) -> u32 {
        match self {
            StatusKind::DoStepStatus => 0,
            StatusKind::PendingStatus => 1,
            StatusKind::LastSuccessfulTime => 2,
            StatusKind::Terminated => 3,
            StatusKind::Unknown(code) => code,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_kinds_round_trip_through_their_codes() {
        for code in 0..6 {
            assert_eq!(StatusKind::from_code(code).code(), code);
        }
        assert_eq!(StatusKind::from_code(4), StatusKind::Unknown(4));
    }
}
