//! Build-time analysis of a curve: dense sampling, regularity, planarity (with the plane
//! and its axis-aligned complement), and where the Frenet curvatures χ_1 … χ_{P−2} are
//! smallest. Allocates freely: it runs once, before the control loop (on rayon's pool
//! for long paths, with the same result as on one thread).

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use super::frenet;
use super::jet::determinant;
use super::planar::Plane;
use super::{CurvatureMin, Located};
use crate::path::curve::{Curve, MAX_DERIVATIVE, Vector};
use crate::path::error::PathError;

/// Turning angle of the unit tangent between consecutive samples the dense sampling
/// aims at (radians). 0.02 rad puts ~300 samples on a full turn.
const SAMPLE_TURNING: f64 = 0.02;
/// Fewest and most samples per segment.
const MIN_SAMPLES: usize = 128;
const MAX_SAMPLES: usize = 8192;
/// Samples used to estimate a segment's turning before the dense sampling.
const COARSE_SAMPLES: usize = 64;
/// Paths of up to this many segments get the per-segment floors above in full. Longer
/// paths share the floors' total (`SHARED_SEGMENTS` × floor) among their segments, down
/// to the `LONG_*` floors: their segments are short pieces of the same geometry, and the
/// dense count still follows each segment's turning (θ / [`SAMPLE_TURNING`]), so the
/// sampling stays as fine as the curve's shape asks while the cost stays linear with a
/// small constant (10⁵ waypoints would otherwise take 2·10⁷ samples).
const SHARED_SEGMENTS: usize = 64;
/// Per-segment floors of long paths: a segment of an odd-degree spline has at most a few
/// local extrema of speed or curvature, and every sampled local minimum is refined by
/// [`brent_min`], so 16 samples per segment still find them.
const LONG_MIN_SAMPLES: usize = 16;
const LONG_COARSE_SAMPLES: usize = 8;

/// `floor` for paths of up to [`SHARED_SEGMENTS`] segments, shared among more.
fn shared_floor(floor: usize, long_floor: usize, segments: usize) -> usize {
    (floor * SHARED_SEGMENTS / segments.max(1)).clamp(long_floor, floor)
}

/// Paths of fewer segments are analysed on the calling thread: there the fork-join of
/// rayon's pool would cost about what it saves (and sweeps already build many such
/// paths at once, one per thread).
const PARALLEL_SEGMENTS: usize = 64;

/// `f(k)` for every segment k = 0 … n−1, in order; on rayon's pool from
/// [`PARALLEL_SEGMENTS`] segments on. Each result depends on its segment alone and the
/// results are combined afterwards in segment order, so the analysis is the same, bit
/// for bit, whatever the number of threads.
fn per_segment<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    if n < PARALLEL_SEGMENTS {
        (0..n).map(f).collect()
    } else {
        (0..n).into_par_iter().map(f).collect()
    }
}

/// ‖σ'‖ below this fraction of the segment's mean speed counts as "not regular".
pub(crate) const REGULARITY_TOLERANCE: f64 = 1e-9;

/// One sample of the curve.
#[derive(Debug, Clone)]
pub(crate) struct Sample<const P: usize> {
    pub lambda: f64,
    pub point: Vector<P>,
    pub tangent: Vector<P>,
    pub speed: f64,
    /// The smallest of χ_1 … χ_{P−2} here (∞ for P = 2), from the same derivatives.
    pub curvature: f64,
}

/// The dense sampling and what it says about the curve.
#[derive(Debug, Clone)]
pub(crate) struct Analysis<const P: usize> {
    /// Each segment's samples, in increasing λ (at least two per segment).
    pub segments: Vec<Vec<Sample<P>>>,
    /// Approximate turning angle ∫‖e_1'‖dλ of each segment.
    pub turning: Vec<f64>,
    /// ℓ: the diagonal of the samples' bounding box (the path's size).
    pub reference_length: f64,
    /// The smallest ‖σ'‖ (refined), where.
    pub min_speed: Located,
}

