//! After fmi2ExitInitializationMode the hot path (fmi2SetReal, fmi2DoStep, fmi2GetReal) allocates
//! nothing: the exports are called in-process, with allocations counted by a wrapping allocator.

use animal_gaits_fmu::ffi::types::*;
use animal_gaits_fmu::ffi::*;
use animal_gaits_fmu::model_description;
use animal_gaits_fmu::variables::vr;
use std::ffi::CString;
use std::path::Path;

#[path = "../../core/tests/support/counting_allocator.rs"]
mod counting_allocator;

#[test]
fn the_step_loop_does_not_allocate() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    // The repository root holds robots/, as the FMU's resources folder does.
    let uri = CString::new(format!("file://{}", repo.canonicalize().unwrap().display())).unwrap();
    let guid = CString::new(model_description::guid()).unwrap();
    let crouch = animal_gaits::RobotConfig::from_file(&repo.join("robots/laikago.toml"))
        .unwrap()
        .stand
        .crouch_joint_angles;
    let robot = CString::new("laikago").unwrap();
    let robot_vr = [vr::ROBOT];
    // The default gait (motion matching) needs motion: the repository's synthetic clips (the
    // packed default database is built from them by `make fmu`, not in the repository).
    let data = CString::new(repo.join("data").to_str().unwrap()).unwrap();
    let mocap_vr = [vr::MOCAP_DIR];
    let q_vrs: Vec<u32> = (vr::Q..vr::Q + 12).collect();
    let tau_vrs: Vec<u32> = (vr::TAU..vr::TAU + 12).collect();
    let mut tau = [0.0; 12];
    let h = 1.0 / 480.0;
    unsafe {
        let c = fmi2_instantiate(
            c"alloc".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            uri.as_ptr(),
            std::ptr::null(),
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2_setup_experiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(
            fmi2_set_string(c, robot_vr.as_ptr(), 1, &robot.as_ptr()),
            fmi2OK
        );
        assert_eq!(
            fmi2_set_string(c, mocap_vr.as_ptr(), 1, &data.as_ptr()),
            fmi2OK
        );
        assert_eq!(fmi2_enter_initialization_mode(c), fmi2OK);
        assert_eq!(
            fmi2_set_real(c, q_vrs.as_ptr(), 12, crouch.as_ptr()),
            fmi2OK
        );
        assert_eq!(fmi2_exit_initialization_mode(c), fmi2OK);
        assert_eq!(fmi2_do_step(c, 0.0, h, 1), fmi2OK);

        let before = counting_allocator::allocations();
        for n in 1..480 {
            assert_eq!(
                fmi2_set_real(c, q_vrs.as_ptr(), 12, crouch.as_ptr()),
                fmi2OK
            );
            assert_eq!(fmi2_do_step(c, n as f64 * h, h, 1), fmi2OK);
            assert_eq!(
                fmi2_get_real(c, tau_vrs.as_ptr(), 12, tau.as_mut_ptr()),
                fmi2OK
            );
        }
        let allocations = counting_allocator::allocations() - before;
        assert_eq!(
            allocations, 0,
            "the step loop allocated {allocations} times"
        );
        assert!(tau.iter().any(|t| *t != 0.0));
        assert_eq!(fmi2_terminate(c), fmi2OK);
        fmi2_free_instance(c);
    }
}
