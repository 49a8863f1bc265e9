//! Analytic curves: the circle of (3.9)–(3.10) with optional constant orientation
//! coordinates, the ellipse of Example 2, and the straight line of Remark 4.1.2.
//!
//! Each is one segment. The circle and the ellipse are closed and periodic in λ with
//! period 2π; the line is open on [0, length] and unit-speed.

use super::bounds::Aabb;
use super::curve::{Curve, Vector};
use super::error::PathError;

/// σ(λ) = c + cos λ · u + sin λ · w on λ ∈ [0, 2π): an ellipse (or a circle when u ⟂ w
/// and ‖u‖ = ‖w‖) in the affine plane through `c` spanned by `u`, `w`.
///
/// The circle (3.10) is `c = (o_c, ψ)`, `u = (r Y_c1, 0)`, `w = (r Y_c2, 0)`: the
/// coordinates past the third stay at the constant orientation ψ. Example 2's ellipse is
/// `c = 0`, `u = (2, 0)`, `w = (0, 1)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Ellipse<const P: usize> {
    center: Vector<P>,
    u: Vector<P>,
    w: Vector<P>,
}

impl<const P: usize> Ellipse<P> {
    /// An ellipse from its centre and its two conjugate semi-axis vectors.
    ///
    /// Errors when a vector is not finite or `u`, `w` are (nearly) parallel, which would
    /// make the curve irregular.
    pub fn new(center: Vector<P>, u: Vector<P>, w: Vector<P>) -> Result<Self, PathError> {
        for (name, v) in [("center", &center), ("u", &u), ("w", &w)] {
            if v.iter().any(|x| !x.is_finite()) {
                return Err(PathError::InvalidParameter {
                    name,
                    reason: format!("not finite: {:?}", v.as_slice()),
                });
            }
        }
        // |u|²|w|² − ⟨u,w⟩² is the squared area of the parallelogram: zero means a
        // degenerate (segment-like) ellipse whose speed vanishes twice per turn.
        let area2 = u.norm_squared() * w.norm_squared() - u.dot(&w).powi(2);
        let scale = u.norm_squared().max(w.norm_squared());
        if !(area2.is_finite() && scale.is_finite()) {
            return Err(PathError::InvalidParameter {
                name: "axes",
                reason: format!(
                    "the semi-axis vectors are too long for f64 arithmetic (their squared area overflows, \
                     ‖u‖ = {:e}, ‖w‖ = {:e}); rescale them",
                    u.amax(),
                    w.amax()
                ),
            });
        }
        if area2.is_nan() || area2 <= 1e-24 * scale * scale || scale == 0.0 {
            return Err(PathError::InvalidParameter {
                name: "axes",
                reason: "the two semi-axis vectors are zero or parallel".into(),
            });
        }
        Ok(Self { center, u, w })
    }

    /// The circle (3.9)–(3.10): centre `o_c` (first three coordinates plus the constant
    /// orientation coordinates ψ in the rest), radius `r`, in the plane spanned by the
    /// orthonormal `axis1` = Y_c1 and `axis2` = Y_c2 (given in R^P; their coordinates past
    /// the third are normally zero).
    pub fn circle(
        center: Vector<P>,
        radius: f64,
        axis1: Vector<P>,
        axis2: Vector<P>,
    ) -> Result<Self, PathError> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(PathError::InvalidParameter {
                name: "radius",
                reason: format!("must be a positive finite number, got {radius}"),
            });
        }
        let (n1, n2) = (axis1.norm(), axis2.norm());
        if !(n1 > 0.0 && n2 > 0.0 && n1.is_finite() && n2.is_finite()) {
            return Err(PathError::InvalidParameter {
                name: "axes",
                reason: "circle axes must be non-zero finite vectors".into(),
            });
        }
        let (a1, a2) = (axis1 / n1, axis2 / n2);
        if a1.dot(&a2).abs() > 1e-9 {
            return Err(PathError::InvalidParameter {
                name: "axes",
                reason: format!(
                    "circle axes must be orthogonal (⟨Y_c1, Y_c2⟩ = {:e} after normalizing)",
                    a1.dot(&a2)
                ),
            });
        }
        Self::new(center, a1 * radius, a2 * radius)
    }

    /// The centre c.
    pub fn center(&self) -> &Vector<P> {
        &self.center
    }

    /// The semi-axis vectors (u, w).
    pub fn axes(&self) -> (&Vector<P>, &Vector<P>) {
        (&self.u, &self.w)
    }
}

