//! Polylines (Remark 4.2.4) and their corner blends (`path::polyline`, `path::blend`).
//!
//! Checked numerically, not trusted from the construction: the legs and corners; the
//! blended curve's continuity across every junction (σ … σ⁗ to 1e-9 of their scale); the
//! blend's derivatives against finite differences; the distance from each corner point to
//! the blended curve against the tolerance (dense sampling, refined), and the distance of
//! every sampled point of the blended curve to the polyline; the cap at half a leg; the
//! errors naming the waypoint; path files with kind = "polyline" framed on straight legs.

use std::f64::consts::PI;

use pathfollow::path::blend::{BlendedPolyline, MIN_BLEND_SPEED};
use pathfollow::path::frame::{FrameChoice, FrameKind};
use pathfollow::path::polyline::Polyline;
use pathfollow::path::projection::ProjectionSettings;
use pathfollow::path::{Curve, FramedPath, MAX_DERIVATIVE, PathError, TubeMap, Vector};
use proptest::prelude::*;

type V3 = Vector<3>;

fn v3(x: f64, y: f64, z: f64) -> V3 {
    V3::new(x, y, z)
}

fn eval<const P: usize, C: Curve<P>>(c: &C, k: usize, lambda: f64) -> [Vector<P>; MAX_DERIVATIVE + 1] {
    let mut out = [Vector::<P>::zeros(); MAX_DERIVATIVE + 1];
    c.eval(k, lambda, &mut out);
    out
}

