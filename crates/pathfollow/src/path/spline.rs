//! Odd-degree interpolating splines through waypoints (§4.1, §4.3.2).
//!
//! Segment k joins waypoints w_k and w_(k+1) and is parametrized by the local chord
//! length, λ ∈ I_k = [0, l_k] with l_k = ‖w_(k+1) − w_k‖ (§4.1, after Assumption 4.1.1;
//! the thesis's path of §4.3.2 is the closed quintic case). Each segment is a polynomial
//! of odd degree d = 2m + 1 stored by its monomial coefficients in λ, and the segments
//! join with d − 1 continuous derivatives, so a degree d ≥ P + 2 satisfies Assumption
//! 4.1.1 (C^(P+1)).
//!
//! # Which spline
//!
//! With m = (d − 1)/2, the spline is the interpolant that minimizes
//!
//! ```text
//! E = Σ_k ∫_0^(l_k) ‖σ_k^(m+1)(λ)‖² dλ
//! ```
//!
//! over all C^m piecewise polynomials of degree d through the waypoints. The minimizer is
//! C^(2m) = C^(d−1) (integrating the first variation by parts, every interior knot
//! contributes the jumps of σ^(m+1) … σ^(2m)), and it satisfies the natural end conditions
//! of the variational problem:
//!
//! * **open, [`SplineEnds::Natural`]**: σ^(m+1) = … = σ^(2m) = 0 at both ends, i.e. the
//!   derivatives (d+1)/2 … d−1 vanish (cubic: σ'' = 0; quintic: σ''' = σ'''' = 0);
//! * **open, [`SplineEnds::Clamped`]**: σ' is given at both ends and
//!   σ^(m+1) = … = σ^(2m−1) = 0 there, i.e. the derivatives (d+1)/2 … d−2 vanish
//!   (cubic: nothing more; quintic: σ''' = 0; septic: σ'''' = σ^(5) = 0);
//! * **closed**: periodic, all derivatives 1 … d−1 continuous across the closure.
//!
//! These are scipy's `make_interp_spline` with `bc_type` = `"natural"` (cubic),
//! `([(3,0),(4,0)], [(3,0),(4,0)])` (natural quintic), `([(1,s),(3,0)], [(1,e),(3,0)])`
//! (clamped quintic) and `"periodic"`, with breakpoints at the cumulative chord lengths;
//! `scripts/reference_spline.py` and `tests/spline.rs` check this.
//!
//! The solution is unique when there are enough waypoints: 2 for any spline, 3 for a
//! closed one (two would retrace one chord with zero speed at both ends), m + 1 for an
//! open natural spline and m − 1 for a clamped one; with fewer, a polynomial of degree
//! ≤ m that vanishes at the waypoints (with zero slope at clamped ends) could be added at
//! no cost, and [`Spline::new`] refuses with [`PathError::TooFewWaypoints`].
//!
//! # How it is computed
//!
//! Through τ = σ^(m+1) (see [`super::bspline`]): τ is a spline of degree m whose B-spline
//! coefficients solve the banded (cyclic when closed) symmetric positive definite
//! B-spline Gram system with divided differences of the waypoints on the right; after
//! diagonal scaling its condition number is bounded independently of the chord lengths.
//! It is factored once — by banded Cholesky for open ends (half-bandwidth m), by the
//! sparse Cholesky factorization of `nalgebra_sparse` for the cyclic system of a closed
//! path — and solved for the P coordinates; cost and memory are linear in the number of
//! waypoints (`benches/spline.rs` and `scripts/bench_spline_scipy.py` compare the build
//! with scipy's `make_interp_spline`).
//! The Taylor coefficients of orders m + 1 … d of each segment come from τ, those of
//! orders 1 … m from local Newton interpolation at each knot, and the constant term is
//! the waypoint itself. Waypoints enter only through chord vectors w_(k+1) − w_k, so a
//! large common offset of the coordinates costs no accuracy.
//!
//! The Hermite form with the knot derivatives as unknowns also gives an SPD banded system
//! (the energy's normal equations), but it loses the continuity of the high derivatives
//! to cancellation; [`super::bspline`] has the numbers.

use std::sync::OnceLock;

use super::bounds::{SegmentTree, polynomial_bounds};
use super::bspline::{MAX_HALF_ORDER, Nodes, taylor_coefficients};
use super::curve::{Curve, Vector};
use super::error::PathError;

