//! Corner stops (Remark 4.2.4): a polyline followed leg by leg, at rest at each corner.
//!
//! At a C⁰ corner the direction jumps, so no frame, and no tube coordinates, go on
//! through it. A follower that stops at the corner does not need them to: it follows the
//! incoming leg as an open path to its end, comes to rest there (η1 → its length,
//! η2 → 0), and turns onto the outgoing leg, a new open path that starts at the point
//! where the tool rests. There ξ1 = 0 and ξ2 = 0 on both legs alike (the tool is on both
//! lines and still), so the switch gives the transversal loops nothing to correct: the
//! turn is exact, whatever the angle (a full reversal included).
//!
//! Each leg is a framed [`Line`]: its frame is constant, its tube coordinates are exact
//! affine maps of y, and past its end they go on along it (the tube of an open end), so
//! the stop's overshoot shows in η1. This module makes the legs; the followers of
//! [`crate::embed`] run them.

use super::analytic::Line;
use super::any::AnyCurve;
use super::file::AnyPath;
use super::frame::FrameChoice;
use super::polyline::Polyline;
use super::projection::ProjectionSettings;
use super::tube::FramedPath;
use super::{Curve, PathError, TubeMap};

/// The legs of a polyline followed with a stop at every corner, in order.
#[derive(Debug, Clone)]
pub struct CornerStops<const P: usize> {
    legs: Vec<AnyPath<P>>,
    closed: bool,
}

impl<const P: usize> CornerStops<P> {
    /// One framed straight line per leg of `polyline` (its closing leg included when
    /// closed), each with the frame `choice` (on a line every frame is constant; the
    /// automatic choice makes it rotation-minimizing).
    ///
    /// # Errors
    ///
    /// What [`FramedPath::new`] reports for a leg (a [`Polyline`] has no zero-length
    /// legs, so none is expected), with the leg's index in
    /// [`PathError::InvalidParameter`]'s reason.
    pub fn new(polyline: &Polyline<P>, choice: FrameChoice) -> Result<Self, PathError> {
        let legs = polyline
            .legs()
            .iter()
            .enumerate()
            .map(|(k, leg)| {
                let line = Line::new(leg.start, leg.end)?;
                FramedPath::new(AnyCurve::Line(line), choice, ProjectionSettings::default()).map_err(|e| {
                    PathError::InvalidParameter {
                        name: "leg",
                        reason: format!("leg {k} (waypoint {k} to the next): {e}"),
                    }
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(CornerStops {
            legs,
            closed: polyline.is_closed(),
        })
    }

    /// The legs, in the order they are followed.
    pub fn legs(&self) -> &[AnyPath<P>] {
        &self.legs
    }

    /// Whether the last leg returns to the first waypoint (then the legs repeat: a lap
    /// is one pass over all of them).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The total length: the polyline's (m).
    pub fn length(&self) -> f64 {
        self.legs.iter().map(TubeMap::length).sum()
    }

    /// The legs, taken.
    pub fn into_legs(self) -> Vec<AnyPath<P>> {
        self.legs
    }
}
