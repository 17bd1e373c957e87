//! Animal Gaits as an FMI 2.0 Co-Simulation FMU (modelIdentifier `AnimalGaits`).
//!
//! - [`ffi`]: the 34 `fmi2*` exports, thin guarded shims (NULL checks, `catch_unwind`, status
//!   mapping), and the C types of the FMI 2 headers.
//! - [`instance`]: one instance: the state machine, the values and the controller.
//! - [`fmu_state`]: FMU states as bytes (fmi2SerializeFMUstate, fmi2DeSerializeFMUstate).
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
pub mod variables;
