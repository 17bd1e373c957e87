//! The plan's plots (footfall diagram, commanded vs planned speed) are drawn by the verification
//! package's `plan_plots` (matplotlib): `gaits plan` runs it with the first Python that has the
//! package installed, or says how to get the plots when none has.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const PLOTS_MODULE: &str = "animal_gaits_verify.plan_plots";

/// Pythons to try, in order: `python3` on the PATH, then the repository's venv (`make setup`).
fn candidate_pythons() -> Vec<PathBuf> {
    let repo_venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    vec![PathBuf::from("python3"), repo_venv]
}

/// The package and what its plots need (matplotlib): a Python that finds the package through
/// PYTHONPATH but lacks matplotlib does not count.
fn has_verification_package(python: &Path) -> bool {
    Command::new(python)
        .args(["-c", &format!("import {PLOTS_MODULE}")])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Writes the plots of the plan in `out_dir` (its plan.csv), or prints how to get them.
pub fn write_plots(out_dir: &Path) -> Result<(), String> {
    let Some(python) = candidate_pythons()
        .into_iter()
        .find(|p| has_verification_package(p))
    else {
        println!(
            "plots: not written, no Python with the verification package (install it with `make setup`, \
             then run: .venv/bin/python -m {PLOTS_MODULE} {})",
            out_dir.display()
        );
        return Ok(());
    };
    let status = Command::new(&python)
        .args(["-m", PLOTS_MODULE])
        .arg(out_dir)
        .status()
        .map_err(|e| format!("{}: {e}", python.display()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!(
            "{} -m {PLOTS_MODULE} {} failed ({status})",
            python.display(),
            out_dir.display()
        ))
    }
}
