//! How far λ* may move in one sampling period for Algorithm 1 to stay in the right
//! basin: the convexity test (4.7) as written, the conservative whole-path window with
//! the squared distance (E4), and the output speed that window allows.
//!
//! The curve is treated through its global parameter u (the segments' parameters laid
//! end to end; the path is C^{d−1}, so this is one smooth parametrized curve). The window
//! at λ* is the largest Δ such that the test holds for every u in [u* − Δ, u* + Δ]
//! (intersected with the domain of an open path: past an end there is nothing to test,
//! so an end does not shorten the window), at most half the period of a closed path.
//!
//! # The whole-path window, exactly
//!
//! With V(u*, u) the test's left side minus its right side at y = σ(u*), the window at
//! u* is the distance from u* to the nearest u with V(u*, u) ≥ 0, so the whole-path
//! window is the smallest |u − u*| over all **pairs** with V(u*, u) ≥ 0. For the squared
//! distance (E4) the pairs are easy to find from the violating point u: V ≥ 0 says
//! that σ(u*) lies in the half-space H(u) = {x : ⟨x − σ(u), σ''(u)⟩ ≥ ‖σ'(u)‖²}, at
//! least ρ(u) = ‖σ'‖²/‖σ''‖ from σ(u). So [`path_window`] computes
//! D(u) = min{|u − u*| : σ(u*) ∈ H(u)} on a grid of u, skipping every u with
//! ρ(u)/v_max ≥ the best D so far (v_max bounds ‖σ'‖, so D(u) ≥ ρ(u)/v_max), finds the
//! nearest u* by scanning the segments outward from u through the bounding-box tree
//! (a segment whose box misses H(u) has no such u*) and refines the smallest values by
//! golden-section search in u, so that the result is the minimum over the continuum of
//! λ*, not over a grid of it, and is conservative. The cost grows like the number of
//! segments times log of it.
//!
//! The printed test (4.7) is degenerate (E4): V(u*, u* + δ) = −δ⟨σ', σ''⟩ + O(δ²), so it
//! fails at arbitrarily small offsets wherever ⟨σ', σ''⟩ ≠ 0 (and on a circle, whose
//! distance from a point of it is concave). Its window is reported as 0 where the test
//! already fails at the smallest offset probed (δ₀ = 10⁻³ of the probing grid), and is
//! otherwise found by walking outward from each sampled λ* as before.

use rayon::prelude::*;

use super::bounds::{Aabb, SegmentTree};
use super::curve::{Curve, Vector};

/// Paths of fewer segments are sampled on the calling thread.
const PARALLEL_SEGMENTS: usize = 64;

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

/// The global parameter of a curve: u ∈ [0, U) ↦ (segment, λ), with the segments'
/// start values tabulated once so that locating a u costs a binary search.
#[derive(Debug, Clone)]
struct Global<'a, const P: usize, C: Curve<P> + ?Sized> {
    curve: &'a C,
    /// starts[k] = Σ_{i<k} span(i) (summed in order), starts[n] = total.
    starts: Vec<f64>,
    total: f64,
}

impl<'a, const P: usize, C: Curve<P> + ?Sized> Global<'a, P, C> {
    fn new(curve: &'a C) -> Self {
        let n = curve.segment_count();
        let mut starts = Vec::with_capacity(n + 1);
        let mut acc = 0.0;
        starts.push(acc);
        for k in 0..n {
            acc += curve.span(k);
            starts.push(acc);
        }
        Self {
            curve,
            starts,
            total: acc,
        }
    }

    fn segments(&self) -> usize {
        self.starts.len() - 1
    }

    fn start_of(&self, k: usize) -> f64 {
        self.starts[k]
    }

    fn span(&self, k: usize) -> f64 {
        self.starts[k + 1] - self.starts[k]
    }

    /// u of (k, λ).
    fn u_of(&self, k: usize, lambda: f64) -> f64 {
        self.starts[k] + (lambda - self.curve.domain(k).0)
    }

