//! The 34 `fmi2*` exports (25 common + 9 Co-Simulation), each a thin guarded shim:
//!
//! 1. a NULL component returns `fmi2Error` (there is no instance to log through);
//! 2. the body runs inside `catch_unwind`: a panic becomes `fmi2Fatal` and a log line, never an
//!    unwind into C (which would abort the importer's process);
//! 3. [`Instance::begin`] checks the call against the state table, pointers are checked before
//!    any slice or `CStr` is made from them (`nvr == 0` needs no pointers), and the work is done
//!    by [`Instance`];
//! 4. [`Instance::finish`] logs a failure and maps the result to the `fmi2Status`.
//!
//! # Safety
//!
//! Every export is `unsafe extern "C"`: the caller (an FMI importer) must pass what the FMI 2.0
//! standard prescribes: a component returned by `fmi2Instantiate` and not yet freed, arrays of
//! the stated lengths, NUL-terminated strings. NULL pointers are detected and rejected; other
//! invalid pointers cannot be.

// The contract is the standard's and the same for all 34 functions: stated once above.
#![allow(clippy::missing_safety_doc)]

pub mod importer_logger;
pub mod types;

use crate::instance::Instance;
use crate::logging::Logger;
use crate::model_description;
use crate::resources;
use crate::saved_states::FmuStateId;
use crate::state_machine::Call;
use crate::status::{CallResult, Failure, Status, StatusKind};
use importer_logger::ImporterLogger;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use types::*;

/// The component handed to the importer. `magic` catches (on a best-effort basis) a pointer that
/// is not an instance of this FMU, e.g. one already freed.
struct Handle {
    magic: u64,
    instance: Instance,
}

const MAGIC: u64 = 0x4147_4149_5453_464d; // "AGAITSFM"

/// # Safety
/// `c` is NULL or a component from `fmi2Instantiate`.
unsafe fn handle<'a>(c: fmi2Component) -> Option<&'a mut Handle> {
    let handle = c.cast::<Handle>();
    if handle.is_null() || !handle.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned; the caller promises a live component.
    let handle = unsafe { &mut *handle };
    (handle.magic == MAGIC).then_some(handle)
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".to_string())
}

/// Run `f` on the instance behind `c` with the state check, panic containment and status mapping.
///
/// # Safety
/// `c` as for [`handle`].
unsafe fn guarded(
    c: fmi2Component,
    call: Call,
    f: impl FnOnce(&mut Instance) -> CallResult<Status>,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    let Some(handle) = (unsafe { handle(c) }) else {
        return fmi2Error;
    };
    let instance: *mut Instance = &mut handle.instance;
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the instance is live for the whole call; this is the only reference in use.
        let instance = unsafe { &mut *instance };
        let result = instance.begin(call).and_then(|()| f(instance));
        instance.finish(call, result)
    }));
    match result {
        Ok(status) => status.code(),
        Err(payload) => {
            let what = panic_message(payload.as_ref());
            // SAFETY: the reference of the unwound closure is gone; the memory is still valid.
            let instance = unsafe { &mut *instance };
            let _ = catch_unwind(AssertUnwindSafe(|| instance.fatal(call, &what)));
            fmi2Fatal
        }
    }
}

/// A slice from a C array of `n` elements; `n == 0` needs no pointer.
///
/// # Safety
/// If not NULL, `ptr` points to `n` valid elements that outlive `'a`.
unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    check_array(ptr, n, what)?;
    // SAFETY: non-NULL, aligned, length within isize (checked); validity is the caller's promise.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// # Safety
/// As for [`slice`], and the elements are writable and not aliased.
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(ptr, n, what)?;
    // SAFETY: as in `slice`.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

fn check_array<T>(ptr: *const T, n: usize, what: &str) -> CallResult {
    if ptr.is_null() {
        return Err(Failure::error(format!(
            "{what} is NULL but its length is {n}"
        )));
    }
    if !ptr.is_aligned() || n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(Failure::error(format!(
            "{what}: misaligned pointer or impossible length {n}"
        )));
    }
    Ok(())
}

