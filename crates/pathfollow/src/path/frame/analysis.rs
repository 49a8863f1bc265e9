//! Build-time analysis of a curve: dense sampling, regularity, planarity (with the plane
//! and its axis-aligned complement), and where the Frenet curvatures χ_1 … χ_{P−2} are
//! smallest. Allocates freely: it runs once, before the control loop.

use nalgebra::{DMatrix, DVector};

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
/// golden section, so 16 samples per segment still find them.
const LONG_MIN_SAMPLES: usize = 16;
const LONG_COARSE_SAMPLES: usize = 8;

/// `floor` for paths of up to [`SHARED_SEGMENTS`] segments, shared among more.
fn shared_floor(floor: usize, long_floor: usize, segments: usize) -> usize {
    (floor * SHARED_SEGMENTS / segments.max(1)).clamp(long_floor, floor)
}
/// Golden-section iterations when a sampled minimum is refined: the bracket shrinks
/// by 0.618^80 ≈ 2e-17, below the resolution of λ.
const GOLDEN_ITERATIONS: usize = 80;

/// ‖σ'‖ below this fraction of the segment's mean speed counts as "not regular".
pub(crate) const REGULARITY_TOLERANCE: f64 = 1e-9;

/// One sample of the curve.
#[derive(Debug, Clone)]
pub(crate) struct Sample<const P: usize> {
    pub segment: usize,
    pub lambda: f64,
    pub point: Vector<P>,
    pub tangent: Vector<P>,
    pub speed: f64,
}

/// The dense sampling and what it says about the curve.
#[derive(Debug, Clone)]
pub(crate) struct Analysis<const P: usize> {
    pub samples: Vec<Sample<P>>,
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

/// Minimizes `f` on [a, b] by golden section; returns (argmin, min) and never leaves
/// the bracket. Unimodality is only needed locally: the bracket comes from a sampled
/// local minimum, so its neighbours bound it.
pub(crate) fn golden_min(mut f: impl FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut a, mut b) = (a, b);
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..GOLDEN_ITERATIONS {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - INV_PHI * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + INV_PHI * (b - a);
            fd = f(d);
        }
        if b - a <= f64::EPSILON * (a.abs() + b.abs()) {
            break;
        }
    }
    let (fa, fb) = (f(a), f(b));
    [(c, fc), (d, fd), (a, fa), (b, fb)]
        .into_iter()
        .fold((c, fc), |best, x| if x.1 < best.1 { x } else { best })
}

/// For each local minimum of the sampled `values` inside one segment (indices `range`
/// of `samples`), refines it with `f` on the bracket between its neighbours; calls
/// `visit(segment, λ, value)` with each refined minimum.
fn refine_minima<const P: usize>(
    samples: &[Sample<P>],
    values: &[f64],
    range: std::ops::Range<usize>,
    mut f: impl FnMut(usize, f64) -> f64,
    mut visit: impl FnMut(usize, f64, f64),
) {
    let (lo, hi) = (range.start, range.end);
    for i in lo..hi {
        let left = if i > lo { values[i - 1] } else { f64::INFINITY };
        let right = if i + 1 < hi { values[i + 1] } else { f64::INFINITY };
        if values[i] <= left && values[i] <= right {
            let k = samples[i].segment;
            let a = samples[if i > lo { i - 1 } else { i }].lambda;
            let b = samples[if i + 1 < hi { i + 1 } else { i }].lambda;
            let (x, fx) = if b > a {
                golden_min(|l| f(k, l), a, b)
            } else {
                (samples[i].lambda, values[i])
            };
            let (x, fx) = if values[i] < fx {
                (samples[i].lambda, values[i])
            } else {
                (x, fx)
            };
            visit(k, x, fx);
        }
    }
}

