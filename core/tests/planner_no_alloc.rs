//! After construction, `MotionMatching::update` allocates nothing (counted with a wrapping
//! global allocator), including the first update, the searches, blends and extractions.

#[path = "mocap_support.rs"]
mod support;

use animal_gaits::gait::matching::SearchMethod;
use animal_gaits::gait::motion_matching::{MotionMatching, MotionMatchingSettings};
use animal_gaits::gait::plan::GaitSource;
use animal_gaits::params::PLANT_RATE_HZ;
use animal_gaits::Command;

#[path = "support/counting_allocator.rs"]
mod counting_allocator;

#[test]
fn update_does_not_allocate() {
    // One test in this binary, so no other thread allocates while counting.
    for method in [SearchMethod::BoundingBoxes, SearchMethod::BruteForce] {
        let mut mm = MotionMatching::new(
            support::synthetic_db(),
            &support::robot("aliengo"),
            MotionMatchingSettings {
                search: method,
                ..Default::default()
            },
        )
        .unwrap();
        let before = counting_allocator::allocations();
        for k in 0..(10 * 480) {
            let t = k as f64 / PLANT_RATE_HZ;
            let cmd = Command {
                vx: 0.09 * t,
                vy: 0.0,
                wz: 0.2 * (0.3 * t).sin(),
            };
            mm.update(t, &cmd);
        }
        mm.reset();
        mm.update(0.0, &Command::default());
        let n = counting_allocator::allocations() - before;
        assert_eq!(n, 0, "{method:?}: update allocated {n} times");
    }
}