/// # Safety
/// `ptr` is NULL or a NUL-terminated string.
unsafe fn c_str<'a>(ptr: *const c_char, what: &str) -> CallResult<&'a CStr> {
    if ptr.is_null() {
        return Err(Failure::error(format!("{what} is NULL")));
    }
    // SAFETY: non-NULL; NUL termination is the caller's promise.
    Ok(unsafe { CStr::from_ptr(ptr) })
}

/// # Safety
/// `ptr` is NULL or valid for one write of `T`.
unsafe fn write_out<T>(ptr: *mut T, value: T, what: &str) -> CallResult<Status> {
    if ptr.is_null() || !ptr.is_aligned() {
        return Err(Failure::error(format!("{what} is NULL or misaligned")));
    }
    // SAFETY: checked above; validity is the caller's promise.
    unsafe { ptr.write(value) };
    Ok(Status::Ok)
}

fn ok(result: CallResult) -> CallResult<Status> {
    result.map(|()| Status::Ok)
}

/// The handle the importer holds for an FMU state: its id as an address, never dereferenced.
fn state_handle(id: FmuStateId) -> fmi2FMUstate {
    std::ptr::without_provenance_mut(id.get())
}

/// The id behind a handle from [`state_handle`]; None for NULL. Whether the id is one of this
/// instance's is the instance's check.
fn state_id(handle: fmi2FMUstate) -> Option<FmuStateId> {
    FmuStateId::new(handle.addr())
}

fn required_state_id(handle: fmi2FMUstate) -> CallResult<FmuStateId> {
    state_id(handle).ok_or_else(|| Failure::error("FMUstate is NULL"))
}

// ---- inquiry ----------------------------------------------------------------------------------

#[unsafe(export_name = "fmi2GetTypesPlatform")]
pub unsafe extern "C" fn fmi2_get_types_platform() -> *const c_char {
    catch_unwind(|| fmi2TypesPlatform.as_ptr()).unwrap_or(std::ptr::null())
}

#[unsafe(export_name = "fmi2GetVersion")]
pub unsafe extern "C" fn fmi2_get_version() -> *const c_char {
    catch_unwind(|| fmi2Version.as_ptr()).unwrap_or(std::ptr::null())
}

#[unsafe(export_name = "fmi2SetDebugLogging")]
pub unsafe extern "C" fn fmi2_set_debug_logging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetDebugLogging, |i| {
            let pointers = slice(categories, n_categories, "categories")?;
            // Grown as the names are read, not sized by the caller's count up front.
            let mut names = Vec::new();
            for (k, &p) in pointers.iter().enumerate() {
                names.push(c_str(p, &format!("categories[{k}]"))?);
            }
            i.set_debug_logging(logging_on != fmi2False, &names)
        })
    }
}

// ---- creation and destruction -------------------------------------------------------------------

#[unsafe(export_name = "fmi2Instantiate")]
pub unsafe extern "C" fn fmi2_instantiate(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or valid for the duration of this call (the standard); copied, not kept.
        let callbacks = unsafe { functions.as_ref() }.copied();
        let name = if instance_name.is_null() {
            None
        } else {
            // SAFETY: non-NULL C string from the importer.
            Some(unsafe { CStr::from_ptr(instance_name) }.to_owned())
        };
        let logger = Logger::new(
            ImporterLogger::from_callbacks(callbacks.as_ref()),
            name.clone().unwrap_or_default(),
            logging_on != fmi2False,
        );
        let fail = |why: String| {
            logger.log(Status::Error, &format!("fmi2Instantiate: {why}"));
            std::ptr::null_mut()
        };
        match name {
            None => return fail("instanceName is NULL".into()),
            Some(n) if n.to_bytes().iter().all(u8::is_ascii_whitespace) => {
                return fail("instanceName is empty".into());
            }
            Some(_) => {}
        }
        if fmu_type != fmi2CoSimulation {
            return fail(format!(
                "fmuType = {fmu_type}: this FMU implements Co-Simulation (fmi2CoSimulation = 1) only"
            ));
        }
        let expected = model_description::guid();
        if fmu_guid.is_null() {
            return fail(format!("fmuGUID is NULL (expected {expected})"));
        }
        // SAFETY: non-NULL C string from the importer.
        let given = unsafe { CStr::from_ptr(fmu_guid) };
        if given.to_bytes() != expected.as_bytes() {
            return fail(format!(
                "wrong GUID \"{}\": this binary belongs to the modelDescription.xml with guid {expected}",
                given.to_string_lossy()
            ));
        }
        let resources = if fmu_resource_location.is_null() {
            resources::resources_next_to_binary()
        } else {
            // SAFETY: non-NULL C string from the importer.
            let uri = unsafe { CStr::from_ptr(fmu_resource_location) }.to_string_lossy();
            match resources::file_uri_to_path(&uri) {
                Ok(path) => Some(path),
                Err(e) => return fail(e.to_string()),
            }
        };
        let _ = visible; // No user interface to show.
        let handle = Box::new(Handle {
            magic: MAGIC,
            instance: Instance::new(logger, resources),
        });
        Box::into_raw(handle).cast()
    }));
    result.unwrap_or(std::ptr::null_mut())
}

