//! Real WBC QPs for the active-set test and bench: Aliengo at its standing pose with perturbed
//! joints (σ 0.1 rad) and velocities (σ 0.3), random task accelerations and force references,
//! cycling through five contact patterns (all feet, both diagonals, three feet, none). The same
//! seed gives the same cases in both, so the bench times exactly the QPs the test checks.
//!
//! [`wbc_trot_sequence`] gives consecutive WBC ticks instead (what a warm start sees): a 0.5 s
//! trot at 120 Hz, the state swaying smoothly about the standing pose.
#![allow(dead_code)]
//!
//! Include with `#[path = ".../support/real_wbc_qp.rs"] mod real_wbc_qp;` next to `mod random_qp;`
//! (it draws from `random_qp::Rng`).

use crate::random_qp::Rng;
use animal_gaits::robot::dynamics::composite_body;
use animal_gaits::wbc::{Wbc, WbcInputs};
use animal_gaits::{Controller, DynamicsWorkspace, RobotModel, StandSettings};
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
                base_wrench: std::array::from_fn(|_| 3.0 * rng.normal()),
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

/// One WBC tick: its inputs and the dynamics they were computed with.
pub struct WbcTick {
    pub inputs: WbcInputs,
    pub dynamics: Box<DynamicsWorkspace>,
}

/// The Aliengo controller the cases are built from (its model and configuration).
pub fn aliengo() -> Controller {
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    Controller::load(&robots, "aliengo", StandSettings::default()).unwrap()
}

/// The WBC inputs of state (q, v) for `model`, with the given tasks (the rest from the robot's
/// configuration), and their dynamics.
pub fn wbc_tick(controller: &Controller, q: [f64; 19], v: [f64; 18], tasks: TickTasks) -> WbcTick {
    let (model, config): (&RobotModel, _) = (controller.model(), controller.config());
    let mut dynamics = Box::new(DynamicsWorkspace::new());
    dynamics.update_all(model, &SVector::from(q), &SVector::from(v));
    WbcTick {
        inputs: WbcInputs {
            q,
            v,
            contact: tasks.contact,
            base_linear_acceleration: tasks.base_linear_acceleration,
            base_angular_acceleration: tasks.base_angular_acceleration,
            foot_acceleration: tasks.foot_acceleration,
            force_reference: tasks.force_reference,
            base_wrench: [0.0; 6],
            friction_coefficient: config.contact.friction_coefficient,
            force_min: config.contact.force_min,
            force_max: config.contact.force_max,
            torque_limit: std::array::from_fn(|j| model.limits[j].effort),
            weights: Default::default(),
        },
        dynamics,
    }
}

/// The task part of [`WbcInputs`].
pub struct TickTasks {
    pub contact: [bool; 4],
    pub base_linear_acceleration: [f64; 3],
    pub base_angular_acceleration: [f64; 3],
    pub foot_acceleration: [[f64; 3]; 4],
    pub force_reference: [f64; 12],
}

/// `count` consecutive ticks of a trot (period 0.5 s, diagonal pairs FR+RL and FL+RR, 120 Hz):
/// joints swaying about the standing angles (0.1 rad, each joint its own phase), the trunk
/// bobbing 1 cm, smooth task accelerations, the weight shared by the stance feet with a
/// forward push.
pub fn wbc_trot_sequence(count: usize) -> Vec<WbcTick> {
    let controller = aliengo();
    let config = controller.config();
    let mut ws = DynamicsWorkspace::new();
    let mut q0 = [0.0; 19];
    q0[2] = config.stand.base_height;
    q0[3] = 1.0;
    q0[7..].copy_from_slice(&config.stand.joint_angles);
    ws.update_all(controller.model(), &SVector::from(q0), &SVector::zeros());
    let mass = composite_body(controller.model(), &ws.kinematics).mass;
    let (period, dt) = (0.5, 1.0 / 120.0);
    let omega = 2.0 * std::f64::consts::PI / period;
    (0..count)
        .map(|tick| {
            let t = tick as f64 * dt;
            let phase = omega * t;
            let mut q = q0;
            let mut v = [0.0; 18];
            q[2] += 0.01 * (2.0 * phase).sin();
            v[2] = 0.02 * omega * (2.0 * phase).cos();
            for j in 0..12 {
                let pj = phase + 0.7 * j as f64;
                q[7 + j] += 0.1 * pj.sin();
                v[6 + j] = 0.1 * omega * pj.cos();
            }
            let first_pair = ((t / (0.5 * period)).floor() as usize).is_multiple_of(2);
            let contact = [first_pair, !first_pair, !first_pair, first_pair];
            let mut force_reference = [0.0; 12];
            let mut foot_acceleration = [[0.0; 3]; 4];
            for leg in 0..4 {
                if contact[leg] {
                    force_reference[3 * leg] = 10.0 * phase.cos();
                    force_reference[3 * leg + 2] = mass * 9.81 / 2.0;
                } else {
                    foot_acceleration[leg] = [5.0 * phase.cos(), 0.5, 20.0 * (2.0 * phase).sin()];
                }
            }
            wbc_tick(
                &controller,
                q,
                v,
                TickTasks {
                    contact,
                    base_linear_acceleration: [0.3 * phase.sin(), 0.1, 0.5 * (2.0 * phase).cos()],
                    base_angular_acceleration: [0.5 * phase.cos(), 0.3 * phase.sin(), 0.0],
                    foot_acceleration,
                    force_reference,
                },
            )
        })
        .collect()
}
