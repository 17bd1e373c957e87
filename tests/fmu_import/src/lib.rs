//! Where the packed FMU is. The test itself is `tests/import.rs`.

use std::path::PathBuf;

/// `$ANIMAL_GAITS_FMU` if set, else `<repo>/target/fmu/AnimalGaits.fmu` (built by `make fmu`).
pub fn fmu_path() -> PathBuf {
    match std::env::var_os("ANIMAL_GAITS_FMU") {
        Some(p) => PathBuf::from(p),
        None => repo_root().join("target/fmu/AnimalGaits.fmu"),
    }
}

pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}
