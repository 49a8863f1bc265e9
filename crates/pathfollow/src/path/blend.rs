//! Polylines with their corners blended within a tolerance (Remark 4.2.4): C⁴ paths made
//! of straight pieces and short polynomial blends.
//!
//! The tube coordinates of §4.2.1 need σ, the frame and their first two λ-derivatives
//! continuous; the planar and rotation-minimizing frames (the ones that exist on
//! straight pieces, where the curvature is zero) read σ … σ''' (see
//! [`super::frame`]), the Frenet frame in R³ σ … σ⁗. A [`BlendedPolyline`] is C⁴, which
//! covers every frame that exists on it for P = 3.
//!
//! # The blend
//!
//! At a corner c with incoming unit direction a and outgoing unit direction b (turn angle
//! θ), both legs are cut at distance δ from c, at p₀ = c − δa and p₁ = c + δb. The blend
//! joins them over a λ interval of length L = 2δ (the legs are unit speed), with
//! t = (λ − λ₀)/L ∈ \[0, 1\]:
//!
//! σ(λ) = p₀ + a(λ − λ₀) + L(b − a)·H(t),  H(t) = 7t⁵ − 14t⁶ + 10t⁷ − 5t⁸/2,
//!
//! so σ' = a + (b − a)h(t) with h = H' = 35t⁴ − 84t⁵ + 70t⁶ − 20t⁷ the septic
//! smoothstep (h(0) = 0, h(1) = 1, h', h'', h''' zero at both ends). Hence at both ends
//! the position and σ' match the legs and σ'' = σ''' = σ⁗ = 0, as on the legs: C⁴. These
//! are the ten conditions of a degree-9 Hermite interpolant; the interpolant they
//! determine is this one, whose degree-9 coefficient vanishes by the symmetry
//! h(t) + h(1 − t) = 1 (which also gives H(1) = 1/2, so σ ends at p₁). The blend is a
//! polynomial, so [`Curve::eval`] returns its derivatives exactly.
//!
//! Properties (used and tested): σ' is a convex combination of a and b, so the speed is
//! at least cos(θ/2) (its value at t = 1/2); the blend stays in the triangle p₀, c, p₁
//! (so the waypoints' box bounds the curve); it is symmetric about the bisector, and its
//! point nearest the corner is σ(1/2) = c + δ(b − a)·35/256, at distance
//! δ·(35/128)·sin(θ/2) — linear in δ.
//!
//! # Choosing δ
//!
//! The deviation of a corner is the distance from the corner point to the blend, the
//! largest distance between the polyline and the blended path there. For each corner the
//! deviation of the blend with δ = 1 is computed numerically (dense sampling and a
//! golden-section refinement of the minimum of ‖σ(t) − c‖) and, since it scales linearly
//! in δ, δ = tolerance / that deviation. δ is then capped at half of each adjacent leg, so
//! that the blends of neighbouring corners do not overlap; **a capped corner deviates
//! less than the tolerance** ([`CornerBlend::capped`], [`CornerBlend::deviation`]). A
//! straight piece that the cuts leave empty (both neighbours capped at half the leg) is
//! dropped and the two blends meet directly.
//!
//! Waypoints where the polyline goes straight on (turn below
//! [`COLLINEAR_ANGLE`]) get no blend. A near-reversal,
//! with cos(θ/2) below [`MIN_BLEND_SPEED`], is refused ([`PathError::CornerReversal`],
//! naming the waypoint): its blend would slow to a near stop with a curvature of order
//! 1/(δ cos²(θ/2)).

use super::bounds::Aabb;
use super::curve::{Curve, Vector};
use super::error::PathError;
use super::polyline::{COLLINEAR_ANGLE, Polyline, turn_angle, waypoint_box};

/// The smallest speed ratio cos(θ/2) a blend may have at its middle: corners that turn
/// by more than π − 2·asin(10⁻³) ≈ π − 0.002 rad are refused.
pub const MIN_BLEND_SPEED: f64 = 1e-3;

/// Default corner tolerance (m) of path files: 1 mm.
pub const DEFAULT_CORNER_TOLERANCE: f64 = 1e-3;

/// H(t) = 7t⁵ − 14t⁶ + 10t⁷ − 5t⁸/2, coefficients of t⁰ … t⁸.
const H: [f64; 9] = [0.0, 0.0, 0.0, 0.0, 0.0, 7.0, -14.0, 10.0, -2.5];

/// Samples of the unit blend in the search for its point nearest the corner.
const DEVIATION_SAMPLES: usize = 64;

/// H^(r)(t) by Horner's scheme on the coefficients i!/(i − r)! c_i; zero for r > 8.
#[inline]
fn h_derivative(r: usize, t: f64) -> f64 {
    if r >= H.len() {
        return 0.0;
    }
    let mut acc = 0.0;
    for i in (r..H.len()).rev() {
        let falling: f64 = ((i - r + 1)..=i).map(|x| x as f64).product();
        acc = acc * t + H[i] * falling;
    }
    acc
}

