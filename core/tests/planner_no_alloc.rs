//! After construction, `MotionMatching::update` allocates nothing (counted with a wrapping
//! global allocator), including the first update, the searches, blends and extractions.

#[path = "mocap_support.rs"]
mod support;

use animal_gaits::gait::matching::SearchMethod;
use animal_gaits::gait::motion_matching::{MotionMatching, MotionMatchingSettings};
use animal_gaits::gait::plan::GaitSource;
use animal_gaits::Command;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct CountingAllocator;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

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
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        for k in 0..(10 * 480) {
            let t = k as f64 / 480.0;
            let cmd = Command {
                vx: 0.09 * t,
                vy: 0.0,
                wz: 0.2 * (0.3 * t).sin(),
            };
            mm.update(t, &cmd);
        }
        mm.reset();
        mm.update(0.0, &Command::default());
        let n = ALLOCATIONS.load(Ordering::SeqCst) - before;
        assert_eq!(n, 0, "{method:?}: update allocated {n} times");
    }
}
