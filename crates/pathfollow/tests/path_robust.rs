//! Far points, huge coordinates and too-low degrees: projections never report NaN or
//! infinity for finite input (they scale, or refuse with a typed error), and a framed
//! path refuses a spline whose stitches are not smooth enough for its tube coordinates.

use pathfollow::path::analytic::Ellipse;
use pathfollow::path::frame::FrameChoice;
use pathfollow::path::projection::{
    ProjectionSettings, WarmStart, global_search, project, try_global_search,
};
use pathfollow::path::spline::{Spline, SplineOptions};
use pathfollow::path::{Curve, FramedPath, PathError, TubeMap, Vector};

fn example2() -> Ellipse<2> {
    Ellipse::new(
        Vector::<2>::zeros(),
        Vector::<2>::new(2.0, 0.0),
        Vector::<2>::new(0.0, 1.0),
    )
    .expect("ellipse")
}

/// λ on the ellipse (2 cos λ, sin λ) nearest to a point at infinity in direction
/// (cos φ, sin φ): the maximizer of 2 cos λ cos φ + sin λ sin φ, λ = atan2(sin φ, 2 cos φ).
fn far_lambda(phi: f64) -> f64 {
    phi.sin().atan2(2.0 * phi.cos()).rem_euclid(std::f64::consts::TAU)
}

fn angle_gap(a: f64, b: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    ((a - b + 0.5 * tau).rem_euclid(tau) - 0.5 * tau).abs()
}

#[test]
fn far_points_find_the_right_lambda_and_a_finite_distance() {
    let e = example2();
    for scale in [1e8, 1e20, 1e100, 1e200, 1e300] {
        for phi in [0.0, 0.7, 2.0, std::f64::consts::PI, 4.0, 5.5] {
            let y = Vector::<2>::new(phi.cos(), phi.sin()) * scale;
            let g = global_search(&e, &y, 256);
            assert!(
                g.distance.is_finite() && g.lambda.is_finite(),
                "{scale:e}, φ = {phi}: {g:?}"
            );
            assert!(
                angle_gap(g.lambda, far_lambda(phi)) < 1e-6,
                "{scale:e}, φ = {phi}: λ = {} instead of {}",
                g.lambda,
                far_lambda(phi)
            );
            // ‖y − σ‖ = scale − ⟨ŷ, σ⟩ + O(1/scale).
            let reach = 2.0 * g.lambda.cos() * phi.cos() + g.lambda.sin() * phi.sin();
            assert!((g.distance - (scale - reach)).abs() <= 4.0 * f64::EPSILON * scale + 1e-6);
            // Algorithm 1 from a warm start elsewhere stays finite too.
            let mut warm = WarmStart::new(0, g.lambda + 0.3, 0.01);
            let p = project(&e, &y, &mut warm, &ProjectionSettings::default());
            assert!(p.distance.is_finite() && p.lambda.is_finite(), "{p:?}");
            assert!((p.distance - g.distance).abs() <= 1e-9 * g.distance);
        }
    }
}

#[test]
fn large_coordinates_on_the_path_side() {
    // A loop 1e40 across: fine for the spline, and every projection finite.
    let s = 1e40;
    let points: Vec<Vector<3>> = (0..10)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 10.0;
            Vector::<3>::new(t.cos(), t.sin(), 0.2 * (2.0 * t).sin()) * s
        })
        .collect();
    let spline = Spline::new(&points, SplineOptions::closed()).expect("large loop");
    for k in 0..10 {
        let y = spline.point(k, 0.3 * spline.span(k)) * 1.01;
        let g = global_search(&spline, &y, 128);
        assert!(g.distance.is_finite() && g.distance > 0.0, "{g:?}");
        // The point is 1 % outside segment k at 30 % of it: found there, at ~1 % of s.
        assert_eq!(g.segment, k);
        assert!((g.lambda / spline.span(k) - 0.3).abs() < 0.05, "{g:?}");
        assert!(g.distance < 0.02 * s && g.distance > 0.005 * s, "{g:?}");
        let mut warm = WarmStart::new(g.segment, g.lambda, 0.0);
        let p = project(&spline, &y, &mut warm, &ProjectionSettings::default());
        assert!(p.distance.is_finite());
        assert!((p.distance - g.distance).abs() <= 1e-9 * g.distance);
    }
    // Chords of 1e200 cannot be held by the chord-length monomial form (a_i ~ l^(1−i)
    // leaves f64): a typed error naming the remedy, not NaN coefficients.
    let huge: Vec<Vector<3>> = points.iter().map(|p| p * 1e160).collect();
    let err = Spline::new(&huge, SplineOptions::closed()).unwrap_err();
    assert!(matches!(err, PathError::SplineSolve { .. }), "{err}");
    assert!(err.to_string().contains("rescale"), "{err}");
    // Ellipse axes whose squares overflow: refused as too long (not as "parallel").
    let err = Ellipse::new(
        Vector::<2>::zeros(),
        Vector::<2>::new(1e160, 0.0),
        Vector::<2>::new(0.0, 1e160),
    )
    .unwrap_err();
    assert!(err.to_string().contains("too long"), "{err}");
}