    /// (segment, λ) of global u; None outside an open curve's domain. A u on a stitch
    /// belongs to the segment that ends there.
    fn locate(&self, u: f64) -> Option<(usize, f64)> {
        let u = if self.curve.is_closed() {
            u.rem_euclid(self.total)
        } else if (0.0..=self.total).contains(&u) {
            u
        } else {
            return None;
        };
        let n = self.segments();
        // The first k with u ≤ starts[k + 1], else the last segment.
        let k = self.starts[1..n].partition_point(|&s| s < u);
        Some((k, self.curve.domain(k).0 + (u - self.starts[k])))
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
/// fails, located by bisection to 1e-12 relative; `limit` when it never fails within
/// `limit` (or before the end of an open path). For the printed test, a failure at the
/// first probe δ₀ gives 0 (the degeneracy of E4, see the module docs).
#[allow(clippy::too_many_arguments)]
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
            // Past the end of an open path there is nothing left to test on this side.
            None => return limit,
            Some(v) if v >= 0.0 => {
                if previous == 0.0 && test == ConvexityTest::Distance {
                    return 0.0;
                }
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

/// The window at global u* (both sides), each side walked at most `limit` far.
fn window_with<const P: usize, C: Curve<P> + ?Sized>(
    g: &Global<P, C>,
    test: ConvexityTest,
    u_star: f64,
    grid: f64,
    limit: f64,
) -> f64 {
    let mut d = [Vector::<P>::zeros(); 1];
    if !g.eval(u_star, &mut d) {
        return 0.0;
    }
    let star = d[0];
    let plus = half_window(g, test, &star, u_star, 1.0, grid, limit);
    if plus == 0.0 {
        return 0.0;
    }
    // The minus side only matters below the plus side.
    let minus = half_window(g, test, &star, u_star, -1.0, grid, plus.min(limit));
    plus.min(minus)
}

/// The probing grid of the walks: 4096 steps over the whole parameter length.
fn grid_of<const P: usize, C: Curve<P> + ?Sized>(g: &Global<P, C>) -> f64 {
    g.total / 4096.0
}

/// On a closed curve nothing beyond half the period is "near" λ*.
fn limit_of<const P: usize, C: Curve<P> + ?Sized>(g: &Global<P, C>) -> f64 {
    if g.curve.is_closed() {
        0.5 * g.total
    } else {
        g.total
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
    let (grid, limit) = (grid_of(&g), limit_of(&g));
    let mut d = [Vector::<P>::zeros(); 1];
    curve.eval(segment, lambda, &mut d);
    let star = d[0];
    let plus = half_window(&g, test, &star, u_star, 1.0, grid, limit);
    let minus = half_window(&g, test, &star, u_star, -1.0, grid, limit);
    plus.min(minus)
}

/// The whole-path Δλ: the smallest window over λ*, with where it occurs.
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
    /// The smallest ‖σ'‖ on the path (at the sampled λ).
    pub min_speed: f64,
}

impl PathWindow {
    /// The largest output speed at which, moving along the path, λ* changes by less than
    /// Δλ per sampling period `period`: Δλ · min‖σ'‖ / Δt.
    pub fn safe_speed(&self, period: f64) -> f64 {
        self.delta_lambda * self.min_speed / period
    }
}

/// The whole-path window for `test`, sampling `samples` points per segment.
///
/// For the squared distance (E4) this is the minimum over every λ* of the path, to
/// about 1e-9 of the window (see the module docs: the grid locates the smallest windows,
/// golden-section search in the continuum refines them); it is the conservative
/// whole-path window. For the printed test (4.7) it is the smallest window at the
/// sampled λ*, 0 as soon as one of them is degenerate.
pub fn path_window<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    test: ConvexityTest,
    samples: usize,
) -> PathWindow {
    let samples = samples.max(1);
    let g = Global::new(curve);
    // A minimum is exact, so the segments may be sampled in any order (in parallel on
    // long paths).
    let segment_min_speed = |k: usize| {
        let (lo, hi) = curve.domain(k);
        let mut min_speed = f64::INFINITY;
        for j in 0..samples {
            let lambda = lo + (hi - lo) * j as f64 / samples as f64;
            let mut d = [Vector::<P>::zeros(); 2];
            curve.eval(k, lambda, &mut d);
            min_speed = min_speed.min(d[1].norm());
        }
        min_speed
    };
    let n = curve.segment_count();
    let min_speed = if n >= PARALLEL_SEGMENTS {
        (0..n)
            .into_par_iter()
            .map(segment_min_speed)
            .reduce(|| f64::INFINITY, f64::min)
    } else {
        (0..n).map(segment_min_speed).fold(f64::INFINITY, f64::min)
    };
    let (delta_lambda, segment, lambda) = match test {
        ConvexityTest::Distance => distance_window(&g, samples),
        ConvexityTest::SquaredDistance => squared_window(&g, samples),
    };
    PathWindow {
        test,
        delta_lambda,
        segment,
        lambda,
        min_speed,
    }
}

/// The printed test's whole-path window: the smallest window at the sampled λ*, each
/// walk capped at the best so far (a longer window cannot lower the minimum).
fn distance_window<const P: usize, C: Curve<P> + ?Sized>(
    g: &Global<P, C>,
    samples: usize,
) -> (f64, usize, f64) {
    let (grid, limit) = (grid_of(g), limit_of(g));
    let mut best = (f64::INFINITY, 0, 0.0);
    for k in 0..g.segments() {
        let (lo, hi) = g.curve.domain(k);
        for j in 0..samples {
            let lambda = lo + (hi - lo) * j as f64 / samples as f64;
            let w = window_with(
                g,
                ConvexityTest::Distance,
                g.u_of(k, lambda),
                grid,
                limit.min(best.0),
            );
            if w < best.0 {
                best = (w, k, lambda);
                if w == 0.0 {
                    return best;
                }
            }
        }
    }
    best
}

/// Probes per segment of the first-crossing search: as dense as the walk's grid
/// (4096 over the path) on short paths, at least this many per segment on long ones
/// (a segment of degree d has at most d crossings; its box has already said it may have
/// one).
const MIN_PROBES: usize = 16;

/// How many samples of the grid are refined by golden-section search.
const REFINED: usize = 4;

/// Golden-section iterations of the refinement: 0.618^60 ≈ 3e-13 of the bracket.
const GOLDEN_ITERATIONS: usize = 60;

/// The half-space of violations at one point u of the path (squared test).
struct Violator<const P: usize> {
    /// σ(u).
    base: Vector<P>,
    /// σ''(u).
    normal: Vector<P>,
    /// ‖σ'(u)‖².
    speed2: f64,
}

impl<const P: usize> Violator<P> {
    fn at<C: Curve<P> + ?Sized>(curve: &C, k: usize, lambda: f64) -> Self {
        let mut d = [Vector::<P>::zeros(); 3];
        curve.eval(k, lambda, &mut d);
        Self {
            base: d[0],
            normal: d[2],
            speed2: d[1].norm_squared(),
        }
    }

    /// ≥ 0 where σ(u*) = x violates the squared test at u (V(u*, u) ≥ 0).
    fn excess(&self, x: &Vector<P>) -> f64 {
        (x - self.base).dot(&self.normal) - self.speed2
    }

    /// Whether a box may hold a violating point (with a margin for rounding, so a box
    /// is ruled out only when it certainly holds none).
    fn may_hit(&self, b: &Aabb<P>) -> bool {
        if b.is_empty() {
            return false;
        }
        let mut support = 0.0;
        let mut reach: f64 = 0.0;
        for i in 0..P {
            let (lo, hi) = (b.lo[i] - self.base[i], b.hi[i] - self.base[i]);
            support += if self.normal[i] > 0.0 {
                self.normal[i] * hi
            } else {
                self.normal[i] * lo
            };
            reach = reach.max(lo.abs()).max(hi.abs());
        }
        support >= self.speed2 - 1e-9 * (self.speed2 + self.normal.amax() * reach)
    }
}

/// D(u) for the violator at global u0 = (k0, λ0): the distance to the nearest u* with
/// σ(u*) ∈ H(u), both ways, if below `cap`; returns (distance, segment, λ) of u*.
fn nearest_violation<const P: usize, C: Curve<P> + ?Sized>(
    g: &Global<P, C>,
    tree: Option<&SegmentTree<P>>,
    probes: usize,
    (k0, lambda0): (usize, f64),
    cap: f64,
) -> Option<(f64, usize, f64)> {
    let v = Violator::at(g.curve, k0, lambda0);
    if !(v.normal.iter().all(|x| x.is_finite()) && v.speed2.is_finite()) || v.normal == Vector::<P>::zeros() {
        return None;
    }
    let u0 = g.u_of(k0, lambda0);
    let forward = side_search(g, tree, probes, &v, u0, k0, true, cap);
    let cap = forward.map_or(cap, |f| f.0.min(cap));
    let backward = side_search(g, tree, probes, &v, u0, k0, false, cap);
    match (forward, backward) {
        (Some(f), Some(b)) => Some(if b.0 < f.0 { b } else { f }),
        (f, b) => f.or(b),
    }
}

/// The first violation on one side of u0 (in segment k0), within `cap`.
#[allow(clippy::too_many_arguments)]
fn side_search<const P: usize, C: Curve<P> + ?Sized>(
    g: &Global<P, C>,
    tree: Option<&SegmentTree<P>>,
    probes: usize,
    v: &Violator<P>,
    u0: f64,
    k0: usize,
    forward: bool,
    cap: f64,
) -> Option<(f64, usize, f64)> {
    let n = g.segments();
    let closed = g.curve.is_closed();
    let mut found = None;
    // Pass 0 walks from k0 to the end of the index range, pass 1 (closed paths) wraps
    // around and comes back to k0; `shift` is the global u of the wrapped copies.
    for pass in 0..if closed { 2 } else { 1 } {
        let range = match (forward, pass) {
            (true, 0) => k0..n,
            (true, _) => 0..k0 + 1,
            (false, 0) => 0..k0 + 1,
            (false, _) => k0..n,
        };
        let shift = if pass == 0 {
            0.0
        } else if forward {
            g.total
        } else {
            -g.total
        };
        let mut stop = false;
        let mut visit = |k: usize| -> bool {
            match probe_segment(g, probes, v, u0, k, shift, forward, cap) {
                Probe::Found(d, l) => {
                    found = Some((d, k, l));
                    stop = true;
                    false
                }
                Probe::Beyond => {
                    stop = true;
                    false
                }
                Probe::Clear => true,
            }
        };
        match tree {
            Some(t) => {
                t.scan(range, forward, &mut |b: &Aabb<P>| v.may_hit(b), &mut visit);
            }
            None => {
                if forward {
                    for k in range {
                        if !visit(k) {
                            break;
                        }
                    }
                } else {
                    for k in range.rev() {
                        if !visit(k) {
                            break;
                        }
                    }
                }
            }
        }
        if stop {
            break;
        }
    }
    found
}

enum Probe {
    /// The first violation, at this distance from u0 and this λ of the segment.
    Found(f64, f64),
    /// The segment starts beyond the cap: nothing nearer remains on this side.
    Beyond,
    /// No violation on the part of the segment within the cap.
    Clear,
}

/// Probes segment k (placed at global u = start + shift) for the first violation met
/// when travelling away from u0, within `cap`.
#[allow(clippy::too_many_arguments)]
fn probe_segment<const P: usize, C: Curve<P> + ?Sized>(
    g: &Global<P, C>,
    probes: usize,
    v: &Violator<P>,
    u0: f64,
    k: usize,
    shift: f64,
    forward: bool,
    cap: f64,
) -> Probe {
    let (lo, _) = g.curve.domain(k);
    let span = g.span(k);
    let start = g.start_of(k) + shift;
    // Offsets t ∈ [0, span] of the segment whose distance from u0 is in (0, cap].
    let (near, far) = if forward {
        // distance(t) = start + t − u0
        ((u0 - start).max(0.0), (u0 + cap - start).min(span))
    } else {
        // distance(t) = u0 − start − t
        ((u0 - start).min(span), (u0 - cap - start).max(0.0))
    };
    let distance = |t: f64| if forward { start + t - u0 } else { u0 - start - t };
    if (forward && near > span) || (!forward && near < 0.0) {
        // Entirely on the other side of u0 (only the wrapped copy of k0 can be).
        return Probe::Clear;
    }
    if distance(near) > cap || (forward && far < near) || (!forward && far > near) {
        return Probe::Beyond;
    }
    let excess = |t: f64| {
        let mut d = [Vector::<P>::zeros(); 1];
        g.curve.eval(k, lo + t, &mut d);
        v.excess(&d[0])
    };
    let length = (far - near).abs();
    let count = ((probes as f64 * length / span).ceil() as usize).max(2);
    let mut previous = near;
    let at_near = excess(near);
    let mut at_previous = at_near;
    if at_near >= 0.0 {
        // Only at a stitch entered after a violation-free neighbour, or at u0 itself.
        return if distance(near) > 0.0 {
            Probe::Found(distance(near), lo + near)
        } else {
            Probe::Clear
        };
    }
    for i in 1..=count {
        let t = near + (far - near) * i as f64 / count as f64;
        let at_t = excess(t);
        if at_t >= 0.0 {
            let ok = first_crossing(&excess, (previous, at_previous), (t, at_t), 1e-13 * (1.0 + span));
            return Probe::Found(distance(ok), lo + ok);
        }
        at_previous = at_t;
        previous = t;
    }
    Probe::Clear
}

/// The crossing of `f` from negative at `ok` to non-negative at `bad`, to within `tol`:
/// the Illinois variant of regula falsi (superlinear on smooth f, bracketing like
/// bisection, to which it falls back if it stalls). Returns the end where f < 0 (or a
/// point where f = 0), so the window it gives is never larger than the true one by more
/// than `tol`.
fn first_crossing(
    f: &impl Fn(f64) -> f64,
    (mut ok, mut f_ok): (f64, f64),
    (mut bad, mut f_bad): (f64, f64),
    tol: f64,
) -> f64 {
    let mut side = 0i8;
    for iteration in 0..200 {
        if (bad - ok).abs() <= tol {
            break;
        }
        let secant = ok - f_ok * (bad - ok) / (f_bad - f_ok);
        // Every fourth step bisects, so a stalled secant cannot slow it below bisection.
        let inside = (secant - ok) * (secant - bad) < 0.0;
        let t = if iteration % 4 == 3 || !inside {
            0.5 * (ok + bad)
        } else {
            secant
        };
        let ft = f(t);
        if ft == 0.0 {
            return t;
        }
        if ft > 0.0 {
            bad = t;
            f_bad = ft;
            if side == 1 {
                f_ok *= 0.5;
            }
            side = 1;
        } else {
            ok = t;
            f_ok = ft;
            if side == -1 {
                f_bad *= 0.5;
            }
            side = -1;
        }
    }
    ok
}

/// The squared test's whole-path window: min over u of D(u) (see the module docs).
fn squared_window<const P: usize, C: Curve<P> + ?Sized>(
    g: &Global<P, C>,
    samples: usize,
) -> (f64, usize, f64) {
    let curve = g.curve;
    let n = g.segments();
    let limit = limit_of(g);
    let tree = curve.bounds().filter(|t| t.segment_count() == n);
    let max_speed = tree
        .and_then(|t| t.max_speed())
        .filter(|v| v.is_finite() && *v > 0.0);
    let probes = (4096 / n).max(MIN_PROBES);
    let lambda_of = |k: usize, j: usize| {
        let (lo, hi) = curve.domain(k);
        lo + (hi - lo) * j as f64 / samples as f64
    };
    // Lower bounds ρ(u)/v_max of D(u) at every grid point (∞ where σ'' = 0, 0 without a
    // speed bound), and the few smallest, which are searched first to get a small cap.
    let bound_at = |index: usize| {
        let (k, j) = (index / samples, index % samples);
        let v = Violator::at(curve, k, lambda_of(k, j));
        match max_speed {
            Some(vmax) => {
                let curvature = v.normal.norm();
                if curvature > 0.0 {
                    // A shade low, so that rounding cannot skip a u that matters.
                    v.speed2 / (curvature * vmax) * (1.0 - 1e-9)
                } else {
                    f64::INFINITY
                }
            }
            None => 0.0,
        }
    };
    // Each bound depends on its grid point alone: on rayon's pool for long paths.
    let bounds: Vec<f64> = if n >= PARALLEL_SEGMENTS {
        (0..n * samples).into_par_iter().map(bound_at).collect()
    } else {
        (0..n * samples).map(bound_at).collect()
    };
    let mut first: Vec<(f64, usize)> = Vec::with_capacity(2 * REFINED + 1);
    for (index, &b) in bounds.iter().enumerate() {
        if first.len() < 2 * REFINED || b < first[first.len() - 1].0 {
            let at = first.partition_point(|x| x.0 <= b);
            first.insert(at, (b, index));
            first.truncate(2 * REFINED);
        }
    }
    // (D, sample index, segment of u*, λ*), best first.
    let mut top: Vec<(f64, usize, usize, f64)> = Vec::with_capacity(REFINED + 1);
    let mut best = limit;
    let search = |index: usize, best: &mut f64, top: &mut Vec<(f64, usize, usize, f64)>| {
        if bounds[index] >= *best && !top.is_empty() {
            return;
        }
        let (k, j) = (index / samples, index % samples);
        // Values up to a little above the best still matter as refinement candidates.
        let cap = (*best * 1.5).min(limit);
        if let Some((d, ks, ls)) = nearest_violation(g, tree, probes, (k, lambda_of(k, j)), cap) {
            let at = top.partition_point(|t| t.0 <= d);
            if at < REFINED {
                top.insert(at, (d, index, ks, ls));
                top.truncate(REFINED);
            }
            *best = best.min(d);
        }
    };
    for &(_, index) in &first {
        search(index, &mut best, &mut top);
    }
    for index in 0..bounds.len() {
        if !first.iter().any(|f| f.1 == index) {
            search(index, &mut best, &mut top);
        }
    }
    let Some(&(d0, _, k0, l0)) = top.first() else {
        // No violation anywhere within the limit: the window is the limit, at λ* = 0.
        return (limit, 0, curve.domain(0).0);
    };
    let mut result = (d0, k0, l0);
    // Golden-section refinement of D(u) between each candidate's grid neighbours.
    for &(_, index, _, _) in &top {
        let (k, j) = (index / samples, index % samples);
        let u = g.u_of(k, lambda_of(k, j));
        let step_here = g.span(k) / samples as f64;
        let step_before = if j > 0 {
            step_here
        } else {
            curve
                .previous_segment(k)
                .map_or(0.0, |p| g.span(p) / samples as f64)
        };
        let (mut a, mut b) = (u - step_before, u + step_here);
        if !curve.is_closed() {
            a = a.max(0.0);
            b = b.min(g.total);
        }
        let cap = (result.0 * 2.0).min(limit);
        let evaluate = |x: f64| -> (f64, usize, f64) {
            match g.locate(x) {
                Some((k, l)) => nearest_violation(g, tree, probes, (k, l), cap).unwrap_or((cap, k, l)),
                None => (cap, 0, 0.0),
            }
        };
        let best_here = golden(evaluate, a, b);
        if best_here.0 < result.0 {
            result = best_here;
        }
    }
    result
}

/// Golden-section minimization of the first component of `f` on [a, b]; returns the
/// smallest value seen (so never worse than the bracket's probes).
fn golden(mut f: impl FnMut(f64) -> (f64, usize, f64), a: f64, b: f64) -> (f64, usize, f64) {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut a, mut b) = (a, b);
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    let mut best = if fd.0 < fc.0 { fd } else { fc };
    for _ in 0..GOLDEN_ITERATIONS {
        if fc.0 < fd.0 {
            b = d;
            d = c;
            fd = fc;
            c = b - INV_PHI * (b - a);
            fc = f(c);
            if fc.0 < best.0 {
                best = fc;
            }
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + INV_PHI * (b - a);
            fd = f(d);
            if fd.0 < best.0 {
                best = fd;
            }
        }
        if b - a <= 1e-13 * (1.0 + a.abs().max(b.abs())) {
            break;
        }
    }
    best
}
