//! [`AnyCurve`]: one type for every curve kind a path file can hold, so that a path can
//! be chosen at run time without dynamic dispatch in the control step.

use super::analytic::{Ellipse, Line};
use super::blend::BlendedPolyline;
use super::bounds::{Aabb, SegmentTree};
use super::curve::{Curve, Vector};
use super::polyline::Polyline;
use super::spline::Spline;

/// A spline, an ellipse (or circle), a line or a polyline (its corners blended or not) in
/// R^P.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyCurve<const P: usize> {
    /// Splines through waypoints (§4.1).
    Spline(Spline<P>),
    /// Circles (3.10) and ellipses (Example 2).
    Ellipse(Ellipse<P>),
    /// Straight lines (Remark 4.1.2).
    Line(Line<P>),
    /// Straight legs with C⁰ corners (Remark 4.2.4): not followable as is (a framed path
    /// needs C³), kept for its legs and corners.
    Polyline(Polyline<P>),
    /// A polyline with its corners blended within a tolerance (C⁴).
    Blended(BlendedPolyline<P>),
}

impl<const P: usize> AnyCurve<P> {
    /// The kind as a path file names it.
    pub fn kind_name(&self) -> &'static str {
        match self {
            AnyCurve::Spline(_) => "spline",
            AnyCurve::Ellipse(_) => "ellipse",
            AnyCurve::Line(_) => "line",
            AnyCurve::Polyline(_) | AnyCurve::Blended(_) => "polyline",
        }
    }

    /// Whether the corners of a polyline are blended (`None` for the other kinds).
    pub fn blended(&self) -> Option<bool> {
        match self {
            AnyCurve::Polyline(_) => Some(false),
            AnyCurve::Blended(_) => Some(true),
            _ => None,
        }
    }

    /// The highest derivative order worth printing: d − 1 for a spline of degree d (the
    /// continuous ones), 1 for a polyline (σ' jumps at the corners, the rest is zero), 4
    /// for a blended one (C⁴), P + 2 for analytic curves (what the frame and the
    /// decoupling use).
    pub fn sample_orders(&self) -> usize {
        match self {
            AnyCurve::Spline(s) => s.degree().saturating_sub(1).max(1),
            AnyCurve::Polyline(_) => 1,
            AnyCurve::Blended(b) => b.continuity(),
            _ => P + 2,
        }
    }
}

macro_rules! delegate {
    ($self:ident, $c:ident => $e:expr) => {
        match $self {
            AnyCurve::Spline($c) => $e,
            AnyCurve::Ellipse($c) => $e,
            AnyCurve::Line($c) => $e,
            AnyCurve::Polyline($c) => $e,
            AnyCurve::Blended($c) => $e,
        }
    };
}

impl<const P: usize> Curve<P> for AnyCurve<P> {
    fn segment_count(&self) -> usize {
        delegate!(self, c => c.segment_count())
    }
    fn domain(&self, k: usize) -> (f64, f64) {
        delegate!(self, c => c.domain(k))
    }
    fn is_closed(&self) -> bool {
        delegate!(self, c => c.is_closed())
    }
    fn continuity(&self) -> usize {
        delegate!(self, c => c.continuity())
    }
    #[inline]
    fn eval(&self, k: usize, lambda: f64, out: &mut [Vector<P>]) {
        delegate!(self, c => c.eval(k, lambda, out))
    }
    fn bounds(&self) -> Option<&SegmentTree<P>> {
        delegate!(self, c => c.bounds())
    }
    fn bounding_box(&self) -> Option<Aabb<P>> {
        delegate!(self, c => c.bounding_box())
    }
    fn polynomial_degree(&self) -> Option<usize> {
        delegate!(self, c => c.polynomial_degree())
    }
}

impl<const P: usize> From<Spline<P>> for AnyCurve<P> {
    fn from(s: Spline<P>) -> Self {
        AnyCurve::Spline(s)
    }
}
impl<const P: usize> From<Ellipse<P>> for AnyCurve<P> {
    fn from(e: Ellipse<P>) -> Self {
        AnyCurve::Ellipse(e)
    }
}
impl<const P: usize> From<Line<P>> for AnyCurve<P> {
    fn from(l: Line<P>) -> Self {
        AnyCurve::Line(l)
    }
}
impl<const P: usize> From<Polyline<P>> for AnyCurve<P> {
    fn from(p: Polyline<P>) -> Self {
        AnyCurve::Polyline(p)
    }
}
impl<const P: usize> From<BlendedPolyline<P>> for AnyCurve<P> {
    fn from(b: BlendedPolyline<P>) -> Self {
        AnyCurve::Blended(b)
    }
}
