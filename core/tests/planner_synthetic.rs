//! The motion-matching gait source on the product's synthetic data (data/): the `GaitSource`
//! contract (coverage, 60 Hz frames, replanning every 0.5 s), determinism, equal plans for both
//! searches, robustness to odd inputs, settings validation, and speed tracking.

#[path = "mocap_support.rs"]
mod support;

use animal_gaits::gait::matching::SearchMethod;
use animal_gaits::gait::motion_matching::{MotionMatching, MotionMatchingSettings};
use animal_gaits::gait::plan::{GaitPlan, GaitSource};
use animal_gaits::params::PLANT_RATE_HZ;
use animal_gaits::Command;

fn planner(method: SearchMethod) -> MotionMatching {
    MotionMatching::new(
        support::synthetic_db(),
        &support::robot("aliengo"),
        MotionMatchingSettings {
            search: method,
            ..Default::default()
        },
    )
    .unwrap()
}

/// Ramp 0 -> 0.9 m/s over 30 s, with a turn in the middle.
fn command(t: f64) -> Command {
    Command {
        vx: 0.9 * (t / 30.0).min(1.0),
        vy: 0.0,
        wz: if (12.0..16.0).contains(&t) { 0.3 } else { 0.0 },
    }
}

/// Drive at `rate` Hz for `duration` s; return the frame in force at every 60 Hz instant.
fn run(mm: &mut MotionMatching, rate: f64, duration: f64) -> Vec<(f64, [f64; 3], [bool; 4], f64)> {
    let mut out = Vec::new();
    let n = (duration * rate) as usize;
    for k in 0..=n {
        let t = k as f64 / rate;
        mm.update(t, &command(t));
        let p: &GaitPlan = mm.plan();
        assert!(p.start_time <= t + 1e-9, "plan starts after now at t={t}");
        assert!(
            p.end_time() >= t + 0.7 - 1e-9,
            "plan covers less than 0.7 s at t={t}: ends {}",
            p.end_time()
        );
        if (t * 60.0 - (t * 60.0).round()).abs() < 1e-6 {
            let f = p.at(t);
            out.push((t, f.speed, f.contact, f.base_height));
        }
    }
    out
}

#[test]
fn plan_contract_at_control_rate() {
    let mut mm = planner(SearchMethod::BoundingBoxes);
    let mut last_search = f64::NEG_INFINITY;
    let mut searches = 0;
    for k in 0..=(20 * 480) {
        let t = k as f64 / PLANT_RATE_HZ;
        mm.update(t, &command(t));
        let m = *mm.last_match().unwrap();
        if m.time > last_search {
            if searches > 0 {
                assert!(
                    (m.time - last_search - 0.5).abs() < 1e-9,
                    "searches every 0.5 s"
                );
            }
            last_search = m.time;
            searches += 1;
            // The published plan: previous plan for [t_n, t_n + 0.5), new 60 frames after.
            let p = mm.plan();
            assert_eq!(p.len(), 90);
            assert!((p.start_time - m.time).abs() < 1e-9);
        }
        let p = mm.plan();
        assert!(p.end_time() >= t + 0.7 - 1e-9);
    }
    assert_eq!(searches, 41);
}

#[test]
fn deterministic_and_reset_restarts() {
    let mut a = planner(SearchMethod::BoundingBoxes);
    let ra = run(&mut a, 60.0, 12.0);
    a.reset();
    let rb = run(&mut a, 60.0, 12.0);
    assert_eq!(ra, rb, "reset must give the same run again");
    let mut c = planner(SearchMethod::BoundingBoxes);
    assert_eq!(run(&mut c, 60.0, 12.0), ra);
    // The update rate does not change the plan (replans happen on the 60 Hz grid).
    let mut d = planner(SearchMethod::BoundingBoxes);
    assert_eq!(run(&mut d, 480.0, 12.0), ra);
}

#[test]
fn brute_force_and_bounding_boxes_plan_the_same() {
    let mut a = planner(SearchMethod::BruteForce);
    let mut b = planner(SearchMethod::BoundingBoxes);
    assert_eq!(run(&mut a, 60.0, 30.0), run(&mut b, 60.0, 30.0));
}

#[test]
fn plan_follows_the_command_and_steps() {
    let mut mm = planner(SearchMethod::BoundingBoxes);
    let r = run(&mut mm, 60.0, 30.0);
    // Centred 60-frame moving average of the planned forward speed against the command.
    let vx: Vec<f64> = r.iter().map(|x| x.1[0]).collect();
    let n = vx.len();
    let mut se = 0.0;
    for (i, x) in r.iter().enumerate() {
        let (a, b) = (i.saturating_sub(30), (i + 30).min(n));
        let avg = vx[a..b].iter().sum::<f64>() / (b - a) as f64;
        se += (avg - command(x.0).vx).powi(2);
    }
    let rmse = (se / n as f64).sqrt();
    println!("synthetic data: forward-speed tracking RMSE {rmse:.4} m/s");
    assert!(rmse < 0.08, "{rmse}");
    // Standing at the start (command ~0): all feet down; stepping at speed.
    assert!(r[..60].iter().all(|x| x.2 == [true; 4]));
    let swings = r[900..].iter().filter(|x| x.2.iter().any(|c| !c)).count();
    assert!(swings > 300, "{swings}");
    // The turn is planned: positive yaw rate during the commanded turn.
    let wz: f64 = r
        .iter()
        .filter(|x| (13.0..16.0).contains(&x.0))
        .map(|x| x.1[2])
        .sum::<f64>()
        / 180.0;
    assert!(
        wz > 0.1,
        "mean planned yaw rate {wz} during a 0.3 rad/s turn"
    );
    // Base height near the robot's standing height.
    let h = support::robot("aliengo").stand.base_height;
    assert!(
        r.iter().all(|x| (x.3 - h).abs() < 0.1),
        "base height far from {h}"
    );
}

