//! Save and restore of the controller's run-time state: a fresh controller that restores a saved
//! state continues bit for bit as the saved one (torques and diagnostics), for every gait source
//! and both solver paths; damaged or foreign blobs are refused with an error and change nothing.

use animal_gaits::controller::MotionData;
use animal_gaits::fault::Fault;
use animal_gaits::locomotion::JointOutput;
use animal_gaits::mpc::MpcSolver;
use animal_gaits::params::PLANT_RATE_HZ;
use animal_gaits::qp::QpStatus;
use animal_gaits::snapshot::{fnv1a64, Snapshot, SnapshotError};
use animal_gaits::wbc::WbcSolver;
use animal_gaits::{
    Command, Controller, ControllerSettings, GaitChoice, Sensors, StandSettings,
    SNAPSHOT_FORMAT_VERSION,
};
use std::path::{Path, PathBuf};

/// Locomotion starts after the rise and the delay: 0.3 s, tick 144.
const RISE_TIME: f64 = 0.2;
const START_DELAY: f64 = 0.1;
/// Saved 0.75 s into walking (past the motion-matching replan at 0.5 s), 3 ticks after a WBC
/// tick (so the restored controller's first steps hold the WBC torque).
const SAVE_TICK: usize = 144 + 360 + 3;
/// Then both step 1.2 s more (two more replans).
const CONTINUE_TICKS: usize = 576;

fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

fn settings(gait: GaitChoice) -> ControllerSettings {
    ControllerSettings {
        stand: StandSettings {
            rise_time: RISE_TIME,
            start_delay: START_DELAY,
            ..Default::default()
        },
        gait,
        motion: (gait == GaitChoice::MotionMatching).then(|| MotionData::Clips {
            dir: Path::new(env!("CARGO_MANIFEST_DIR")).join("../data"),
            manifest: None,
        }),
        ..Default::default()
    }
}

fn clarabel(gait: GaitChoice) -> ControllerSettings {
    ControllerSettings {
        mpc_solver: MpcSolver::Clarabel,
        wbc_solver: WbcSolver::Clarabel,
        joint_output: JointOutput::IntegratedPd,
        ..settings(gait)
    }
}

fn build(robot: &str, s: &ControllerSettings) -> Controller {
    Controller::load_with_settings(&robots_dir(), robot, s.clone()).unwrap()
}

/// Sensors and command at a tick.
type Inputs = fn(&Controller, usize) -> (f64, Sensors, Command);

/// A robot held near its standing pose: trunk and joints follow small sinusoids (velocities
/// consistent with them), the command changes over time. Deterministic in the tick.
fn held(c: &Controller, tick: usize) -> (f64, Sensors, Command) {
    let t = tick as f64 / PLANT_RATE_HZ;
    let w = std::f64::consts::TAU * 1.3;
    let (s, co) = (w * t).sin_cos();
    let stand = &c.config().stand;
    let roll = 0.01 * s;
    let roll_rate = 0.01 * w * co;
    let mut sensors = Sensors {
        base_position_world: [0.002 * s, 0.0, stand.base_height + 0.004 * s],
        base_quat_wxyz: [(0.5 * roll).cos(), (0.5 * roll).sin(), 0.0, 0.0],
        base_velocity_world: [0.002 * w * co, 0.0, 0.004 * w * co],
        base_angular_velocity_body: [roll_rate, 0.0, 0.0],
        q: stand.joint_angles,
        qd: [0.0; 12],
    };
    for j in 0..12 {
        let phase = 0.4 * j as f64;
        sensors.q[j] += 0.02 * (w * t + phase).sin();
        sensors.qd[j] = 0.02 * w * (w * t + phase).cos();
    }
    let command = Command {
        vx: 0.3 + 0.1 * (0.5 * t).sin(),
        vy: 0.05,
        wz: if t > 0.8 { 0.2 } else { 0.0 },
    };
    (t, sensors, command)
}

/// Ticks during which [`tipped`] rolls the trunk past the MPC's 30 degree bound.
const TIPPED: std::ops::Range<usize> = 400..480;

/// [`held`], with the trunk rolled by 0.8 rad during [`TIPPED`]: the controller holds, and
/// 0.5 s after it rises again and walks.
fn tipped(c: &Controller, tick: usize) -> (f64, Sensors, Command) {
    let (t, mut sensors, command) = held(c, tick);
    if TIPPED.contains(&tick) {
        sensors.base_quat_wxyz = [0.4f64.cos(), 0.4f64.sin(), 0.0, 0.0];
    }
    (t, sensors, command)
}

fn step(c: &mut Controller, inputs: Inputs, tick: usize) -> [f64; 12] {
    let (t, sensors, command) = inputs(c, tick);
    *c.step(t, &sensors, &command).unwrap()
}

/// Every output bit: torques, every diagnostics field but the solvers' wall-clock times, and
/// the step's health, as their snapshot bytes (which name every field of the types).
fn outputs(c: &Controller, tau: &[f64; 12]) -> Vec<u8> {
    let mut diagnostics = c.diagnostics();
    diagnostics.mpc.solve_time = 0.0;
    diagnostics.wbc.solve_time = 0.0;
    let mut out = Vec::new();
    tau.save(&mut out);
    diagnostics.save(&mut out);
    c.health().save(&mut out);
    out
}

