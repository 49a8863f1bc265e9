//! Tube coordinates (E1): Jacobian and second-order term against finite differences at
//! points off the path; η1 continuity; Algorithm 1 through the S3 self-crossing.

mod common;

use common::{Lcg, s3_spline, s7_spline};
use pathfollow::path::analytic::Ellipse;
use pathfollow::path::convexity::{ConvexityTest, path_window};
use pathfollow::path::frame::FrameChoice;
use pathfollow::path::level_set::LevelSetCircle;
use pathfollow::path::projection::{ProjectionSettings, WarmStart, global_search, project};
use pathfollow::path::{Curve, FramedPath, TubeMap, Vector};

fn s3_path() -> FramedPath<3, pathfollow::path::spline::Spline<3>> {
    FramedPath::new(s3_spline(), FrameChoice::Auto, ProjectionSettings::default()).expect("S3 path")
}

/// ŷ at y with the warm start copied (so each evaluation starts from the same memory).
fn yhat<const P: usize, T: TubeMap<P>>(t: &T, warm: &WarmStart, y: &Vector<P>) -> Vector<P> {
    let mut w = *warm;
    t.evaluate(&mut w, y, &Vector::<P>::zeros())
        .expect("inside the tube")
        .yhat
}

/// Checks Dŷ, ẏᵀD²ŷẏ and (η2, ξ2) = Dŷẏ against central differences at (y, ẏ).
fn check_derivatives<const P: usize, T: TubeMap<P>>(
    t: &T,
    warm: &WarmStart,
    y: &Vector<P>,
    ydot: &Vector<P>,
) {
    let mut w = *warm;
    let tc = t.evaluate(&mut w, y, ydot).expect("inside the tube");
    let scale = tc.jacobian.norm().max(1.0);
    // Jacobian column by column.
    let h = 1e-6;
    for c in 0..P {
        let mut dy = Vector::<P>::zeros();
        dy[c] = h;
        let fd = (yhat(t, warm, &(y + dy)) - yhat(t, warm, &(y - dy))) / (2.0 * h);
        let col = tc.jacobian.column(c);
        assert!(
            (fd - col).norm() < 1e-6 * scale,
            "Dŷ column {c} at y = {y:?}: fd {fd:?} vs {col:?}"
        );
    }
    // Second-order term along ẏ: second differences, Richardson-extrapolated so that the
    // O(h²) truncation (large where the curvature is) does not hide a real mismatch.
    let second = |h: f64| {
        (yhat(t, warm, &(y + ydot * h)) - 2.0 * yhat(t, warm, y) + yhat(t, warm, &(y - ydot * h))) / (h * h)
    };
    let fd2 = (second(1e-3) * 4.0 - second(2e-3)) / 3.0;
    let s2 = tc.second_order.norm().max(ydot.norm_squared() * scale);
    assert!(
        (fd2 - tc.second_order).norm() < 1e-6 * s2.max(1.0),
        "ẏᵀD²ŷẏ at y = {y:?}: fd {fd2:?} vs {:?}",
        tc.second_order
    );
    // Velocities are the Jacobian applied to ẏ.
    assert!((tc.jacobian * ydot - tc.yhat_dot).norm() < 1e-12 * scale * ydot.norm().max(1.0));
}

#[test]
fn s3_tube_derivatives_match_finite_differences_off_the_path() {
    let path = s3_path();
    let curve = path.curve();
    let mut rng = Lcg(7);
    for k in 0..curve.segment_count() {
        for j in 0..5 {
            let lambda = curve.span(k) * (0.1 + 0.2 * j as f64);
            // Off the path by up to 2 cm, moving at up to 0.3 m/s in any direction.
            let y = curve.point(k, lambda) + rng.vector::<3>() * 0.02;
            let ydot = rng.vector::<3>() * 0.3;
            let warm = path.start(&y);
            check_derivatives(&path, &warm, &y, &ydot);
        }
    }
}

