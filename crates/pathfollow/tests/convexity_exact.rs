//! The conservative whole-path window (E4, squared distance) is the minimum of the
//! window over the continuum of λ*, not over a grid of it: checked against an
//! independent computation written here from the definition, by a different method
//! (a walk from each λ* with bisection on the defining condition, over a dense λ* grid
//! that is zoomed in around its smallest value), on the ellipse of Example 2 and on
//! splines.
//!
//! The window at u* is min over both sides of the first offset δ where
//! ⟨σ(u*) − σ(u* ± δ), σ''(u* ± δ)⟩ ≥ ‖σ'(u* ± δ)‖² (at most half the period of a
//! closed path; an open path's end does not bound it).

mod common;

use pathfollow::path::Curve;
use pathfollow::path::Vector;
use pathfollow::path::analytic::Ellipse;
use pathfollow::path::convexity::{ConvexityTest, path_window, window_at};
use pathfollow::path::spline::{Spline, SplineOptions};

/// The curve as one function of the global parameter u (own bookkeeping, on purpose not
/// the library's).
struct Unrolled<'a, const P: usize, C: Curve<P>> {
    curve: &'a C,
    starts: Vec<f64>,
}

impl<'a, const P: usize, C: Curve<P>> Unrolled<'a, P, C> {
    fn new(curve: &'a C) -> Self {
        let mut starts = vec![0.0];
        for k in 0..curve.segment_count() {
            let last = starts[starts.len() - 1];
            starts.push(last + curve.span(k));
        }
        Self { curve, starts }
    }
    fn total(&self) -> f64 {
        self.starts[self.starts.len() - 1]
    }
    /// σ, σ', σ'' at u; `None` outside an open curve.
    fn at(&self, u: f64) -> Option<[Vector<P>; 3]> {
        let u = if self.curve.is_closed() {
            u.rem_euclid(self.total())
        } else if (0.0..=self.total()).contains(&u) {
            u
        } else {
            return None;
        };
        let mut k = 0;
        while k + 1 < self.curve.segment_count() && u > self.starts[k + 1] {
            k += 1;
        }
        let mut d = [Vector::<P>::zeros(); 3];
        self.curve
            .eval(k, self.curve.domain(k).0 + u - self.starts[k], &mut d);
        Some(d)
    }
    /// The defining condition at offset δ from u*: ≥ 0 where the test fails.
    fn condition(&self, star: &Vector<P>, u: f64) -> Option<f64> {
        self.at(u).map(|d| (star - d[0]).dot(&d[2]) - d[1].norm_squared())
    }
    /// The window at u*, walking with `step` and bisecting each crossing to 1e-14.
    fn window(&self, u_star: f64, step: f64) -> f64 {
        let limit = if self.curve.is_closed() {
            0.5 * self.total()
        } else {
            self.total()
        };
        let star = self.at(u_star).expect("on the curve")[0];
        let mut best = limit;
        for side in [1.0, -1.0] {
            let mut previous = 0.0;
            let mut delta = step;
            while delta < best {
                match self.condition(&star, u_star + side * delta) {
                    None => break,
                    Some(c) if c >= 0.0 => {
                        let (mut lo, mut hi) = (previous, delta);
                        while hi - lo > 1e-14 {
                            let mid = 0.5 * (lo + hi);
                            if self
                                .condition(&star, u_star + side * mid)
                                .is_some_and(|c| c >= 0.0)
                            {
                                hi = mid;
                            } else {
                                lo = mid;
                            }
                        }
                        best = best.min(lo);
                        break;
                    }
                    Some(_) => {}
                }
                previous = delta;
                delta += step;
            }
        }
        best
    }
    /// min over u* of the window: a dense grid of u*, then three zooms (×1/40 each) around
    /// the smallest grid value.
    fn minimum(&self, grid: usize, step: f64) -> (f64, f64) {
        let (mut lo, mut hi) = (0.0, self.total());
        let mut best = (f64::INFINITY, 0.0);
        for _ in 0..4 {
            let h = (hi - lo) / grid as f64;
            for i in 0..=grid {
                let u = lo + h * i as f64;
                if !self.curve.is_closed() && !(0.0..=self.total()).contains(&u) {
                    continue;
                }
                let w = self.window(u, step);
                if w < best.0 {
                    best = (w, u);
                }
            }
            lo = best.1 - 2.0 * h;
            hi = best.1 + 2.0 * h;
        }
        best
    }
}

/// path_window against the independent minimum, and against the library's own window
/// at the λ* it reports.
fn check<const P: usize, C: Curve<P>>(name: &str, curve: &C, grid: usize, step: f64) {
    let reference = Unrolled::new(curve);
    let (expected, at) = reference.minimum(grid, step);
    let got = path_window(curve, ConvexityTest::SquaredDistance, 64);
    assert!(
        (got.delta_lambda - expected).abs() < 1e-6,
        "{name}: path_window Δλ = {} at segment {} λ* = {}, independent minimum {expected} at u* = {at}",
        got.delta_lambda,
        got.segment,
        got.lambda
    );
    // The reported λ* is where the window is that small (the library's per-λ* walk,
    // which has its own 1/4096 grid, may only find it larger by that resolution).
    let there = window_at(curve, ConvexityTest::SquaredDistance, got.segment, got.lambda);
    assert!(
        (there - got.delta_lambda).abs() < 1e-6,
        "{name}: window at the reported λ* is {there}, Δλ = {}",
        got.delta_lambda
    );
    // Conservative: not above any window at a grid λ*.
    for k in 0..curve.segment_count() {
        let (lo, hi) = curve.domain(k);
        for j in 0..16 {
            let l = lo + (hi - lo) * j as f64 / 16.0;
            let w = window_at(curve, ConvexityTest::SquaredDistance, k, l);
            assert!(
                got.delta_lambda <= w + 1e-12,
                "{name}: Δλ {} above the window {w} at {k}, {l}",
                got.delta_lambda
            );
        }
    }
}

#[test]
fn ellipse_of_example_2() {
    let e = Ellipse::new(
        Vector::<2>::zeros(),
        Vector::<2>::new(2.0, 0.0),
        Vector::<2>::new(0.0, 1.0),
    )
    .expect("ellipse");
    check("ellipse (2, 1)", &e, 2000, 2e-3);
}

#[test]
fn closed_spline_s3() {
    check("S3", &common::s3_spline(), 3000, 2e-4);
}

#[test]
fn open_spline() {
    // An open planar quintic with uneven chords and a tight turn in the middle.
    let points: Vec<Vector<2>> = [
        (0.0, 0.0),
        (1.0, 0.2),
        (1.8, 0.9),
        (2.0, 1.6),
        (1.5, 2.0),
        (1.0, 1.7),
        (1.2, 1.1),
        (2.4, 0.8),
        (3.5, 1.4),
    ]
    .iter()
    .map(|&(x, y)| Vector::<2>::new(x, y))
    .collect();
    let spline = Spline::new(&points, SplineOptions::open()).expect("open quintic");
    check("open quintic", &spline, 3000, 5e-4);
}