impl<const P: usize> Curve<P> for Ellipse<P> {
    fn segment_count(&self) -> usize {
        1
    }
    fn domain(&self, _k: usize) -> (f64, f64) {
        (0.0, std::f64::consts::TAU)
    }
    fn is_closed(&self) -> bool {
        true
    }
    fn continuity(&self) -> usize {
        usize::MAX
    }
    /// c ± (√(u_i² + w_i²))_i: the extremes of u_i cos λ + w_i sin λ per coordinate.
    fn bounding_box(&self) -> Option<Aabb<P>> {
        let half = Vector::<P>::from_fn(|i, _| self.u[i].hypot(self.w[i]));
        Some(Aabb {
            lo: self.center - half,
            hi: self.center + half,
        })
    }
    fn eval(&self, _k: usize, lambda: f64, out: &mut [Vector<P>]) {
        let (s, c) = lambda.sin_cos();
        for (i, o) in out.iter_mut().enumerate() {
            // d^i/dλ^i (cos λ, sin λ) cycles with period 4.
            let (dc, ds) = match i % 4 {
                0 => (c, s),
                1 => (-s, c),
                2 => (-c, -s),
                _ => (s, -c),
            };
            *o = self.u * dc + self.w * ds;
            if i == 0 {
                *o += self.center;
            }
        }
    }
}

/// The straight segment σ(λ) = start + λ·(end − start)/‖end − start‖, λ ∈ [0, ‖end − start‖]
/// (unit speed). Its frame is the constant frame of Remark 4.1.2.
#[derive(Debug, Clone, PartialEq)]
pub struct Line<const P: usize> {
    start: Vector<P>,
    direction: Vector<P>,
    length: f64,
}

impl<const P: usize> Line<P> {
    /// The segment from `start` to `end`; errors when they coincide or are not finite.
    pub fn new(start: Vector<P>, end: Vector<P>) -> Result<Self, PathError> {
        if start.iter().chain(end.iter()).any(|x| !x.is_finite()) {
            return Err(PathError::InvalidParameter {
                name: "start/end",
                reason: "line end points must be finite".into(),
            });
        }
        let d = end - start;
        let length = d.norm();
        if length.is_nan() || length <= 1e-12 * (1.0 + start.norm()) {
            return Err(PathError::InvalidParameter {
                name: "end",
                reason: "line start and end coincide".into(),
            });
        }
        Ok(Self {
            start,
            direction: d / length,
            length,
        })
    }

    /// The unit direction.
    pub fn direction(&self) -> &Vector<P> {
        &self.direction
    }
}

impl<const P: usize> Curve<P> for Line<P> {
    fn segment_count(&self) -> usize {
        1
    }
    fn domain(&self, _k: usize) -> (f64, f64) {
        (0.0, self.length)
    }
    fn is_closed(&self) -> bool {
        false
    }
    fn continuity(&self) -> usize {
        usize::MAX
    }
    fn bounding_box(&self) -> Option<Aabb<P>> {
        let end = self.start + self.direction * self.length;
        Some(Aabb {
            lo: self.start.inf(&end),
            hi: self.start.sup(&end),
        })
    }
    fn eval(&self, _k: usize, lambda: f64, out: &mut [Vector<P>]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = match i {
                0 => self.start + self.direction * lambda,
                1 => self.direction,
                _ => Vector::zeros(),
            };
        }
    }
}
