//! MPC solve, WBC solve and one second of the whole controller (480 FMU steps) on Aliengo
//! trotting at 0.5 m/s with the robot held at its standing pose. Prints p50 and p99 of the QP
//! solve times measured inside Clarabel, then runs criterion.

use animal_gaits::locomotion::JointOutput;
use animal_gaits::params::PLANT_RATE_HZ;
use animal_gaits::{Command, Controller, ControllerSettings, GaitChoice, Sensors};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

#[path = "../tests/support/held_robot.rs"]
mod held_robot;
use held_robot::{quick_rise, robots_dir, standing_sensors};

fn controller(robot: &str) -> (Controller, Sensors) {
    let settings = ControllerSettings {
        joint_output: JointOutput::Held,
        qp_dump_dir: None,
        ..quick_rise(GaitChoice::Trot)
    };
    let c = Controller::load_with_settings(&robots_dir(), robot, settings).unwrap();
    let s = standing_sensors(&c);
    (c, s)
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn bench(c: &mut Criterion) {
    let (mut ctl, sensors) = controller("aliengo");
    let cmd = Command {
        vx: 0.5,
        vy: 0.0,
        wz: 0.0,
    };
    // Warm up past the rise, then record the solve times of 20 s of control.
    let mut t = 0.0;
    let mut k = 0u64;
    let (mut mpc, mut wbc) = (Vec::new(), Vec::new());
    let (mut last_mpc, mut last_wbc) = (f64::NAN, f64::NAN);
    while t < 21.0 {
        t = k as f64 / PLANT_RATE_HZ;
        ctl.step(t, &sensors, &cmd).unwrap();
        let d = ctl.diagnostics();
        if t > 1.0 {
            if d.mpc.solve_time != last_mpc {
                mpc.push(d.mpc.solve_time * 1e3);
            }
            if d.wbc.solve_time != last_wbc {
                wbc.push(d.wbc.solve_time * 1e3);
            }
        }
        last_mpc = d.mpc.solve_time;
        last_wbc = d.wbc.solve_time;
        k += 1;
    }
    println!("aliengo trot 0.5 m/s, held robot: MPC solves {} p50 {:.3} ms p99 {:.3} ms; WBC solves {} p50 {:.3} ms p99 {:.3} ms", mpc.len(), percentile(&mut mpc, 0.5), percentile(&mut mpc, 0.99), wbc.len(), percentile(&mut wbc, 0.5), percentile(&mut wbc, 0.99));
    let mut group = c.benchmark_group("controller");
    group.sample_size(10);
    group.bench_function("one_second_of_control/aliengo", |b| {
        b.iter(|| {
            for _ in 0..480 {
                t += 1.0 / PLANT_RATE_HZ;
                black_box(ctl.step(t, &sensors, &cmd).unwrap());
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