/// One corner's blend, as built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornerBlend<const P: usize> {
    /// Index of the corner's waypoint in the polyline.
    pub waypoint: usize,
    /// The corner point c.
    pub corner: Vector<P>,
    /// The turn angle θ (radians).
    pub angle: f64,
    /// δ: how far from the corner each leg is cut (the blend spans λ ∈ \[s − δ, s + δ\]
    /// around the corner's arclength s along the polyline).
    pub cut: f64,
    /// The distance from the corner point to the blend (computed on the built blend):
    /// the tolerance, or less when `capped`.
    pub deviation: f64,
    /// Whether δ was capped at half an adjacent leg (then `deviation` < tolerance).
    pub capped: bool,
    /// The curve segment the blend is.
    pub segment: usize,
}

/// One segment: a straight piece of a leg, or a corner's blend.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Piece<const P: usize> {
    /// σ = start + (λ − λ₀)·direction.
    Straight {
        start: Vector<P>,
        direction: Vector<P>,
        lambda0: f64,
        end: f64,
    },
    /// The blend of the module docs; `blend` indexes [`BlendedPolyline::blends`].
    Blend {
        p0: Vector<P>,
        a: Vector<P>,
        b: Vector<P>,
        length: f64,
        lambda0: f64,
        blend: usize,
    },
}

impl<const P: usize> Piece<P> {
    fn domain(&self) -> (f64, f64) {
        match *self {
            Piece::Straight { lambda0, end, .. } => (lambda0, end),
            Piece::Blend { lambda0, length, .. } => (lambda0, lambda0 + length),
        }
    }

    #[inline]
    fn eval(&self, lambda: f64, out: &mut [Vector<P>]) {
        match *self {
            Piece::Straight {
                start,
                direction,
                lambda0,
                ..
            } => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = match i {
                        0 => start + direction * (lambda - lambda0),
                        1 => direction,
                        _ => Vector::zeros(),
                    };
                }
            }
            Piece::Blend {
                p0,
                a,
                b,
                length,
                lambda0,
                ..
            } => {
                let t = (lambda - lambda0) / length;
                let ba = b - a;
                let inv = 1.0 / length;
                // σ^(r) = (b − a)·H^(r)(t)·L^(1 − r) for r ≥ 2.
                let mut scale = 1.0;
                for (r, o) in out.iter_mut().enumerate() {
                    let hr = h_derivative(r, t);
                    *o = match r {
                        0 => p0 + a * (lambda - lambda0) + ba * (length * hr),
                        1 => a + ba * hr,
                        _ => {
                            scale *= inv;
                            ba * (hr * scale)
                        }
                    };
                }
            }
        }
    }
}

/// A [`Polyline`] with each corner replaced by a polynomial blend within a tolerance:
/// C⁴ (module docs). Segments are the straight pieces and the blends in path order, all
/// on one λ axis, the polyline's arclength (the blend of a corner at arclength s spans
/// \[s − δ, s + δ\]; on a closed path the blend of waypoint 0 is the last segment, on
/// \[ℓ − δ, ℓ + δ\] with ℓ the length).
#[derive(Debug, Clone, PartialEq)]
pub struct BlendedPolyline<const P: usize> {
    polyline: Polyline<P>,
    tolerance: f64,
    pieces: Vec<Piece<P>>,
    blends: Vec<CornerBlend<P>>,
    bounds: Aabb<P>,
}

/// ‖σ(t) − c‖ on the unit blend (δ = 1) at `t`.
fn unit_distance<const P: usize>(a: &Vector<P>, b: &Vector<P>, t: f64) -> f64 {
    // σ − c = −a + 2(a t + (b − a) H(t)).
    (a * (2.0 * t - 1.0) + (b - a) * (2.0 * h_derivative(0, t))).norm()
}

