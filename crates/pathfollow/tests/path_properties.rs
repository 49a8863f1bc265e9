//! Property tests of the path geometry (proptest): on random closed and open quintic
//! splines in R^3,
//!
//! * the global projection finds the nearest point of the whole path (against a dense
//!   search written here), and the bounding-box pruning does not change its answer;
//! * every frame is orthonormal and positively oriented;
//! * tube coordinates invert: y ↦ (η1, ξ1) ↦ σ(λ*(η1)) + Σ ξ_j e_(j+1) = y.
//!
//! Case counts are small (each case builds a spline and a frame) so the file runs in a
//! few seconds under the test profile.

use pathfollow::path::bounds::{Aabb, SegmentTree};
use pathfollow::path::frame::FrameChoice;
use pathfollow::path::projection::{ProjectionSettings, global_search};
use pathfollow::path::spline::{Spline, SplineOptions};
use pathfollow::path::{Curve, FramedPath, TubeMap, Vector};
use proptest::prelude::*;

/// Waypoints on a wobbly loop (closed) or a wobbly arc (open): radius, height and
/// angle perturbed per waypoint, so the curves are varied but regular.
fn waypoints(closed: bool) -> impl Strategy<Value = Vec<Vector<3>>> {
    (5usize..11).prop_flat_map(move |n| {
        prop::collection::vec((-0.25f64..0.25, -0.3f64..0.3, -0.2f64..0.2), n).prop_map(move |noise| {
            let count = noise.len();
            noise
                .iter()
                .enumerate()
                .map(|(k, (dr, dz, dt))| {
                    let span = if closed { std::f64::consts::TAU } else { 4.0 };
                    let t = span * (k as f64 + 0.5 * dt) / count as f64;
                    let r = 1.0 + dr;
                    Vector::<3>::new(r * t.cos(), r * t.sin(), *dz)
                })
                .collect()
        })
    })
}

fn spline(points: &[Vector<3>], closed: bool) -> Spline<3> {
    let options = if closed {
        SplineOptions::closed()
    } else {
        SplineOptions::open()
    };
    Spline::new(points, options).expect("random spline")
}

/// The same curve without its search tree (the exhaustive global search).
struct Blind<'a>(&'a Spline<3>);

impl Curve<3> for Blind<'_> {
    fn segment_count(&self) -> usize {
        self.0.segment_count()
    }
    fn domain(&self, k: usize) -> (f64, f64) {
        self.0.domain(k)
    }
    fn is_closed(&self) -> bool {
        self.0.is_closed()
    }
    fn continuity(&self) -> usize {
        self.0.continuity()
    }
    fn bounds(&self) -> Option<&SegmentTree<3>> {
        None
    }
    fn bounding_box(&self) -> Option<Aabb<3>> {
        self.0.bounding_box()
    }
    fn eval(&self, k: usize, lambda: f64, out: &mut [Vector<3>]) {
        self.0.eval(k, lambda, out);
    }
}