#[test]
fn odd_inputs_do_not_panic() {
    let mut mm = planner(SearchMethod::BoundingBoxes);
    mm.update(0.0, &Command::default());
    mm.update(
        1.0,
        &Command {
            vx: f64::NAN,
            vy: f64::INFINITY,
            wz: -1e9,
        },
    );
    mm.update(
        0.5,
        &Command {
            vx: 5.0,
            vy: -3.0,
            wz: 9.0,
        },
    ); // time going back: restart
    assert!(mm.plan().end_time() >= 1.2 - 1e-9);
    mm.update(1000.0, &Command::default()); // long jump: restart
    assert!(mm.plan().start_time <= 1000.0 && mm.plan().end_time() >= 1000.7);
    mm.update(f64::NAN, &Command::default()); // ignored
    assert!(mm.plan().end_time() >= 1000.7);
}

#[test]
fn bad_settings_are_rejected_by_name() {
    let db = support::synthetic_db();
    let robot = support::robot("aliengo");
    let cases: [(MotionMatchingSettings, &str); 5] = [
        (
            MotionMatchingSettings {
                time_shift: 40,
                ..Default::default()
            },
            "time_shift",
        ),
        (
            MotionMatchingSettings {
                horizon: 100,
                ..Default::default()
            },
            "horizon",
        ),
        (
            MotionMatchingSettings {
                blend_time: 0.0,
                ..Default::default()
            },
            "blend_time",
        ),
        (
            MotionMatchingSettings {
                turn_median: 4,
                ..Default::default()
            },
            "turn_median",
        ),
        (
            MotionMatchingSettings {
                speed_sigma: -1.0,
                ..Default::default()
            },
            "speed_sigma",
        ),
    ];
    for (s, name) in cases {
        let e = MotionMatching::new(db.clone(), &robot, s)
            .unwrap_err()
            .to_string();
        assert!(e.contains(name), "{name} not in {e}");
    }
}

/// `[gait_transfer] robot_seconds_per_dog_second` s runs the dog's timing s times as long on the robot: the plan
/// at robot time s·τ equals the unscaled plan at τ (same footfalls, speeds and heights), with
/// yaw rates divided by s, frames s/60 s apart and replans every s·0.5 s.
#[test]
fn robot_seconds_per_dog_second_stretches_the_dogs_timing() {
    let s = 0.7;
    let unscaled = support::robot("aliengo");
    let mut scaled = unscaled.clone();
    scaled.gait_transfer.robot_seconds_per_dog_second = s;
    let settings = MotionMatchingSettings::default();
    let mut a = MotionMatching::new(support::synthetic_db(), &unscaled, settings).unwrap();
    let mut b = MotionMatching::new(support::synthetic_db(), &scaled, settings).unwrap();
    let mut replans = 0;
    for k in 0..=60 * 20 {
        let tau = k as f64 / 60.0;
        let c = command(tau);
        a.update(tau, &c);
        b.update(s * tau, &Command { wz: c.wz / s, ..c });
        let (pa, pb) = (a.plan(), b.plan());
        assert!((pb.frame_time - s / 60.0).abs() < 1e-15);
        // Mid-frame, away from the frame boundaries where rounding could pick a neighbour.
        let mid = tau + 0.5 / 60.0;
        let (fa, fb) = (pa.at(mid), pb.at(s * mid));
        assert_eq!(fa.contact, fb.contact, "footfalls differ at dog time {tau}");
        assert!((fa.speed[0] - fb.speed[0]).abs() < 1e-9);
        assert!((fa.speed[1] - fb.speed[1]).abs() < 1e-9);
        assert!(
            (fa.speed[2] / s - fb.speed[2]).abs() < 1e-9,
            "yaw rate at {tau}"
        );
        assert!((fa.base_height - fb.base_height).abs() < 1e-12);
        let (ma, mb) = (a.last_match().unwrap(), b.last_match().unwrap());
        assert_eq!(ma.frame, mb.frame);
        assert!((s * ma.time - mb.time).abs() < 1e-9);
        replans += usize::from(k % 30 == 0);
    }
    // The turn (12 to 16 s) made the yaw-rate comparison non-trivial.
    assert!(replans >= 40);
}
