//! Integration tests of `path::spline` (§4.1, §4.3.2; SPEC-NOTES §4 S3 and S7).
//!
//! Every property is checked numerically rather than trusted from the construction:
//! interpolation, continuity at each stitch and across the closure, the end conditions,
//! the derivatives against finite differences, and the whole curve against scipy's
//! `make_interp_spline` (an independent B-spline collocation) via
//! `scripts/reference_spline.py`.

use std::f64::consts::PI;
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use pathfollow::path::spline::{Spline, SplineEnds, SplineOptions};
use pathfollow::path::{Curve, PathError, Vector};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

// ---------------------------------------------------------------------------------------
// Helpers

/// A random walk with chords of length 0.2 … 2 (a 10:1 spread) in random directions.
fn random_walk<const P: usize>(count: usize, seed: u64) -> Vec<Vector<P>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut points = vec![Vector::<P>::zeros()];
    while points.len() < count {
        let direction = Vector::<P>::from_fn(|_, _| rng.random_range(-1.0..1.0));
        if direction.norm() < 0.1 {
            continue;
        }
        let step = direction.normalize() * rng.random_range(0.2..2.0);
        let last = points[points.len() - 1];
        points.push(last + step);
    }
    points
}

/// A closed loop (a perturbed circle in the first two coordinates, wiggles in the rest).
fn random_loop<const P: usize>(count: usize, seed: u64) -> Vec<Vector<P>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|k| {
            let t = 2.0 * PI * (k as f64 + rng.random_range(-0.3..0.3)) / count as f64;
            let r = 1.0 + rng.random_range(-0.2..0.2);
            Vector::<P>::from_fn(|i, _| match i {
                0 => r * t.cos(),
                1 => r * t.sin(),
                _ => 0.3 * rng.random_range(-1.0..1.0),
            })
        })
        .collect()
}

fn s3_waypoints() -> Vec<Vector<3>> {
    (0..=14)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / 14.0;
            Vector::<3>::new(
                0.45 + 0.12 * (2.0 * t).sin(),
                0.15 * t.sin(),
                0.30 + 0.05 * (2.0 * t).cos(),
            )
        })
        .collect()
}

fn s7_waypoints() -> Vec<Vector<3>> {
    (0..=12)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / 12.0;
            Vector::<3>::new(1.5 * (2.0 * t).sin(), 1.5 + 1.4 * t.sin(), 0.4)
        })
        .collect()
}

fn derivatives<const P: usize>(spline: &Spline<P>, k: usize, lambda: f64) -> Vec<Vector<P>> {
    let mut out = vec![Vector::<P>::zeros(); spline.degree() + 2];
    spline.eval(k, lambda, &mut out);
    out
}

/// max over the knots (both sides of each) of ‖σ^(r)‖, r = 0 … d: the scale each
/// derivative order is compared at.
fn derivative_scales<const P: usize>(spline: &Spline<P>) -> Vec<f64> {
    let mut scale = vec![0.0_f64; spline.degree() + 1];
    for k in 0..spline.segment_count() {
        for lambda in [0.0, spline.span(k)] {
            for (r, v) in derivatives(spline, k, lambda)
                .iter()
                .take(spline.degree() + 1)
                .enumerate()
            {
                scale[r] = scale[r].max(v.norm());
            }
        }
    }
    scale
}

fn extent<const P: usize>(points: &[Vector<P>]) -> f64 {
    let (lo, hi) = points
        .iter()
        .fold((points[0], points[0]), |(lo, hi), w| (lo.inf(w), hi.sup(w)));
    (hi - lo).norm()
}

/// The option sets every generic property is checked for at one degree.
fn option_sets<const P: usize>(degree: usize) -> Vec<(&'static str, SplineOptions<P>)> {
    let mut sets = vec![
        ("open natural", SplineOptions::<P>::open().with_degree(degree)),
        ("closed", SplineOptions::<P>::closed().with_degree(degree)),
    ];
    if degree > 1 {
        let start = Vector::<P>::from_fn(|i, _| if i == 0 { 1.0 } else { 0.0 });
        let end = Vector::<P>::from_fn(|i, _| if i == 1 { -0.8 } else { 0.3 });
        sets.push((
            "open clamped",
            SplineOptions::<P>::clamped(start, end).with_degree(degree),
        ));
    }
    sets
}

