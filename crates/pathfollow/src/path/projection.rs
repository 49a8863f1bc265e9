//! The projection λ* = ϖ_k*(y) of (4.3): Algorithm 1 (warm-started monotone descent with
//! ×1.2 / ×0.5 step adaptation and segment switching), corrected as SPEC-NOTES E2 says,
//! and the global search that provides the first warm start (Assumption 4.2.1).
//!
//! Corrections to the printed Algorithm 1 (E2, and one more found while implementing):
//! * line 2 evaluates the cost at the trial point λ*′ and line 4 keeps that value;
//! * the loop has an iteration cap, and the stopping test is on the step size α < ε:
//!   the printed test |λ*′ − λ*| < ε is met trivially right after any accepted step,
//!   where λ* ← λ*′ (this slip is not in E2);
//! * when λ* leaves I_k the overshoot carries into the neighbour's parameter; closed
//!   paths wrap n ↔ 1; open paths stop at their end points and project onto them;
//! * a switch straight back to the segment just left means the minimum is at the stitch:
//!   the projection stops there instead of oscillating.
//!
//! After the descent, Newton steps on F(λ) = ⟨y − σ(λ), σ'(λ)⟩ = 0 refine λ* to machine
//! precision (F' = −(‖σ'‖² − ⟨y − σ, σ''⟩), the tube margin), because the exact
//! derivatives of E1 hold at the exact λ* only.
//!
//! Both searches compare ½‖y − σ‖² through a per-query `Metric`: the textbook arithmetic
//! for ordinary inputs; power-of-two scaling when coordinates exceed 2^400, so that no
//! square overflows; and, for points farther than 2^24 curve sizes, the expanded form
//! ½‖p‖²T/‖q‖ − ⟨q̂, p⟩ (q = y − c, p = (σ − c)/T), which still tells the nearest point
//! where y − σ would round σ away. The global search visits a spline's segments nearest
//! bounding box first ([`super::bounds`]) and skips those whose box is farther than the
//! best point found, with the exhaustive search's result.

use super::bounds::Aabb;
use super::curve::{Curve, Vector};
use super::error::PathError;

/// Tuning of Algorithm 1.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProjectionSettings {
    /// ε: the descent stops when its step α falls below this (parameter units). The
    /// default 1e-5 leaves the last digits to the Newton refinement (quadratic from
    /// there), which halves the descent's iterations against 1e-7 (S3: 11 per step on
    /// average instead of 23) with the same λ*.
    pub tolerance: f64,
    /// Cap on descent iterations per call, over all segment switches.
    pub max_iterations: usize,
    /// α for the first call after a global search (parameter units); afterwards the step
    /// starts at the last call's displacement, which tracks η2 Δt as the thesis suggests.
    pub initial_step: f64,
    /// Newton refinements of λ* after the descent (0 keeps the thesis's accuracy ε).
    pub newton_steps: usize,
}

impl Default for ProjectionSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-5,
            max_iterations: 200,
            initial_step: 1e-3,
            newton_steps: 3,
        }
    }
}

/// Algorithm 1's memory between calls: the previous (k*, λ*) and step size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarmStart {
    /// k*, the segment of the previous solution.
    pub segment: usize,
    /// λ*, the previous parameter.
    pub lambda: f64,
    /// The initial step α for the next call.
    pub step: f64,
}

impl WarmStart {
    /// A warm start at (k, λ) with step α.
    pub fn new(segment: usize, lambda: f64, step: f64) -> Self {
        Self {
            segment,
            lambda,
            step,
        }
    }
}

/// One projection's result.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Projection {
    /// k*: the segment of the closest point.
    pub segment: usize,
    /// λ* ∈ I_k*.
    pub lambda: f64,
    /// ‖y − σ_k*(λ*)‖.
    pub distance: f64,
    /// Descent iterations of Algorithm 1 (the count of Figure 4.10), all segments.
    pub iterations: usize,
    /// Newton refinement steps taken.
    pub newton_iterations: usize,
    /// Segment switches during this call.
    pub segment_switches: usize,
    /// False when the iteration cap stopped the descent.
    pub converged: bool,
    /// True when λ* was clamped to an end point of an open path.
    pub at_end: bool,
}

/// Points farther from the curve's bounding box than this many times the box's size
/// are "far": the plain difference y − σ would round away σ's variation there (at
/// 2^24 ≈ 1.7e7 sizes it keeps 8 digits of it, at 1e16 none), so [`Metric::Far`]
/// compares them by the expanded form instead.
const FAR: f64 = 16_777_216.0;

