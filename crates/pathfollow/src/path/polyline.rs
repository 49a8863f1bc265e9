//! Polylines: straight legs between waypoints, with C⁰ corners (Remark 4.2.4).
//!
//! A [`Polyline`] is the path a machining program or a teach pendant gives: waypoints
//! joined by straight legs. Leg k runs from waypoint k to waypoint k + 1 (back to
//! waypoint 0 after the last one of a closed polyline) and is parametrized by arclength
//! along the whole polyline, λ ∈ \[s_k, s_(k+1)\] with s_0 = 0 and s_(k+1) − s_k the
//! leg's length; so σ' is the unit leg direction and every higher derivative is zero.
//!
//! At a corner the direction jumps: the curve is only C⁰ there ([`Curve::continuity`]
//! is 0), and the tube coordinates of §4.2.1 — which need σ, the frame and their first
//! two λ-derivatives continuous — do not exist across it. [`FramedPath`] refuses such a
//! curve ([`PathError::NotSmooth`]); [`BlendedPolyline`] replaces every corner by a local
//! polynomial blend within a tolerance and is C⁴.
//!
//! [`FramedPath`]: super::tube::FramedPath
//! [`BlendedPolyline`]: super::blend::BlendedPolyline

use super::bounds::Aabb;
use super::curve::{Curve, Vector};
use super::error::PathError;
use super::spline::{CLOSURE_TOLERANCE, REPEAT_TOLERANCE, check_finite, extent, scaled_norm};

/// A turn angle at or below this (radians) counts as no turn: the waypoint is on a
/// straight line through its neighbours and is not listed as a corner.
pub const COLLINEAR_ANGLE: f64 = 1e-12;

/// One straight leg of a polyline: σ(λ) = start + (λ − λ_start)·direction on
/// \[λ_start, λ_start + length\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg<const P: usize> {
    /// Where the leg starts (its waypoint).
    pub start: Vector<P>,
    /// Where it ends (the next waypoint).
    pub end: Vector<P>,
    /// The unit direction (end − start)/‖end − start‖.
    pub direction: Vector<P>,
    /// ‖end − start‖.
    pub length: f64,
    /// λ at the start: the arclength of the legs before it.
    pub lambda_start: f64,
}

impl<const P: usize> Leg<P> {
    /// The point at parameter λ (λ − λ_start along the leg).
    pub fn point(&self, lambda: f64) -> Vector<P> {
        self.start + self.direction * (lambda - self.lambda_start)
    }
}

/// A corner of a polyline: a waypoint where the direction turns (Remark 4.2.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner<const P: usize> {
    /// Index of the waypoint (in [`Polyline::waypoints`]).
    pub waypoint: usize,
    /// The waypoint itself.
    pub point: Vector<P>,
    /// Index of the leg that arrives at it.
    pub incoming: usize,
    /// Index of the leg that leaves it.
    pub outgoing: usize,
    /// The turn angle θ ∈ (0, π] between the two legs' directions (0 would be straight
    /// on, π a reversal).
    pub angle: f64,
}

/// Straight legs between waypoints, open or closed, each parametrized by arclength
/// (module docs). C⁰ at the corners.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline<const P: usize> {
    waypoints: Vec<Vector<P>>,
    legs: Vec<Leg<P>>,
    closed: bool,
}

impl<const P: usize> Polyline<P> {
    /// The polyline through `waypoints`; `closed` adds the leg from the last waypoint
    /// back to the first (a last waypoint equal to the first, within
    /// [`CLOSURE_TOLERANCE`] of the waypoints' extent, is dropped first, as for splines).
    ///
    /// # Errors
    ///
    /// [`PathError::NonFiniteWaypoint`] (index, coordinate);
    /// [`PathError::TooFewWaypoints`] for fewer than 2 waypoints (3 distinct ones when
    /// closed); [`PathError::RepeatedWaypoint`] for consecutive waypoints closer than
    /// [`REPEAT_TOLERANCE`] of the extent (the leg `first` would have no direction),
    /// including the closing pair (n − 1, 0); [`PathError::InvalidParameter`] when the
    /// extent overflows f64.
    pub fn new(waypoints: &[Vector<P>], closed: bool) -> Result<Self, PathError> {
        let what = if closed { "a closed polyline" } else { "a polyline" };
        if waypoints.len() < 2 {
            return Err(PathError::TooFewWaypoints {
                count: waypoints.len(),
                minimum: if closed { 3 } else { 2 },
                what: what.into(),
            });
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
            if chord.is_nan() || chord <= REPEAT_TOLERANCE * scale {
                Err(PathError::RepeatedWaypoint { first, second, chord })
            } else {
                Ok(())
            }
        };
        for i in 0..waypoints.len() - 1 {
            repeated(i, i + 1)?;
        }
        let mut points = waypoints.to_vec();
        if closed {
            let last = points.len() - 1;
            if scaled_norm(&(points[last] - points[0])) <= CLOSURE_TOLERANCE * scale {
                points.pop();
            }
            if points.len() < 3 {
                return Err(PathError::TooFewWaypoints {
                    count: points.len(),
                    minimum: 3,
                    what: what.into(),
                });
            }
            repeated(points.len() - 1, 0)?;
        }
        let n = points.len();
        let count = if closed { n } else { n - 1 };
        let mut legs = Vec::with_capacity(count);
        let mut lambda = 0.0;
        for k in 0..count {
            let (start, end) = (points[k], points[(k + 1) % n]);
            let length = scaled_norm(&(end - start));
            legs.push(Leg {
                start,
                end,
                direction: (end - start) / length,
                length,
                lambda_start: lambda,
            });
            lambda += length;
        }
        Ok(Self {
            waypoints: points,
            legs,
            closed,
        })
    }

