//! A global allocator that counts allocations, for the "hot path allocates nothing" tests.
//! Included with `#[path]` by each such test binary (a global allocator is per binary).
//!
//! Counts are per thread: the test harness allocates on its own threads while a test runs (seen
//! in CI as a handful of stray allocations in a section that makes none), so a process-wide count
//! would make these tests flaky. The counter is a const-initialized `Cell` with no destructor, so
//! reading it from inside the allocator never allocates or touches a destroyed thread-local.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

pub struct CountingAllocator;

thread_local! {
    static THREAD_ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = THREAD_ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Allocations (and reallocations) so far on the calling thread.
pub fn allocations() -> usize {
    THREAD_ALLOCATIONS.with(|c| c.get())
}