/// The highest degree supported (the fit's work arrays are sized for it). The frame of
/// §4.2.1 needs C^(P+1) with P ≤ 6, i.e. degree 9 at most, so this leaves room.
pub const MAX_DEGREE: usize = 2 * MAX_HALF_ORDER + 1;

/// Relative distance (to the waypoints' bounding-box diagonal) below which the last
/// waypoint of a closed path counts as a repetition of the first and is dropped.
pub const CLOSURE_TOLERANCE: f64 = 1e-12;

/// Relative chord length (to the waypoints' bounding-box diagonal) at or below which two
/// consecutive waypoints count as repeated. Such chords are input mistakes rather than
/// geometry: the fit itself stays accurate far beyond (continuity to 10⁻¹⁰ at chord
/// ratios of 10⁶, see [`super::bspline`]).
pub const REPEAT_TOLERANCE: f64 = 1e-10;

/// End conditions of an open spline (a closed spline is periodic and refuses
/// [`SplineEnds::Clamped`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SplineEnds<const P: usize> {
    /// The natural conditions of the energy: derivatives (d+1)/2 … d−1 vanish at both
    /// ends (cubic: σ'' = 0).
    Natural,
    /// σ' = dσ/dλ given at both ends; derivatives (d+1)/2 … d−2 vanish there.
    ///
    /// λ is the chord-length parameter, so a unit vector asks for unit speed, which the
    /// chord-length parametrization has approximately; a vector of length v asks for v
    /// times that.
    Clamped {
        /// σ'(0) on the first segment.
        start: Vector<P>,
        /// σ'(l_(n−1)) on the last segment.
        end: Vector<P>,
    },
}

/// How to build a [`Spline`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplineOptions<const P: usize> {
    /// Odd polynomial degree d ≥ 1; the spline is C^(d−1).
    pub degree: usize,
    /// Whether the path is closed (periodic).
    pub closed: bool,
    /// End conditions of an open path; must be [`SplineEnds::Natural`] when closed.
    pub ends: SplineEnds<P>,
}

impl<const P: usize> SplineOptions<P> {
    /// The smallest odd degree ≥ P + 2, the lowest that gives the C^(P+1) continuity of
    /// Assumption 4.1.1: quintic for P = 2, 3, septic for P = 4, 5, degree 9 for P = 6.
    #[must_use]
    pub const fn default_degree() -> usize {
        (P + 2) | 1
    }

    /// An open natural spline of the default degree.
    #[must_use]
    pub const fn open() -> Self {
        Self {
            degree: Self::default_degree(),
            closed: false,
            ends: SplineEnds::Natural,
        }
    }

    /// A closed (periodic) spline of the default degree.
    #[must_use]
    pub const fn closed() -> Self {
        Self {
            degree: Self::default_degree(),
            closed: true,
            ends: SplineEnds::Natural,
        }
    }

    /// An open spline of the default degree with clamped end derivatives dσ/dλ.
    #[must_use]
    pub const fn clamped(start: Vector<P>, end: Vector<P>) -> Self {
        Self {
            degree: Self::default_degree(),
            closed: false,
            ends: SplineEnds::Clamped { start, end },
        }
    }

    /// The same options with another degree.
    #[must_use]
    pub const fn with_degree(self, degree: usize) -> Self {
        Self { degree, ..self }
    }
}

impl<const P: usize> Default for SplineOptions<P> {
    /// [`SplineOptions::open`].
    fn default() -> Self {
        Self::open()
    }
}

/// An interpolating spline of odd degree d through waypoints in R^P: the path (4.2) made
/// of the segments σ_k: [0, l_k] → R^P of (4.1), chord-length parametrized (§4.1, §4.3.2),
/// C^(d−1) at every stitch (Assumption 4.1.1 when d ≥ P + 2); see the module docs for
/// the end conditions.
///
/// Built once, immutable, `Send + Sync`; [`Curve::eval`] allocates nothing.
#[derive(Debug, Clone)]
pub struct Spline<const P: usize> {
    /// The distinct waypoints (a closed path's repeated first point dropped).
    waypoints: Vec<Vector<P>>,
    /// l_k, one per segment.
    chords: Vec<f64>,
    degree: usize,
    closed: bool,
    ends: SplineEnds<P>,
    /// Segment k's monomial coefficients in λ: entries k(d+1) … k(d+1)+d, λ⁰ first.
    coefficients: Vec<Vector<P>>,
    /// falling[r(d+1) + i] = i!/(i − r)!, the factor of a_i λ^(i−r) in σ^(r).
    falling: Vec<f64>,
    /// Bounding boxes of the segments (Bernstein hulls) for the whole-path searches,
    /// built on the first search or projection (O(n), allocates once): a spline that is
    /// only evaluated never pays for it. [`FramedPath::new`](super::tube::FramedPath::new)
    /// builds it, so its per-step projections do not allocate.
    tree: OnceLock<SegmentTree<P>>,
}

