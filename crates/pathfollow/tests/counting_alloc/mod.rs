//! A counting global allocator for the no-allocation tests. A test binary that includes
//! this module (`mod counting_alloc;`) counts the allocations and reallocations made *by
//! the calling thread* (thread-local, so the test harness's own threads do not count).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
    // `try_with`: allocations during thread teardown must not panic.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations so far on this thread.
pub fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

/// Allocations made by `step` over `states`, at t = 0.02 i, after one warm-up call at
/// `states[0]` (where buffers may take their size). `step` returns a number that is
/// summed and checked finite, so the work cannot be optimized away.
#[allow(dead_code)]
pub fn allocations_in_steps<X>(states: &[X], mut step: impl FnMut(f64, &X) -> f64) -> usize {
    step(0.0, &states[0]);
    let before = allocations();
    let mut acc = 0.0;
    for (i, x) in states.iter().enumerate() {
        acc += step(0.02 * i as f64, x);
    }
    let after = allocations();
    assert!(acc.is_finite());
    after - before
}