#[unsafe(export_name = "fmi2FreeInstance")]
pub unsafe extern "C" fn fmi2_free_instance(c: fmi2Component) {
    // SAFETY: forwarded contract.
    let Some(handle) = (unsafe { handle(c) }) else {
        return;
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let instance = &handle.instance;
        if let Err(e) = instance.begin(Call::FreeInstance) {
            // Only *fatal* (or stepInProgress, never entered) forbid it; free the memory anyway.
            instance.logger().log(
                Status::Warning,
                &format!("fmi2FreeInstance: {}; freeing anyway", e.message),
            );
        }
        instance.log_event("freed");
        handle.magic = 0;
    }));
    // SAFETY: from Box::into_raw in fmi2Instantiate; the importer frees each component once.
    let boxed = unsafe { Box::from_raw(c.cast::<Handle>()) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

// ---- initialization, termination, reset ---------------------------------------------------------

#[unsafe(export_name = "fmi2SetupExperiment")]
pub unsafe extern "C" fn fmi2_setup_experiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let tolerance = (tolerance_defined != fmi2False).then_some(tolerance);
    let stop_time = (stop_time_defined != fmi2False).then_some(stop_time);
    unsafe {
        guarded(c, Call::SetupExperiment, |i| {
            ok(i.setup_experiment(tolerance, start_time, stop_time))
        })
    }
}

#[unsafe(export_name = "fmi2EnterInitializationMode")]
pub unsafe extern "C" fn fmi2_enter_initialization_mode(c: fmi2Component) -> fmi2Status {
    unsafe {
        guarded(c, Call::EnterInitializationMode, |i| {
            ok(i.enter_initialization_mode())
        })
    }
}

#[unsafe(export_name = "fmi2ExitInitializationMode")]
pub unsafe extern "C" fn fmi2_exit_initialization_mode(c: fmi2Component) -> fmi2Status {
    unsafe {
        guarded(c, Call::ExitInitializationMode, |i| {
            ok(i.exit_initialization_mode())
        })
    }
}

#[unsafe(export_name = "fmi2Terminate")]
pub unsafe extern "C" fn fmi2_terminate(c: fmi2Component) -> fmi2Status {
    unsafe { guarded(c, Call::Terminate, |i| ok(i.terminate())) }
}

#[unsafe(export_name = "fmi2Reset")]
pub unsafe extern "C" fn fmi2_reset(c: fmi2Component) -> fmi2Status {
    unsafe { guarded(c, Call::Reset, |i| ok(i.reset())) }
}

// ---- get and set --------------------------------------------------------------------------------

#[unsafe(export_name = "fmi2GetReal")]
pub unsafe extern "C" fn fmi2_get_real(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetReal, |i| {
            let (vr, value) = (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?);
            ok(i.get_real(vr, value))
        })
    }
}

#[unsafe(export_name = "fmi2GetInteger")]
pub unsafe extern "C" fn fmi2_get_integer(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetInteger, |i| {
            let (vr, value) = (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?);
            ok(i.get_integer(vr, value))
        })
    }
}

