//! The trivial path of a scalar output: the real line itself, P = 1.
//!
//! Example 3 of the thesis (two blocks, output the position of block 2) has P = 1, so
//! "there are no transversal dynamics" and the position along the path is η1 = y
//! (§4.2.3). The frame of §4.2.1 needs P ≥ 2 ([`super::frame`] refuses P = 1 at compile
//! time), and a path in R¹ needs none: ŷ = η1 = y − origin, Dŷ = 1, ẏᵀD²ŷẏ = 0.

use super::curve::Vector;
use super::error::PathError;
use super::projection::{Projection, WarmStart};
use super::tube::{TubeCoordinates, TubeMap};
use nalgebra::SMatrix;

/// The straight line R¹ as a [`TubeMap<1>`]: η1 = y − origin, η2 = ẏ.
///
/// Every output is on the path (there is no transversal direction), so the tube is the
/// whole line and [`TubeMap::evaluate`] never fails.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Axis {
    origin: f64,
}

impl Axis {
    /// The axis with η1 = 0 at y = `origin`; errors when `origin` is not finite.
    pub fn new(origin: f64) -> Result<Self, PathError> {
        if !origin.is_finite() {
            return Err(PathError::InvalidParameter {
                name: "origin",
                reason: format!("must be finite, got {origin}"),
            });
        }
        Ok(Self { origin })
    }

    /// The point y where η1 = 0.
    pub fn origin(&self) -> f64 {
        self.origin
    }
}

impl TubeMap<1> for Axis {
    fn start(&self, y: &Vector<1>) -> WarmStart {
        // No projection to warm-start: λ* = y − origin exactly; a zero step keeps the
        // reported Algorithm 1 work at zero.
        WarmStart::new(0, y[0] - self.origin, 0.0)
    }

    fn evaluate(
        &self,
        warm: &mut WarmStart,
        y: &Vector<1>,
        ydot: &Vector<1>,
    ) -> Result<TubeCoordinates<1>, PathError> {
        let lambda = y[0] - self.origin;
        warm.lambda = lambda;
        Ok(TubeCoordinates {
            yhat: Vector::<1>::new(lambda),
            yhat_dot: *ydot,
            jacobian: SMatrix::<f64, 1, 1>::identity(),
            second_order: Vector::<1>::zeros(),
            // ‖σ'‖² − ⟨y − σ, σ''⟩ with σ' = 1, σ'' = 0: the line is its own tube.
            margin: 1.0,
            projection: Projection {
                segment: 0,
                lambda,
                distance: 0.0,
                iterations: 0,
                newton_iterations: 0,
                segment_switches: 0,
                converged: true,
                at_end: false,
            },
        })
    }

    fn length(&self) -> f64 {
        f64::INFINITY
    }

    fn is_closed(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eta1_is_the_output_less_the_origin() {
        let axis = Axis::new(0.5).expect("finite origin");
        let y = Vector::<1>::new(2.0);
        let mut warm = axis.start(&y);
        let c = axis
            .evaluate(&mut warm, &y, &Vector::<1>::new(-0.3))
            .expect("always inside");
        assert_eq!(c.eta1(), 1.5);
        assert_eq!(c.eta2(), -0.3);
        assert_eq!(c.jacobian[(0, 0)], 1.0);
        assert_eq!(c.second_order[0], 0.0);
        assert!(Axis::new(f64::NAN).is_err());
    }
}