#[test]
fn s7_and_circle_tube_derivatives_match_finite_differences() {
    let path = FramedPath::new(s7_spline(), FrameChoice::Auto, ProjectionSettings::default()).expect("S7");
    let mut rng = Lcg(11);
    for k in 0..12 {
        let y = path.curve().point(k, 0.37 * path.curve().span(k)) + rng.vector::<3>() * 0.1;
        let warm = path.start(&y);
        check_derivatives(&path, &warm, &y, &(rng.vector::<3>() * 0.5));
    }
    // The S1 circle in R^4 (with an orientation coordinate) as a framed curve ...
    let circle = Ellipse::circle(
        Vector::<4>::new(0.5, 0.0, 0.0, 0.2),
        0.1,
        Vector::<4>::new(1.0, 0.0, 0.0, 0.0),
        Vector::<4>::new(0.0, 0.0, 1.0, 0.0),
    )
    .expect("circle");
    let framed =
        FramedPath::new(circle, FrameChoice::Auto, ProjectionSettings::default()).expect("framed circle");
    // ... and as Chapter 3's level set.
    let level = LevelSetCircle::<4>::new(
        nalgebra::Vector3::new(0.5, 0.0, 0.0),
        0.1,
        nalgebra::Vector3::new(1.0, 0.0, 0.0),
        nalgebra::Vector3::new(0.0, 0.0, 1.0),
        &[0.2],
    )
    .expect("level set");
    for j in 0..20 {
        let a = j as f64 * 0.3;
        let y = Vector::<4>::new(0.5 + 0.12 * a.cos(), 0.01 * a.sin(), 0.09 * a.sin(), 0.25)
            + rng.vector::<4>() * 0.01;
        let ydot = rng.vector::<4>() * 0.2;
        check_derivatives(&framed, &framed.start(&y), &y, &ydot);
        check_derivatives(&level, &level.start(&y), &y, &ydot);
    }
}

#[test]
fn eta1_is_continuous_across_stitches_and_jumps_by_the_length_at_closure() {
    let path = s3_path();
    let curve = path.curve();
    let arc = path.arclength();
    let n = curve.segment_count();
    let zero = Vector::<3>::zeros();
    let mut rng = Lcg(3);
    for k in 0..n {
        let next = (k + 1) % n;
        // On the path, ε of arclength either side of the stitch: η1 moves by 2ε (or by
        // 2ε − L across the closure of the closed path).
        let eps = 1e-4;
        let stitch = arc.offset(k) + arc.segment_length(k);
        let (kb, lb) = arc.locate(curve, stitch - eps);
        let (ka, la) = arc.locate(curve, stitch + eps);
        let (yb, ya) = (curve.point(kb, lb), curve.point(ka, la));
        let tb = path
            .evaluate(&mut WarmStart::new(kb, lb, 1e-4), &yb, &zero)
            .expect("tube");
        let ta = path
            .evaluate(&mut WarmStart::new(ka, la, 1e-4), &ya, &zero)
            .expect("tube");
        let expected = if next == 0 {
            2.0 * eps - path.length()
        } else {
            2.0 * eps
        };
        let jump = ta.eta1() - tb.eta1();
        assert!(
            (jump - expected).abs() < 1e-10,
            "stitch {k}→{next}: η1 jump {jump}, expected {expected}"
        );
        // Off the path, the same offset just before and after the stitch, each projected
        // from its own side: ξ1 continuous.
        let offset = rng.vector::<3>() * 0.003;
        let (lo, hi) = (curve.span(k) - 1e-9, 1e-9);
        let before = curve.point(k, lo) + offset;
        let after = curve.point(next, hi) + offset;
        let tb = path
            .evaluate(&mut WarmStart::new(k, lo, 1e-6), &before, &zero)
            .expect("tube");
        let ta = path
            .evaluate(&mut WarmStart::new(next, hi, 1e-6), &after, &zero)
            .expect("tube");
        for j in 1..3 {
            assert!(
                (ta.yhat[j] - tb.yhat[j]).abs() < 1e-7,
                "ξ1 discontinuous at stitch {k}: {} vs {}",
                ta.yhat[j],
                tb.yhat[j]
            );
        }
    }
    // Exactly the length: at the closure point itself, labelled from both sides.
    let last = n - 1;
    let y = curve.point(0, 0.0);
    let mut start = global_search(curve, &y, 64);
    start.segment = 0;
    start.lambda = 0.0;
    let a = path.coordinates_at(start, &y, &zero).expect("tube");
    let mut end = start;
    end.segment = last;
    end.lambda = curve.span(last);
    let b = path.coordinates_at(end, &y, &zero).expect("tube");
    assert!(
        (b.eta1() - a.eta1() - path.length()).abs() < 1e-12 * path.length(),
        "{} {}",
        a.eta1(),
        b.eta1()
    );
}