#[test]
fn unrepresentable_inputs_are_typed_errors() {
    let e = example2();
    let err = try_global_search(&e, &Vector::<2>::new(f64::NAN, 0.0), 64).unwrap_err();
    assert!(
        matches!(err, PathError::NonFinitePoint { coordinate: 0, .. }),
        "{err}"
    );
    let err = try_global_search(&e, &Vector::<2>::new(0.0, f64::INFINITY), 64).unwrap_err();
    assert!(
        matches!(err, PathError::NonFinitePoint { coordinate: 1, .. }),
        "{err}"
    );
    // A unit circle centred at −1.5e308 (in f64 its points' x all round to the centre)
    // and a point at +1.5e308: the distance is not a number; at +0.2e308 it is
    // (1.7e308), and reported.
    let circle = Ellipse::new(
        Vector::<2>::new(-1.5e308, 0.0),
        Vector::<2>::new(1.0, 0.0),
        Vector::<2>::new(0.0, 1.0),
    )
    .expect("circle near -1.5e308");
    let err = try_global_search(&circle, &Vector::<2>::new(1.5e308, 0.0), 64).unwrap_err();
    assert!(matches!(err, PathError::DistanceOverflow { .. }), "{err}");
    assert!(
        err.to_string().contains("exceeds the largest finite number"),
        "{err}"
    );
    let ok = try_global_search(&circle, &Vector::<2>::new(0.2e308, 1.0), 64).expect("representable");
    assert!(ok.distance.is_finite() && ok.lambda.is_finite(), "{ok:?}");
    assert!((ok.distance - 1.7e308).abs() < 1e-12 * 1.7e308, "{ok:?}");
}

#[test]
fn tube_coordinates_refuse_non_finite_input() {
    let e = example2();
    let path = FramedPath::new(e, FrameChoice::Auto, ProjectionSettings::default()).expect("ellipse path");
    let mut warm = path.start(&Vector::<2>::new(2.1, 0.0));
    let err = path
        .evaluate(&mut warm, &Vector::<2>::new(f64::NAN, 0.0), &Vector::<2>::zeros())
        .unwrap_err();
    assert!(
        matches!(err, PathError::NonFinitePoint { coordinate: 0, .. }),
        "{err}"
    );
    let err = path
        .evaluate(
            &mut warm,
            &Vector::<2>::new(2.1, 0.0),
            &Vector::<2>::new(0.0, f64::NAN),
        )
        .unwrap_err();
    assert!(
        matches!(err, PathError::NonFinitePoint { coordinate: 3, .. }),
        "{err}"
    );
    // The warm start was not poisoned.
    assert!(warm.lambda.is_finite());
    let ok = path
        .evaluate(&mut warm, &Vector::<2>::new(2.1, 0.0), &Vector::<2>::zeros())
        .expect("inside");
    assert!(ok.yhat.iter().all(|x| x.is_finite()));
}

fn waypoints3() -> Vec<Vector<3>> {
    (0..8)
        .map(|k| {
            let t = 0.8 * k as f64;
            Vector::<3>::new(t.cos(), t.sin(), 0.3 * t)
        })
        .collect()
}

#[test]
fn too_low_a_degree_is_refused_where_the_framed_path_is_built() {
    let settings = ProjectionSettings::default();
    // Degree 1 in R^3: a polyline, whose tangent jumps at every waypoint.
    let linear =
        Spline::new(&waypoints3(), SplineOptions::open().with_degree(1)).expect("the spline itself is fine");
    let err = FramedPath::new(linear, FrameChoice::Auto, settings).unwrap_err();
    match &err {
        PathError::DegreeTooLow {
            degree: 1,
            dimension: 3,
            needed: 3,
            continuity: 0,
            minimum: 5,
            default: 5,
            ..
        } => {}
        other => panic!("wrong error: {other:?}"),
    }
    let text = err.to_string();
    for needle in ["degree 1", "R^3", "C^3", "degree ≥ 5", "default for R^3 is 5"] {
        assert!(text.contains(needle), "`{needle}` missing: {text}");
    }
    // A cubic (C²) is one short of σ''' for every frame.
    let cubic = Spline::new(&waypoints3(), SplineOptions::open().with_degree(3)).expect("cubic");
    let err = FramedPath::new(cubic, FrameChoice::RotationMinimizing, settings).unwrap_err();
    assert!(
        matches!(
            err,
            PathError::DegreeTooLow {
                degree: 3,
                needed: 3,
                minimum: 5,
                ..
            }
        ),
        "{err}"
    );
    // Frenet in R^4 reads σ^(5): degree 5 (C⁴) is refused, the default 7 is accepted.
    let points4: Vec<Vector<4>> = (0..9)
        .map(|k| {
            let t = 0.7 * k as f64;
            Vector::<4>::new(t.cos(), t.sin(), (2.0 * t).cos(), (1.5 * t).sin())
        })
        .collect();
    let quintic = Spline::new(&points4, SplineOptions::open().with_degree(5)).expect("quintic in R^4");
    let err = FramedPath::new(quintic, FrameChoice::Frenet, settings).unwrap_err();
    assert!(
        matches!(
            err,
            PathError::DegreeTooLow {
                degree: 5,
                dimension: 4,
                needed: 5,
                minimum: 7,
                frame: "Frenet",
                ..
            }
        ),
        "{err}"
    );
    let septic = Spline::new(&points4, SplineOptions::open()).expect("septic in R^4");
    assert!(FramedPath::new(septic, FrameChoice::Frenet, settings).is_ok());
    // The default degree works in every dimension with every frame that exists.
    let quintic3 = Spline::new(&waypoints3(), SplineOptions::open()).expect("quintic");
    assert!(FramedPath::new(quintic3, FrameChoice::Auto, settings).is_ok());
}
