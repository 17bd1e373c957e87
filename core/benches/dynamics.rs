//! M + b + g + all four feet Jacobians and J̇v for one state (target: median <= 20 µs).

use animal_gaits::robot::dynamics::DynamicsWorkspace;
use animal_gaits::robot::kinematics::{ConfigVector, VelocityVector};
use animal_gaits::RobotModel;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;

fn sample_state(model: &RobotModel) -> (ConfigVector, VelocityVector) {
    let mut q = ConfigVector::zeros();
    q[2] = 0.4;
    let quat = nalgebra::UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7);
    q[3] = quat.w;
    q[4] = quat.i;
    q[5] = quat.j;
    q[6] = quat.k;
    for j in 0..12 {
        let l = &model.limits[j];
        q[7 + j] = l.lower + (0.3 + 0.03 * j as f64) * (l.upper - l.lower);
    }
    let v = VelocityVector::from_fn(|i, _| ((i as f64) * 0.37).sin());
    (q, v)
}

fn bench(c: &mut Criterion) {
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    for name in ["a1", "aliengo", "laikago"] {
        let model =
            RobotModel::from_urdf_file(&robots.join(format!("{name}.urdf"))).expect("robot URDF");
        let (q, v) = sample_state(&model);
        let mut ws = DynamicsWorkspace::new();
        c.bench_function(&format!("dynamics_all/{name}"), |b| {
            b.iter(|| {
                ws.update_all(&model, black_box(&q), black_box(&v));
                black_box(&ws.mass_matrix);
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