/// Run A to `save_tick`, save, restore into a fresh B, then step both `more` ticks and compare
/// every output bit at every tick. Returns the blob.
fn check_continuation(
    robot: &str,
    s: &ControllerSettings,
    save_tick: usize,
    more: usize,
) -> Vec<u8> {
    check_continuation_with(robot, s, s, held, save_tick, more)
}

/// [`check_continuation`] with B built from `sb`, both driven by `inputs`.
fn check_continuation_with(
    robot: &str,
    s: &ControllerSettings,
    sb: &ControllerSettings,
    inputs: Inputs,
    save_tick: usize,
    more: usize,
) -> Vec<u8> {
    let mut a = build(robot, s);
    for k in 0..save_tick {
        step(&mut a, inputs, k);
    }
    let mut blob = Vec::new();
    a.save_state(&mut blob);
    let mut b = build(robot, sb);
    b.restore_state(&blob).unwrap();
    // A restored controller saves the same bytes.
    let mut again = Vec::new();
    b.save_state(&mut again);
    assert!(
        again == blob,
        "{robot} {:?}: save(restore(blob)) != blob",
        s.gait
    );
    assert_eq!(a.torques(), b.torques());
    let mut walking = 0;
    for k in save_tick..save_tick + more {
        let ta = step(&mut a, inputs, k);
        let tb = step(&mut b, inputs, k);
        let (oa, ob) = (outputs(&a, &ta), outputs(&b, &tb));
        assert!(
            oa == ob,
            "{robot} {:?}: tick {k} ({} after the restore) differs:\nA {:?}\nB {:?}\nA {ta:?}\nB {tb:?}",
            s.gait,
            k - save_tick,
            a.diagnostics(),
            b.diagnostics()
        );
        walking += usize::from(a.diagnostics().mpc.status == QpStatus::Solved);
    }
    if s.gait != GaitChoice::Stand {
        assert!(walking > more / 2, "{robot} {:?}: not walking", s.gait);
        assert_eq!(a.diagnostics().fallbacks, 0, "{robot} {:?}", s.gait);
    }
    blob
}

#[test]
fn stand_continues_bit_for_bit() {
    let s = settings(GaitChoice::Stand);
    // Mid-rise, and holding.
    let blob = check_continuation("aliengo", &s, 50, CONTINUE_TICKS);
    check_continuation("aliengo", &s, SAVE_TICK, CONTINUE_TICKS);
    eprintln!("stand: {} bytes", blob.len());
}

#[test]
fn standing_gains_are_part_of_the_state() {
    // They may be tuned while running: a controller built with others takes the saved ones.
    let mut tuned = settings(GaitChoice::Trot);
    tuned.stand.bandwidth *= 1.5;
    tuned.stand.damping_ratio *= 1.2;
    let plain = settings(GaitChoice::Trot);
    check_continuation_with("aliengo", &tuned, &plain, held, 50, CONTINUE_TICKS);
}

#[test]
fn fault_hold_and_recovery_continue_bit_for_bit() {
    let s = settings(GaitChoice::Trot);
    // Saved while holding, and while back inside the envelope waiting to recover.
    for save_tick in [450, 700] {
        check_continuation_with("aliengo", &s, &s, tipped, save_tick, CONTINUE_TICKS);
    }
    // The scenario does hold and recover.
    let mut c = build("aliengo", &s);
    let (mut held_ticks, mut recovered) = (0, false);
    for k in 0..1100 {
        step(&mut c, tipped, k);
        held_ticks += usize::from(c.health().fault == Fault::TrunkTilted);
        recovered |= c.health().recovered;
    }
    assert!(
        held_ticks >= TIPPED.len() && recovered,
        "{held_ticks} {recovered}"
    );
    assert_eq!(c.diagnostics().mpc.status, QpStatus::Solved);
}

#[test]
fn trot_continues_bit_for_bit() {
    let s = settings(GaitChoice::Trot);
    let blob = check_continuation("aliengo", &s, SAVE_TICK, CONTINUE_TICKS);
    // Before locomotion starts, and on its very first tick.
    check_continuation("aliengo", &s, 100, CONTINUE_TICKS);
    check_continuation("a1", &s, 145, CONTINUE_TICKS);
    eprintln!("trot: {} bytes", blob.len());
}

#[test]
fn motion_matching_continues_bit_for_bit() {
    let s = settings(GaitChoice::MotionMatching);
    let blob = check_continuation("aliengo", &s, SAVE_TICK, CONTINUE_TICKS);
    // Saved on the tick of a replan (locomotion start + 0.5 s) and on the A1 (time-scaled plan).
    check_continuation("aliengo", &s, 144 + 240, CONTINUE_TICKS);
    check_continuation("a1", &s, SAVE_TICK + 1, CONTINUE_TICKS);
    eprintln!("motion_matching: {} bytes", blob.len());
}