/// Coordinates up to this magnitude (2^400 ≈ 2.6e120) keep squared distances finite
/// (≤ 6 · (2^401)² ≪ f64::MAX); beyond it the arithmetic is done in units of a power of
/// two, which scales exactly.
const UNSCALED: f64 = 2.582_249_878_086_908_6e120;

/// How one query point's squared distance ½‖y − σ(λ)‖² is evaluated and compared.
///
/// Every quantity is the textbook one times a positive constant fixed for the query, so
/// comparisons, the sign of the slope and the Newton ratio slope/curvature are those of
/// ½‖y − σ‖² itself. For ordinary inputs (coordinates below [`UNSCALED`], y within
/// [`FAR`] sizes of the curve) the constant is 1 and the arithmetic is exactly the
/// textbook one; otherwise nothing overflows and far points still find the right λ.
#[derive(Debug, Clone, Copy)]
enum Metric<const P: usize> {
    /// ½‖y_s − σ/S‖² with y_s = y/S, S a power of two (1 for ordinary coordinates).
    Near {
        y: Vector<P>,
        inv_scale: f64,
        scale: f64,
    },
    /// y far from the curve: with c the centre of the curve's box, q = y − c,
    /// q̂ = q/‖q‖, p = (σ − c)/T (T a power of two near the curve's size),
    /// (½‖y − σ‖² − ½‖q‖²)/(‖q‖T) = ½‖p‖²·T/‖q‖ − ⟨q̂, p⟩, which is O(1) and resolves
    /// the direction in which σ reaches towards y however far y is.
    Far {
        y: Vector<P>,
        inv_scale: f64,
        scale: f64,
        center: Vector<P>,
        q_hat: Vector<P>,
        inv_t: f64,
        /// T/‖q‖.
        ratio: f64,
        /// 1/‖q‖.
        inv_q: f64,
    },
}

/// The largest power of two ≤ x (x > 0 finite), or 1 for x ≤ [`UNSCALED`].
fn scale_for(x: f64) -> f64 {
    if x <= UNSCALED || !x.is_finite() {
        return 1.0;
    }
    // x = m · 2^e with m ∈ [1, 2): the exponent bits of a normal number.
    f64::from_bits(x.to_bits() & 0x7ff0_0000_0000_0000)
}

/// The largest power of two ≤ x for x > 0 finite (x itself for subnormals and 0).
fn power_of_two_below(x: f64) -> f64 {
    if x >= f64::MIN_POSITIVE && x.is_finite() {
        f64::from_bits(x.to_bits() & 0x7ff0_0000_0000_0000)
    } else {
        x
    }
}

impl<const P: usize> Metric<P> {
    fn new<C: Curve<P> + ?Sized>(curve: &C, y: &Vector<P>) -> Self {
        let bbox = curve
            .bounding_box()
            .filter(|b| !b.is_empty() && b.magnitude().is_finite());
        let magnitude = bbox.map_or(0.0, |b| b.magnitude()).max(y.amax());
        let scale = scale_for(magnitude);
        let inv_scale = 1.0 / scale;
        let near = Metric::Near {
            y: y * inv_scale,
            inv_scale,
            scale,
        };
        let Some(bbox) = bbox else {
            return near;
        };
        // Distances in units of `scale`, so that neither the gap nor the size overflow.
        let ys = y * inv_scale;
        let scaled = Aabb {
            lo: bbox.lo * inv_scale,
            hi: bbox.hi * inv_scale,
        };
        let size = scaled.half_extent();
        let gap = scaled.gap(&ys).norm();
        // NaN (a NaN point) counts as near: the plain form then reports NaN as it should.
        if gap.is_nan() || gap <= FAR * size || size <= 0.0 {
            return near;
        }
        let center_s = scaled.center();
        let q = ys - center_s;
        let q_norm = q.norm();
        let t = power_of_two_below(bbox.half_extent());
        Metric::Far {
            y: ys,
            inv_scale,
            scale,
            center: bbox.center(),
            q_hat: q / q_norm,
            inv_t: 1.0 / t,
            ratio: (t * inv_scale) / q_norm,
            inv_q: inv_scale / q_norm,
        }
    }

    /// The cost at σ (only compared with other costs of the same query).
    #[inline]
    fn cost(&self, sigma: &Vector<P>) -> f64 {
        match self {
            Metric::Near { y, inv_scale, .. } => 0.5 * (y - sigma * *inv_scale).norm_squared(),
            Metric::Far {
                center,
                q_hat,
                inv_t,
                ratio,
                ..
            } => {
                let p = (sigma - center) * *inv_t;
                0.5 * p.norm_squared() * ratio - q_hat.dot(&p)
            }
        }
    }

