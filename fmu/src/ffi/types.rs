//! The C types of the FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`), written out
//! by hand so that the FMU links nothing but `core`. They are checked against the bindgen output
//! of the official headers (crate `fmi-sys`) at compile time: see the tests at the end of
//! `ffi.rs`.

#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use crate::status::{Status, StatusKind};
use std::ffi::{c_char, c_int, c_uint, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
/// `int`, not `bool`: `fmi2True = 1`, `fmi2False = 0`.
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

/// A C enum; bindgen (and the C ABI on this platform) represent it as `unsigned int`.
pub type fmi2Status = c_uint;
pub const fmi2OK: fmi2Status = Status::Ok.code();
pub const fmi2Warning: fmi2Status = Status::Warning.code();
pub const fmi2Discard: fmi2Status = Status::Discard.code();
pub const fmi2Error: fmi2Status = Status::Error.code();
pub const fmi2Fatal: fmi2Status = Status::Fatal.code();
pub const fmi2Pending: fmi2Status = Status::PENDING_CODE;

pub type fmi2Type = c_uint;
pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

pub type fmi2StatusKind = c_uint;
pub const fmi2DoStepStatus: fmi2StatusKind = StatusKind::DoStepStatus.code();
pub const fmi2PendingStatus: fmi2StatusKind = StatusKind::PendingStatus.code();
pub const fmi2LastSuccessfulTime: fmi2StatusKind = StatusKind::LastSuccessfulTime.code();
pub const fmi2Terminated: fmi2StatusKind = StatusKind::Terminated.code();

/// The logger is variadic: `logger(env, instanceName, status, category, message, ...)`, where
/// `message` is a printf format. This FMU always passes `"%s"` and the text as the one argument.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// Passed to `fmi2Instantiate`; valid only during that call, so the FMU copies what it keeps.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// `fmi2GetTypesPlatform()` must return this.
pub const fmi2TypesPlatform: &std::ffi::CStr = c"default";
/// `fmi2GetVersion()` must return this.
pub const fmi2Version: &std::ffi::CStr = c"2.0";