#[unsafe(export_name = "fmi2GetBoolean")]
pub unsafe extern "C" fn fmi2_get_boolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetBoolean, |i| {
            let (vr, value) = (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?);
            let mut read = [false; crate::variables::vr::N_BOOLEANS];
            // Read into a fixed buffer a chunk at a time: fmi2Boolean is a C int, not a bool.
            for (vrs, out) in vr.chunks(read.len()).zip(value.chunks_mut(read.len())) {
                i.get_boolean(vrs, &mut read[..vrs.len()])?;
                for (o, &b) in out.iter_mut().zip(&read) {
                    *o = if b { fmi2True } else { fmi2False };
                }
            }
            Ok(Status::Ok)
        })
    }
}

#[unsafe(export_name = "fmi2GetString")]
pub unsafe extern "C" fn fmi2_get_string(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetString, |i| {
            let (vr, value) = (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?);
            let strings = i.get_string(vr)?;
            for (&r, v) in vr.iter().zip(value.iter_mut()) {
                *v = strings[r as usize].as_ptr();
            }
            Ok(Status::Ok)
        })
    }
}

#[unsafe(export_name = "fmi2SetReal")]
pub unsafe extern "C" fn fmi2_set_real(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetReal, |i| {
            let (vr, value) = (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);
            i.set_real(vr, value)
        })
    }
}

#[unsafe(export_name = "fmi2SetInteger")]
pub unsafe extern "C" fn fmi2_set_integer(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetInteger, |i| {
            let (vr, _) = (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);
            ok(i.set_integer(vr))
        })
    }
}

#[unsafe(export_name = "fmi2SetBoolean")]
pub unsafe extern "C" fn fmi2_set_boolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetBoolean, |i| {
            let (vr, value) = (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);
            let mut set = [false; crate::variables::vr::N_BOOLEANS];
            for (vrs, values) in vr.chunks(set.len()).zip(value.chunks(set.len())) {
                for (b, &v) in set.iter_mut().zip(values) {
                    *b = v != fmi2False;
                }
                i.set_boolean(vrs, &set[..vrs.len()])?;
            }
            Ok(Status::Ok)
        })
    }
}

#[unsafe(export_name = "fmi2SetString")]
pub unsafe extern "C" fn fmi2_set_string(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetString, |i| {
            let (vr, pointers) = (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);
            // The references first, and no slot before its string is read: a call with an
            // unknown reference or a NULL string costs nothing, whatever nvr says.
            i.check_string_references(vr)?;
            let mut strings = Vec::new();
            for (k, &p) in pointers.iter().enumerate() {
                strings.push(c_str(p, &format!("value[{k}]"))?);
            }
            ok(i.set_string(vr, &strings))
        })
    }
}

// ---- FMU state ----------------------------------------------------------------------------------

#[unsafe(export_name = "fmi2GetFMUstate")]
pub unsafe extern "C" fn fmi2_get_fmu_state(
    c: fmi2Component,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetFMUstate, |i| {
            if fmu_state.is_null() {
                return Err(Failure::error("FMUstate is NULL"));
            }
            let state = i.get_fmu_state(state_id(fmu_state.read()))?;
            write_out(fmu_state, state_handle(state), "FMUstate")
        })
    }
}

#[unsafe(export_name = "fmi2SetFMUstate")]
pub unsafe extern "C" fn fmi2_set_fmu_state(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetFMUstate, |i| {
            ok(i.set_fmu_state(required_state_id(fmu_state)?))
        })
    }
}

#[unsafe(export_name = "fmi2FreeFMUstate")]
pub unsafe extern "C" fn fmi2_free_fmu_state(
    c: fmi2Component,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::FreeFMUstate, |i| {
            if fmu_state.is_null() {
                return Err(Failure::error("FMUstate is NULL"));
            }
            i.free_fmu_state(state_id(fmu_state.read()))?;
            write_out(fmu_state, std::ptr::null_mut(), "FMUstate")
        })
    }
}

#[unsafe(export_name = "fmi2SerializedFMUstateSize")]
pub unsafe extern "C" fn fmi2_serialized_fmu_state_size(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SerializedFMUstateSize, |i| {
            let n = i.serialized_fmu_state_size(required_state_id(fmu_state)?)?;
            write_out(size, n, "size")
        })
    }
}

#[unsafe(export_name = "fmi2SerializeFMUstate")]
pub unsafe extern "C" fn fmi2_serialize_fmu_state(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    serialized_state: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SerializeFMUstate, |i| {
            let out = slice_mut(serialized_state.cast::<u8>(), size, "serializedState")?;
            ok(i.serialize_fmu_state(required_state_id(fmu_state)?, out))
        })
    }
}