/// Equal when the data is equal: the search tree is derived from it (and may not have
/// been built yet on either side).
impl<const P: usize> PartialEq for Spline<P> {
    fn eq(&self, other: &Self) -> bool {
        self.waypoints == other.waypoints
            && self.chords == other.chords
            && self.degree == other.degree
            && self.closed == other.closed
            && self.ends == other.ends
            && self.coefficients == other.coefficients
    }
}

impl<const P: usize> Spline<P> {
    /// The spline through `waypoints` (§4.1).
    ///
    /// For a closed path, a last waypoint equal to the first (within
    /// [`CLOSURE_TOLERANCE`] of the waypoints' extent) is dropped; otherwise the closing
    /// segment back to the first waypoint is added. So the 15 waypoints of the thesis's
    /// path (§4.3.2, last = first) give 14 segments.
    ///
    /// # Errors
    ///
    /// The first problem found, naming the waypoint(s):
    /// [`PathError::EvenDegree`] (even or zero degree), [`PathError::DegreeTooHigh`]
    /// (above [`MAX_DEGREE`]),
    /// [`PathError::InvalidParameter`] (clamped ends on a closed or linear spline, or
    /// non-finite end derivatives; coordinates whose extent overflows),
    /// [`PathError::NonFiniteWaypoint`], [`PathError::TooFewWaypoints`] (see its docs
    /// for the minima), [`PathError::RepeatedWaypoint`] (consecutive waypoints closer
    /// than [`REPEAT_TOLERANCE`] of the extent, including the closure pair
    /// (n − 1, 0) of a closed path), [`PathError::SplineSolve`] (numerical failure).
    pub fn new(waypoints: &[Vector<P>], options: SplineOptions<P>) -> Result<Self, PathError> {
        validate_options(&options)?;
        let points = distinct_waypoints(waypoints, &options)?;
        let chords = chord_lengths(&points, options.closed);
        let nodes = match (options.closed, options.ends) {
            (true, _) => Nodes::Periodic,
            (false, SplineEnds::Natural) => Nodes::Natural,
            (false, SplineEnds::Clamped { start, end }) => Nodes::Clamped { start, end },
        };
        let coefficients = taylor_coefficients(&points, &chords, nodes, options.degree)?;
        if let Some(k) = coefficients
            .chunks(options.degree + 1)
            .position(|c| c.iter().any(|v| !v.iter().all(|x| x.is_finite())))
        {
            return Err(PathError::SplineSolve {
                reason: format!(
                    "segment {k} has non-finite coefficients (chord length {:e}); \
                     rescale the waypoints to moderate units",
                    chords[k]
                ),
            });
        }
        let d = options.degree;
        let falling = (0..=d)
            .flat_map(|r| (0..=d).map(move |i| falling_factorial(i, r)))
            .collect();
        Ok(Self {
            waypoints: points,
            chords,
            degree: d,
            closed: options.closed,
            ends: options.ends,
            coefficients,
            falling,
            tree: OnceLock::new(),
        })
    }

    /// The spline through waypoints given as raw rows (as a path file gives them).
    ///
    /// # Errors
    ///
    /// [`PathError::DimensionMismatch`] for a row without P coordinates (index, P, found),
    /// [`PathError::NonFiniteWaypoint`] (index, coordinate, value), then everything
    /// [`Spline::new`] reports.
    pub fn from_rows<R: AsRef<[f64]>>(rows: &[R], options: SplineOptions<P>) -> Result<Self, PathError> {
        let mut points = Vec::with_capacity(rows.len());
        for (index, row) in rows.iter().enumerate() {
            let row = row.as_ref();
            if row.len() != P {
                return Err(PathError::DimensionMismatch {
                    index,
                    expected: P,
                    found: row.len(),
                });
            }
            check_finite(index, row)?;
            points.push(Vector::<P>::from_column_slice(row));
        }
        Self::new(&points, options)
    }

