//! How far λ* may move in one sampling period for Algorithm 1 to stay in the right
//! basin: the convexity test (4.7) as written, the conservative whole-path window with
//! the squared distance (E4), and the output speed that window allows.
//!
//! The curve is treated through its global parameter u (the segments' parameters laid
//! end to end; the path is C^{d−1}, so this is one smooth parametrized curve). The window
//! at λ* is the largest Δ such that the test holds for every u in [u* − Δ, u* + Δ]
//! (intersected with the domain of an open path).

use super::curve::{Curve, Vector};

/// Which convexity condition a window uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ConvexityTest {
    /// (4.7) as printed: second derivative of ‖y − σ(λ)‖ at y = σ(λ*). Degenerate next
    /// to λ* where ⟨σ', σ''⟩ ≠ 0 (E4): there it gives 0.
    Distance,
    /// Second derivative of ½‖y − σ(λ)‖²: ⟨σ(λ*) − σ(λ), σ''(λ)⟩ < ‖σ'(λ)‖² (E4).
    SquaredDistance,
}

/// The global parameter of a curve: u ∈ [0, U) ↦ (segment, λ).
#[derive(Debug, Clone, Copy)]
struct Global<'a, const P: usize, C: Curve<P> + ?Sized> {
    curve: &'a C,
    total: f64,
}

impl<'a, const P: usize, C: Curve<P> + ?Sized> Global<'a, P, C> {
    fn new(curve: &'a C) -> Self {
        let total = (0..curve.segment_count()).map(|k| curve.span(k)).sum();
        Self { curve, total }
    }

    fn start_of(&self, k: usize) -> f64 {
        (0..k).map(|i| self.curve.span(i)).sum()
    }

    /// (segment, λ) of global u; None outside an open curve's domain.
    fn locate(&self, u: f64) -> Option<(usize, f64)> {
        let u = if self.curve.is_closed() {
            u.rem_euclid(self.total)
        } else if (0.0..=self.total).contains(&u) {
            u
        } else {
            return None;
        };
        let mut acc = 0.0;
        let n = self.curve.segment_count();
        for k in 0..n {
            let span = self.curve.span(k);
            if u <= acc + span || k + 1 == n {
                return Some((k, self.curve.domain(k).0 + (u - acc)));
            }
            acc += span;
        }
        None
    }

    fn eval(&self, u: f64, out: &mut [Vector<P>]) -> bool {
        match self.locate(u) {
            Some((k, l)) => {
                self.curve.eval(k, l, out);
                true
            }
            None => false,
        }
    }
}

/// The test's left side minus its right side at u, for y = σ(u*): negative means the
/// condition holds. `None` outside an open curve.
fn violation<const P: usize, C: Curve<P> + ?Sized>(
    g: &Global<P, C>,
    test: ConvexityTest,
    star: &Vector<P>,
    u: f64,
) -> Option<f64> {
    let mut d = [Vector::<P>::zeros(); 3];
    if !g.eval(u, &mut d) {
        return None;
    }
    let diff = star - d[0];
    let speed2 = d[1].norm_squared();
    Some(match test {
        ConvexityTest::SquaredDistance => diff.dot(&d[2]) - speed2,
        ConvexityTest::Distance => {
            let n2 = diff.norm_squared();
            let radial = if n2 > 0.0 {
                diff.dot(&d[1]).powi(2) / n2
            } else {
                speed2
            };
            diff.dot(&d[2]) + radial - speed2
        }
    })
}

/// The half-window on one side of u* (direction ±1): the first offset where the test
/// fails, located by bisection to 1e-12 relative; `limit` when it never fails.
fn half_window<const P: usize, C: Curve<P> + ?Sized>(
    g: &Global<P, C>,
    test: ConvexityTest,
    star: &Vector<P>,
    u_star: f64,
    direction: f64,
    grid: f64,
    limit: f64,
) -> f64 {
    // Geometric offsets first (the printed test can fail arbitrarily close to λ*), then
    // a uniform grid.
    let mut previous = 0.0;
    // Start where rounding in ⟨Δ,σ'⟩²/‖Δ‖² (≈ ε/δ) is far below the O(δ) degeneracy of E4.
    let mut delta = grid * 1e-3;
    loop {
        let delta_now = delta.min(limit);
        match violation(g, test, star, u_star + direction * delta_now) {
            None => return delta_now, // the end of an open path bounds the window
            Some(v) if v >= 0.0 => {
                let (mut lo, mut hi) = (previous, delta_now);
                while hi - lo > 1e-12 * (1.0 + hi) {
                    let mid = 0.5 * (lo + hi);
                    match violation(g, test, star, u_star + direction * mid) {
                        Some(v) if v < 0.0 => lo = mid,
                        _ => hi = mid,
                    }
                }
                return lo;
            }
            Some(_) => {}
        }
        if delta_now >= limit {
            return limit;
        }
        previous = delta_now;
        delta = if delta < grid { delta * 2.0 } else { delta + grid };
    }
}

/// Δλ of the test at λ* = `lambda` on segment `segment`: the largest symmetric window in
/// which the test holds (Example 2: 1.5136 for (4.7) on the ellipse (2 cos λ, sin λ) at
/// λ* = 0; 2.0358 with the squared distance).
pub fn window_at<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    test: ConvexityTest,
    segment: usize,
    lambda: f64,
) -> f64 {
    let g = Global::new(curve);
    let u_star = g.start_of(segment) + (lambda - curve.domain(segment).0);
    let mut d = [Vector::<P>::zeros(); 1];
    curve.eval(segment, lambda, &mut d);
    let star = d[0];
    let grid = g.total / 4096.0;
    // On a closed curve nothing beyond half the period is "near" λ*.
    let limit = if curve.is_closed() { 0.5 * g.total } else { g.total };
    let plus = half_window(&g, test, &star, u_star, 1.0, grid, limit);
    let minus = half_window(&g, test, &star, u_star, -1.0, grid, limit);
    plus.min(minus)
}

/// The whole-path Δλ: the smallest window over λ* sampled at `samples` points per
/// segment, with where it occurs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PathWindow {
    /// The test used.
    pub test: ConvexityTest,
    /// min over λ* of the window.
    pub delta_lambda: f64,
    /// Where the minimum is: segment and λ*.
    pub segment: usize,
    /// λ* at the minimum.
    pub lambda: f64,
    /// The smallest ‖σ'‖ on the path.
    pub min_speed: f64,
}

impl PathWindow {
    /// The largest output speed at which, moving along the path, λ* changes by less than
    /// Δλ per sampling period `period`: Δλ · min‖σ'‖ / Δt.
    pub fn safe_speed(&self, period: f64) -> f64 {
        self.delta_lambda * self.min_speed / period
    }
}

/// The whole-path window for `test`.
pub fn path_window<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    test: ConvexityTest,
    samples: usize,
) -> PathWindow {
    let mut best = PathWindow {
        test,
        delta_lambda: f64::INFINITY,
        segment: 0,
        lambda: 0.0,
        min_speed: f64::INFINITY,
    };
    for k in 0..curve.segment_count() {
        let (lo, hi) = curve.domain(k);
        for j in 0..samples {
            let lambda = lo + (hi - lo) * j as f64 / samples as f64;
            let w = window_at(curve, test, k, lambda);
            if w < best.delta_lambda {
                best.delta_lambda = w;
                best.segment = k;
                best.lambda = lambda;
            }
            let mut d = [Vector::<P>::zeros(); 2];
            curve.eval(k, lambda, &mut d);
            best.min_speed = best.min_speed.min(d[1].norm());
        }
    }
    best
}