#[test]
fn algorithm1_keeps_its_branch_through_the_s3_self_crossing() {
    let path = s3_path();
    let curve = path.curve();
    let length = path.length();
    let crossing = Vector::<3>::new(0.45, 0.0, 0.35);
    let (ds, settings) = (0.1 * 0.02, *path.settings());
    let mut warm = path.start(&curve.point(0, 0.0));
    let mut s = 0.0;
    let (mut total_iterations, mut max_iterations, mut near_crossing) = (0, 0, 0);
    // Two laps at 0.1 m/s sampled every 20 ms.
    while s < 2.0 * length {
        let (k, lambda) = path.arclength().locate(curve, s);
        let y = curve.point(k, lambda);
        let p = project(curve, &y, &mut warm, &settings);
        let same = (p.segment == k && (p.lambda - lambda).abs() < 1e-8)
            || (curve.next_segment(p.segment) == Some(k)
                && (p.lambda - curve.span(p.segment)).abs() < 1e-8
                && lambda < 1e-8)
            || (curve.next_segment(k) == Some(p.segment)
                && p.lambda < 1e-8
                && (lambda - curve.span(k)).abs() < 1e-8);
        assert!(
            same,
            "s = {s}: expected segment {k} λ {lambda}, got {} λ {}",
            p.segment, p.lambda
        );
        assert!(p.converged);
        if (y - crossing).norm() < 0.01 {
            near_crossing += 1;
        }
        total_iterations += p.iterations;
        max_iterations = max_iterations.max(p.iterations);
        s += ds;
    }
    assert!(
        near_crossing > 10,
        "the motion must pass the crossing: {near_crossing}"
    );
    assert!(total_iterations > 0 && max_iterations < settings.max_iterations);
}

#[test]
fn warm_starts_within_the_window_find_the_global_minimum() {
    let path = s3_path();
    let curve = path.curve();
    let window = path_window(curve, ConvexityTest::SquaredDistance, 32);
    assert!(window.delta_lambda > 0.0);
    let settings = *path.settings();
    let mut rng = Lcg(5);
    for _ in 0..300 {
        let k = ((rng.next() + 1.0) * 7.0) as usize % 14;
        let lambda = (rng.next() + 1.0) * 0.5 * curve.span(k);
        // On the path (where Δλ is defined) and slightly off it.
        for off in [0.0, 0.002] {
            let y = curve.point(k, lambda) + rng.vector::<3>() * off;
            let g = global_search(curve, &y, 512);
            let start = g.lambda + rng.next() * 0.9 * window.delta_lambda;
            let mut warm = WarmStart::new(g.segment, start, 0.01);
            let p = project(curve, &y, &mut warm, &settings);
            assert!(
                (p.distance - g.distance).abs() < 1e-10,
                "warm {start} on {}: {} vs global {}",
                g.segment,
                p.distance,
                g.distance
            );
        }
    }
}