    /// The distinct waypoints the spline interpolates: σ_k(0) = w_k, σ_k(l_k) = w_(k+1)
    /// (w_0 again after the last segment of a closed path).
    #[must_use]
    pub fn waypoints(&self) -> &[Vector<P>] {
        &self.waypoints
    }

    /// The polynomial degree d.
    #[must_use]
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The end conditions (always [`SplineEnds::Natural`] for a closed spline).
    #[must_use]
    pub fn ends(&self) -> SplineEnds<P> {
        self.ends
    }

    /// The chord lengths l_k, one per segment: I_k = [0, l_k].
    #[must_use]
    pub fn chord_lengths(&self) -> &[f64] {
        &self.chords
    }

    /// Σ_k l_k, the total parameter length (a lower bound of the arclength).
    #[must_use]
    pub fn total_chord_length(&self) -> f64 {
        self.chords.iter().sum()
    }

    /// The global knots 0, l_0, l_0 + l_1, …, Σ l_k (segment count + 1 values): the
    /// breakpoints of the spline seen as one function of the cumulative chord length.
    #[must_use]
    pub fn knots(&self) -> Vec<f64> {
        std::iter::once(0.0)
            .chain(self.chords.iter().scan(0.0, |s, l| {
                *s += l;
                Some(*s)
            }))
            .collect()
    }

    /// Segment k's monomial coefficients a_0 … a_d in the local λ:
    /// σ_k(λ) = Σ_i a_i λ^i (the form printed in §4.3.2).
    ///
    /// # Panics
    ///
    /// If `k >= segment_count()`.
    #[must_use]
    pub fn segment_coefficients(&self, k: usize) -> &[Vector<P>] {
        let width = self.degree + 1;
        &self.coefficients[k * width..(k + 1) * width]
    }
}

impl<const P: usize> Curve<P> for Spline<P> {
    fn segment_count(&self) -> usize {
        self.chords.len()
    }

    fn domain(&self, k: usize) -> (f64, f64) {
        (0.0, self.chords[k])
    }

    fn is_closed(&self) -> bool {
        self.closed
    }

    fn continuity(&self) -> usize {
        self.degree - 1
    }

    fn polynomial_degree(&self) -> Option<usize> {
        Some(self.degree)
    }

    fn bounds(&self) -> Option<&SegmentTree<P>> {
        Some(self.tree.get_or_init(|| {
            let (boxes, speeds): (Vec<_>, Vec<_>) = self
                .coefficients
                .chunks(self.degree + 1)
                .zip(&self.chords)
                .map(|(a, l)| polynomial_bounds(a, *l))
                .unzip();
            SegmentTree::with_speeds(&boxes, speeds)
        }))
    }

    /// σ_k^(r)(λ) for r < `out.len()` by Horner's scheme on the derivative's
    /// coefficients i!/(i−r)! a_i; orders above d are zero. Panics if `k` is not a
    /// segment.
    fn eval(&self, k: usize, lambda: f64, out: &mut [Vector<P>]) {
        let d = self.degree;
        let coefficients = self.segment_coefficients(k);
        for (r, slot) in out.iter_mut().enumerate() {
            if r > d {
                *slot = Vector::zeros();
                continue;
            }
            let factors = &self.falling[r * (d + 1)..(r + 1) * (d + 1)];
            let mut acc = Vector::<P>::zeros();
            for i in (r..=d).rev() {
                acc = acc * lambda + coefficients[i] * factors[i];
            }
            *slot = acc;
        }
    }
}

/// i!/(i − r)! (0 when r > i), exact in f64 for the degrees supported.
fn falling_factorial(i: usize, r: usize) -> f64 {
    if r > i {
        0.0
    } else {
        ((i - r + 1)..=i).map(|x| x as f64).product()
    }
}

pub(super) fn check_finite(index: usize, coordinates: &[f64]) -> Result<(), PathError> {
    match coordinates.iter().position(|x| !x.is_finite()) {
        Some(coordinate) => Err(PathError::NonFiniteWaypoint {
            index,
            coordinate,
            value: coordinates[coordinate],
        }),
        None => Ok(()),
    }
}