/// Evaluates σ … σ^(order) into a stack buffer.
fn eval_into<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    lambda: f64,
    order: usize,
) -> [Vector<P>; MAX_DERIVATIVE + 1] {
    let mut out = [Vector::<P>::zeros(); MAX_DERIVATIVE + 1];
    curve.eval(k, lambda, &mut out[..=order]);
    out
}

/// The smallest of χ_1 … χ_{P−2} from σ … σ^(P−1) (the first one on ties), with its
/// 0-based index; (0, ∞) for P = 2.
fn smallest_curvature<const P: usize>(sigma: &[Vector<P>]) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    if P < 3 {
        return best;
    }
    let chi = frenet::curvatures(sigma);
    for (i, &c) in chi[..P - 2].iter().enumerate() {
        if c < best.1 {
            best = (i, c);
        }
    }
    best
}

/// Minimizes `f` on [a, b] by Brent's method (R. P. Brent, *Algorithms for Minimization
/// without Derivatives*, 1973, ch. 5: parabolic interpolation through the three best
/// points so far, and a golden-section step whenever the parabola's step is not a safe
/// reduction). Returns the best point evaluated, (argmin, min); it never leaves the
/// bracket. Unimodality is only needed locally: the bracket comes from a sampled local
/// minimum, so its neighbours bound it.
///
/// Why Brent's method rather than plain golden section: golden section spends ~80
/// evaluations on every bracket to shrink it to f64 resolution, and the analysis refines
/// one or two minima of speed and of curvature per segment, so on paths of 10⁵ segments
/// that was most of the loading time. Brent's method converges superlinearly on a
/// smooth minimum and is never much slower than golden section on a kink (χ_1 = |κ| at
/// a planar inflection) or when the minimum is at an end of the bracket.
///
/// It stops when either
/// * the bracket around x is within `tol` = 2ε|x| + ε(b − a)/10 of it (b − a the initial
///   bracket): f64 resolution of λ (golden section's 80 iterations ended at 2·10⁻¹⁷ of
///   the bracket), not Brent's customary √ε, because on a kink the value found is only
///   as small as the bracket is narrow; or
/// * the (convex) parabola through the three best points predicts less than
///   [`FLAT_DECREASE`]·ε|f(x)| of further decrease: f is flat to rounding around x, so
///   no λ can be told from x by its value any more. This is where the smooth minima end
///   (after a handful of evaluations instead of ~60 spent wandering in rounding noise);
///   the value is then found to rounding, and the location as well as rounding in f
///   allows, which is all golden section achieved too. The test is relative to |f(x)|,
///   so a minimum near 0 (a speed near a cusp, χ at an inflection) is pursued to λ
///   resolution.
pub(crate) fn brent_min(mut f: impl FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    /// (3 − √5)/2: the golden-section fraction.
    const GOLDEN: f64 = 0.381_966_011_250_105_1;
    /// Far more than any bracket needs (each step shrinks it or moves x by ≥ tol).
    const MAX_ITERATIONS: usize = 200;
    let t = 0.1 * f64::EPSILON * (b - a);
    let (mut a, mut b) = (a, b);
    let mut x = a + GOLDEN * (b - a);
    let mut fx = f(x);
    let (mut w, mut fw, mut v, mut fv) = (x, fx, x, fx);
    // d: the last step; e: the step before it.
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..MAX_ITERATIONS {
        let m = 0.5 * (a + b);
        let tol = 2.0 * f64::EPSILON * x.abs() + t;
        if (x - m).abs() <= 2.0 * tol - 0.5 * (b - a) {
            break;
        }
        let mut parabolic = false;
        if e.abs() > tol {
            // The parabola through (x, fx), (w, fw), (v, fv): its vertex is x + p/q.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let before_last = e;
            e = d;
            // Accept it if it is inside the bracket and less than half the step before
            // last (else the interpolation is not converging: golden section).
            if p.abs() < (0.5 * q * before_last).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                if x != w && x != v && w != v {
                    let curvature = ((fw - fx) / (w - x) - (fv - fx) / (v - x)) / (w - v);
                    if curvature > 0.0 && curvature * d * d <= FLAT_DECREASE * f64::EPSILON * fx.abs() {
                        break;
                    }
                }
                let u = x + d;
                if u - a < 2.0 * tol || b - u < 2.0 * tol {
                    d = if x < m { tol } else { -tol };
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x < m { b - x } else { a - x };
            d = GOLDEN * e;
        }
        // Never a step below tol: it could not tell the points apart.
        let u = if d.abs() >= tol {
            x + d
        } else {
            x + tol.copysign(d)
        };
        let fu = f(u);
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

/// The parabola's predicted decrease, in units of ε|f(x)|, below which [`brent_min`]
/// takes f as flat to rounding.
const FLAT_DECREASE: f64 = 4.0;

/// The sampled function one sample interval past each end of a segment, along the path
/// (see [`refine_minima`]).
#[derive(Debug, Clone, Copy)]
struct Beyond {
    /// At the previous segment's second-to-last sample.
    before: Option<f64>,
    /// At the next segment's second sample.
    after: Option<f64>,
}

impl Beyond {
    /// For segment `k` of `curve`: `None` past an end of an open path, and everywhere
    /// unless the stitches carry the function on continuously (`smooth`).
    fn of<const P: usize, C: Curve<P> + ?Sized>(
        curve: &C,
        segments: &[Vec<Sample<P>>],
        k: usize,
        smooth: bool,
        value: impl Fn(&Sample<P>) -> f64,
    ) -> Self {
        if !smooth {
            return Self {
                before: None,
                after: None,
            };
        }
        Self {
            before: curve.previous_segment(k).map(|p| {
                let s = &segments[p];
                value(&s[s.len() - 2])
            }),
            after: curve.next_segment(k).map(|q| value(&segments[q][1])),
        }
    }
}

/// For each local minimum of `value` over one segment's `samples` (in increasing λ),
/// refines it with `f` (the function at λ in that segment) on the bracket between its
/// neighbours; calls `visit(λ, value)` with each refined minimum, in increasing λ.
///
/// A sampled minimum at an end of the segment whose bracket is cut by the stitch is
/// settled without search when the path goes on downhill past it (`beyond`: the value
/// one sample interval further along the path, across a stitch the function is
/// continuous at, is smaller). Then it is no local minimum of the path: under the same
/// local unimodality the refinement assumes everywhere, now on the two sample intervals
/// either side of the stitch, the segment's smallest value near that end is the end
/// sample itself; the path's minimum lies further on and is refined in the next
/// segment. On long paths most segments' sampled minima are of this kind, and a search
/// would need ~60 evaluations to close in on the end.
fn refine_minima<const P: usize>(
    samples: &[Sample<P>],
    value: impl Fn(&Sample<P>) -> f64,
    beyond: Beyond,
    mut f: impl FnMut(f64) -> f64,
    mut visit: impl FnMut(f64, f64),
) {
    let n = samples.len();
    for i in 0..n {
        let here = value(&samples[i]);
        let left = if i > 0 {
            value(&samples[i - 1])
        } else {
            f64::INFINITY
        };
        let right = if i + 1 < n {
            value(&samples[i + 1])
        } else {
            f64::INFINITY
        };
        if !(here <= left && here <= right) {
            continue;
        }
        let downhill = (i == 0 && beyond.before.is_some_and(|v| v < here))
            || (i + 1 == n && beyond.after.is_some_and(|v| v < here));
        let a = samples[i.saturating_sub(1)].lambda;
        let b = samples[(i + 1).min(n - 1)].lambda;
        let (x, fx) = if b > a && !downhill {
            brent_min(&mut f, a, b)
        } else {
            (samples[i].lambda, here)
        };
        let (x, fx) = if here < fx {
            (samples[i].lambda, here)
        } else {
            (x, fx)
        };
        visit(x, fx);
    }
}

/// Samples segment `k` of `curve`: a coarse pass for its turning angle, then the dense
/// pass (at least `min_samples` + 1 samples). Errs where σ is not finite or σ' vanishes
/// at a sample, or on an empty or non-finite parameter interval.
fn sample_segment<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    coarse_samples: usize,
    min_samples: usize,
) -> Result<(Vec<Sample<P>>, f64), PathError> {
    let order = (P - 1).max(1);
    let (a, b) = curve.domain(k);
    if !(a.is_finite() && b.is_finite() && b > a) {
        return Err(PathError::InvalidParameter {
            name: "domain",
            reason: format!("segment {k} has parameter interval [{a}, {b}], which is empty or not finite"),
        });
    }
    // Coarse pass: the turning angle sets the density of the dense pass.
    let mut theta = 0.0;
    let mut prev: Option<Vector<P>> = None;
    for i in 0..=coarse_samples {
        let lambda = a + (b - a) * i as f64 / coarse_samples as f64;
        let s = eval_into(curve, k, lambda, 1)[1];
        let t = s / s.norm();
        // A zero or non-finite σ' here is diagnosed by the dense pass below;
        // it must not poison the estimate.
        if t.iter().all(|x| x.is_finite()) {
            if let Some(p) = prev {
                theta += p.dot(&t).clamp(-1.0, 1.0).acos();
            }
            prev = Some(t);
        }
    }
    let count = ((theta / SAMPLE_TURNING).ceil() as usize).clamp(min_samples, MAX_SAMPLES);
    let mut samples = Vec::with_capacity(count + 1);
    for i in 0..=count {
        let lambda = if i == count {
            b
        } else {
            a + (b - a) * i as f64 / count as f64
        };
        let s = eval_into(curve, k, lambda, order);
        let finite = s[..=order].iter().all(|v| v.iter().all(|x| x.is_finite()));
        let speed = s[1].norm();
        if !finite {
            return Err(PathError::NotRegular {
                segment: k,
                lambda,
                speed: f64::NAN,
            });
        }
        if speed.is_nan() || speed <= 0.0 {
            return Err(PathError::NotRegular {
                segment: k,
                lambda,
                speed,
            });
        }
        samples.push(Sample {
            lambda,
            point: s[0],
            tangent: s[1] / speed,
            speed,
            curvature: smallest_curvature::<P>(&s[..=order]).1,
        });
    }
    Ok((samples, theta))
}

impl<const P: usize> Analysis<P> {
    /// Samples every segment densely (adapted to its turning) and checks regularity.
    ///
    /// The segments are sampled, and then their minima refined, independently (in
    /// parallel on long paths, see [`per_segment`]); errors are those of a pass in
    /// segment order: the first segment whose sampling fails, else the first one that
    /// is not regular.
    pub fn new<C: Curve<P> + ?Sized>(curve: &C) -> Result<Self, PathError> {
        let n = curve.segment_count();
        if n == 0 {
            return Err(PathError::InvalidParameter {
                name: "curve",
                reason: "the curve has no segments".into(),
            });
        }
        let min_samples = shared_floor(MIN_SAMPLES, LONG_MIN_SAMPLES, n);
        let coarse_samples = shared_floor(COARSE_SAMPLES, LONG_COARSE_SAMPLES, n);
        let (segments, turning): (Vec<_>, Vec<_>) =
            per_segment(n, |k| sample_segment(curve, k, coarse_samples, min_samples))
                .into_iter()
                .collect::<Result<Vec<_>, _>>()?
                .into_iter()
                .unzip();

        // Regularity: every refined local minimum of the speed, compared with the
        // segment's mean speed (the ratio is independent of the parametrization's scale).
        let smooth = curve.continuity() >= 1;
        let speed_minima = per_segment(n, |k| {
            let mut found = Vec::new();
            refine_minima(
                &segments[k],
                |s| s.speed,
                Beyond::of(curve, &segments, k, smooth, |s| s.speed),
                |l| eval_into(curve, k, l, 1)[1].norm(),
                |l, v| found.push((l, v)),
            );
            found
        });
        let mut min_speed = Located {
            value: f64::INFINITY,
            segment: 0,
            lambda: 0.0,
        };
        for (k, found) in speed_minima.iter().enumerate() {
            let mut worst: Option<(f64, f64)> = None;
            for &(l, v) in found {
                if v < min_speed.value {
                    min_speed = Located {
                        value: v,
                        segment: k,
                        lambda: l,
                    };
                }
                if worst.is_none_or(|w| v < w.1) {
                    worst = Some((l, v));
                }
            }
            let mean = segments[k].iter().map(|s| s.speed).sum::<f64>() / segments[k].len() as f64;
            if let Some((l, v)) = worst.filter(|w| w.1.is_nan() || w.1 <= REGULARITY_TOLERANCE * mean) {
                return Err(PathError::NotRegular {
                    segment: k,
                    lambda: l,
                    speed: v,
                });
            }
        }

        let mut lo = Vector::<P>::repeat(f64::INFINITY);
        let mut hi = Vector::<P>::repeat(f64::NEG_INFINITY);
        for s in segments.iter().flatten() {
            lo = lo.inf(&s.point);
            hi = hi.sup(&s.point);
        }
        let reference_length = (hi - lo).norm();
        if reference_length.is_nan() || reference_length <= 0.0 {
            return Err(PathError::NotRegular {
                segment: 0,
                lambda: curve.domain(0).0,
                speed: 0.0,
            });
        }
        Ok(Self {
            segments,
            turning,
            reference_length,
            min_speed,
        })
    }

    /// The smallest of χ_1 … χ_{P−2} over the curve (refined local minima of the
    /// sampled min_i χ_i), or `None` when P = 2 (E3 then needs no curvature).
    ///
    /// Each segment's minima are refined on their own (in parallel on long paths) and
    /// then compared in segment order, the first of equal values kept.
    pub fn min_curvature<C: Curve<P> + ?Sized>(&self, curve: &C) -> Option<CurvatureMin> {
        if P < 3 {
            return None;
        }
        let order = P - 1;
        let ell = self.reference_length;
        // χ_1 … χ_{P−2} need σ' … σ^(P−1), continuous across the stitches.
        let smooth = curve.continuity() >= order;
        let smallest = |k: usize, l: f64| smallest_curvature::<P>(&eval_into(curve, k, l, order)[..=order]);
        let minima = per_segment(self.segments.len(), |k| {
            let mut found = Vec::new();
            refine_minima(
                &self.segments[k],
                |s| s.curvature,
                Beyond::of(curve, &self.segments, k, smooth, |s| s.curvature),
                |l| smallest(k, l).1,
                |l, _| found.push((l, smallest(k, l))),
            );
            found
        });
        let mut best: Option<CurvatureMin> = None;
        for (k, found) in minima.iter().enumerate() {
            for &(l, (i, c)) in found {
                if best.as_ref().is_none_or(|b| c < b.value) {
                    best = Some(CurvatureMin {
                        index: i + 1,
                        value: c,
                        relative: c * ell,
                        segment: k,
                        lambda: l,
                    });
                }
            }
        }
        best
    }

    /// Fits the affine 2-plane closest to the samples' points and tangents. Returns the
    /// oriented plane with its constant complement (see [`Plane`]), the planarity
    /// residual (largest out-of-plane component of a unit tangent or of a point offset
    /// divided by ℓ) and where it is largest.
    pub fn fit_plane(&self) -> (Plane<P>, f64, Located) {
        let ell = self.reference_length;
        // The running mean: a plain sum of points at 1e308 overflows to inf (and the
        // scatter below to NaN), the mean of them does not.
        let center = self
            .segments
            .iter()
            .flatten()
            .enumerate()
            .fold(Vector::<P>::zeros(), |mean, (k, s)| {
                mean + (s.point - mean) / (k + 1) as f64
            });
        let mut scatter = DMatrix::<f64>::zeros(P, P);
        for s in self.segments.iter().flatten() {
            let d = (s.point - center) / ell;
            for i in 0..P {
                for j in 0..P {
                    scatter[(i, j)] += s.tangent[i] * s.tangent[j] + d[i] * d[j];
                }
            }
        }
        let eig = scatter.symmetric_eigen();
        let mut order: Vec<usize> = (0..P).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let column = |i: usize| Vector::<P>::from_iterator(eig.eigenvectors.column(order[i]).iter().copied());
        let u = column(0);
        let v = column(1);

        let residual_of = |basis: &[Vector<P>]| -> (f64, Located) {
            let mut worst = Located {
                value: 0.0,
                segment: 0,
                lambda: self.segments[0][0].lambda,
            };
            for (k, s) in self
                .segments
                .iter()
                .enumerate()
                .flat_map(|(k, seg)| seg.iter().map(move |s| (k, s)))
            {
                for w in [s.tangent, (s.point - center) / ell] {
                    let mut r = w;
                    for b in basis {
                        r -= b * r.dot(b);
                    }
                    let x = r.norm();
                    if x > worst.value {
                        worst = Located {
                            value: x,
                            segment: k,
                            lambda: s.lambda,
                        };
                    }
                }
            }
            (worst.value, worst)
        };

        let (line_residual, line_worst) = residual_of(&[u]);
        let (residual, worst, plane_u, plane_v, complement) = if line_residual <= super::PLANAR_TOLERANCE {
            // A straight line: the plane is not determined by the curve. Choose the
            // complement closest to coordinate axes first, then the plane is the line
            // plus whatever direction is left.
            let (r, w) = (line_residual, line_worst);
            let complement = axis_complement(&[u], P - 2);
            let mut span = vec![u];
            span.extend_from_slice(&complement);
            let v = axis_complement(&span, 1)[0];
            (r, w, u, v, complement)
        } else {
            let (r, w) = residual_of(&[u, v]);
            let complement = axis_complement(&[u, v], P - 2);
            (r, w, u, v, complement)
        };
        // The complement is what the frame keeps constant: where it is an axis up to
        // rounding (the usual case: a horizontal plane, an orientation coordinate),
        // make it exactly that axis, and re-orthonormalize the plane basis against it,
        // so that e.g. e3 = (0, 0, 1) exactly rather than with 1e-29 residue.
        let complement = snap_to_axes(&complement);
        let mut plane_u = plane_u;
        let mut plane_v = plane_v;
        for _ in 0..2 {
            for c in &complement {
                plane_u -= c * plane_u.dot(c);
                plane_v -= c * plane_v.dot(c);
            }
        }
        plane_u /= plane_u.norm();
        plane_v -= plane_u * plane_v.dot(&plane_u);
        plane_v /= plane_v.norm();
        let mut constant = [Vector::<P>::zeros(); P];
        constant[0] = plane_u;
        constant[1] = plane_v;
        constant[2..].copy_from_slice(&complement);
        if determinant(&constant) < 0.0 {
            plane_v = -plane_v;
        }
        constant[0] = Vector::zeros();
        constant[1] = Vector::zeros();
        (
            Plane {
                u: plane_u,
                v: plane_v,
                constant,
            },
            residual,
            worst,
        )
    }
}

/// Zeroes the components of orthonormal `vectors` that are rounding residue (below
/// 1e-14), then re-orthonormalizes them in order; vectors that were axes up to rounding
/// become exact axes, others are unchanged to 1e-14.
fn snap_to_axes<const P: usize>(vectors: &[Vector<P>]) -> Vec<Vector<P>> {
    let mut out: Vec<Vector<P>> = Vec::with_capacity(vectors.len());
    for v in vectors {
        let mut x = v.map(|c| if c.abs() < 1e-14 { 0.0 } else { c });
        for o in &out {
            x -= o * x.dot(o);
        }
        out.push(x / x.norm());
    }
    out
}

/// The k-th coordinate axis.
fn axis<const P: usize>(k: usize) -> Vector<P> {
    let mut x = Vector::<P>::zeros();
    x[k] = 1.0;
    x
}

/// An orthonormal basis of `count` vectors orthogonal to the orthonormal `span`, as
/// close as possible to coordinate axes, ordered by axis index.
///
/// Axes are picked greedily by the size of their component orthogonal to `span` and to
/// the axes already picked (ties go to the higher index, so that for a line along x in
/// R^3 the complement is z and the plane is the horizontal one). The basis is then the
/// orthonormal basis of span^⊥ closest in Frobenius norm to the picked axes (orthogonal
/// Procrustes: the polar factor of their projections), so an axis that lies in span^⊥
/// is returned exactly, with its sign.
pub(crate) fn axis_complement<const P: usize>(span: &[Vector<P>], count: usize) -> Vec<Vector<P>> {
    if count == 0 {
        return Vec::new();
    }
    let project = |x: &Vector<P>, basis: &[Vector<P>]| {
        let mut r = *x;
        for _ in 0..2 {
            for b in basis {
                r -= b * r.dot(b);
            }
        }
        r
    };
    let mut basis: Vec<Vector<P>> = span.to_vec();
    let mut axes = Vec::with_capacity(count);
    for _ in 0..count {
        let mut best: Option<(usize, f64, Vector<P>)> = None;
        for k in (0..P).rev() {
            if axes.contains(&k) {
                continue;
            }
            let r = project(&axis::<P>(k), &basis);
            let x = r.norm();
            if best.as_ref().is_none_or(|b| x > b.1 + 1e-12) {
                best = Some((k, x, r));
            }
        }
        let (k, x, r) = best.expect("count ≤ P − span.len() leaves an axis");
        axes.push(k);
        basis.push(r / x);
    }
    axes.sort_unstable();
    // Procrustes on the projections onto span^⊥.
    let mut b = DMatrix::<f64>::zeros(P, count);
    for (j, &k) in axes.iter().enumerate() {
        let r = project(&axis::<P>(k), span);
        b.set_column(j, &DVector::from_column_slice(r.as_slice()));
    }
    let svd = b.svd(true, true);
    let (Some(uu), Some(vt)) = (svd.u, svd.v_t) else {
        unreachable!("SVD was asked for both factors")
    };
    let polar = uu * vt;
    let mut out: Vec<Vector<P>> = (0..count)
        .map(|j| Vector::<P>::from_iterator(polar.column(j).iter().copied()))
        .collect();
    // Clean up rounding so the complement is orthonormal to machine precision.
    for j in 0..count {
        let mut x = project(&out[j], span);
        x = project(&x, &out[..j]);
        out[j] = x / x.norm();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::spline::{Spline, SplineOptions};

    /// Runs `f` on a pool of `threads` threads.
    fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool")
            .install(f)
    }

    #[test]
    fn brent_min_finds_smooth_kinked_and_end_minima_to_lambda_resolution() {
        let counted = |f: &dyn Fn(f64) -> f64, a: f64, b: f64| {
            let mut n = 0;
            let (x, fx) = brent_min(
                |l| {
                    n += 1;
                    assert!((a..=b).contains(&l), "left the bracket at {l}");
                    f(l)
                },
                a,
                b,
            );
            (x, fx, n)
        };
        // A smooth minimum of value 0: the location to λ resolution, fast.
        let x0 = 0.123_456_789_012_345;
        let (x, _, n) = counted(&|l| (l - x0).powi(2) * (1.0 + l), 0.1, 0.2);
        assert!((x - x0).abs() < 1e-15, "{x} vs {x0}");
        assert!(n < 30, "{n} evaluations");
        // A smooth minimum of value 2: flat to rounding within ~√ε of x0; the value to
        // rounding, in a handful of evaluations.
        let (x, fx, n) = counted(&|l| 2.0 + 3.0 * (l - x0).powi(2), 0.1, 0.2);
        assert!(fx - 2.0 <= 8.0 * f64::EPSILON, "{fx}");
        assert!((x - x0).abs() < 1e-7, "{x} vs {x0}");
        assert!(n < 15, "{n} evaluations");
        // A kink (χ = |κ| at a planar inflection): to λ resolution.
        let (x, fx, _) = counted(&|l| (l - x0).abs(), 0.1, 0.2);
        assert!((x - x0).abs() < 1e-16 && fx < 1e-16, "{x}, {fx}");
        // At an end of the bracket.
        let (x, _, _) = counted(&|l| l, 0.0, 1e-3);
        assert!(x < 1e-18, "{x}");
        let (x, _, _) = counted(&|l| -l, 0.0, 1e-3);
        assert!(1e-3 - x < 1e-18, "{x}");
    }

    /// A long open quintic in R³ through a wiggly helix, with an inflection-like dip of
    /// the curvature, so that every kind of sampled minimum occurs.
    fn long_spline(n: usize) -> Spline<3> {
        let waypoints: Vec<Vector<3>> = (0..=n)
            .map(|i| {
                let t = i as f64 * 0.05;
                Vector::<3>::new(
                    t.cos() + 0.02 * t,
                    t.sin() * (1.0 + 0.3 * (0.7 * t).sin()),
                    0.1 * t,
                )
            })
            .collect();
        Spline::new(&waypoints, SplineOptions::<3>::open()).expect("a spline")
    }

    #[test]
    fn path_analysis_is_the_same_on_any_number_of_threads() {
        let spline = long_spline(4 * PARALLEL_SEGMENTS);
        let run = || {
            let a = Analysis::new(&spline).expect("regular");
            let samples: Vec<(f64, f64, f64)> = a
                .segments
                .iter()
                .flatten()
                .map(|s| (s.lambda, s.speed, s.curvature))
                .collect();
            (samples, a.min_speed, a.min_curvature(&spline), a.turning.clone())
        };
        let one = on_threads(1, run);
        for threads in [2, 3] {
            let many = on_threads(threads, run);
            assert!(
                one.0
                    .iter()
                    .zip(&many.0)
                    .all(|(x, y)| x.0.to_bits() == y.0.to_bits()
                        && x.1.to_bits() == y.1.to_bits()
                        && x.2.to_bits() == y.2.to_bits())
            );
            assert_eq!(one.0.len(), many.0.len());
            assert_eq!(one.1, many.1);
            assert_eq!(one.2, many.2);
            assert_eq!(one.3, many.3);
        }
    }

    #[test]
    fn path_minima_settled_at_stitches_are_the_refined_minima() {
        // The speed and curvature minima found with the stitch shortcut equal those of
        // refining every sampled minimum in its own segment (no shortcut).
        let spline = long_spline(2 * PARALLEL_SEGMENTS);
        let a = Analysis::new(&spline).expect("regular");
        let none = Beyond {
            before: None,
            after: None,
        };
        let mut speed = (f64::INFINITY, 0, 0.0);
        let mut curvature = (f64::INFINITY, 0, 0.0);
        for (k, samples) in a.segments.iter().enumerate() {
            refine_minima(
                samples,
                |s| s.speed,
                none,
                |l| eval_into(&spline, k, l, 1)[1].norm(),
                |l, v| {
                    if v < speed.0 {
                        speed = (v, k, l);
                    }
                },
            );
            refine_minima(
                samples,
                |s| s.curvature,
                none,
                |l| smallest_curvature::<3>(&eval_into(&spline, k, l, 2)[..=2]).1,
                |l, v| {
                    if v < curvature.0 {
                        curvature = (v, k, l);
                    }
                },
            );
        }
        let m = a.min_curvature(&spline).expect("P = 3");
        // The same minimum, up to rounding and to the stitch it is reported at.
        assert!((a.min_speed.value - speed.0).abs() <= 4.0 * f64::EPSILON * speed.0);
        assert!(
            (m.value - curvature.0).abs() <= 1e-12 * curvature.0,
            "{} vs {}",
            m.value,
            curvature.0
        );
        // And the shortcut is taken: most segments' sampled minima are at an end.
        let ends = a
            .segments
            .iter()
            .filter(|s| {
                let c: Vec<f64> = s.iter().map(|x| x.curvature).collect();
                c[0] <= c[1] || c[c.len() - 1] <= c[c.len() - 2]
            })
            .count();
        assert!(ends > a.segments.len() / 2, "{ends} of {}", a.segments.len());
    }
}