/// The distance from the corner to the blend with cut `delta` between unit directions
/// `a`, `b`: min over t of ‖σ(t) − c‖, by sampling and golden-section refinement.
fn deviation<const P: usize>(a: &Vector<P>, b: &Vector<P>, delta: f64) -> f64 {
    let f = |t: f64| unit_distance(a, b, t);
    let step = 1.0 / DEVIATION_SAMPLES as f64;
    let best = (0..=DEVIATION_SAMPLES)
        .map(|i| i as f64 * step)
        .min_by(|x, y| f(*x).total_cmp(&f(*y)))
        .unwrap_or(0.5);
    let (mut lo, mut hi) = ((best - step).max(0.0), (best + step).min(1.0));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..80 {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    delta * f1.min(f2).min(f(best))
}

impl<const P: usize> BlendedPolyline<P> {
    /// Blends every corner of `polyline` so that it deviates from the corner point by
    /// `tolerance` (less where a cut is capped at half a leg; module docs).
    ///
    /// # Errors
    ///
    /// [`PathError::InvalidParameter`] (`corner_tolerance`) unless the tolerance is a
    /// positive finite number; [`PathError::CornerReversal`] naming the first corner
    /// that turns back by nearly π.
    pub fn new(polyline: Polyline<P>, tolerance: f64) -> Result<Self, PathError> {
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(PathError::InvalidParameter {
                name: "corner_tolerance",
                reason: format!("must be a positive finite length, got {tolerance}"),
            });
        }
        let legs = polyline.legs();
        let n = legs.len();
        let closed = polyline.is_closed();
        // cut[j]: δ at the joint where leg j − 1 (leg n − 1 for j = 0 when closed) meets
        // leg j; zero where there is no blend.
        let mut cut = vec![0.0; n + 1];
        let mut info = vec![(0.0, false); n + 1];
        let joints = if closed { 0..n } else { 1..n };
        for j in joints {
            let (inc, out) = (&legs[(j + n - 1) % n], &legs[j]);
            let (a, b) = (inc.direction, out.direction);
            let angle = turn_angle(&a, &b);
            if angle <= COLLINEAR_ANGLE {
                continue;
            }
            let speed = (a + b).norm() / 2.0;
            if speed.is_nan() || speed < MIN_BLEND_SPEED {
                return Err(PathError::CornerReversal {
                    waypoint: j,
                    angle,
                    margin: std::f64::consts::PI - 2.0 * MIN_BLEND_SPEED.acos(),
                });
            }
            let unit = deviation(&a, &b, 1.0);
            let wanted = tolerance / unit;
            let cap = 0.5 * inc.length.min(out.length);
            let capped = wanted > cap;
            cut[j] = if capped { cap } else { wanted };
            info[j] = (angle, capped);
        }
        if closed {
            cut[n] = cut[0];
            info[n] = info[0];
        }
        let mut pieces = Vec::with_capacity(2 * n);
        let mut blends = Vec::with_capacity(n);
        let mut blend_at = |j: usize, pieces: &mut Vec<Piece<P>>| {
            let (inc, out) = (&legs[(j + n - 1) % n], &legs[j % n]);
            let delta = cut[j];
            let (a, b) = (inc.direction, out.direction);
            let s = inc.lambda_start + inc.length;
            pieces.push(Piece::Blend {
                p0: out.start - a * delta,
                a,
                b,
                length: 2.0 * delta,
                lambda0: s - delta,
                blend: blends.len(),
            });
            let (angle, capped) = info[j];
            blends.push(CornerBlend {
                waypoint: j % n,
                corner: out.start,
                angle,
                cut: delta,
                deviation: deviation(&a, &b, delta),
                capped,
                segment: pieces.len() - 1,
            });
        };
        for (k, leg) in legs.iter().enumerate() {
            if k > 0 && cut[k] > 0.0 {
                blend_at(k, &mut pieces);
            }
            let (from, to) = (cut[k], leg.length - cut[k + 1]);
            if to - from > 1e-9 * leg.length {
                pieces.push(Piece::Straight {
                    start: leg.point(leg.lambda_start + from),
                    direction: leg.direction,
                    lambda0: leg.lambda_start + from,
                    end: leg.lambda_start + to,
                });
            }
        }
        if closed && cut[0] > 0.0 {
            blend_at(n, &mut pieces);
        }
        let bounds = waypoint_box(polyline.waypoints());
        Ok(Self {
            polyline,
            tolerance,
            pieces,
            blends,
            bounds,
        })
    }

    /// The polyline whose corners are blended.
    pub fn polyline(&self) -> &Polyline<P> {
        &self.polyline
    }

    /// The corner tolerance asked for.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The blends, in path order (on a closed path the blend of waypoint 0 comes last).
    pub fn blends(&self) -> &[CornerBlend<P>] {
        &self.blends
    }

    /// The blend that segment `k` is, if it is one (else it is a straight piece).
    pub fn segment_blend(&self, k: usize) -> Option<&CornerBlend<P>> {
        match self.pieces[k] {
            Piece::Blend { blend, .. } => self.blends.get(blend),
            Piece::Straight { .. } => None,
        }
    }

    /// The largest deviation of any corner (0 without corners): at most the tolerance.
    pub fn max_deviation(&self) -> f64 {
        self.blends.iter().map(|b| b.deviation).fold(0.0, f64::max)
    }
}

impl<const P: usize> Curve<P> for BlendedPolyline<P> {
    fn segment_count(&self) -> usize {
        self.pieces.len()
    }
    fn domain(&self, k: usize) -> (f64, f64) {
        self.pieces[k].domain()
    }
    fn is_closed(&self) -> bool {
        self.polyline.is_closed()
    }
    /// 4: position, σ' and σ'' = σ''' = σ⁗ = 0 match where a blend meets a straight
    /// piece (or the next blend).
    fn continuity(&self) -> usize {
        4
    }
    fn bounding_box(&self) -> Option<Aabb<P>> {
        Some(self.bounds)
    }
    /// Straight pieces: point, direction, zeros. Blends: the polynomial of the module
    /// docs and its exact derivatives (zero past order 9). Allocation-free.
    #[inline]
    fn eval(&self, k: usize, lambda: f64, out: &mut [Vector<P>]) {
        self.pieces[k].eval(lambda, out);
    }
}