/// Distance from `y` to the polyline (its legs as closed segments).
fn distance_to_polyline<const P: usize>(poly: &Polyline<P>, y: &Vector<P>) -> f64 {
    poly.legs()
        .iter()
        .map(|l| {
            let t = (y - l.start).dot(&l.direction).clamp(0.0, l.length);
            (l.start + l.direction * t - y).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// min over the segment of ‖σ(λ) − c‖: dense samples, then golden-section refinement.
fn distance_to_segment<const P: usize, C: Curve<P>>(c: &C, k: usize, point: &Vector<P>) -> f64 {
    let (a, b) = c.domain(k);
    let f = |l: f64| (c.point(k, l) - point).norm();
    let n = 2000;
    let h = (b - a) / n as f64;
    let i = (0..=n)
        .min_by(|i, j| f(a + *i as f64 * h).total_cmp(&f(a + *j as f64 * h)))
        .unwrap();
    let (mut lo, mut hi) = (
        (a + (i as f64 - 1.0) * h).max(a),
        (a + (i as f64 + 1.0) * h).min(b),
    );
    for _ in 0..100 {
        let m1 = lo + (hi - lo) / 3.0;
        let m2 = hi - (hi - lo) / 3.0;
        if f(m1) < f(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    f(0.5 * (lo + hi))
}

/// Every junction of the curve (k, next) matches in σ … σ⁗ to 1e-9 of each order's
/// scale (the largest value of that derivative over the two segments); returns the
/// largest relative jump of orders 0..=4 and the smallest relative jump of order 5 at a
/// blend (which should not be continuous: the curve is C⁴, not more).
fn junction_jumps<const P: usize, C: Curve<P>>(c: &C) -> (f64, f64) {
    let mut worst: f64 = 0.0;
    let mut fifth = f64::INFINITY;
    for k in 0..c.segment_count() {
        let Some(next) = c.next_segment(k) else {
            continue;
        };
        let end = eval(c, k, c.domain(k).1);
        let start = eval(c, next, c.domain(next).0);
        let scale = |r: usize| {
            let mut s: f64 = 0.0;
            for seg in [k, next] {
                let (a, b) = c.domain(seg);
                for i in 0..=64 {
                    s = s.max(eval(c, seg, a + (b - a) * i as f64 / 64.0)[r].norm());
                }
            }
            s
        };
        for r in 0..=5 {
            let jump = (end[r] - start[r]).norm();
            let s = scale(r);
            if r <= 4 {
                let rel = jump / s.max(f64::MIN_POSITIVE);
                assert!(
                    jump <= 1e-9 * s || jump < 1e-300,
                    "junction {k}→{next}: σ^({r}) jumps by {jump:e} (scale {s:e})"
                );
                worst = worst.max(if s > 0.0 { rel } else { 0.0 });
            } else if s > 0.0 {
                fifth = fifth.min(jump / s);
            }
        }
    }
    (worst, fifth)
}

fn square(side: f64) -> Vec<V3> {
    vec![
        v3(0.45, -side / 2.0, 0.2),
        v3(0.45 + side, -side / 2.0, 0.2),
        v3(0.45 + side, side / 2.0, 0.2),
        v3(0.45, side / 2.0, 0.2),
    ]
}

// ---------------------------------------------------------------------------------------
// The polyline

#[test]
fn polyline_legs_are_unit_speed_on_the_arclength_and_the_corners_are_listed() {
    let w = vec![
        v3(0.0, 0.0, 0.0),
        v3(3.0, 0.0, 0.0),
        v3(3.0, 4.0, 0.0),
        v3(3.0, 4.0, 12.0),
    ];
    let p = Polyline::new(&w, false).expect("polyline");
    assert_eq!(p.segment_count(), 3);
    assert_eq!(p.continuity(), 0);
    assert_eq!(p.domain(0), (0.0, 3.0));
    assert_eq!(p.domain(1), (3.0, 7.0));
    assert_eq!(p.domain(2), (7.0, 19.0));
    assert_eq!(p.length(), 19.0);
    let d = eval(&p, 1, 5.0);
    assert!((d[0] - v3(3.0, 2.0, 0.0)).norm() < 1e-15);
    assert!((d[1] - v3(0.0, 1.0, 0.0)).norm() < 1e-15);
    assert!(d[2..].iter().all(|x| x.norm() == 0.0));
    // The legs meet at the waypoints.
    for k in 0..2 {
        let a = p.point(k, p.domain(k).1);
        let b = p.point(k + 1, p.domain(k + 1).0);
        assert!((a - b).norm() < 1e-15 && (a - w[k + 1]).norm() < 1e-15);
    }
    let legs = p.legs();
    assert_eq!(legs.len(), 3);
    assert_eq!((legs[2].start, legs[2].end, legs[2].length), (w[2], w[3], 12.0));
    let corners = p.corners();
    assert_eq!(corners.iter().map(|c| c.waypoint).collect::<Vec<_>>(), [1, 2]);
    for c in &corners {
        assert!((c.angle - PI / 2.0).abs() < 1e-15, "turn {}", c.angle);
        assert_eq!((c.incoming, c.outgoing), (c.waypoint - 1, c.waypoint));
    }
    // A closed square: four corners, waypoint 0 among them; collinear waypoints are none.
    let mut sq = square(0.04);
    sq.insert(1, v3(0.47, -0.02, 0.2));
    let closed = Polyline::new(&sq, true).expect("closed");
    assert_eq!(closed.segment_count(), 5);
    let c = closed.corners();
    assert_eq!(c.iter().map(|c| c.waypoint).collect::<Vec<_>>(), [0, 2, 3, 4]);
    assert_eq!((c[0].incoming, c[0].outgoing), (4, 0));
    assert!((closed.length() - 0.16).abs() < 1e-15);
    // A closed polyline whose last waypoint repeats the first drops it.
    let mut again = square(0.04);
    again.push(again[0]);
    assert_eq!(Polyline::new(&again, true).expect("closed").segment_count(), 4);
}

#[test]
fn degenerate_polylines_are_errors_naming_the_waypoint() {
    let w = vec![
        v3(0.0, 0.0, 0.0),
        v3(1.0, 0.0, 0.0),
        v3(1.0, 0.0, 0.0),
        v3(1.0, 1.0, 0.0),
    ];
    let e = Polyline::new(&w, false).unwrap_err();
    assert!(
        matches!(
            e,
            PathError::RepeatedWaypoint {
                first: 1,
                second: 2,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("waypoints 1 and 2 coincide"), "{e}");
    assert!(e.to_string().contains("segment 1"), "{e}");
    let e = Polyline::new(&w[..1], false).unwrap_err();
    assert!(
        matches!(
            e,
            PathError::TooFewWaypoints {
                count: 1,
                minimum: 2,
                ..
            }
        ),
        "{e:?}"
    );
    let e = Polyline::new(&w[..2], true).unwrap_err();
    assert!(
        matches!(
            e,
            PathError::TooFewWaypoints {
                count: 2,
                minimum: 3,
                ..
            }
        ),
        "{e:?}"
    );
    let mut bad = square(1.0);
    bad[2].y = f64::NAN;
    let e = Polyline::new(&bad, false).unwrap_err();
    assert!(
        matches!(
            e,
            PathError::NonFiniteWaypoint {
                index: 2,
                coordinate: 1,
                ..
            }
        ),
        "{e:?}"
    );
    let e = Polyline::<3>::from_rows(&[vec![0.0, 0.0, 0.0], vec![1.0, 0.0]], false).unwrap_err();
    assert!(
        matches!(
            e,
            PathError::DimensionMismatch {
                index: 1,
                found: 2,
                ..
            }
        ),
        "{e:?}"
    );
    // The closing pair of a closed polyline.
    let near = vec![
        v3(0.0, 0.0, 0.0),
        v3(1.0, 0.0, 0.0),
        v3(1.0, 1.0, 0.0),
        v3(1e-11, 0.0, 0.0),
    ];
    let e = Polyline::new(&near, true).unwrap_err();
    assert!(
        matches!(
            e,
            PathError::RepeatedWaypoint {
                first: 3,
                second: 0,
                ..
            }
        ),
        "{e:?}"
    );
    // Bad tolerances.
    let p = Polyline::new(&square(1.0), true).unwrap();
    for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = BlendedPolyline::new(p.clone(), t).unwrap_err();
        assert!(
            matches!(
                e,
                PathError::InvalidParameter {
                    name: "corner_tolerance",
                    ..
                }
            ),
            "{e:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// The blend

#[test]
fn blended_corners_are_c4_and_their_derivatives_are_exact() {
    // A non-planar zig-zag with turns from 20° to 160°, open and closed.
    let w = vec![
        v3(0.0, 0.0, 0.0),
        v3(0.1, 0.0, 0.0),
        v3(0.2, 0.035, 0.01),
        v3(0.12, 0.06, 0.03),
        v3(0.2, 0.07, 0.05),
        v3(0.15, 0.15, 0.02),
    ];
    for closed in [false, true] {
        let b = BlendedPolyline::new(Polyline::new(&w, closed).unwrap(), 2e-3).unwrap();
        assert_eq!(b.continuity(), 4);
        let (worst, fifth) = junction_jumps(&b);
        println!(
            "closed = {closed}: {} segments, {} blends; largest relative jump of σ…σ⁗ at a junction {worst:.1e}, \
             smallest of σ^(5) {fifth:.2}",
            b.segment_count(),
            b.blends().len()
        );
        assert!(worst < 1e-9);
        assert!(fifth > 1e-3, "σ^(5) should jump at a blend's ends (C⁴, not C⁵)");
        // Finite differences of σ^(r) against σ^(r+1) inside every blend.
        for blend in b.blends() {
            let k = blend.segment;
            let (lo, hi) = b.domain(k);
            for i in 1..8 {
                let l = lo + (hi - lo) * i as f64 / 8.0;
                let h = (hi - lo) * 1e-4;
                let (dp, dm, d) = (eval(&b, k, l + h), eval(&b, k, l - h), eval(&b, k, l));
                for r in 0..MAX_DERIVATIVE {
                    let fd = (dp[r] - dm[r]) / (2.0 * h);
                    let scale = (0..=16)
                        .map(|j| eval(&b, k, lo + (hi - lo) * j as f64 / 16.0)[r + 1].norm())
                        .fold(0.0, f64::max);
                    let err = (fd - d[r + 1]).norm();
                    assert!(
                        err <= 1e-6 * scale,
                        "blend at waypoint {}: σ^({}) vs the difference of σ^({r}): {err:e} (scale {scale:e})",
                        blend.waypoint,
                        r + 1
                    );
                }
                // Degree 8: σ^(9) would be zero; order 8 is constant.
                assert!((dp[8] - dm[8]).norm() <= 1e-9 * d[8].norm());
            }
        }
    }
}

#[test]
fn the_blend_passes_each_corner_at_the_tolerance_and_stays_within_it() {
    let w = vec![
        v3(0.0, 0.0, 0.0),
        v3(0.1, 0.0, 0.0),
        v3(0.2, 0.035, 0.01),
        v3(0.12, 0.06, 0.03),
        v3(0.2, 0.07, 0.05),
        v3(0.15, 0.15, 0.02),
        v3(0.15, 0.3, 0.02),
    ];
    let tolerance = 1e-3;
    let poly = Polyline::new(&w, false).unwrap();
    let b = BlendedPolyline::new(poly.clone(), tolerance).unwrap();
    assert_eq!(b.blends().len(), 5);
    for blend in b.blends() {
        assert!(!blend.capped);
        let measured = distance_to_segment(&b, blend.segment, &blend.corner);
        // The closed form of the module docs: δ·(35/128)·sin(θ/2).
        let closed_form = blend.cut * 35.0 / 128.0 * (blend.angle / 2.0).sin();
        println!(
            "waypoint {}: turn {:.4} rad, cut δ = {:.4e} m, distance corner–curve {measured:.9e} m \
             (tolerance {tolerance:e}, reported {:.9e}, closed form {closed_form:.9e})",
            blend.waypoint, blend.angle, blend.cut, blend.deviation
        );
        assert!(
            (measured - tolerance).abs() <= 1e-6 * tolerance,
            "{measured} vs {tolerance}"
        );
        assert!((blend.deviation - tolerance).abs() <= 1e-9 * tolerance);
        assert!((closed_form - tolerance).abs() <= 1e-9 * tolerance);
        // No other part of the curve comes closer to the corner.
        for k in 0..b.segment_count() {
            assert!(distance_to_segment(&b, k, &blend.corner) >= measured * (1.0 - 1e-9));
        }
    }
    // Every point of the blended curve is within the tolerance of the polyline.
    let mut largest: f64 = 0.0;
    for k in 0..b.segment_count() {
        let (lo, hi) = b.domain(k);
        for i in 0..=400 {
            let y = b.point(k, lo + (hi - lo) * i as f64 / 400.0);
            largest = largest.max(distance_to_polyline(&poly, &y));
        }
    }
    println!(
        "largest distance of the blended curve to the polyline: {largest:.6e} m (tolerance {tolerance:e})"
    );
    assert!(largest <= tolerance * (1.0 + 1e-12));
    assert!(largest > 0.5 * tolerance);
    // The λ axis is the polyline's: the straight pieces sit where the legs are.
    let total = b.domain(b.segment_count() - 1).1;
    assert!((total - poly.length()).abs() < 1e-14);
}

#[test]
fn short_legs_cap_the_cut_at_half_a_leg_and_then_deviate_less() {
    // A 2 mm jog between two long legs: with 1 mm tolerance the cuts would be ~3.7 mm.
    let w = vec![
        v3(0.0, 0.0, 0.0),
        v3(0.1, 0.0, 0.0),
        v3(0.1, 0.002, 0.0),
        v3(0.2, 0.002, 0.0),
    ];
    let tolerance = 1e-3;
    let b = BlendedPolyline::new(Polyline::new(&w, false).unwrap(), tolerance).unwrap();
    assert_eq!(b.blends().len(), 2);
    for blend in b.blends() {
        assert!(blend.capped);
        assert!((blend.cut - 1e-3).abs() < 1e-15, "cut {}", blend.cut);
        let measured = distance_to_segment(&b, blend.segment, &blend.corner);
        println!(
            "capped corner {}: cut {:.3e} m, distance {measured:.6e} m < tolerance {tolerance:e}",
            blend.waypoint, blend.cut
        );
        assert!(measured < tolerance && (measured - blend.deviation).abs() < 1e-9 * tolerance);
    }
    // The jog's straight piece is used up: the two blends meet directly, still C⁴.
    assert_eq!(b.segment_count(), 4);
    assert!(b.segment_blend(1).is_some() && b.segment_blend(2).is_some());
    let (worst, _) = junction_jumps(&b);
    assert!(worst < 1e-9);
    assert!(b.max_deviation() < tolerance);
}

#[test]
fn near_reversals_blend_or_are_refused_naming_the_corner() {
    let corner = |angle: f64| {
        let (s, c) = angle.sin_cos();
        vec![v3(-1.0, 0.0, 0.0), v3(0.0, 0.0, 0.0), v3(c, s, 0.0)]
    };
    // Turn by π − 0.01: blends, passing the corner at the tolerance.
    let b = BlendedPolyline::new(Polyline::new(&corner(PI - 0.01), false).unwrap(), 1e-3).unwrap();
    let blend = b.blends()[0];
    let measured = distance_to_segment(&b, blend.segment, &blend.corner);
    println!(
        "turn π − 0.01: distance {measured:.9e}, min speed {:.3e}",
        (0..=100)
            .map(|i| {
                let (lo, hi) = b.domain(blend.segment);
                eval(&b, blend.segment, lo + (hi - lo) * i as f64 / 100.0)[1].norm()
            })
            .fold(f64::INFINITY, f64::min)
    );
    assert!((measured - 1e-3).abs() < 1e-9);
    let framed = FramedPath::new(b, FrameChoice::Auto, ProjectionSettings::default()).expect("frame");
    assert_eq!(framed.frame_report().kind, FrameKind::Planar);
    // Turn by π − 1e-4: refused at waypoint 1.
    let e = BlendedPolyline::new(Polyline::new(&corner(PI - 1e-4), false).unwrap(), 1e-3).unwrap_err();
    match &e {
        PathError::CornerReversal {
            waypoint,
            angle,
            margin,
        } => {
            assert_eq!(*waypoint, 1);
            assert!((angle - (PI - 1e-4)).abs() < 1e-12);
            assert!((margin - 2.0 * MIN_BLEND_SPEED).abs() < 1e-8, "{margin}");
        }
        _ => panic!("{e:?}"),
    }
    assert!(e.to_string().contains("waypoint 1"), "{e}");
    // A full reversal too.
    let e = BlendedPolyline::new(
        Polyline::new(&[v3(0.0, 0.0, 0.0), v3(1.0, 0.0, 0.0), v3(0.5, 0.0, 0.0)], false).unwrap(),
        1e-3,
    )
    .unwrap_err();
    assert!(
        matches!(e, PathError::CornerReversal { waypoint: 1, .. }),
        "{e:?}"
    );
}

#[test]
fn unblended_corners_are_refused_by_the_framed_path() {
    let p = Polyline::new(&square(0.04), true).unwrap();
    let e = FramedPath::new(p, FrameChoice::Auto, ProjectionSettings::default()).unwrap_err();
    assert!(
        matches!(
            e,
            PathError::NotSmooth {
                continuity: 0,
                needed: 3,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("blend the corners"), "{e}");
}

// ---------------------------------------------------------------------------------------
// Path files

const SQUARE: &str = r#"
[path]
kind = "polyline"
closed = true
corner_tolerance = 0.002
waypoints = [[0.45, -0.02, 0.2], [0.49, -0.02, 0.2], [0.49, 0.02, 0.2], [0.45, 0.02, 0.2]]
"#;

#[test]
fn a_square_path_file_loads_and_is_followable_on_its_straight_legs() {
    let loaded = pathfollow::path::file::parse("square.toml", SQUARE).expect("square");
    let pathfollow::path::file::PathByDimension::P3(path) = &loaded.path else {
        panic!("not in R^3");
    };
    assert_eq!(path.curve().kind_name(), "polyline");
    assert_eq!(path.curve().blended(), Some(true));
    assert_eq!(path.curve().segment_count(), 8);
    assert_eq!(path.frame_report().kind, FrameKind::Planar);
    // Each 90° blend (cut ≈ 10.3 mm for 2 mm) is about 2.2 mm shorter than its corner.
    assert!(
        path.length() < 0.16 && path.length() > 0.145,
        "length {}",
        path.length()
    );
    // Tube coordinates on a straight leg (1 mm inside the square) and at a corner blend.
    for y in [v3(0.47, -0.019, 0.2), v3(0.4885, 0.0185, 0.201)] {
        let mut warm = path.start(&y);
        let t = path
            .evaluate(&mut warm, &y, &V3::zeros())
            .expect("inside the tube");
        let p = t.projection;
        let on = path.curve().point(p.segment, p.lambda);
        assert!(((y - on).norm() - t.yhat.rows(1, 2).norm()).abs() < 1e-12);
        println!(
            "y = {y:?}: segment {}, η1 = {:.6}, ‖ξ1‖ = {:.3e}",
            p.segment,
            t.eta1(),
            t.yhat.rows(1, 2).norm()
        );
    }
    // A non-planar polyline: the rotation-minimizing frame, also on straight legs.
    let skew = r#"
        [path]
        kind = "polyline"
        waypoints = [[0.4, 0.0, 0.2], [0.5, 0.0, 0.2], [0.5, 0.1, 0.2], [0.5, 0.1, 0.3]]
    "#;
    let loaded = pathfollow::path::file::parse("skew.toml", skew).expect("skew");
    let pathfollow::path::file::PathByDimension::P3(path) = &loaded.path else {
        panic!("not in R^3");
    };
    assert_eq!(path.frame_report().kind, FrameKind::RotationMinimizing);
}

#[test]
fn polyline_path_file_errors_name_the_key() {
    let cases = [
        (
            SQUARE.replace("corner_tolerance = 0.002", "corner_tolerance = -1.0"),
            "path.corner_tolerance",
            "positive",
        ),
        (
            SQUARE.replace("closed = true", "closed = true\ncorners = \"stop\""),
            "path.corner_tolerance",
            "blended",
        ),
        (
            SQUARE.replace("corner_tolerance = 0.002", "corners = \"stop\""),
            "path.corners",
            "C^0",
        ),
        (
            SQUARE.replace("[0.49, 0.02, 0.2], [0.45", "[0.49, -0.02, 0.2], [0.45"),
            "path.waypoints[2]",
            "coincide",
        ),
        (
            SQUARE.replace(
                "[0.49, 0.02, 0.2], [0.45, 0.02, 0.2]",
                "[0.41, -0.02, 0.2], [0.45, 0.02, 0.2]",
            ),
            "path.waypoints[1]",
            "reversal",
        ),
        (
            SQUARE.replace("closed = true", "degree = 5"),
            "path.degree",
            "does not apply",
        ),
        (
            SQUARE.replace("kind = \"polyline\"", "kind = \"polyline\"\nprogram = \"a.nc\""),
            "path.program",
            "does not apply",
        ),
    ];
    for (text, key, needle) in cases {
        let e = pathfollow::path::file::parse("square.toml", &text).unwrap_err();
        println!("{e}");
        assert_eq!(e.key, key, "{e}");
        assert!(e.message.contains(needle), "{e}");
        assert!(e.line > 0, "{e}");
    }
}

// ---------------------------------------------------------------------------------------
// Random polylines

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random non-degenerate polylines (turns below the reversal limit): each corner's
    /// deviation is at most the tolerance, equal to it where not capped, and the dense
    /// curve stays within it of the polyline; the junctions are C⁴.
    #[test]
    fn random_polylines_blend_within_the_tolerance(
        steps in prop::collection::vec((0.002f64..0.2, -2.9f64..2.9, -1.0f64..1.0), 2..8),
        tolerance in 1e-4f64..5e-3,
    ) {
        let mut w = vec![V3::zeros()];
        let mut heading = 0.0f64;
        for (length, turn, climb) in &steps {
            heading += turn;
            let last = w[w.len() - 1];
            let d = v3(heading.cos(), heading.sin(), *climb).normalize();
            w.push(last + d * *length);
        }
        let poly = Polyline::new(&w, false).unwrap();
        let b = match BlendedPolyline::new(poly.clone(), tolerance) {
            Ok(b) => b,
            Err(PathError::CornerReversal { .. }) => return Ok(()),
            Err(e) => panic!("{e}"),
        };
        for blend in b.blends() {
            let measured = distance_to_segment(&b, blend.segment, &blend.corner);
            prop_assert!(measured <= tolerance * (1.0 + 1e-6), "{measured} > {tolerance}");
            if !blend.capped {
                prop_assert!((measured - tolerance).abs() <= 1e-6 * tolerance);
            }
        }
        for k in 0..b.segment_count() {
            let (lo, hi) = b.domain(k);
            for i in 0..=50 {
                let y = b.point(k, lo + (hi - lo) * i as f64 / 50.0);
                prop_assert!(distance_to_polyline(&poly, &y) <= tolerance * (1.0 + 1e-9));
            }
        }
        junction_jumps(&b);
    }
}
