//! Animal Gaits as an FMI 2.0 Co-Simulation FMU (modelIdentifier `AnimalGaits`).
//!
//! - [`ffi`]: the 34 `fmi2*` exports, thin guarded shims (NULL checks, `catch_unwind`, status
//!   mapping), the C types of the FMI 2 headers and every pointer: nothing else sees C.
//! - [`instance`]: one instance: the state machine's transitions, the values and the controller.
//! - [`state_machine`]: the standard's states and allowed-call table.
//! - [`simulation`]: the values an FMU state captures.
//! - [`settings`]: the FMU's parameters as the controller's settings.
//! - [`saved_states`]: the FMU states handed out, behind ids.
//! - [`fmu_state`]: FMU states as bytes (fmi2SerializeFMUstate, fmi2DeSerializeFMUstate).
//! - [`status`]: what a call returns (`fmi2Status`) and why it failed; imports nothing of the
//!   crate.
//! - [`variables`]: the one variable table (value references, causality, start, min, max, unit).
//! - [`model_description`]: `modelDescription.xml` and the GUID, generated from that table.
//! - [`resources`]: `fmuResourceLocation` URI -> path.
//! - [`logging`]: the importer's logger, called as `logger(..., "%s", text)`.
//!
//! The controller itself is `animal_gaits::Controller`; nothing here computes torques.

pub mod ffi;
pub mod fmu_state;
pub mod instance;
pub mod logging;
pub mod model_description;
pub mod resources;
pub mod saved_states;
pub mod settings;
pub mod simulation;
pub mod state_machine;
pub mod status;
pub mod variables;
