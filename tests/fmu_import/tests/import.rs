//! Import the packed FMU with the `fmi` crate (rust-fmi), instantiate it for Co-Simulation and
//! step it through a rise, as an independent importer would. Needs `make fmu` first.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi2::Fmi2Error;
use fmi::traits::FmiImport as _;
use fmu_import::{fmu_path, repo_root};
use std::ffi::CString;

fn import() -> Fmi2Import {
    let path = fmu_path();
    assert!(
        path.is_file(),
        "{} not found: run `make fmu` first (or set ANIMAL_GAITS_FMU)",
        path.display()
    );
    fmi::import::from_path(&path)
        .unwrap_or_else(|e| panic!("cannot import {}: {e}", path.display()))
}

#[test]
fn import_instantiate_and_step() {
    let import = import();
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    let vr = |name: &str| {
        md.model_variable_by_name(name)
            .unwrap_or_else(|e| panic!("no variable {name}: {e:?}"))
            .value_reference
    };
    let q: Vec<u32> = (1..=12).map(|k| vr(&format!("q[{k}]"))).collect();
    let tau: Vec<u32> = (1..=12).map(|k| vr(&format!("tau[{k}]"))).collect();
    let base_z = vr("base.p[3]");
    let robot = vr("robot");

    let config =
        animal_gaits::RobotConfig::from_file(&repo_root().join("robots/aliengo.toml")).unwrap();
    let crouch = config.stand.crouch_joint_angles;

    let h = 1.0 / 480.0;
    let mut inst = import
        .instantiate_cs("fmu_import_test", false, true)
        .expect("instantiate");
    inst.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    inst.set_string(&[robot], &[CString::new("aliengo").unwrap()])
        .unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real(&q, &crouch).unwrap();
    inst.set_real(&[base_z], &[0.2]).unwrap();
    inst.exit_initialization_mode().unwrap();

    let mut torques = [0.0; 12];
    for n in 0..240 {
        inst.set_real(&q, &crouch).unwrap();
        inst.do_step(n as f64 * h, h, true)
            .unwrap_or_else(|e| panic!("doStep {n}: {e:?}"));
        inst.get_real(&tau, &mut torques).unwrap();
        assert!(
            torques.iter().all(|t| t.is_finite()),
            "step {n}: {torques:?}"
        );
    }
    // Held in the crouch while the reference rises, the knees push: non-zero torques.
    assert!(torques.iter().any(|t| t.abs() > 1.0), "{torques:?}");

    let mut name = [CString::default()];
    inst.get_string(&[robot], &mut name).unwrap();
    assert_eq!(name[0].to_str().unwrap(), "aliengo");

    // A step that does not start at the FMU's time is refused.
    assert!(matches!(inst.do_step(0.0, h, true), Err(Fmi2Error::Error)));
    inst.reset().unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real(&q, &crouch).unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.do_step(0.0, h, true).unwrap();
    inst.terminate().unwrap();
}

#[test]
fn wrong_fmu_type_is_refused() {
    let import = import();
    assert!(
        import.instantiate_me("me", false, true).is_err(),
        "a Co-Simulation-only FMU must refuse Model Exchange"
    );
}
