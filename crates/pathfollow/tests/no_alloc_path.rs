//! The per-step path computations allocate nothing after construction: a counting global
//! allocator around projection and tube evaluation.

mod common;
mod counting_alloc;

use pathfollow::path::frame::FrameChoice;
use pathfollow::path::projection::{ProjectionSettings, project};
use pathfollow::path::{Curve, FramedPath, TubeMap, Vector};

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
    let before = counting_alloc::allocations();
    let mut acc = 0.0;
    for y in &points {
        let mut w = warm;
        acc += project(curve, y, &mut w, &settings).lambda;
        acc += path.evaluate(&mut warm, y, &ydot).expect("inside").eta1();
    }
    let after = counting_alloc::allocations();
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "allocations in the per-step path computations");
}

#[test]
fn the_first_projection_after_construction_does_not_allocate() {
    // Without a global search first: the spline's search tree (read by the projection
    // for its scaling) must already exist when FramedPath::new returns.
    let path = FramedPath::new(
        common::s3_spline(),
        FrameChoice::Auto,
        ProjectionSettings::default(),
    )
    .expect("S3");
    let curve = path.curve();
    let y = curve.point(3, 0.01) + Vector::<3>::new(0.001, 0.0, -0.001);
    let far = Vector::<3>::new(1e200, -1e200, 3.0);
    let ydot = Vector::<3>::new(0.1, 0.0, 0.0);
    let mut warm = pathfollow::path::projection::WarmStart::new(3, 0.0, 1e-3);
    let before = counting_alloc::allocations();
    let c = path.evaluate(&mut warm, &y, &ydot).expect("inside");
    let mut far_warm = warm;
    let p = project(curve, &far, &mut far_warm, path.settings());
    let after = counting_alloc::allocations();
    assert!(c.eta1().is_finite() && p.distance.is_finite());
    assert_eq!(after - before, 0, "allocations in the first projection");
}

#[test]
fn a_blended_polyline_is_evaluated_and_followed_without_allocating() {
    use pathfollow::path::blend::BlendedPolyline;
    use pathfollow::path::polyline::Polyline;
    let square = [
        Vector::<3>::new(0.45, -0.02, 0.2),
        Vector::<3>::new(0.49, -0.02, 0.2),
        Vector::<3>::new(0.49, 0.02, 0.2),
        Vector::<3>::new(0.45, 0.02, 0.2),
    ];
    let curve = BlendedPolyline::new(Polyline::new(&square, true).expect("square"), 1e-3).expect("blend");
    let path = FramedPath::new(curve, FrameChoice::Auto, ProjectionSettings::default()).expect("framed");
    let curve = path.curve();
    let ydot = Vector::<3>::new(0.01, 0.0, 0.0);
    let mut points = Vec::with_capacity(400);
    for i in 0..400 {
        let (k, l) = path.arclength().locate(curve, path.length() * i as f64 / 400.0);
        points.push(curve.point(k, l) + Vector::<3>::new(0.0, 0.0, 0.0005));
    }
    let mut warm = path.start(&points[0]);
    let mut out = [Vector::<3>::zeros(); pathfollow::path::MAX_DERIVATIVE + 1];
    let before = counting_alloc::allocations();
    let mut acc = 0.0;
    for y in &points {
        acc += path.evaluate(&mut warm, y, &ydot).expect("inside").eta1();
        for k in 0..curve.segment_count() {
            curve.eval(k, curve.domain(k).0, &mut out);
            acc += out[8].norm();
        }
    }
    let after = counting_alloc::allocations();
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "allocations following a blended polyline");
}