    /// The slope of the cost, a positive multiple of −⟨y − σ, σ'⟩.
    #[inline]
    fn slope(&self, sigma: &Vector<P>, d1: &Vector<P>) -> f64 {
        match self {
            Metric::Near { y, inv_scale, .. } => -(y - sigma * *inv_scale).dot(d1),
            Metric::Far {
                center,
                q_hat,
                inv_t,
                ratio,
                ..
            } => ((sigma - center) * (*inv_t * ratio) - q_hat).dot(d1),
        }
    }

    /// The same multiple of the curvature ‖σ'‖² − ⟨y − σ, σ''⟩ (the tube margin).
    #[inline]
    fn curvature(&self, sigma: &Vector<P>, d1: &Vector<P>, d2: &Vector<P>) -> f64 {
        match self {
            Metric::Near { y, inv_scale, .. } => {
                d1.norm_squared() * inv_scale - (y - sigma * *inv_scale).dot(d2)
            }
            Metric::Far {
                center,
                q_hat,
                inv_t,
                ratio,
                inv_q,
                ..
            } => d1.norm_squared() * inv_q - (q_hat - (sigma - center) * (*inv_t * ratio)).dot(d2),
        }
    }

    /// A lower bound of the cost over a box (for pruning the global search).
    #[inline]
    fn lower_bound(&self, b: &Aabb<P>) -> f64 {
        if b.is_empty() {
            return f64::INFINITY;
        }
        match self {
            Metric::Near { y, inv_scale, .. } => {
                let scaled = Aabb {
                    lo: b.lo * *inv_scale,
                    hi: b.hi * *inv_scale,
                };
                0.5 * scaled.gap(y).norm_squared()
            }
            // ½‖p‖²T/‖q‖ ≥ 0, and −⟨q̂, p⟩ ≥ −max over the box.
            Metric::Far {
                center, q_hat, inv_t, ..
            } => {
                let shifted = Aabb {
                    lo: (b.lo - center) * *inv_t,
                    hi: (b.hi - center) * *inv_t,
                };
                -shifted.support(q_hat)
            }
        }
    }

    /// ‖y − σ‖, without overflow where it is representable.
    #[inline]
    fn distance(&self, sigma: &Vector<P>) -> f64 {
        let (Metric::Near { y, inv_scale, scale }
        | Metric::Far {
            y, inv_scale, scale, ..
        }) = self;
        (y - sigma * *inv_scale).norm() * scale
    }
}

#[inline]
fn cost_and_slope<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    lambda: f64,
    metric: &Metric<P>,
) -> (f64, f64) {
    let mut d = [Vector::<P>::zeros(); 2];
    curve.eval(k, lambda, &mut d);
    // ½‖y − σ‖² has the same minimizers as ‖y − σ‖ and its slope −⟨y − σ, σ'⟩ has the
    // same sign as the thesis's gradient; only the sign enters the step (α g/|g|).
    (metric.cost(&d[0]), metric.slope(&d[0], &d[1]))
}

/// Newton steps on F(λ) = ⟨y − σ, σ'⟩ from `lambda`, each limited to `max_step`; returns
/// the refined λ and the number of steps taken. Stops early where the margin is not
/// positive (λ is then not a strict local minimum and Newton could climb).
fn newton_refine<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    mut lambda: f64,
    metric: &Metric<P>,
    steps: usize,
    max_step: f64,
) -> (f64, usize) {
    let mut taken = 0;
    for _ in 0..steps {
        let mut d = [Vector::<P>::zeros(); 3];
        curve.eval(k, lambda, &mut d);
        let f = -metric.slope(&d[0], &d[1]);
        let margin = metric.curvature(&d[0], &d[1], &d[2]);
        if margin.is_nan() || margin <= 0.0 {
            break;
        }
        let delta = f / margin;
        if delta.is_nan() || delta.abs() > max_step {
            break;
        }
        lambda += delta;
        taken += 1;
        if delta.abs() <= 1e-15 * (1.0 + lambda.abs()) {
            break;
        }
    }
    (lambda, taken)
}