#[test]
fn clarabel_paths_continue_bit_for_bit() {
    let trot = check_continuation(
        "aliengo",
        &clarabel(GaitChoice::Trot),
        SAVE_TICK,
        CONTINUE_TICKS,
    );
    let mm = check_continuation(
        "aliengo",
        &clarabel(GaitChoice::MotionMatching),
        SAVE_TICK,
        CONTINUE_TICKS,
    );
    eprintln!(
        "Clarabel trot: {} bytes, Clarabel motion_matching: {} bytes",
        trot.len(),
        mm.len()
    );
}

/// Header length and checksum made valid again after an edit of the payload.
fn reseal(blob: &mut Vec<u8>) {
    blob.truncate(blob.len() - 8);
    let total = (blob.len() + 8) as u64;
    blob[12..20].copy_from_slice(&total.to_le_bytes());
    let sum = fnv1a64(blob);
    blob.extend_from_slice(&sum.to_le_bytes());
}

fn state(c: &Controller) -> Vec<u8> {
    let mut out = Vec::new();
    c.save_state(&mut out);
    out
}

#[test]
fn damaged_and_foreign_blobs_are_refused_and_change_nothing() {
    let s = settings(GaitChoice::Trot);
    let mut a = build("aliengo", &s);
    for k in 0..SAVE_TICK {
        step(&mut a, held, k);
    }
    let blob = state(&a);
    let mut b = build("aliengo", &s);
    for k in 0..200 {
        step(&mut b, held, k);
    }
    let before = state(&b);
    let mut refuse = |bad: &[u8], why: &str| -> SnapshotError {
        let e = b.restore_state(bad).expect_err(why);
        assert!(
            state(&b) == before,
            "{why}: a refused blob changed the controller"
        );
        assert!(!e.to_string().is_empty());
        e
    };
    let n = blob.len();
    for cut in [
        0,
        1,
        7,
        8,
        12,
        19,
        20,
        21,
        n / 3,
        n / 2,
        n - 9,
        n - 8,
        n - 1,
    ] {
        let e = refuse(&blob[..cut], "truncated");
        assert!(
            matches!(
                e,
                SnapshotError::Truncated { .. } | SnapshotError::Length { .. }
            ),
            "cut at {cut}: {e}"
        );
    }
    let mut longer = blob.clone();
    longer.push(0);
    refuse(&longer, "one byte too many");
    for i in [20, 30, n / 4, n / 2, n - 20, n - 1] {
        let mut bad = blob.clone();
        bad[i] ^= 0x10;
        let e = refuse(&bad, "flipped byte");
        assert!(matches!(e, SnapshotError::Checksum { .. }), "byte {i}: {e}");
    }
    let mut bad = blob.clone();
    bad[0] = b'X';
    assert_eq!(refuse(&bad, "magic"), SnapshotError::BadMagic);
    let mut bad = blob.clone();
    bad[8..12].copy_from_slice(&(SNAPSHOT_FORMAT_VERSION + 1).to_le_bytes());
    let e = refuse(&bad, "version");
    assert!(matches!(e, SnapshotError::Version { .. }), "{e}");
    assert!(e.to_string().contains("version"), "{e}");

    // Checksum-valid blobs whose payload stops early, or has bytes left over: refused, and the
    // half-restored state is rolled back.
    for cut in [60, n / 2, n - 9] {
        let mut short = blob[..cut].to_vec();
        short.extend_from_slice(&[0; 8]);
        reseal(&mut short);
        let e = refuse(&short, "payload cut");
        assert!(
            matches!(e, SnapshotError::Truncated { .. }),
            "cut {cut}: {e}"
        );
    }
    let mut long = blob.clone();
    long.splice(n - 8..n - 8, [0u8; 3]);
    reseal(&mut long);
    assert!(matches!(
        refuse(&long, "trailing bytes"),
        SnapshotError::TrailingBytes { extra: 3 }
    ));

    // Made for another robot, gait or solver.
    let foreign = |robot: &str, s: &ControllerSettings| {
        let mut c = build(robot, s);
        for k in 0..SAVE_TICK {
            step(&mut c, held, k);
        }
        state(&c)
    };
    let e = refuse(&foreign("a1", &s), "robot");
    assert!(e.to_string().contains("robot a1"), "{e}");
    let e = refuse(&foreign("aliengo", &settings(GaitChoice::Stand)), "gait");
    assert!(e.to_string().contains("gait stand"), "{e}");
    let e = refuse(&foreign("aliengo", &clarabel(GaitChoice::Trot)), "solver");
    assert!(e.to_string().contains("MPC solver Clarabel"), "{e}");
    let mut slow = s.clone();
    slow.stand.rise_time *= 2.0;
    let e = refuse(&foreign("aliengo", &slow), "rise time");
    assert!(e.to_string().contains("rise time"), "{e}");

    // The controller still works, and still restores a good blob.
    b.restore_state(&blob).unwrap();
    assert!(state(&b) == blob);
}

#[test]
fn every_qp_status_has_a_distinct_code() {
    let mut codes: Vec<i32> = QpStatus::ALL.iter().map(|s| s.code()).collect();
    codes.sort();
    codes.dedup();
    assert_eq!(codes.len(), QpStatus::ALL.len());
}