/// Checks degree and end conditions.
fn validate_options<const P: usize>(options: &SplineOptions<P>) -> Result<(), PathError> {
    let degree = options.degree;
    if degree % 2 == 0 {
        return Err(PathError::EvenDegree { degree });
    }
    if degree > MAX_DEGREE {
        return Err(PathError::DegreeTooHigh {
            degree,
            maximum: MAX_DEGREE,
        });
    }
    if let SplineEnds::Clamped { start, end } = options.ends {
        let reason = if options.closed {
            Some("a closed spline is periodic and takes no end conditions".to_string())
        } else if degree == 1 {
            Some("a linear spline (degree 1) cannot take end derivatives".to_string())
        } else if !start.iter().chain(end.iter()).all(|x| x.is_finite()) {
            Some(format!(
                "clamped end derivatives must be finite, got {start:?} and {end:?}"
            ))
        } else {
            None
        };
        if let Some(reason) = reason {
            return Err(PathError::InvalidParameter { name: "ends", reason });
        }
    }
    Ok(())
}

/// Validates the waypoints and returns the distinct ones (closure duplicate dropped).
fn distinct_waypoints<const P: usize>(
    waypoints: &[Vector<P>],
    options: &SplineOptions<P>,
) -> Result<Vec<Vector<P>>, PathError> {
    let too_few =
        |count: usize, minimum: usize, what: String| Err(PathError::TooFewWaypoints { count, minimum, what });
    if waypoints.len() < 2 {
        return too_few(waypoints.len(), 2, "a spline".into());
    }
    for (index, w) in waypoints.iter().enumerate() {
        check_finite(index, w.as_slice())?;
    }
    let scale = extent(waypoints);
    if !scale.is_finite() {
        return Err(PathError::InvalidParameter {
            name: "waypoints",
            reason: "the waypoints' extent overflows f64; rescale them".into(),
        });
    }
    let repeated = |first: usize, second: usize| {
        let chord = scaled_norm(&(waypoints[second] - waypoints[first]));
        if chord <= REPEAT_TOLERANCE * scale {
            Err(PathError::RepeatedWaypoint { first, second, chord })
        } else {
            Ok(())
        }
    };
    for i in 0..waypoints.len() - 1 {
        repeated(i, i + 1)?;
    }
    let mut points = waypoints.to_vec();
    let last = waypoints.len() - 1;
    if options.closed {
        if scaled_norm(&(waypoints[last] - waypoints[0])) <= CLOSURE_TOLERANCE * scale {
            points.pop();
        } else {
            // Neither the same point nor a proper waypoint: the closing chord would be
            // degenerate.
            repeated(last, 0)?;
        }
    }
    let count = points.len();
    let m = (options.degree - 1) / 2;
    let (minimum, what) = match (options.closed, options.ends) {
        // Two points would retrace one chord, with zero speed at both waypoints.
        (true, _) => (3, "a closed spline".to_string()),
        // With fewer waypoints, a polynomial of degree ≤ m through zeros at the knots
        // (with zero slope at the ends when clamped) can be added at no energy cost.
        (false, SplineEnds::Natural) => (
            (m + 1).max(2),
            format!("an open natural spline of degree {}", options.degree),
        ),
        (false, SplineEnds::Clamped { .. }) => (
            m.saturating_sub(1).max(2),
            format!("an open clamped spline of degree {}", options.degree),
        ),
    };
    if count < minimum {
        return too_few(count, minimum, what);
    }
    Ok(points)
}

/// The bounding-box diagonal of the waypoints: the scale of every tolerance.
pub(super) fn extent<const P: usize>(waypoints: &[Vector<P>]) -> f64 {
    let first = waypoints[0];
    let (lo, hi) = waypoints
        .iter()
        .fold((first, first), |(lo, hi), w| (lo.inf(w), hi.sup(w)));
    scaled_norm(&(hi - lo))
}

fn chord_lengths<const P: usize>(points: &[Vector<P>], closed: bool) -> Vec<f64> {
    let n = points.len();
    let segments = if closed { n } else { n - 1 };
    (0..segments)
        .map(|k| scaled_norm(&(points[(k + 1) % n] - points[k])))
        .collect()
}

/// ‖v‖ without overflow or underflow of the squares: the plain norm where the largest
/// coordinate is moderate (bit-identical to it there), else computed in units of that
/// coordinate, so that waypoints near 1e200 have finite chords and extent.
pub(super) fn scaled_norm<const P: usize>(v: &Vector<P>) -> f64 {
    let largest = v.amax();
    if (1e-150..=1e150).contains(&largest) || largest == 0.0 || !largest.is_finite() {
        v.norm()
    } else {
        (v / largest).norm() * largest
    }
}