/// Algorithm 1: the closest point near the warm start. Updates `warm` in place.
/// Allocates nothing.
///
/// For finite `y` every field of the result is finite, however far y is or however
/// large the coordinates (the squared distance is compared in scaled units, see
/// `Metric`), as long as the distance itself is below f64::MAX; non-finite `y` gives
/// non-finite results ([`FramedPath`](super::tube::FramedPath) refuses it first).
pub fn project<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    y: &Vector<P>,
    warm: &mut WarmStart,
    settings: &ProjectionSettings,
) -> Projection {
    let metric = Metric::new(curve, y);
    let n = curve.segment_count();
    let mut k = warm.segment.min(n - 1);
    let mut lambda = warm.lambda;
    let start_step = warm.step.max(4.0 * settings.tolerance);
    let mut iterations = 0;
    let mut newton_iterations = 0;
    let mut switches = 0;
    let mut converged = true;
    let mut at_end = false;
    let mut last_direction = 0i8;
    let mut displacement = 0.0;

    loop {
        // Lines 1–11: monotone descent with step adaptation.
        let (mut f, mut slope) = cost_and_slope(curve, k, lambda, &metric);
        let mut alpha = start_step;
        while alpha >= settings.tolerance && slope != 0.0 {
            if iterations >= settings.max_iterations {
                converged = false;
                break;
            }
            iterations += 1;
            let trial = lambda - alpha * slope.signum();
            let (ft, st) = cost_and_slope(curve, k, trial, &metric);
            if ft < f {
                displacement += trial - lambda;
                lambda = trial;
                f = ft;
                slope = st;
                alpha *= 1.2;
            } else {
                alpha *= 0.5;
            }
        }
        let (refined, taken) = newton_refine(
            curve,
            k,
            lambda,
            &metric,
            settings.newton_steps,
            4.0 * settings.tolerance.max(alpha),
        );
        displacement += refined - lambda;
        lambda = refined;
        newton_iterations += taken;

        // Lines 12–18: which segment are we on?
        let (lo, hi) = curve.domain(k);
        let (direction, neighbour) = if lambda > hi {
            (1i8, curve.next_segment(k))
        } else if lambda < lo {
            (-1i8, curve.previous_segment(k))
        } else {
            break;
        };
        let boundary = if direction > 0 { hi } else { lo };
        match neighbour {
            Some(next) if last_direction != -direction && switches <= n => {
                let (nlo, nhi) = curve.domain(next);
                lambda = if direction > 0 {
                    nlo + (lambda - hi)
                } else {
                    nhi - (lo - lambda)
                };
                k = next;
                switches += 1;
                last_direction = direction;
            }
            Some(_) => {
                // Both sides of the stitch pull towards it: the minimum is the stitch.
                displacement += boundary - lambda;
                lambda = boundary;
                break;
            }
            None => {
                displacement += boundary - lambda;
                lambda = boundary;
                at_end = true;
                break;
            }
        }
    }

    let mut d = [Vector::<P>::zeros(); 1];
    curve.eval(k, lambda, &mut d);
    warm.segment = k;
    warm.lambda = lambda;
    warm.step = displacement.abs();
    Projection {
        segment: k,
        lambda,
        distance: metric.distance(&d[0]),
        iterations,
        newton_iterations,
        segment_switches: switches,
        converged,
        at_end,
    }
}

/// The global closest point by dense sampling (`samples` per segment, ends included)
/// refined by safeguarded Newton within the best sample's neighbourhood on each segment
/// (Assumption 4.2.1). Independent of any warm start; allocates nothing.
///
/// On a curve with a bounding-box tree ([`Curve::bounds`], every spline) the segments
/// are visited nearest box first and a segment is skipped when its box is farther than
/// the best point found so far; the result is the one of visiting every segment (the
/// boxes enclose their segments, and ties go to the lowest segment index either way),
/// at a cost that grows like the number of segments near y instead of all of them.
///
/// Overflow-free as [`project`]; see [`try_global_search`] for a variant that refuses
/// non-finite points and unrepresentable distances with an error.
pub fn global_search<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    y: &Vector<P>,
    samples: usize,
) -> Projection {
    let metric = Metric::new(curve, y);
    let samples = samples.max(2);
    // (cost, segment, λ); the lexicographic order on (cost, segment) reproduces the
    // exhaustive loop's "first strictly smaller" rule whatever the visiting order. A Cell,
    // because the tree's pruning test reads it while the visitor updates it.
    let best = std::cell::Cell::new((f64::INFINITY, usize::MAX, 0.0f64));
    let consider = |k: usize| {
        let (f, lambda) = search_segment(curve, k, &metric, samples);
        let b = best.get();
        if f < b.0 || (f == b.0 && k < b.1) || b.1 == usize::MAX {
            best.set((f, k, lambda));
        }
    };
    match curve.bounds() {
        Some(tree) if tree.segment_count() == curve.segment_count() => {
            // A box is skipped only when its bound exceeds the best cost by more than the
            // rounding of either (relative 1e-9, and an absolute floor), so a segment that
            // could tie is still evaluated.
            let slack = |c: f64| c + 1e-9 * c.abs() + 1e-300;
            tree.best_first(
                |b| metric.lower_bound(b) <= slack(best.get().0),
                |b| metric.lower_bound(b),
                |k| {
                    consider(k);
                    true
                },
            );
        }
        _ => (0..curve.segment_count()).for_each(consider),
    }
    if best.get().1 == usize::MAX {
        // Only a NaN point prunes every box; it still gets an answer (NaN distance).
        (0..curve.segment_count()).for_each(consider);
    }
    let best = best.get();
    let (_, k, lambda) = best;
    let (lo, hi) = curve.domain(k);
    let mut d = [Vector::<P>::zeros(); 1];
    curve.eval(k, lambda, &mut d);
    Projection {
        segment: k,
        lambda,
        distance: metric.distance(&d[0]),
        iterations: 0,
        newton_iterations: 0,
        segment_switches: 0,
        converged: true,
        at_end: !curve.is_closed()
            && ((k == 0 && lambda <= lo) || (k + 1 == curve.segment_count() && lambda >= hi)),
    }
}

