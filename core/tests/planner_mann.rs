//! Open-loop planning on the real MANN clips with Aliengo's scale: the 0 -> 0.9 m/s ramp over
//! 30 s is tracked with an RMSE of the 60-frame moving average ≤ 0.08 m/s, and both searches give
//! the same plan. (The gait-per-speed acceptance is checked by the independent classifier in
//! verification/tests/test_gait_classify.py on the `gaits plan` output.)

#[path = "mocap_support.rs"]
mod support;

use animal_gaits::gait::matching::SearchMethod;
use animal_gaits::gait::motion_matching::{MotionMatching, MotionMatchingSettings};
use animal_gaits::gait::plan::{GaitSource, PlanFrame};
use animal_gaits::Command;

fn ramp_plan(method: SearchMethod) -> Option<Vec<(f64, f64, PlanFrame)>> {
    let db = support::mann_db()?;
    let settings = MotionMatchingSettings {
        search: method,
        ..Default::default()
    };
    let mut mm = MotionMatching::new(db, &support::robot("aliengo"), settings).unwrap();
    let mut out = Vec::new();
    for k in 0..=(30 * 60) {
        let t = k as f64 / 60.0;
        let cmd = Command {
            vx: 0.9 * t / 30.0,
            ..Default::default()
        };
        mm.update(t, &cmd);
        out.push((t, cmd.vx, mm.plan().at(t)));
    }
    Some(out)
}

#[test]
fn ramp_is_tracked_open_loop() {
    let Some(r) = ramp_plan(SearchMethod::BoundingBoxes) else {
        return;
    };
    let vx: Vec<f64> = r.iter().map(|x| x.2.speed[0]).collect();
    let n = vx.len();
    let avg: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(30), (i + 30).min(n));
            vx[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect();
    let rmse = (r
        .iter()
        .zip(&avg)
        .map(|(x, a)| (a - x.1).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    println!("MANN ramp 0 -> 0.9 m/s over 30 s (Aliengo, k = 0.4): tracking RMSE {rmse:.4} m/s");
    for band in [(0.0, 0.3), (0.3, 0.6), (0.6, 0.9)] {
        let sel: Vec<usize> = (0..n)
            .filter(|&i| r[i].1 >= band.0 && r[i].1 < band.1)
            .collect();
        let e =
            (sel.iter().map(|&i| (avg[i] - r[i].1).powi(2)).sum::<f64>() / sel.len() as f64).sqrt();
        println!("  command {:.1}-{:.1} m/s: RMSE {e:.4}", band.0, band.1);
    }
    assert!(rmse <= 0.08, "tracking RMSE {rmse} m/s > 0.08");
}

#[test]
fn both_searches_plan_the_same_ramp() {
    let Some(a) = ramp_plan(SearchMethod::BruteForce) else {
        return;
    };
    let b = ramp_plan(SearchMethod::BoundingBoxes).unwrap();
    assert_eq!(a, b);
}