impl<const P: usize> Analysis<P> {
    /// Samples every segment densely (adapted to its turning) and checks regularity.
    pub fn new<C: Curve<P> + ?Sized>(curve: &C) -> Result<Self, PathError> {
        let n = curve.segment_count();
        if n == 0 {
            return Err(PathError::InvalidParameter {
                name: "curve",
                reason: "the curve has no segments".into(),
            });
        }
        let order = (P - 1).max(1);
        let min_samples = shared_floor(MIN_SAMPLES, LONG_MIN_SAMPLES, n);
        let coarse_samples = shared_floor(COARSE_SAMPLES, LONG_COARSE_SAMPLES, n);
        let mut samples = Vec::new();
        let mut turning = Vec::with_capacity(n);
        let mut ranges = Vec::with_capacity(n);
        for k in 0..n {
            let (a, b) = curve.domain(k);
            if !(a.is_finite() && b.is_finite() && b > a) {
                return Err(PathError::InvalidParameter {
                    name: "domain",
                    reason: format!(
                        "segment {k} has parameter interval [{a}, {b}], which is empty or not finite"
                    ),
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
            turning.push(theta);
            let count = ((theta / SAMPLE_TURNING).ceil() as usize).clamp(min_samples, MAX_SAMPLES);
            let start = samples.len();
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
                    segment: k,
                    lambda,
                    point: s[0],
                    tangent: s[1] / speed,
                    speed,
                });
            }
            ranges.push(start..samples.len());
        }

        // Regularity: refine every local minimum of the speed, compare with the
        // segment's mean speed (the ratio is independent of the parametrization's scale).
        let speeds: Vec<f64> = samples.iter().map(|s| s.speed).collect();
        let mut min_speed = Located {
            value: f64::INFINITY,
            segment: 0,
            lambda: 0.0,
        };
        for range in &ranges {
            let mean = speeds[range.clone()].iter().sum::<f64>() / range.len() as f64;
            let mut worst: Option<(usize, f64, f64)> = None;
            refine_minima(
                &samples,
                &speeds,
                range.clone(),
                |k, l| eval_into(curve, k, l, 1)[1].norm(),
                |k, l, v| {
                    if v < min_speed.value {
                        min_speed = Located {
                            value: v,
                            segment: k,
                            lambda: l,
                        };
                    }
                    if worst.is_none_or(|w| v < w.2) {
                        worst = Some((k, l, v));
                    }
                },
            );
            if let Some((k, l, v)) = worst.filter(|w| w.2.is_nan() || w.2 <= REGULARITY_TOLERANCE * mean) {
                return Err(PathError::NotRegular {
                    segment: k,
                    lambda: l,
                    speed: v,
                });
            }
        }

        let mut lo = Vector::<P>::repeat(f64::INFINITY);
        let mut hi = Vector::<P>::repeat(f64::NEG_INFINITY);
        for s in &samples {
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
            samples,
            turning,
            reference_length,
            min_speed,
        })
    }

    fn segment_ranges(&self) -> Vec<std::ops::Range<usize>> {
        let mut out: Vec<std::ops::Range<usize>> = Vec::new();
        for (i, s) in self.samples.iter().enumerate() {
            match out.last_mut() {
                Some(r) if self.samples[r.start].segment == s.segment => r.end = i + 1,
                _ => out.push(i..i + 1),
            }
        }
        out
    }

    /// The smallest of χ_1 … χ_{P−2} over the curve (refined local minima of the
    /// sampled min_i χ_i), or `None` when P = 2 (E3 then needs no curvature).
    pub fn min_curvature<C: Curve<P> + ?Sized>(&self, curve: &C) -> Option<CurvatureMin> {
        if P < 3 {
            return None;
        }
        let order = P - 1;
        let ell = self.reference_length;
        let smallest = |k: usize, l: f64| -> (usize, f64) {
            let chi = frenet::curvatures(&eval_into(curve, k, l, order)[..=order]);
            let mut best = (0, f64::INFINITY);
            for (i, &c) in chi[..P - 2].iter().enumerate() {
                if c < best.1 {
                    best = (i, c);
                }
            }
            best
        };
        let values: Vec<f64> = self
            .samples
            .iter()
            .map(|s| smallest(s.segment, s.lambda).1)
            .collect();
        let mut best: Option<CurvatureMin> = None;
        for range in self.segment_ranges() {
            refine_minima(
                &self.samples,
                &values,
                range,
                |k, l| smallest(k, l).1,
                |k, l, _| {
                    let (i, c) = smallest(k, l);
                    if best.as_ref().is_none_or(|b| c < b.value) {
                        best = Some(CurvatureMin {
                            index: i + 1,
                            value: c,
                            relative: c * ell,
                            segment: k,
                            lambda: l,
                        });
                    }
                },
            );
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
            .samples
            .iter()
            .enumerate()
            .fold(Vector::<P>::zeros(), |mean, (k, s)| {
                mean + (s.point - mean) / (k + 1) as f64
            });
        let mut scatter = DMatrix::<f64>::zeros(P, P);
        for s in &self.samples {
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
                lambda: self.samples[0].lambda,
            };
            for s in &self.samples {
                for w in [s.tangent, (s.point - center) / ell] {
                    let mut r = w;
                    for b in basis {
                        r -= b * r.dot(b);
                    }
                    let x = r.norm();
                    if x > worst.value {
                        worst = Located {
                            value: x,
                            segment: s.segment,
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
