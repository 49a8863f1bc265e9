//! The whole-path computations are near-linear in the number of segments: work counts
//! (curve evaluations, through a counting wrapper), not wall-clock times, so the test is
//! as meaningful on a loaded CI machine as on a quiet one.
//!
//! Before the bounding-box tree and the pair formulation of the window, the global
//! search evaluated every segment (samples × n per point) and the whole-path window
//! walked 4096 grid steps per sampled λ*, each locating its u by a linear scan: 1000
//! waypoints took ~40 s in `path info`, 10⁴ did not finish.

use std::sync::atomic::{AtomicUsize, Ordering};

use pathfollow::path::bounds::{Aabb, SegmentTree};
use pathfollow::path::convexity::{ConvexityTest, path_window};
use pathfollow::path::frame::FrameChoice;
use pathfollow::path::projection::{ProjectionSettings, global_search};
use pathfollow::path::spline::{Spline, SplineOptions};
use pathfollow::path::{Curve, FramedPath, Vector};

/// A curve that counts its evaluations (and forwards the search tree, or hides it).
struct Counting<C> {
    inner: C,
    evals: AtomicUsize,
    with_tree: bool,
}

impl<C> Counting<C> {
    fn new(inner: C, with_tree: bool) -> Self {
        Self {
            inner,
            evals: AtomicUsize::new(0),
            with_tree,
        }
    }
    fn take(&self) -> usize {
        self.evals.swap(0, Ordering::Relaxed)
    }
}

impl<const P: usize, C: Curve<P>> Curve<P> for Counting<C> {
    fn segment_count(&self) -> usize {
        self.inner.segment_count()
    }
    fn domain(&self, k: usize) -> (f64, f64) {
        self.inner.domain(k)
    }
    fn is_closed(&self) -> bool {
        self.inner.is_closed()
    }
    fn continuity(&self) -> usize {
        self.inner.continuity()
    }
    fn polynomial_degree(&self) -> Option<usize> {
        self.inner.polynomial_degree()
    }
    fn bounds(&self) -> Option<&SegmentTree<P>> {
        if self.with_tree { self.inner.bounds() } else { None }
    }
    fn bounding_box(&self) -> Option<Aabb<P>> {
        self.inner.bounding_box()
    }
    fn eval(&self, k: usize, lambda: f64, out: &mut [Vector<P>]) {
        self.evals.fetch_add(1, Ordering::Relaxed);
        self.inner.eval(k, lambda, out);
    }
}

/// The wavy closed loop of the spline bench with `count` waypoints.
fn closed_loop(count: usize) -> Spline<3> {
    let points: Vec<Vector<3>> = (0..count)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / count as f64;
            let r = 1.0 + 0.2 * (7.0 * t).sin();
            Vector::<3>::new(r * t.cos(), r * t.sin(), 0.3 * (5.0 * t).cos())
        })
        .collect();
    Spline::new(&points, SplineOptions::closed()).expect("closed loop")
}

/// The open helix-like walk of the spline bench.
fn open_walk(count: usize) -> Spline<3> {
    let points: Vec<Vector<3>> = (0..count)
        .map(|k| {
            let t = 0.05 * k as f64;
            Vector::<3>::new(
                t.cos() + 0.01 * k as f64,
                t.sin(),
                0.002 * k as f64 + 0.1 * (3.0 * t).sin(),
            )
        })
        .collect();
    Spline::new(&points, SplineOptions::open()).expect("open walk")
}

#[test]
fn global_search_looks_at_the_segments_near_the_point_only() {
    let n = 20_000;
    let samples = 64;
    let curve = Counting::new(closed_loop(n), true);
    let blind = Counting::new(closed_loop(n), false);
    let mut worst = 0;
    for i in 0..40 {
        let t = 0.157 * i as f64;
        // On, inside and outside the loop, and far away.
        let r = [0.5, 1.0, 1.3, 40.0][i % 4];
        let y = Vector::<3>::new(r * t.cos(), r * t.sin(), 0.1);
        let p = global_search(&curve, &y, samples);
        worst = worst.max(curve.take());
        if i % 8 == 0 {
            // Pruning changes nothing: the exhaustive search gives the same answer.
            let q = global_search(&blind, &y, samples);
            assert_eq!(
                (p.segment, p.lambda, p.distance),
                (q.segment, q.lambda, q.distance),
                "y = {y:?}"
            );
            assert!(blind.take() >= n * samples);
        }
    }
    eprintln!("global search, {n} segments: at most {worst} evaluations per point");
    // A point sees a handful of segments (those whose boxes are as near as its nearest
    // point), not 20 000: at most 200 segments' worth of samples.
    assert!(
        worst <= 200 * (samples + 110),
        "{worst} evaluations for one point ({n} segments)"
    );
}

/// Evaluations of the squared-distance whole-path window per segment, for `n` segments.
fn window_work(curve: &Counting<Spline<3>>, samples: usize) -> (f64, f64) {
    curve.take();
    let w = path_window(curve, ConvexityTest::SquaredDistance, samples);
    let evals = curve.take();
    (evals as f64 / curve.segment_count() as f64, w.delta_lambda)
}

#[test]
fn whole_path_window_is_linear_in_the_segments() {
    let samples = 8;
    for (small, large) in [
        (
            Counting::new(closed_loop(2_000), true),
            Counting::new(closed_loop(16_000), true),
        ),
        (
            Counting::new(open_walk(2_000), true),
            Counting::new(open_walk(16_000), true),
        ),
    ] {
        let (per_small, w_small) = window_work(&small, samples);
        let (per_large, w_large) = window_work(&large, samples);
        eprintln!(
            "window: {per_small:.0} → {per_large:.0} evaluations per segment (Δλ {w_small} → {w_large})"
        );
        // The same geometry sampled 8× finer has the same window.
        assert!(
            (w_small - w_large).abs() < 1e-3 * w_small,
            "{w_small} vs {w_large}"
        );
        // Per-segment work stays bounded (a log factor at most) as n grows 8×: the old
        // walk was ~4096 × n per sampled λ*.
        assert!(
            per_large < 2.0 * per_small + 50.0,
            "{per_small} → {per_large} evaluations per segment"
        );
        assert!(per_large < 500.0, "{per_large} evaluations per segment");
        let (per_thesis, _) = {
            large.take();
            let _ = path_window(&large, ConvexityTest::Distance, samples);
            (large.take() as f64 / large.segment_count() as f64, ())
        };
        eprintln!("(4.7) window: {per_thesis:.2} evaluations per segment");
        assert!(
            per_thesis < 50.0,
            "(4.7) window: {per_thesis} evaluations per segment"
        );
    }
}

#[test]
fn framed_path_construction_is_linear_in_the_segments() {
    let per_segment = |n: usize| {
        let curve = Counting::new(open_walk(n), true);
        let path = FramedPath::new(curve, FrameChoice::Auto, ProjectionSettings::default()).expect("framed");
        path.curve().take() as f64 / n as f64
    };
    let (small, large) = (per_segment(2_000), per_segment(16_000));
    eprintln!("FramedPath::new: {small:.0} → {large:.0} evaluations per segment");
    // Frame analysis, curvature refinement and arclength tables: a bounded number of
    // evaluations per segment (the floors are shared among segments beyond 64).
    assert!(large <= small * 1.1, "{small} → {large} evaluations per segment");
    assert!(large < 1_000.0, "{large} evaluations per segment");
}