/// The smallest distance over 4000 equally spaced points per segment (ends included).
fn dense_distance(curve: &Spline<3>, y: &Vector<3>) -> f64 {
    let mut best = f64::INFINITY;
    for k in 0..curve.segment_count() {
        let (lo, hi) = curve.domain(k);
        for j in 0..=4000 {
            let l = lo + (hi - lo) * j as f64 / 4000.0;
            best = best.min((y - curve.point(k, l)).norm());
        }
    }
    best
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn global_projection_is_the_nearest_point(
        points in waypoints(true),
        closed in any::<bool>(),
        (x, yy, z) in (-2.0f64..2.0, -2.0f64..2.0, -1.0f64..1.0),
    ) {
        let points = if closed { points } else { points[..points.len() - 1].to_vec() };
        let curve = spline(&points, closed);
        let y = Vector::<3>::new(x, yy, z);
        let g = global_search(&curve, &y, 64);
        let dense = dense_distance(&curve, &y);
        // Never farther than the dense search (the refinement is exact to rounding),
        // and the dense search is within its own spacing² of the true minimum.
        prop_assert!(g.distance <= dense + 1e-12, "global {} vs dense {}", g.distance, dense);
        prop_assert!(g.distance >= dense - 1e-6, "global {} below dense {}", g.distance, dense);
        prop_assert!(((y - curve.point(g.segment, g.lambda)).norm() - g.distance).abs() < 1e-12);
        // Pruning by boxes returns exactly the exhaustive answer.
        let e = global_search(&Blind(&curve), &y, 64);
        prop_assert_eq!((g.segment, g.lambda, g.distance), (e.segment, e.lambda, e.distance));
    }

    #[test]
    fn frames_are_orthonormal_and_positive(
        points in waypoints(true),
        choice in prop::sample::select(vec![FrameChoice::Auto, FrameChoice::RotationMinimizing]),
        at in (0usize..64, 0.0f64..1.0),
    ) {
        let curve = spline(&points, true);
        let path = FramedPath::new(curve, choice, ProjectionSettings::default()).expect("frame");
        let curve = path.curve();
        let k = at.0 % curve.segment_count();
        let lambda = at.1 * curve.span(k);
        let jet = path.frame().eval_at(curve, k, lambda);
        for i in 0..3 {
            for j in 0..3 {
                let expected = if i == j { 1.0 } else { 0.0 };
                prop_assert!((jet.e[i].dot(&jet.e[j]) - expected).abs() < 1e-12, "e{} · e{} at {}, {}", i + 1, j + 1, k, lambda);
                // d/dλ ⟨e_i, e_j⟩ = 0: the derivatives are skew in the frame.
                let skew = jet.de[i].dot(&jet.e[j]) + jet.e[i].dot(&jet.de[j]);
                prop_assert!(skew.abs() < 1e-9 * (1.0 + jet.de[i].norm() + jet.de[j].norm()), "e{}' skew", i + 1);
            }
        }
        prop_assert!((jet.e[0].cross(&jet.e[1]).dot(&jet.e[2]) - 1.0).abs() < 1e-12, "orientation");
        let mut d = [Vector::<3>::zeros(); 2];
        curve.eval(k, lambda, &mut d);
        prop_assert!((jet.e[0] - d[1] / d[1].norm()).norm() < 1e-12, "e1 = σ'/‖σ'‖");
    }

    #[test]
    fn tube_coordinates_invert(
        points in waypoints(true),
        closed in any::<bool>(),
        at in (0usize..64, 0.05f64..0.95),
        offset in (-0.03f64..0.03, -0.03f64..0.03),
    ) {
        let points = if closed { points } else { points[..points.len() - 1].to_vec() };
        let curve = spline(&points, closed);
        let path = FramedPath::new(curve, FrameChoice::Auto, ProjectionSettings::default()).expect("frame");
        let curve = path.curve();
        let k = at.0 % curve.segment_count();
        let lambda = at.1 * curve.span(k);
        // A point near the path, off it along the frame's normals.
        let jet = path.frame().eval_at(curve, k, lambda);
        let y = curve.point(k, lambda) + jet.e[1] * offset.0 + jet.e[2] * offset.1;
        let mut warm = path.start(&y);
        let c = path.evaluate(&mut warm, &y, &Vector::<3>::zeros()).expect("inside the tube");
        // η1 ↦ (k*, λ*) by the inverse arclength map, then back to y with ξ1.
        let (k2, l2) = path.arclength().locate(curve, c.eta1());
        let frame = path.frame().eval_at(curve, k2, l2);
        let back = curve.point(k2, l2) + frame.e[1] * c.yhat[1] + frame.e[2] * c.yhat[2];
        prop_assert!((back - y).norm() < 1e-9, "y {:?} → ŷ {:?} → {:?}", y, c.yhat, back);
        // And ξ1 is the offset put in (the projection of a point on the normal plane).
        prop_assert!((c.yhat[1] - offset.0).abs() < 1e-9 && (c.yhat[2] - offset.1).abs() < 1e-9);
    }
}
