//! The per-step path computations allocate nothing after construction: a counting global
//! allocator around projection and tube evaluation.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use pathfollow::path::frame::FrameChoice;
use pathfollow::path::projection::{ProjectionSettings, project};
use pathfollow::path::{Curve, FramedPath, TubeMap, Vector};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn projection_and_tube_evaluation_do_not_allocate() {
    let path = FramedPath::new(
        common::s3_spline(),
        FrameChoice::Auto,
        ProjectionSettings::default(),
    )
    .expect("S3");
    let curve = path.curve();
    let mut warm = path.start(&curve.point(0, 0.0));
    let settings = *path.settings();
    let ydot = Vector::<3>::new(0.1, 0.0, 0.0);
    let mut points = Vec::with_capacity(1000);
    for i in 0..1000 {
        let (k, l) = path.arclength().locate(curve, i as f64 * 0.002);
        points.push(curve.point(k, l) + Vector::<3>::new(0.001, 0.0, -0.001));
    }
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut acc = 0.0;
    for y in &points {
        let mut w = warm;
        acc += project(curve, y, &mut w, &settings).lambda;
        acc += path.evaluate(&mut warm, y, &ydot).expect("inside").eta1();
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "allocations in the per-step path computations");
}
