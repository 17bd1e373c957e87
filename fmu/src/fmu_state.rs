//! FMU states as bytes, for fmi2SerializeFMUstate and fmi2DeSerializeFMUstate.
//!
//! A serialized state is a blob in the core's framing (`animal_gaits::snapshot`: magic, format
//! version, length, FNV-1a checksum) whose payload is this FMU's own format version and GUID, then
//! every value of the instance (the state machine's state, every variable, the experiment, the
//! time) and, once initialized, the controller's run-time state (its own blob). The controller
//! is not written whole: deserializing rebuilds it from the parameters in the blob, as
//! fmi2ExitInitializationMode does, and restores its run-time state into it, so a state
//! deserialized in a fresh instance, in another process, continues bit for bit.
//!
//! A truncated or corrupted blob, one of another format version or one made by an FMU with another
//! GUID (another interface) is refused with the reason, never with a panic.

use crate::model_description;
use crate::simulation::{Experiment, Simulation};
use crate::state_machine::State;
use crate::variables::vr;
use animal_gaits::snapshot::{self, read_tag, Reader, Snapshot, SnapshotError};
use animal_gaits::Controller;
use std::ffi::CString;

/// Version of this file's payload layout; bump it whenever it changes.
pub const FMU_STATE_FORMAT_VERSION: u32 = 1;

/// The state machine's state is written as its index in this list.
const STATES: [State; 6] = State::ALL;

fn state_tag(state: State) -> u8 {
    STATES.iter().position(|&s| s == state).unwrap_or(0) as u8
}

/// The bytes of an FMU state.
pub(crate) fn serialize(sim: &Simulation) -> Vec<u8> {
    let mut out = Vec::new();
    snapshot::write_blob(&mut out, |out| {
        FMU_STATE_FORMAT_VERSION.save(out);
        snapshot::write_str(out, model_description::guid());
        state_tag(sim.state).save(out);
        sim.reals.save(out);
        sim.integers.map(|x| x as i64).save(out);
        sim.booleans.save(out);
        sim.tunables_changed.save(out);
        for s in &sim.strings {
            let bytes = s.as_bytes();
            (bytes.len() as u64).save(out);
            out.extend_from_slice(bytes);
        }
        sim.experiment
            .map(|e| (e.start_time, e.stop_time))
            .save(out);
        sim.time.save(out);
        sim.set_since_step.save(out);
        match &sim.controller {
            None => 0u8.save(out),
            Some(c) => {
                1u8.save(out);
                let mut blob = Vec::new();
                c.save_state(&mut blob);
                (blob.len() as u64).save(out);
                out.extend_from_slice(&blob);
            }
        }
    });
    out
}

/// The FMU state in `bytes`. `build` makes the controller from the deserialized parameters (the
/// instance's resources tell where the robot files are); its run-time state is then restored.
pub(crate) fn deserialize(
    bytes: &[u8],
    build: impl FnOnce(&Simulation) -> Result<Controller, String>,
) -> Result<Simulation, String> {
    let why = |e: SnapshotError| format!("serialized FMU state refused: {e}");
    let mut r = snapshot::open_blob(bytes).map_err(why)?;
    let version = r.u32().map_err(why)?;
    if version != FMU_STATE_FORMAT_VERSION {
        return Err(format!(
            "serialized FMU state refused: FMU state format version {version}; this FMU reads version \
             {FMU_STATE_FORMAT_VERSION}"
        ));
    }
    let guid = r.str().map_err(why)?;
    if guid != model_description::guid() {
        return Err(format!(
            "serialized FMU state refused: it was made by the FMU with GUID {guid}; this one is {} (another \
             interface or version)",
            model_description::guid()
        ));
    }
    let mut sim = Simulation::new();
    let (mut controller_blob, mut built) = (None, None);
    read_fields(&mut r, &mut sim, &mut controller_blob).map_err(why)?;
    r.finish().map_err(why)?;
    if let Some(blob) = controller_blob {
        let mut controller = build(&sim).map_err(|e| {
            format!("serialized FMU state refused: cannot rebuild its controller: {e}")
        })?;
        controller.restore_state(blob).map_err(why)?;
        built = Some(controller);
    }
    sim.controller = built;
    Ok(sim)
}

fn read_fields<'a>(
    r: &mut Reader<'a>,
    sim: &mut Simulation,
    controller_blob: &mut Option<&'a [u8]>,
) -> Result<(), SnapshotError> {
    sim.state = STATES[read_tag(r, "state machine state", STATES.len() as u8)? as usize];
    sim.reals.restore(r)?;
    let mut integers = [0i64; vr::N_INTEGERS];
    integers.restore(r)?;
    for (to, from) in sim.integers.iter_mut().zip(integers) {
        *to = i32::try_from(from).map_err(|_| SnapshotError::Invalid {
            what: "Integer value",
            value: from as u64,
        })?;
    }
    sim.booleans.restore(r)?;
    sim.tunables_changed.restore(r)?;
    for s in sim.strings.iter_mut() {
        let n = r.length_prefix()?;
        let offset = r.position();
        *s = CString::new(r.take(n)?).map_err(|_| SnapshotError::Invalid {
            what: "String value (holds a NUL byte) at offset",
            value: offset as u64,
        })?;
    }
    let mut experiment: Option<(f64, Option<f64>)> = None;
    experiment.restore(r)?;
    sim.experiment = experiment.map(|(start_time, stop_time)| Experiment {
        start_time,
        stop_time,
    });
    sim.time.restore(r)?;
    sim.set_since_step.restore(r)?;
    if read_tag(r, "controller flag", 2)? == 1 {
        let n = r.length_prefix()?;
        *controller_blob = Some(r.take(n)?);
    }
    Ok(())
}
