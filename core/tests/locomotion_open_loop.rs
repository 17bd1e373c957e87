//! The locomotion pipeline on a robot held at its standing pose (sensors frozen, no physics):
//! every MPC and WBC solve succeeds, torques are finite and within limits, the standing WBC
//! carries the weight, and QP dumps are written when asked.

use animal_gaits::locomotion::JointOutput;
use animal_gaits::mpc::MpcSolver;
use animal_gaits::params::PLANT_RATE_HZ;
use animal_gaits::wbc::WbcSolver;
use animal_gaits::{Command, Controller, ControllerSettings, GaitChoice};
use std::path::Path;

#[path = "support/held_robot.rs"]
mod held_robot;
use held_robot::{quick_rise, robots_dir, standing_sensors};

#[test]
fn trot_pipeline_runs_on_a_held_robot_and_dumps_its_qps() {
    let dump = Path::new(env!("CARGO_TARGET_TMPDIR")).join("qp_dump_open_loop");
    let _ = std::fs::remove_dir_all(&dump);
    for robot in ["a1", "aliengo", "laikago"] {
        let settings = ControllerSettings {
            joint_output: JointOutput::Held,
            wbc_solver: if robot == "laikago" {
                WbcSolver::Clarabel
            } else {
                WbcSolver::ActiveSet
            },
            // Laikago runs the two reference (Clarabel) paths, the others the fast ones.
            mpc_solver: if robot == "laikago" {
                MpcSolver::Clarabel
            } else {
                MpcSolver::Riccati
            },
            motion: None,
            qp_dump_dir: if robot == "aliengo" {
                Some(dump.clone())
            } else {
                None
            },
            ..quick_rise(GaitChoice::Trot)
        };
        let mut c = Controller::load_with_settings(&robots_dir(), robot, settings).unwrap();
        let sensors = standing_sensors(&c);
        let command = Command {
            vx: 0.3,
            vy: 0.0,
            wz: 0.0,
        };
        let limits: Vec<f64> = c.model().limits.iter().map(|l| l.effort).collect();
        let mut solved = 0;
        for k in 0..960 {
            let t = k as f64 / PLANT_RATE_HZ;
            let tau = *c.step(t, &sensors, &command).unwrap();
            assert!(
                tau.iter()
                    .zip(&limits)
                    .all(|(x, l)| x.is_finite() && x.abs() <= l + 1e-9),
                "{robot} t={t}: {tau:?}"
            );
            let d = c.diagnostics();
            if t > 0.8 {
                assert!(d.mpc.status.is_ok(), "{robot} t={t}: MPC {:?}", d.mpc);
                assert!(d.wbc.status.is_ok(), "{robot} t={t}: WBC {:?}", d.wbc);
                solved += 1;
            }
        }
        let d = c.diagnostics();
        assert_eq!(d.fallbacks, 0, "{robot}");
        assert!(solved > 0);
        let fz: f64 = (0..4).map(|i| d.f_mpc[3 * i + 2]).sum();
        let weight = c.model().total_mass * 9.81;
        assert!(
            fz > 0.5 * weight && fz < 1.5 * weight,
            "{robot}: MPC vertical force {fz} vs weight {weight}"
        );
    }
    let mpc = std::fs::read_to_string(dump.join("mpc.jsonl")).unwrap();
    let wbc = std::fs::read_to_string(dump.join("wbc.jsonl")).unwrap();
    assert!(mpc.lines().count() >= 10 && wbc.lines().count() >= 40);
    let first: serde_json::Value = serde_json::from_str(mpc.lines().next().unwrap()).unwrap();
    assert_eq!(first["schema"], "animal_gaits.qp_dump.v1");
    assert_eq!(first["solution"]["status"], "Solved");
}

#[test]
fn motion_matching_gait_plugs_into_the_controller() {
    use animal_gaits::controller::MotionData;
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    let settings = ControllerSettings {
        motion: Some(MotionData::Clips {
            dir: data,
            manifest: None,
        }),
        ..quick_rise(GaitChoice::MotionMatching)
    };
    let mut c = Controller::load_with_settings(&robots_dir(), "aliengo", settings).unwrap();
    let sensors = standing_sensors(&c);
    let command = Command {
        vx: 0.3,
        vy: 0.0,
        wz: 0.0,
    };
    let mut planned = Vec::new();
    for k in 0..1440 {
        let t = k as f64 / PLANT_RATE_HZ;
        let tau = *c.step(t, &sensors, &command).unwrap();
        assert!(tau.iter().all(|x| x.is_finite()));
        let d = c.diagnostics();
        if t > 1.0 {
            assert!(
                d.mpc.status.is_ok() && d.wbc.status.is_ok(),
                "t={t}: {:?} {:?}",
                d.mpc,
                d.wbc
            );
            planned.push(d.planned_speed[0]);
        }
    }
    // The planner's speed follows the command (robot units) on average.
    let mean = planned.iter().sum::<f64>() / planned.len() as f64;
    assert!(mean > 0.1 && mean < 0.5, "mean planned speed {mean}");

    // Without motion data the gait cannot be built, and says why.
    let err = Controller::load_with_settings(
        &robots_dir(),
        "aliengo",
        ControllerSettings {
            gait: GaitChoice::MotionMatching,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("motion data"), "{err}");
}