fn build<const P: usize>(options: SplineOptions<P>, seed: u64) -> (Vec<Vector<P>>, Spline<P>) {
    let points = if options.closed {
        random_loop::<P>(9, seed)
    } else {
        random_walk::<P>(9, seed)
    };
    let spline = Spline::new(&points, options).expect("valid waypoints");
    (points, spline)
}

/// Runs `check` for degrees 1, 3, 5, 7 and every option set, in R^P.
fn for_all_cases<const P: usize>(check: impl Fn(&str, &[Vector<P>], &Spline<P>)) {
    for degree in [1, 3, 5, 7] {
        for (name, options) in option_sets::<P>(degree) {
            let (points, spline) = build(options, 17 + degree as u64 * 31 + P as u64);
            check(&format!("P={P} degree {degree} {name}"), &points, &spline);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Interpolation, continuity, end conditions, finite differences

fn check_interpolation<const P: usize>(case: &str, points: &[Vector<P>], spline: &Spline<P>) {
    let n = spline.segment_count();
    assert_eq!(
        n,
        if spline.is_closed() {
            points.len()
        } else {
            points.len() - 1
        },
        "{case}"
    );
    // 1e-12 of the path's extent, plus a few ulps of the coordinates themselves (no
    // result can be closer than that to a waypoint far from the origin).
    let magnitude = points.iter().map(|w| w.amax()).fold(0.0, f64::max);
    let tolerance = 1e-12 * extent(points) + 4.0 * f64::EPSILON * magnitude;
    for k in 0..n {
        let start = spline.point(k, 0.0);
        let end = spline.point(k, spline.span(k));
        let next = points[(k + 1) % points.len()];
        assert!(
            (start - points[k]).norm() <= tolerance,
            "{case}: σ_{k}(0) = {start} ≠ w_{k}"
        );
        assert!(
            (end - next).norm() <= tolerance,
            "{case}: σ_{k}(l_{k}) = {end} ≠ w_{}",
            k + 1
        );
        assert_eq!(
            spline.domain(k),
            (0.0, (next - points[k]).norm()),
            "{case}: chord-length domain"
        );
    }
}

fn check_continuity<const P: usize>(case: &str, _points: &[Vector<P>], spline: &Spline<P>) {
    let d = spline.degree();
    assert_eq!(spline.continuity(), d - 1, "{case}");
    let scale = derivative_scales(spline);
    for k in 0..spline.segment_count() {
        let Some(next) = spline.next_segment(k) else {
            continue;
        };
        let left = derivatives(spline, k, spline.span(k));
        let right = derivatives(spline, next, 0.0);
        for r in 0..d {
            let jump = (left[r] - right[r]).norm();
            assert!(
                jump <= 1e-9 * scale[r],
                "{case}: σ^({r}) jumps by {jump:e} (scale {:e}) from segment {k} to {next}",
                scale[r]
            );
        }
    }
}

fn check_end_conditions<const P: usize>(case: &str, _points: &[Vector<P>], spline: &Spline<P>) {
    if spline.is_closed() {
        return;
    }
    let d = spline.degree();
    let m = (d - 1) / 2;
    let scale = derivative_scales(spline);
    let last = spline.segment_count() - 1;
    let start = derivatives(spline, 0, 0.0);
    let end = derivatives(spline, last, spline.span(last));
    let vanishing = match spline.ends() {
        SplineEnds::Natural => (m + 1)..(2 * m + 1),
        SplineEnds::Clamped { start: s, end: e } => {
            assert!(
                (start[1] - s).norm() <= 1e-12 * s.norm(),
                "{case}: σ'(start) = {}",
                start[1]
            );
            assert!(
                (end[1] - e).norm() <= 1e-12 * e.norm(),
                "{case}: σ'(end) = {}",
                end[1]
            );
            (m + 1)..(2 * m)
        }
    };
    for r in vanishing {
        for (which, v) in [("start", start[r]), ("end", end[r])] {
            assert!(
                v.norm() <= 1e-9 * scale[r].max(1.0),
                "{case}: σ^({r}) at the {which} = {v}"
            );
        }
    }
}

fn check_finite_differences<const P: usize>(case: &str, _points: &[Vector<P>], spline: &Spline<P>) {
    let d = spline.degree();
    let scale = derivative_scales(spline);
    for k in 0..spline.segment_count() {
        let length = spline.span(k);
        let step = 1e-4 * length;
        // Interior points and the ends (σ's own polynomial continues past them).
        for fraction in [0.0, 0.37, 0.81, 1.0] {
            let lambda = fraction * length;
            let exact = derivatives(spline, k, lambda);
            let plus = derivatives(spline, k, lambda + step);
            let minus = derivatives(spline, k, lambda - step);
            // Orders 1 … d + 1: the last is identically zero.
            for r in 1..=d + 1 {
                let fd = (plus[r - 1] - minus[r - 1]) / (2.0 * step);
                let error = (fd - exact[r]).norm();
                let tolerance = 1e-6 * scale[r.min(d)] + 1e-10 * scale[r - 1] / step;
                assert!(
                    error <= tolerance,
                    "{case}: segment {k} λ = {lambda}: σ^({r}) = {} but finite difference {fd} (error {error:e})",
                    exact[r]
                );
            }
            assert_eq!(
                exact[d + 1],
                Vector::<P>::zeros(),
                "{case}: σ^(d+1) must be exactly zero"
            );
        }
    }
}

#[test]
fn splines_interpolate_every_waypoint() {
    for_all_cases::<2>(check_interpolation);
    for_all_cases::<3>(check_interpolation);
    for_all_cases::<4>(check_interpolation);
}

#[test]
fn derivatives_below_the_degree_are_continuous_at_every_stitch_and_the_closure() {
    for_all_cases::<2>(check_continuity);
    for_all_cases::<3>(check_continuity);
    for_all_cases::<4>(check_continuity);
}

#[test]
fn open_splines_meet_their_end_conditions() {
    for_all_cases::<2>(check_end_conditions);
    for_all_cases::<3>(check_end_conditions);
    for_all_cases::<4>(check_end_conditions);
}

#[test]
fn derivatives_match_central_finite_differences() {
    for_all_cases::<2>(check_finite_differences);
    for_all_cases::<3>(check_finite_differences);
    for_all_cases::<4>(check_finite_differences);
}

#[test]
fn eval_returns_the_polynomial_continuation_and_zeros_past_the_degree() {
    let (_, spline) = build(SplineOptions::<3>::open(), 5);
    let coefficients = spline.segment_coefficients(2);
    assert_eq!(coefficients.len(), 6);
    for lambda in [-0.7_f64, 0.0, 0.4, 3.5] {
        let direct: Vector<3> = coefficients
            .iter()
            .enumerate()
            .map(|(i, a)| a * lambda.powi(i as i32))
            .sum();
        let mut out = [Vector::<3>::zeros(); 9];
        out.iter_mut().for_each(|v| *v = Vector::repeat(f64::NAN));
        spline.eval(2, lambda, &mut out);
        assert!(
            (out[0] - direct).norm() <= 1e-12 * direct.norm().max(1.0),
            "λ = {lambda}"
        );
        assert_eq!(out[5], coefficients[5] * 120.0, "σ^(5) = 5! a_5");
        for v in &out[6..] {
            assert_eq!(*v, Vector::<3>::zeros());
        }
    }
    // Fewer outputs than derivatives: only what was asked for is written.
    let mut one = [Vector::<3>::zeros(); 1];
    spline.eval(0, 0.3, &mut one);
    assert_eq!(one[0], spline.point(0, 0.3));
    spline.eval(0, 0.3, &mut []);
}

#[test]
fn default_degree_is_the_smallest_odd_degree_giving_c_p_plus_1() {
    assert_eq!(SplineOptions::<2>::default_degree(), 5);
    assert_eq!(SplineOptions::<3>::default_degree(), 5);
    assert_eq!(SplineOptions::<4>::default_degree(), 7);
    assert_eq!(SplineOptions::<5>::default_degree(), 7);
    assert_eq!(SplineOptions::<6>::default_degree(), 9);
    assert_eq!(SplineOptions::<3>::default(), SplineOptions::<3>::open());
    assert!(SplineOptions::<3>::closed().closed);
}

// ---------------------------------------------------------------------------------------
// Long paths and uneven chords (conditioning)

fn check_all<const P: usize>(case: &str, points: &[Vector<P>], spline: &Spline<P>) {
    check_interpolation(case, points, spline);
    check_continuity(case, points, spline);
    check_end_conditions(case, points, spline);
}

#[test]
fn thousand_waypoint_quintics_stay_accurate() {
    let open = random_walk::<3>(1000, 3);
    let spline = Spline::new(&open, SplineOptions::open()).expect("open");
    assert_eq!(spline.segment_count(), 999);
    check_all("1000 open", &open, &spline);
    let closed = random_loop::<3>(1000, 4);
    let spline = Spline::new(&closed, SplineOptions::closed()).expect("closed");
    assert_eq!(spline.segment_count(), 1000);
    check_all("1000 closed", &closed, &spline);
    let spline = Spline::new(&closed, SplineOptions::closed().with_degree(9)).expect("closed nonic");
    check_all("1000 closed degree 9", &closed, &spline);
}

/// A zig-zag whose chords alternate between 1 and 1/ratio, shifted by a large common
/// offset (which the construction must not feel).
fn zig_zag(ratio: f64) -> Vec<Vector<3>> {
    let mut points = vec![Vector::<3>::new(1e4, -2e4, 3e4)];
    for k in 0..40 {
        let step = if k % 2 == 0 { 1.0 } else { 1.0 / ratio };
        let angle = 0.7 * k as f64;
        let last = points[points.len() - 1];
        points.push(last + Vector::<3>::new(angle.cos(), angle.sin(), 0.3).normalize() * step);
    }
    points
}

#[test]
fn very_different_chord_lengths_stay_accurate() {
    // Chord ratios up to 10⁴, all supported odd degrees the frame needs: the B-spline Gram
    // system keeps every property at the same tolerances as for even chords.
    for ratio in [1e2, 1e4] {
        let points = zig_zag(ratio);
        for degree in [3, 5, 7, 9] {
            let case = format!("chord ratio {ratio:e}, degree {degree}");
            for options in [
                SplineOptions::open().with_degree(degree),
                SplineOptions::closed().with_degree(degree),
            ] {
                let spline = Spline::new(&points, options).expect(&case);
                check_all(&case, &points, &spline);
            }
        }
    }
}

#[test]
fn short_closed_paths_wrap_their_basis_correctly() {
    // Three waypoints and degree up to 15: the periodic B-splines and the windows of the
    // knot jets wrap around the loop several times.
    let triangle = [
        Vector::<2>::new(0.0, 0.0),
        Vector::<2>::new(1.0, 0.0),
        Vector::<2>::new(0.3, 0.8),
    ];
    for degree in [1, 3, 5, 7, 9, 15] {
        let spline = Spline::new(&triangle, SplineOptions::closed().with_degree(degree)).expect("triangle");
        assert_eq!(spline.segment_count(), 3);
        check_all(&format!("closed triangle degree {degree}"), &triangle, &spline);
    }
}

#[test]
fn lowest_waypoint_counts_give_the_interpolating_polynomial() {
    // An open natural spline through exactly m + 1 waypoints is their polynomial of degree
    // m (τ = 0); a clamped one through m − 1 is fixed by the points and the end slopes.
    let points = random_walk::<3>(3, 8);
    let spline = Spline::new(&points, SplineOptions::open()).expect("quintic through 3");
    check_all("quintic through 3", &points, &spline);
    for k in 0..2 {
        for r in 3..=5 {
            assert_eq!(
                spline.segment_coefficients(k)[r],
                Vector::<3>::zeros(),
                "a_{r} of segment {k}"
            );
        }
    }
    let clamped = SplineOptions::<3>::clamped(Vector::x(), Vector::y()).with_degree(9);
    let spline = Spline::new(&points, clamped).expect("degree 9 clamped through 3");
    check_all("degree 9 clamped through 3", &points, &spline);
    let two = &points[..2];
    let spline = Spline::new(two, clamped.with_degree(7)).expect("septic clamped through 2");
    check_all("septic clamped through 2", two, &spline);
}

#[test]
fn knots_and_chords_describe_the_parametrization() {
    let points = random_walk::<2>(6, 21);
    let spline = Spline::new(&points, SplineOptions::open().with_degree(3)).expect("cubic");
    let chords: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    assert_eq!(spline.chord_lengths(), chords.as_slice());
    let knots = spline.knots();
    assert_eq!(knots[0], 0.0);
    for (k, l) in chords.iter().enumerate() {
        assert!((knots[k + 1] - knots[k] - l).abs() < 1e-15);
        assert_eq!(spline.span(k), *l);
    }
    assert_eq!(spline.waypoints(), points.as_slice());
    assert!(!spline.is_closed());
    assert_eq!(spline.next_segment(4), None);
}

// ---------------------------------------------------------------------------------------
// The reference paths of SPEC-NOTES §4

#[test]
fn s3_closed_quintic_has_14_segments_and_is_c4_across_the_closure() {
    let waypoints = s3_waypoints();
    let spline = Spline::new(&waypoints, SplineOptions::closed()).expect("S3");
    assert_eq!(spline.segment_count(), 14, "last waypoint = first is dropped");
    assert_eq!(spline.waypoints().len(), 14);
    assert_eq!(spline.degree(), 5);
    assert_eq!(spline.continuity(), 4);
    assert_eq!(spline.next_segment(13), Some(0));
    check_all("S3", &waypoints[..14], &spline);
    let knots = spline.knots();
    assert_eq!(knots.len(), 15);
    assert!((knots[14] - spline.total_chord_length()).abs() < 1e-15);
}

#[test]
fn s7_figure_eight_is_closed_and_stays_at_height_0_4() {
    let waypoints = s7_waypoints();
    let spline = Spline::new(&waypoints, SplineOptions::closed()).expect("S7");
    assert_eq!(spline.segment_count(), 12);
    check_all("S7", &waypoints[..12], &spline);
    let mut out = [Vector::<3>::zeros(); 9];
    for k in 0..12 {
        for i in 0..=20 {
            let lambda = spline.span(k) * (i as f64 / 20.0);
            spline.eval(k, lambda, &mut out);
            assert_eq!(out[0].z, 0.4, "segment {k} λ = {lambda}");
            for (r, v) in out.iter().enumerate().skip(1) {
                assert_eq!(v.z, 0.0, "segment {k} λ = {lambda}: z^({r})");
            }
        }
    }
    // It crosses itself at (0, 1.5, 0.4): waypoints 0 and 6 are both there.
    assert!((spline.point(0, 0.0) - Vector::<3>::new(0.0, 1.5, 0.4)).norm() < 1e-15);
    assert!((spline.point(6, 0.0) - Vector::<3>::new(0.0, 1.5, 0.4)).norm() < 1e-15);
}

// ---------------------------------------------------------------------------------------
// The independent witness: scipy

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Whether python3 with scipy is available; if not, explains and (unless
/// PATHFOLLOW_REQUIRE_SCIPY=1) lets the caller skip.
fn scipy_available(test: &str) -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import scipy.interpolate"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        let message = format!(
            "{test}: SKIPPED: python3 with scipy is not available (install with `pip install scipy`); \
             set PATHFOLLOW_REQUIRE_SCIPY=1 to make this a failure"
        );
        assert!(
            std::env::var("PATHFOLLOW_REQUIRE_SCIPY").as_deref() != Ok("1"),
            "{message}"
        );
        eprintln!("{message}");
    }
    ok
}

/// Runs scripts/reference_spline.py on a request; returns (knots, values[s][order]).
fn scipy_reference(request: &serde_json::Value) -> (Vec<f64>, Vec<Vec<Vec<f64>>>) {
    let script = workspace_root().join("scripts/reference_spline.py");
    let mut child = Command::new("python3")
        .arg(&script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python3 starts");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(request.to_string().as_bytes())
        .expect("request written");
    let output = child.wait_with_output().expect("script runs");
    assert!(
        output.status.success(),
        "{} failed: {}",
        script.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    let answer: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON answer");
    let knots = serde_json::from_value(answer["knots"].clone()).expect("knots");
    let values = serde_json::from_value(answer["values"].clone()).expect("values");
    (knots, values)
}

/// Compares the spline with scipy at interior points of every segment, every derivative
/// order below the degree, relative to each order's scale.
fn compare_with_scipy<const P: usize>(
    case: &str,
    waypoints: &[Vector<P>],
    options: SplineOptions<P>,
    ends: serde_json::Value,
) {
    let spline = Spline::new(waypoints, options).expect(case);
    let d = spline.degree();
    let knots = spline.knots();
    let mut at = Vec::new();
    let mut places = Vec::new();
    for (k, start) in knots.iter().take(spline.segment_count()).enumerate() {
        for fraction in [0.1, 0.5, 0.9] {
            at.push(start + fraction * spline.span(k));
            places.push((k, fraction * spline.span(k)));
        }
    }
    let rows: Vec<Vec<f64>> = waypoints.iter().map(|w| w.iter().copied().collect()).collect();
    let request = serde_json::json!({
        "waypoints": rows, "degree": d, "ends": ends, "at": at, "derivatives": d,
    });
    let (scipy_knots, values) = scipy_reference(&request);
    for (a, b) in knots.iter().zip(&scipy_knots) {
        assert!(
            (a - b).abs() <= 1e-13 * knots[knots.len() - 1],
            "{case}: knots {a} vs {b}"
        );
    }
    let scale = derivative_scales(&spline);
    let mut worst = 0.0_f64;
    for ((k, lambda), reference) in places.iter().zip(&values) {
        let ours = derivatives(&spline, *k, *lambda);
        for r in 0..=d {
            let theirs = Vector::<P>::from_column_slice(&reference[r]);
            let error = (ours[r] - theirs).norm() / scale[r].max(1e-300);
            worst = worst.max(error);
            assert!(
                error <= 1e-10,
                "{case}: segment {k} λ = {lambda}: σ^({r}) = {} vs scipy {theirs} (relative {error:e})",
                ours[r]
            );
        }
    }
    eprintln!("{case}: worst relative difference from scipy {worst:e}");
}

#[test]
fn s3_closed_quintic_matches_scipy_periodic_interpolant() {
    if !scipy_available("s3_closed_quintic_matches_scipy_periodic_interpolant") {
        return;
    }
    compare_with_scipy(
        "S3 periodic quintic",
        &s3_waypoints(),
        SplineOptions::closed(),
        "periodic".into(),
    );
}

#[test]
fn open_and_closed_splines_match_scipy() {
    if !scipy_available("open_and_closed_splines_match_scipy") {
        return;
    }
    let walk = random_walk::<3>(12, 99);
    let planar = random_walk::<2>(10, 7);
    compare_with_scipy(
        "natural cubic",
        &walk,
        SplineOptions::open().with_degree(3),
        "natural".into(),
    );
    compare_with_scipy("natural quintic", &walk, SplineOptions::open(), "natural".into());
    compare_with_scipy(
        "natural septic P=2",
        &planar,
        SplineOptions::open().with_degree(7),
        "natural".into(),
    );
    let (start, end) = (Vector::<3>::new(1.0, 0.0, 0.0), Vector::<3>::new(0.0, 0.6, -0.8));
    let clamped = serde_json::json!({"clamped": {"start": [1.0, 0.0, 0.0], "end": [0.0, 0.6, -0.8]}});
    compare_with_scipy(
        "clamped cubic",
        &walk,
        SplineOptions::clamped(start, end).with_degree(3),
        clamped.clone(),
    );
    compare_with_scipy(
        "clamped quintic",
        &walk,
        SplineOptions::clamped(start, end),
        clamped.clone(),
    );
    compare_with_scipy(
        "clamped septic",
        &walk,
        SplineOptions::clamped(start, end).with_degree(7),
        clamped,
    );
    compare_with_scipy(
        "periodic cubic (auto-closed)",
        &random_loop::<3>(11, 5),
        SplineOptions::closed().with_degree(3),
        "periodic".into(),
    );
    compare_with_scipy(
        "periodic septic",
        &random_loop::<2>(13, 6),
        SplineOptions::closed().with_degree(7),
        "periodic".into(),
    );
}

// ---------------------------------------------------------------------------------------
// Bad input

fn rows(points: &[[f64; 3]]) -> Vec<Vec<f64>> {
    points.iter().map(|p| p.to_vec()).collect()
}

const SQUARE: [[f64; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];

#[test]
fn too_few_waypoints_are_refused_with_the_minimum() {
    let open = SplineOptions::<3>::open();
    for count in [0, 1] {
        let err = Spline::<3>::from_rows(&rows(&SQUARE[..count]), open).unwrap_err();
        assert!(
            matches!(err, PathError::TooFewWaypoints { count: c, minimum: 2, .. } if c == count),
            "{err}"
        );
    }
    // An open natural quintic through 2 points is undetermined (any parabola through
    // them with zero energy could be added); 3 suffice. A cubic needs 2.
    let err = Spline::<3>::from_rows(&rows(&SQUARE[..2]), open).unwrap_err();
    assert!(
        matches!(
            err,
            PathError::TooFewWaypoints {
                count: 2,
                minimum: 3,
                ..
            }
        ),
        "{err}"
    );
    assert!(Spline::<3>::from_rows(&rows(&SQUARE[..3]), open).is_ok());
    assert!(Spline::<3>::from_rows(&rows(&SQUARE[..2]), open.with_degree(3)).is_ok());
    // Clamped ends fix the slope, so 2 points do for degrees up to 7 …
    let clamped = SplineOptions::<3>::clamped(Vector::x(), Vector::y());
    assert!(Spline::<3>::from_rows(&rows(&SQUARE[..2]), clamped.with_degree(7)).is_ok());
    // … but not for degree 11 (m = 5 needs m − 1 = 4).
    let err = Spline::<3>::from_rows(&rows(&SQUARE[..3]), clamped.with_degree(11)).unwrap_err();
    assert!(
        matches!(
            err,
            PathError::TooFewWaypoints {
                count: 3,
                minimum: 4,
                ..
            }
        ),
        "{err}"
    );
    // A closed path needs 3 distinct waypoints; a repeated first point does not count.
    let closed = SplineOptions::<3>::closed();
    let back_and_forth = rows(&[SQUARE[0], SQUARE[1], SQUARE[0]]);
    let err = Spline::<3>::from_rows(&back_and_forth, closed).unwrap_err();
    assert!(
        matches!(
            err,
            PathError::TooFewWaypoints {
                count: 2,
                minimum: 3,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("closed"), "{err}");
    assert_eq!(
        Spline::<3>::from_rows(&rows(&SQUARE[..3]), closed).map(|s| s.segment_count()),
        Ok(3)
    );
}

#[test]
fn repeated_consecutive_waypoints_name_both_indices() {
    let points = rows(&[SQUARE[0], SQUARE[1], SQUARE[1], SQUARE[2]]);
    let err = Spline::<3>::from_rows(&points, SplineOptions::open()).unwrap_err();
    assert_eq!(
        err,
        PathError::RepeatedWaypoint {
            first: 1,
            second: 2,
            chord: 0.0
        }
    );
    // The closure pair of a closed path: a last point neither equal to the first nor
    // a proper waypoint away from it.
    let mut points = rows(&SQUARE);
    points.push(vec![1e-11, 0.0, 0.0]);
    let err = Spline::<3>::from_rows(&points, SplineOptions::closed()).unwrap_err();
    assert!(
        matches!(
            err,
            PathError::RepeatedWaypoint {
                first: 4,
                second: 0,
                ..
            }
        ),
        "{err}"
    );
    // Equal to the first within 1e-12 of the extent: dropped, the path closes.
    let mut points = rows(&SQUARE);
    points.push(vec![1e-13, 0.0, 0.0]);
    let spline = Spline::<3>::from_rows(&points, SplineOptions::closed()).expect("closes");
    assert_eq!(spline.segment_count(), 4);
    // All points equal.
    let err = Spline::<3>::from_rows(&rows(&[[2.0; 3]; 5]), SplineOptions::open()).unwrap_err();
    assert!(
        matches!(
            err,
            PathError::RepeatedWaypoint {
                first: 0,
                second: 1,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn non_finite_and_misshapen_rows_name_the_waypoint() {
    let mut points = rows(&SQUARE);
    points[2][1] = f64::NAN;
    let err = Spline::<3>::from_rows(&points, SplineOptions::open()).unwrap_err();
    assert!(
        matches!(err, PathError::NonFiniteWaypoint { index: 2, coordinate: 1, value } if value.is_nan()),
        "{err}"
    );
    points[2][1] = f64::NEG_INFINITY;
    let err = Spline::<3>::from_rows(&points, SplineOptions::open()).unwrap_err();
    assert_eq!(
        err,
        PathError::NonFiniteWaypoint {
            index: 2,
            coordinate: 1,
            value: f64::NEG_INFINITY
        }
    );
    let mut points = rows(&SQUARE);
    points[3].pop();
    let err = Spline::<3>::from_rows(&points, SplineOptions::open()).unwrap_err();
    assert_eq!(
        err,
        PathError::DimensionMismatch {
            index: 3,
            expected: 3,
            found: 2
        }
    );
    // Through `new` as well.
    let mut vectors: Vec<Vector<3>> = SQUARE.iter().map(|p| Vector::<3>::from(*p)).collect();
    vectors[1].z = f64::INFINITY;
    let err = Spline::new(&vectors, SplineOptions::open()).unwrap_err();
    assert!(
        matches!(
            err,
            PathError::NonFiniteWaypoint {
                index: 1,
                coordinate: 2,
                ..
            }
        ),
        "{err}"
    );
    // Extents that overflow.
    let huge = rows(&[[-1.5e308, 0.0, 0.0], [1.5e308, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let err = Spline::<3>::from_rows(&huge, SplineOptions::open()).unwrap_err();
    assert!(
        matches!(
            err,
            PathError::InvalidParameter {
                name: "waypoints",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn bad_degrees_and_end_conditions_are_refused() {
    for degree in [0, 2, 4, 6] {
        let err =
            Spline::<3>::from_rows(&rows(&SQUARE), SplineOptions::open().with_degree(degree)).unwrap_err();
        assert_eq!(err, PathError::EvenDegree { degree });
    }
    let err = Spline::<3>::from_rows(&rows(&SQUARE), SplineOptions::open().with_degree(17)).unwrap_err();
    assert_eq!(
        err,
        PathError::DegreeTooHigh {
            degree: 17,
            maximum: 15
        }
    );
    assert!(Spline::<3>::from_rows(&rows(&SQUARE), SplineOptions::closed().with_degree(15)).is_ok());
    let clamped = SplineOptions::<3>::clamped(Vector::x(), Vector::y());
    let closed_clamped = SplineOptions {
        closed: true,
        ..clamped
    };
    for options in [closed_clamped, clamped.with_degree(1)] {
        let err = Spline::<3>::from_rows(&rows(&SQUARE), options).unwrap_err();
        assert!(
            matches!(err, PathError::InvalidParameter { name: "ends", .. }),
            "{err}"
        );
    }
    let nan_end = SplineOptions::<3>::clamped(Vector::x(), Vector::repeat(f64::NAN));
    let err = Spline::<3>::from_rows(&rows(&SQUARE), nan_end).unwrap_err();
    assert!(
        matches!(err, PathError::InvalidParameter { name: "ends", .. }),
        "{err}"
    );
}

fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0_f64,
        2 => Just(0.0),
        1 => Just(1.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e300),
        1 => Just(-1e-300),
        1 => any::<f64>(),
    ]
}

fn options() -> impl Strategy<Value = SplineOptions<3>> {
    let vector = || prop::array::uniform3(coordinate()).prop_map(Vector::<3>::from);
    let ends = prop_oneof![
        Just(SplineEnds::Natural),
        (vector(), vector()).prop_map(|(start, end)| SplineEnds::Clamped { start, end }),
    ];
    (0..18_usize, any::<bool>(), ends).prop_map(|(degree, closed, ends)| SplineOptions {
        degree,
        closed,
        ends,
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Arbitrary rows (any count, any length, any numbers) and options never panic; a
    /// spline that builds evaluates to finite values that interpolate its waypoints.
    #[test]
    fn arbitrary_rows_never_panic(
        rows in prop::collection::vec(prop::collection::vec(coordinate(), 0..=4), 0..10),
        options in options(),
    ) {
        if let Ok(spline) = Spline::<3>::from_rows(&rows, options) {
            let points = spline.waypoints();
            let mut out = [Vector::<3>::zeros(); 9];
            for k in 0..spline.segment_count() {
                spline.eval(k, spline.span(k), &mut out);
                prop_assert!(out.iter().all(|v| v.iter().all(|x| x.is_finite())));
                let next = points[(k + 1) % points.len()];
                prop_assert!((out[0] - next).norm() <= 1e-9 * extent(points));
            }
        }
    }
}