    /// The polyline through waypoints given as raw rows (as a path file gives them).
    ///
    /// # Errors
    ///
    /// [`PathError::DimensionMismatch`] for a row without P coordinates, then everything
    /// [`Polyline::new`] reports.
    pub fn from_rows<R: AsRef<[f64]>>(rows: &[R], closed: bool) -> Result<Self, PathError> {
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
        Self::new(&points, closed)
    }

    /// The distinct waypoints (a closed polyline's duplicate last point dropped).
    pub fn waypoints(&self) -> &[Vector<P>] {
        &self.waypoints
    }

    /// The legs in order (segment k of the curve is leg k).
    pub fn legs(&self) -> &[Leg<P>] {
        &self.legs
    }

    /// The total length Σ_k ‖w_(k+1) − w_k‖ (= the end of the last leg's λ interval).
    pub fn length(&self) -> f64 {
        self.legs.last().map_or(0.0, |l| l.lambda_start + l.length)
    }

    /// The corners (Remark 4.2.4): every interior waypoint (every waypoint, when closed)
    /// where the direction turns by more than [`COLLINEAR_ANGLE`], in waypoint order.
    pub fn corners(&self) -> Vec<Corner<P>> {
        let n = self.legs.len();
        let joints: Vec<(usize, usize)> = if self.closed {
            (0..n).map(|k| ((k + n - 1) % n, k)).collect()
        } else {
            (1..n).map(|k| (k - 1, k)).collect()
        };
        joints
            .into_iter()
            .filter_map(|(incoming, outgoing)| {
                let angle = turn_angle(&self.legs[incoming].direction, &self.legs[outgoing].direction);
                (angle > COLLINEAR_ANGLE).then(|| Corner {
                    waypoint: outgoing,
                    point: self.legs[outgoing].start,
                    incoming,
                    outgoing,
                    angle,
                })
            })
            .collect()
    }
}

/// The angle between two unit vectors, accurate near 0 and near π (2·atan2 of the
/// half-difference and the half-sum).
pub(super) fn turn_angle<const P: usize>(a: &Vector<P>, b: &Vector<P>) -> f64 {
    2.0 * (b - a).norm().atan2((a + b).norm())
}

/// The box around the waypoints (which encloses the polyline and its blends).
pub(super) fn waypoint_box<const P: usize>(waypoints: &[Vector<P>]) -> Aabb<P> {
    let first = waypoints[0];
    let (lo, hi) = waypoints
        .iter()
        .fold((first, first), |(lo, hi), w| (lo.inf(w), hi.sup(w)));
    Aabb { lo, hi }
}

impl<const P: usize> Curve<P> for Polyline<P> {
    fn segment_count(&self) -> usize {
        self.legs.len()
    }
    fn domain(&self, k: usize) -> (f64, f64) {
        let l = &self.legs[k];
        (l.lambda_start, l.lambda_start + l.length)
    }
    fn is_closed(&self) -> bool {
        self.closed
    }
    /// 0: the direction jumps at the corners.
    fn continuity(&self) -> usize {
        0
    }
    fn bounding_box(&self) -> Option<Aabb<P>> {
        Some(waypoint_box(&self.waypoints))
    }
    /// The leg's line (continued past its ends): the point, the unit direction, zeros.
    fn eval(&self, k: usize, lambda: f64, out: &mut [Vector<P>]) {
        let l = &self.legs[k];
        for (i, o) in out.iter_mut().enumerate() {
            *o = match i {
                0 => l.point(lambda),
                1 => l.direction,
                _ => Vector::zeros(),
            };
        }
    }
}