#[unsafe(export_name = "fmi2DeSerializeFMUstate")]
pub unsafe extern "C" fn fmi2_de_serialize_fmu_state(
    c: fmi2Component,
    serialized_state: *const fmi2Byte,
    size: usize,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::DeSerializeFMUstate, |i| {
            if fmu_state.is_null() {
                return Err(Failure::error("FMUstate is NULL"));
            }
            let bytes = slice(serialized_state.cast::<u8>(), size, "serializedState")?;
            let state = i.deserialize_fmu_state(bytes)?;
            write_out(fmu_state, state_handle(state), "FMUstate")
        })
    }
}

#[unsafe(export_name = "fmi2GetDirectionalDerivative")]
pub unsafe extern "C" fn fmi2_get_directional_derivative(
    c: fmi2Component,
    _v_unknown_ref: *const fmi2ValueReference,
    _n_unknown: usize,
    _v_known_ref: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetDirectionalDerivative, |i| {
            ok(i.get_directional_derivative())
        })
    }
}

// ---- Co-Simulation ------------------------------------------------------------------------------

#[unsafe(export_name = "fmi2SetRealInputDerivatives")]
pub unsafe extern "C" fn fmi2_set_real_input_derivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::SetRealInputDerivatives, |i| {
            ok(i.set_real_input_derivatives())
        })
    }
}

#[unsafe(export_name = "fmi2GetRealOutputDerivatives")]
pub unsafe extern "C" fn fmi2_get_real_output_derivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetRealOutputDerivatives, |i| {
            ok(i.get_real_output_derivatives())
        })
    }
}

#[unsafe(export_name = "fmi2DoStep")]
pub unsafe extern "C" fn fmi2_do_step(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::DoStep, |i| {
            i.do_step(current_communication_point, communication_step_size)
        })
    }
}

#[unsafe(export_name = "fmi2CancelStep")]
pub unsafe extern "C" fn fmi2_cancel_step(c: fmi2Component) -> fmi2Status {
    unsafe { guarded(c, Call::CancelStep, |i| ok(i.cancel_step())) }
}

#[unsafe(export_name = "fmi2GetStatus")]
pub unsafe extern "C" fn fmi2_get_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetStatus, |i| {
            let status = i.get_status(StatusKind::from_code(kind))?;
            write_out(value, status.code(), "value")
        })
    }
}

#[unsafe(export_name = "fmi2GetRealStatus")]
pub unsafe extern "C" fn fmi2_get_real_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetRealStatus, |i| {
            write_out(
                value,
                i.get_real_status(StatusKind::from_code(kind))?,
                "value",
            )
        })
    }
}

#[unsafe(export_name = "fmi2GetIntegerStatus")]
pub unsafe extern "C" fn fmi2_get_integer_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetIntegerStatus, |i| {
            write_out(
                value,
                i.get_integer_status(StatusKind::from_code(kind))?,
                "value",
            )
        })
    }
}

#[unsafe(export_name = "fmi2GetBooleanStatus")]
pub unsafe extern "C" fn fmi2_get_boolean_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetBooleanStatus, |i| {
            let b = if i.get_boolean_status(StatusKind::from_code(kind))? {
                fmi2True
            } else {
                fmi2False
            };
            write_out(value, b, "value")
        })
    }
}

