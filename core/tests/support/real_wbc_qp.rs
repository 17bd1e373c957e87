//! Real WBC QPs for the active-set test and bench: Aliengo at its standing pose with perturbed
//! joints (σ 0.1 rad) and velocities (σ 0.3), random task accelerations and force references,
//! cycling through five contact patterns (all feet, both diagonals, three feet, none). The same
//! seed gives the same cases in both, so the bench times exactly the QPs the test checks.
//!
//! Include with `#[path = ".../support/real_wbc_qp.rs"] mod real_wbc_qp;` next to `mod random_qp;`
//! (it draws from `random_qp::Rng`).

use crate::random_qp::Rng;
use animal_gaits::robot::dynamics::composite_body;
use animal_gaits::wbc::{Wbc, WbcInputs};
use animal_gaits::{Controller, DynamicsWorkspace, StandSettings};
use nalgebra::SVector;
use std::path::Path;

const CONTACT_PATTERNS: [[bool; 4]; 5] = [
    [true; 4],
    [true, false, false, true],
    [false, true, true, false],
    [true, true, true, false],
    [false, false, false, false],
];

/// `count` cases, each its contact pattern (FR, FL, RR, RL) and the WBC after one (cold) solve,
/// whose `qp()` is the QP in the sparse standard form.
pub fn real_wbc_cases(count: usize) -> Vec<([bool; 4], Box<Wbc>)> {
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let controller = Controller::load(&robots, "aliengo", StandSettings::default()).unwrap();
    let (model, config) = (controller.model(), controller.config());
    let mut ws = DynamicsWorkspace::new();
    let mut rng = Rng(42);
    (0..count)
        .map(|case| {
            let contact = CONTACT_PATTERNS[case % CONTACT_PATTERNS.len()];
            let mut q = [0.0; 19];
            q[2] = config.stand.base_height;
            q[3] = 1.0;
            for j in 0..12 {
                q[7 + j] = config.stand.joint_angles[j] + 0.1 * rng.normal();
            }
            let v: [f64; 18] = std::array::from_fn(|_| 0.3 * rng.normal());
            ws.update_all(model, &SVector::from(q), &SVector::from(v));
            let mass = composite_body(model, &ws.kinematics).mass;
            let stance = contact.iter().filter(|c| **c).count().max(1) as f64;
            let mut force_reference = [0.0; 12];
            for leg in 0..4 {
                if contact[leg] {
                    force_reference[3 * leg + 2] = mass * 9.81 / stance;
                    force_reference[3 * leg] = 5.0 * rng.normal();
                }
            }
            let inputs = WbcInputs {
                q,
                v,
                contact,
                base_linear_acceleration: std::array::from_fn(|_| rng.normal()),
                base_angular_acceleration: std::array::from_fn(|_| 2.0 * rng.normal()),
                foot_acceleration: std::array::from_fn(|_| {
                    std::array::from_fn(|_| 5.0 * rng.normal())
                }),
                force_reference,
                friction_coefficient: config.contact.friction_coefficient,
                force_min: config.contact.force_min,
                force_max: config.contact.force_max,
                torque_limit: std::array::from_fn(|j| model.limits[j].effort),
                weights: Default::default(),
            };
            let mut wbc = Box::new(Wbc::new(&inputs, &ws));
            wbc.solve(&inputs, &ws);
            wbc.assemble_standard_form(&inputs, &ws);
            (contact, wbc)
        })
        .collect()
}
