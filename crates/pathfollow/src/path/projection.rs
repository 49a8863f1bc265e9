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

use super::curve::{Curve, Vector};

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

#[inline]
fn cost_and_slope<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    lambda: f64,
    y: &Vector<P>,
) -> (f64, f64) {
    let mut d = [Vector::<P>::zeros(); 2];
    curve.eval(k, lambda, &mut d);
    let r = y - d[0];
    // ½‖y − σ‖² has the same minimizers as ‖y − σ‖ and its slope −⟨y − σ, σ'⟩ has the
    // same sign as the thesis's gradient; only the sign enters the step (α g/|g|).
    (0.5 * r.norm_squared(), -r.dot(&d[1]))
}

/// Newton steps on F(λ) = ⟨y − σ, σ'⟩ from `lambda`, each limited to `max_step`; returns
/// the refined λ and the number of steps taken. Stops early where the margin is not
/// positive (λ is then not a strict local minimum and Newton could climb).
fn newton_refine<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    mut lambda: f64,
    y: &Vector<P>,
    steps: usize,
    max_step: f64,
) -> (f64, usize) {
    let mut taken = 0;
    for _ in 0..steps {
        let mut d = [Vector::<P>::zeros(); 3];
        curve.eval(k, lambda, &mut d);
        let r = y - d[0];
        let f = r.dot(&d[1]);
        let margin = d[1].norm_squared() - r.dot(&d[2]);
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
pub fn project<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    y: &Vector<P>,
    warm: &mut WarmStart,
    settings: &ProjectionSettings,
) -> Projection {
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
        let (mut f, mut slope) = cost_and_slope(curve, k, lambda, y);
        let mut alpha = start_step;
        while alpha >= settings.tolerance && slope != 0.0 {
            if iterations >= settings.max_iterations {
                converged = false;
                break;
            }
            iterations += 1;
            let trial = lambda - alpha * slope.signum();
            let (ft, st) = cost_and_slope(curve, k, trial, y);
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
            y,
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
        distance: (y - d[0]).norm(),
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
pub fn global_search<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    y: &Vector<P>,
    samples: usize,
) -> Projection {
    let samples = samples.max(2);
    let mut best = (f64::INFINITY, 0usize, 0.0f64);
    for k in 0..curve.segment_count() {
        let (lo, hi) = curve.domain(k);
        let h = (hi - lo) / (samples - 1) as f64;
        let mut seg_best = (f64::INFINITY, lo);
        for j in 0..samples {
            let l = lo + h * j as f64;
            let (f, _) = cost_and_slope(curve, k, l, y);
            if f < seg_best.0 {
                seg_best = (f, l);
            }
        }
        let lambda = refine_in_bracket(curve, k, y, (seg_best.1 - h).max(lo), (seg_best.1 + h).min(hi));
        let (f, _) = cost_and_slope(curve, k, lambda, y);
        let f = f.min(seg_best.0);
        let lambda = if f < seg_best.0 { lambda } else { seg_best.1 };
        if f < best.0 {
            best = (f, k, lambda);
        }
    }
    let (f, k, lambda) = best;
    let (lo, hi) = curve.domain(k);
    Projection {
        segment: k,
        lambda,
        distance: (2.0 * f).sqrt(),
        iterations: 0,
        newton_iterations: 0,
        segment_switches: 0,
        converged: true,
        at_end: !curve.is_closed()
            && ((k == 0 && lambda <= lo) || (k + 1 == curve.segment_count() && lambda >= hi)),
    }
}

/// Minimizes ½‖y − σ_k‖² on [a, b]: bisection on the slope with Newton steps where they
/// stay inside the bracket; returns an end when the slope does not change sign.
fn refine_in_bracket<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    y: &Vector<P>,
    mut a: f64,
    mut b: f64,
) -> f64 {
    let (_, sa) = cost_and_slope(curve, k, a, y);
    let (_, sb) = cost_and_slope(curve, k, b, y);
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
        let r = y - d[0];
        let slope = -r.dot(&d[1]);
        let curvature = d[1].norm_squared() - r.dot(&d[2]);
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