#[unsafe(export_name = "fmi2GetStringStatus")]
pub unsafe extern "C" fn fmi2_get_string_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        guarded(c, Call::GetStringStatus, |i| {
            let text = i.get_string_status(StatusKind::from_code(kind))?;
            write_out(value, text.as_ptr(), "value")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_sys::fmi2 as h;
    use std::mem::{align_of, offset_of, size_of};

    /// Each export assigned to the function-pointer typedef that bindgen made from the official
    /// `fmi2FunctionTypes.h`: this only compiles if every signature matches the header.
    #[test]
    fn exports_match_the_official_headers() {
        let _: h::fmi2GetTypesPlatformTYPE = Some(fmi2_get_types_platform);
        let _: h::fmi2GetVersionTYPE = Some(fmi2_get_version);
        let _: h::fmi2SetDebugLoggingTYPE = Some(fmi2_set_debug_logging);
        let _: h::fmi2FreeInstanceTYPE = Some(fmi2_free_instance);
        let _: h::fmi2SetupExperimentTYPE = Some(fmi2_setup_experiment);
        let _: h::fmi2EnterInitializationModeTYPE = Some(fmi2_enter_initialization_mode);
        let _: h::fmi2ExitInitializationModeTYPE = Some(fmi2_exit_initialization_mode);
        let _: h::fmi2TerminateTYPE = Some(fmi2_terminate);
        let _: h::fmi2ResetTYPE = Some(fmi2_reset);
        let _: h::fmi2GetRealTYPE = Some(fmi2_get_real);
        let _: h::fmi2GetIntegerTYPE = Some(fmi2_get_integer);
        let _: h::fmi2GetBooleanTYPE = Some(fmi2_get_boolean);
        let _: h::fmi2GetStringTYPE = Some(fmi2_get_string);
        let _: h::fmi2SetRealTYPE = Some(fmi2_set_real);
        let _: h::fmi2SetIntegerTYPE = Some(fmi2_set_integer);
        let _: h::fmi2SetBooleanTYPE = Some(fmi2_set_boolean);
        let _: h::fmi2SetStringTYPE = Some(fmi2_set_string);
        let _: h::fmi2GetFMUstateTYPE = Some(fmi2_get_fmu_state);
        let _: h::fmi2SetFMUstateTYPE = Some(fmi2_set_fmu_state);
        let _: h::fmi2FreeFMUstateTYPE = Some(fmi2_free_fmu_state);
        let _: h::fmi2SerializedFMUstateSizeTYPE = Some(fmi2_serialized_fmu_state_size);
        let _: h::fmi2SerializeFMUstateTYPE = Some(fmi2_serialize_fmu_state);
        let _: h::fmi2DeSerializeFMUstateTYPE = Some(fmi2_de_serialize_fmu_state);
        let _: h::fmi2GetDirectionalDerivativeTYPE = Some(fmi2_get_directional_derivative);
        let _: h::fmi2SetRealInputDerivativesTYPE = Some(fmi2_set_real_input_derivatives);
        let _: h::fmi2GetRealOutputDerivativesTYPE = Some(fmi2_get_real_output_derivatives);
        let _: h::fmi2DoStepTYPE = Some(fmi2_do_step);
        let _: h::fmi2CancelStepTYPE = Some(fmi2_cancel_step);
        let _: h::fmi2GetStatusTYPE = Some(fmi2_get_status);
        let _: h::fmi2GetRealStatusTYPE = Some(fmi2_get_real_status);
        let _: h::fmi2GetIntegerStatusTYPE = Some(fmi2_get_integer_status);
        let _: h::fmi2GetBooleanStatusTYPE = Some(fmi2_get_boolean_status);
        let _: h::fmi2GetStringStatusTYPE = Some(fmi2_get_string_status);
        // fmi2Instantiate takes this crate's fmi2CallbackFunctions, a distinct Rust type of the
        // same C struct: its other parameters are checked through a header-typed wrapper, the
        // struct by layout and by the types of its fields.
        unsafe extern "C" fn instantiate_as_header(
            a: h::fmi2String,
            b: h::fmi2Type,
            c: h::fmi2String,
            d: h::fmi2String,
            e: *const h::fmi2CallbackFunctions,
            f: h::fmi2Boolean,
            g: h::fmi2Boolean,
        ) -> h::fmi2Component {
            unsafe { fmi2_instantiate(a, b, c, d, e.cast(), f, g) }
        }
        let _: h::fmi2InstantiateTYPE = Some(instantiate_as_header);
        assert_eq!(
            size_of::<fmi2CallbackFunctions>(),
            size_of::<h::fmi2CallbackFunctions>()
        );
        assert_eq!(
            align_of::<fmi2CallbackFunctions>(),
            align_of::<h::fmi2CallbackFunctions>()
        );
        assert_eq!(
            offset_of!(fmi2CallbackFunctions, logger),
            offset_of!(h::fmi2CallbackFunctions, logger)
        );
        assert_eq!(
            offset_of!(fmi2CallbackFunctions, allocateMemory),
            offset_of!(h::fmi2CallbackFunctions, allocateMemory)
        );
        assert_eq!(
            offset_of!(fmi2CallbackFunctions, freeMemory),
            offset_of!(h::fmi2CallbackFunctions, freeMemory)
        );
        assert_eq!(
            offset_of!(fmi2CallbackFunctions, stepFinished),
            offset_of!(h::fmi2CallbackFunctions, stepFinished)
        );
        assert_eq!(
            offset_of!(fmi2CallbackFunctions, componentEnvironment),
            offset_of!(h::fmi2CallbackFunctions, componentEnvironment)
        );
        let ours = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let _: h::fmi2CallbackLogger = ours.logger;
        let _: h::fmi2CallbackAllocateMemory = ours.allocateMemory;
        let _: h::fmi2CallbackFreeMemory = ours.freeMemory;
        let _: h::fmi2StepFinished = ours.stepFinished;
        let _: h::fmi2ComponentEnvironment = ours.componentEnvironment;
        // The status and enum constants.
        assert_eq!(
            [
                fmi2OK,
                fmi2Warning,
                fmi2Discard,
                fmi2Error,
                fmi2Fatal,
                fmi2Pending
            ],
            [
                h::fmi2Status_fmi2OK,
                h::fmi2Status_fmi2Warning,
                h::fmi2Status_fmi2Discard,
                h::fmi2Status_fmi2Error,
                h::fmi2Status_fmi2Fatal,
                h::fmi2Status_fmi2Pending
            ]
        );
        assert_eq!(
            [fmi2ModelExchange, fmi2CoSimulation],
            [h::fmi2Type_fmi2ModelExchange, h::fmi2Type_fmi2CoSimulation]
        );
        assert_eq!(
            [
                fmi2DoStepStatus,
                fmi2PendingStatus,
                fmi2LastSuccessfulTime,
                fmi2Terminated
            ],
            [
                h::fmi2StatusKind_fmi2DoStepStatus,
                h::fmi2StatusKind_fmi2PendingStatus,
                h::fmi2StatusKind_fmi2LastSuccessfulTime,
                h::fmi2StatusKind_fmi2Terminated
            ]
        );
        assert_eq!(fmi2TypesPlatform.to_bytes_with_nul(), h::fmi2TypesPlatform);
        assert_eq!(fmi2Version.to_bytes_with_nul(), h::fmi2Version);
    }

    #[test]
    fn a_panic_becomes_fatal_and_the_instance_refuses_further_calls() {
        let instance = Instance::new(Logger::new(None, c"p".to_owned(), false), None);
        let c: fmi2Component = Box::into_raw(Box::new(Handle {
            magic: MAGIC,
            instance,
        }))
        .cast();
        let status = unsafe { guarded(c, Call::Reset, |_| panic!("boom")) };
        assert_eq!(status, fmi2Fatal);
        assert_eq!(
            unsafe { fmi2_reset(c) },
            fmi2Error,
            "no call is allowed after fmi2Fatal"
        );
        unsafe { fmi2_free_instance(c) };
    }

    #[test]
    fn null_component_and_null_arrays_are_errors_not_crashes() {
        let null = std::ptr::null_mut();
        assert_eq!(unsafe { fmi2_do_step(null, 0.0, 0.1, 0) }, fmi2Error);
        assert_eq!(
            unsafe { fmi2_get_real(null, std::ptr::null(), 3, std::ptr::null_mut()) },
            fmi2Error
        );
        unsafe { fmi2_free_instance(null) };
        let instance = Instance::new(Logger::new(None, c"n".to_owned(), false), None);
        let c: fmi2Component = Box::into_raw(Box::new(Handle {
            magic: MAGIC,
            instance,
        }))
        .cast();
        assert_eq!(
            unsafe { fmi2_set_real(c, std::ptr::null(), 0, std::ptr::null()) },
            fmi2OK,
            "nvr = 0"
        );
        assert_eq!(
            unsafe { fmi2_set_real(c, std::ptr::null(), 2, std::ptr::null()) },
            fmi2Error
        );
        unsafe { fmi2_free_instance(c) };
    }
}
