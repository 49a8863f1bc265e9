//! The level-set circle of Chapter 3: ξ1 = s(y) of (3.11) and η1 = ϖ(y) of (3.12),
//! behind the same [`TubeMap`] interface as the framed spline, so that Chapter 3's
//! controller is the same code as Chapter 4's.
//!
//! In circle coordinates y_c = [Y_c1 Y_c2 Y_c3]ᵀ(y_{1:3} − o_c) (the inverse of (3.9)):
//! ξ1¹ = y_c1² + y_c2² − r² (on the cylinder), ξ1² = y_c3 (in the plane), and for P > 3
//! ξ1^j = y_{j+1} − ψ_j (the orientation coordinates); η1 = r·atan2(y_c2, y_c1) ∈ (−rπ, rπ].

use nalgebra::{Matrix3, SMatrix, Vector3};

use super::curve::Vector;
use super::error::PathError;
use super::projection::{Projection, WarmStart};
use super::tube::{TubeCoordinates, TubeMap};

/// The circle (3.9)–(3.10) as the zero level set (3.11), with the projection (3.12).
#[derive(Debug, Clone, PartialEq)]
pub struct LevelSetCircle<const P: usize> {
    /// Rows are Y_c1, Y_c2, Y_c3 (so `basis * (y − o_c)` gives y_c).
    basis: Matrix3<f64>,
    center: Vector3<f64>,
    radius: f64,
    /// ψ in entries 3..P (entries 0..3 unused).
    orientation: Vector<P>,
}

impl<const P: usize> LevelSetCircle<P> {
    /// The circle of centre `o_c`, radius `r`, in the plane of the orthonormal Y_c1, Y_c2
    /// (Y_c3 = Y_c1 × Y_c2), with the constant orientation coordinates `psi` (P − 3 of them).
    pub fn new(
        center: Vector3<f64>,
        radius: f64,
        axis1: Vector3<f64>,
        axis2: Vector3<f64>,
        psi: &[f64],
    ) -> Result<Self, PathError> {
        if P < 3 {
            return Err(PathError::UnsupportedDimension { dimension: P });
        }
        if psi.len() != P - 3 {
            return Err(PathError::InvalidParameter {
                name: "orientation",
                reason: format!(
                    "needs {} orientation values for P = {P}, got {}",
                    P - 3,
                    psi.len()
                ),
            });
        }
        if !(radius.is_finite() && radius > 0.0) {
            return Err(PathError::InvalidParameter {
                name: "radius",
                reason: format!("must be positive and finite, got {radius}"),
            });
        }
        let (n1, n2) = (axis1.norm(), axis2.norm());
        if !(n1 > 0.0 && n2 > 0.0 && n1.is_finite() && n2.is_finite())
            || (axis1 / n1).dot(&(axis2 / n2)).abs() > 1e-9
        {
            return Err(PathError::InvalidParameter {
                name: "axes",
                reason: "Y_c1 and Y_c2 must be orthogonal non-zero vectors".into(),
            });
        }
        if center.iter().chain(psi.iter()).any(|x| !x.is_finite()) {
            return Err(PathError::InvalidParameter {
                name: "center",
                reason: "not finite".into(),
            });
        }
        let (a1, a2) = (axis1 / n1, axis2 / n2);
        let basis = Matrix3::from_rows(&[a1.transpose(), a2.transpose(), a1.cross(&a2).transpose()]);
        let mut orientation = Vector::<P>::zeros();
        for (i, v) in psi.iter().enumerate() {
            orientation[3 + i] = *v;
        }
        Ok(Self {
            basis,
            center,
            radius,
            orientation,
        })
    }
}

impl<const P: usize> TubeMap<P> for LevelSetCircle<P> {
    fn start(&self, _y: &Vector<P>) -> WarmStart {
        // The projection (3.12) is closed-form: no memory needed.
        WarmStart::new(0, 0.0, 0.0)
    }

    fn evaluate(
        &self,
        warm: &mut WarmStart,
        y: &Vector<P>,
        ydot: &Vector<P>,
    ) -> Result<TubeCoordinates<P>, PathError> {
        let yc = self.basis * (Vector3::new(y[0], y[1], y[2]) - self.center);
        let vc = self.basis * Vector3::new(ydot[0], ydot[1], ydot[2]);
        let rho2 = yc.x * yc.x + yc.y * yc.y;
        let angle = yc.y.atan2(yc.x);
        if rho2.is_nan() || rho2 <= 1e-12 * self.radius * self.radius {
            // (3.12) is singular on the circle's axis.
            return Err(PathError::OutsideTube {
                segment: 0,
                lambda: angle,
                margin: rho2.sqrt(),
            });
        }
        let r = self.radius;
        let mut yhat = Vector::<P>::zeros();
        let mut yhat_dot = Vector::<P>::zeros();
        let mut jacobian = SMatrix::<f64, P, P>::zeros();
        let mut second_order = Vector::<P>::zeros();

        // Gradients in circle coordinates, mapped back by the rows of `basis`.
        let put_row = |jac: &mut SMatrix<f64, P, P>, row: usize, grad_c: Vector3<f64>| {
            let g = self.basis.transpose() * grad_c;
            for c in 0..3 {
                jac[(row, c)] = g[c];
            }
        };
        // η1 = r atan2(y_c2, y_c1).
        let cross = yc.x * vc.y - yc.y * vc.x;
        let radial = yc.x * vc.x + yc.y * vc.y;
        yhat[0] = r * angle;
        yhat_dot[0] = r * cross / rho2;
        put_row(&mut jacobian, 0, Vector3::new(-yc.y, yc.x, 0.0) * (r / rho2));
        second_order[0] = -2.0 * r * cross * radial / (rho2 * rho2);
        // ξ1¹ = y_c1² + y_c2² − r² (the cylinder).
        yhat[1] = rho2 - r * r;
        yhat_dot[1] = 2.0 * radial;
        put_row(&mut jacobian, 1, Vector3::new(2.0 * yc.x, 2.0 * yc.y, 0.0));
        second_order[1] = 2.0 * (vc.x * vc.x + vc.y * vc.y);
        // ξ1² = y_c3 (the plane).
        yhat[2] = yc.z;
        yhat_dot[2] = vc.z;
        put_row(&mut jacobian, 2, Vector3::new(0.0, 0.0, 1.0));
        // ξ1^j = y_{j+1} − ψ_j (orientation).
        for j in 3..P {
            yhat[j] = y[j] - self.orientation[j];
            yhat_dot[j] = ydot[j];
            jacobian[(j, j)] = 1.0;
        }
        let rho = rho2.sqrt();
        warm.lambda = angle;
        let projection = Projection {
            segment: 0,
            lambda: angle,
            distance: ((rho - r).powi(2) + yc.z * yc.z + (3..P).map(|j| yhat[j].powi(2)).sum::<f64>()).sqrt(),
            iterations: 0,
            newton_iterations: 0,
            segment_switches: 0,
            converged: true,
            at_end: false,
        };
        Ok(TubeCoordinates {
            yhat,
            yhat_dot,
            jacobian,
            second_order,
            margin: rho,
            projection,
        })
    }

    fn length(&self) -> f64 {
        std::f64::consts::TAU * self.radius
    }

    fn is_closed(&self) -> bool {
        true
    }
}
