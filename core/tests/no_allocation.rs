//! After initialisation the hot paths allocate nothing: counted with a wrapping global allocator.

use animal_gaits::params::PLANT_RATE_HZ;
use animal_gaits::robot::dynamics::DynamicsWorkspace;
use animal_gaits::robot::kinematics::{ConfigVector, VelocityVector};
use animal_gaits::{Command, Controller, GaitChoice, RobotModel, Sensors, StandSettings};

#[path = "support/counting_allocator.rs"]
mod counting_allocator;

#[path = "support/held_robot.rs"]
mod held_robot;
use held_robot::{quick_rise, robots_dir, standing_sensors};

/// Allocations made by `f` on this thread (the counter is per thread).
fn allocations_during(mut f: impl FnMut()) -> usize {
    let before = counting_allocator::allocations();
    f();
    counting_allocator::allocations() - before
}

#[test]
fn hot_paths_do_not_allocate() {
    // The counter itself sees an allocation.
    let seen = allocations_during(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert!(seen >= 1, "the counting allocator missed an allocation");
    let model = RobotModel::from_urdf_file(&robots_dir().join("aliengo.urdf")).unwrap();
    let mut ws = DynamicsWorkspace::new();
    let mut q = ConfigVector::zeros();
    q[3] = 1.0;
    q[2] = 0.4;
    let v = VelocityVector::from_fn(|i, _| 0.1 * i as f64);
    let n = allocations_during(|| {
        for _ in 0..100 {
            ws.update_all(&model, &q, &v);
        }
    });
    assert_eq!(n, 0, "DynamicsWorkspace::update_all allocated {n} times");

    let mut controller =
        Controller::load(&robots_dir(), "aliengo", StandSettings::default()).unwrap();
    let mut sensors = Sensors {
        base_quat_wxyz: [1.0, 0.0, 0.0, 0.0],
        ..Default::default()
    };
    sensors.base_position_world[2] = 0.3;
    sensors.q = controller.config().stand.crouch_joint_angles;
    let command = Command::default();
    controller.step(0.0, &sensors, &command).unwrap();
    let n = allocations_during(|| {
        for k in 1..200 {
            controller
                .step(k as f64 / PLANT_RATE_HZ, &sensors, &command)
                .unwrap();
        }
    });
    assert_eq!(n, 0, "Controller::step allocated {n} times");

    // Walking: trot with the default solvers (active-set MPC and WBC), on a held robot,
    // counted over the second second (after the rise and the gait's start).
    let mut walker =
        Controller::load_with_settings(&robots_dir(), "aliengo", quick_rise(GaitChoice::Trot))
            .unwrap();
    let held = standing_sensors(&walker);
    let walk = Command {
        vx: 0.5,
        vy: 0.1,
        wz: 0.3,
    };
    for k in 0..480 {
        walker.step(k as f64 / PLANT_RATE_HZ, &held, &walk).unwrap();
    }
    let mut mpc_solves = 0;
    let mut last = walker.diagnostics().mpc.solve_time;
    let n = allocations_during(|| {
        for k in 480..960 {
            walker.step(k as f64 / PLANT_RATE_HZ, &held, &walk).unwrap();
            let d = walker.diagnostics();
            if d.mpc.solve_time != last && d.mpc.status.is_ok() {
                mpc_solves += 1;
            }
            last = d.mpc.solve_time;
        }
    });
    assert!(
        mpc_solves >= 25,
        "only {mpc_solves} MPC solves in the counted second"
    );
    assert_eq!(n, 0, "walking Controller::step allocated {n} times");
}