/// [`global_search`] for inputs from outside: refuses a point with a NaN or infinite
/// coordinate ([`PathError::NonFinitePoint`]) and a point whose distance to the curve
/// exceeds f64::MAX ([`PathError::DistanceOverflow`]), so that every result it returns
/// is finite.
pub fn try_global_search<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    y: &Vector<P>,
    samples: usize,
) -> Result<Projection, PathError> {
    if let Some(coordinate) = y.iter().position(|x| !x.is_finite()) {
        return Err(PathError::NonFinitePoint {
            coordinate,
            value: y[coordinate],
        });
    }
    let p = global_search(curve, y, samples);
    if !p.distance.is_finite() {
        return Err(PathError::DistanceOverflow {
            segment: p.segment,
            lambda: p.lambda,
        });
    }
    Ok(p)
}

/// The exhaustive search of one segment: the best of `samples` equally spaced points,
/// refined in its neighbourhood. Returns (cost, λ).
fn search_segment<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    metric: &Metric<P>,
    samples: usize,
) -> (f64, f64) {
    let (lo, hi) = curve.domain(k);
    let h = (hi - lo) / (samples - 1) as f64;
    let mut seg_best = (f64::INFINITY, lo);
    for j in 0..samples {
        let l = lo + h * j as f64;
        let (f, _) = cost_and_slope(curve, k, l, metric);
        if f < seg_best.0 {
            seg_best = (f, l);
        }
    }
    let lambda = refine_in_bracket(
        curve,
        k,
        metric,
        (seg_best.1 - h).max(lo),
        (seg_best.1 + h).min(hi),
    );
    let (f, _) = cost_and_slope(curve, k, lambda, metric);
    if f < seg_best.0 { (f, lambda) } else { seg_best }
}

/// Minimizes ½‖y − σ_k‖² on [a, b]: bisection on the slope with Newton steps where they
/// stay inside the bracket; returns an end when the slope does not change sign.
fn refine_in_bracket<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    metric: &Metric<P>,
    mut a: f64,
    mut b: f64,
) -> f64 {
    let (_, sa) = cost_and_slope(curve, k, a, metric);
    let (_, sb) = cost_and_slope(curve, k, b, metric);
    if sa >= 0.0 && sb >= 0.0 {
        return a;
    }
    if sa <= 0.0 && sb <= 0.0 {
        return b;
    }
    if sa > 0.0 {
        // Slope rises through zero at a minimum: orient the bracket so slope(a) < 0.
        std::mem::swap(&mut a, &mut b);
    }
    let mut x = 0.5 * (a + b);
    for _ in 0..100 {
        let mut d = [Vector::<P>::zeros(); 3];
        curve.eval(k, x, &mut d);
        let slope = metric.slope(&d[0], &d[1]);
        let curvature = metric.curvature(&d[0], &d[1], &d[2]);
        if slope < 0.0 {
            a = x;
        } else {
            b = x;
        }
        let newton = x - slope / curvature;
        let inside = curvature > 0.0 && (newton - a) * (newton - b) < 0.0;
        let next = if inside { newton } else { 0.5 * (a + b) };
        if (next - x).abs() <= 1e-15 * (1.0 + x.abs()) {
            return next;
        }
        x = next;
    }
    x
}
