//! The pose tube (issue 17): a position path σ with an orientation R_d along it, and
//! tube coordinates on SE(3) for an output that carries the tool's orientation.
//!
//! # The output it reads
//!
//! y = (p, φ) ∈ R⁶ with φ = log R the rotation vector of the tool's world orientation, and
//! ẏ = (ṗ, ω) with ω the *world angular velocity* (Ṙ = \[ω\]× R), not φ̇ — the
//! convention of [`OutputComponent::Orientation`](crate::system::OutputComponent). R is
//! rebuilt as exp(φ), exact at every angle, so the chart's cut at a half turn never
//! reaches the coordinates. Everything below differentiates along (ṗ, ω), and the
//! second-order term is the part of ŷ̈ at (p̈, ω̇) = 0.
//!
//! # The coordinates
//!
//! ŷ = (η1, ξ1¹, ξ1², o¹, o², o³): the position's tube coordinates of Chapter 4 (η1 the
//! arclength of the projection λ* of p, ξ1 the cross-track offsets along the frame),
//! then the orientation error against R_d(λ*), the orientation *at the position's
//! projection* (the orientation rides on λ*; it has no projection of its own).
//!
//! With R_e = R_dᵀ R, e = log R_e, w = (dR_d/dλ) R_dᵀ the path's spatial angular rate per
//! unit λ (w' its derivative) and λ̇ = dλ*/dp · ṗ:
//!
//! * **All three held** (no free axis): o = e. The relative body rate is
//!   ω_e = Rᵀ(ω − w λ̇), so ė = J_r⁻¹(e) ω_e and, with ω_b = Rᵀω,
//!   ë = (d/dt J_r⁻¹(e)) ω_e + J_r⁻¹(e) (−ω_b × ω_e + Rᵀ(ω̇ − w' λ̇² − w λ̈*)).
//! * **Free rotation about tool axis f** (e.g. z for a spinning nozzle): with (i, j, f)
//!   cyclic, d_a = R_d e_a the path frame's axes and t_f = R e_f the tool's free axis,
//!   o¹ = −⟨d_j, t_f⟩, o² = ⟨d_i, t_f⟩ — the tool axis's components across the
//!   commanded one, equal to (e_i, e_j) to first order, zero exactly when t_f = d_f
//!   whatever the rotation about it, and (unlike the log map's components) defined for any
//!   such rotation, so the free motion cannot reach a chart's cut. With ḋ_a = W × d_a,
//!   W = w λ̇, and ṫ_f = ω × t_f, each is s⟨d_a, t_f⟩ with
//!   d/dt = s(⟨W × d_a, t_f⟩ + ⟨d_a, ω × t_f⟩) and
//!   d²/dt² = s(⟨(w'λ̇² + w λ̈*) × d_a + W × (W × d_a), t_f⟩ + 2⟨W × d_a, ω × t_f⟩ +
//!   ⟨d_a, ω̇ × t_f + ω × (ω × t_f)⟩). o³ = e_f reports the free rotation (its rows are
//!   exact too, but [`TubeMap::free_components`] tells the controller to leave it).
//!
//! The tube of the orientation part: J_r⁻¹ is regular for |e| < 2π, so the full error is
//! a coordinate wherever e is (|e| < π); the axis coordinates are one while the tool axis
//! is within 90° of the commanded one.

use nalgebra::{Matrix3, SMatrix, Vector3};

use super::curve::{Curve, Vector};
use super::error::PathError;
use super::orientation::OrientationPath;
use super::projection::WarmStart;
use super::so3::{RightJacobianInverse, exp, log};
use super::tube::{FramedPath, TubeCoordinates, TubeMap};

/// A position path with an orientation along it, and the tool axis left free or not.
#[derive(Debug, Clone)]
pub struct PoseTube<C: Curve<3>> {
    position: FramedPath<3, C>,
    orientation: OrientationPath,
    free_axis: Option<usize>,
}

impl<C: Curve<3>> PoseTube<C> {
    /// The pose tube of `position` with `orientation` along the same segments, the
    /// rotation about tool axis `free_axis` (0 = x, 1 = y, 2 = z) left free or none.
    ///
    /// # Errors
    ///
    /// [`PathError::InvalidParameter`] when the orientation's segments are not the
    /// curve's (count, domains, closure), or `free_axis` is not 0, 1 or 2.
    pub fn new(
        position: FramedPath<3, C>,
        orientation: OrientationPath,
        free_axis: Option<usize>,
    ) -> Result<Self, PathError> {
        let curve = position.curve();
        let invalid = |reason: String| PathError::InvalidParameter {
            name: "orientation",
            reason,
        };
        if orientation.segment_count() != curve.segment_count() {
            return Err(invalid(format!(
                "the orientation has {} segments, the path {}",
                orientation.segment_count(),
                curve.segment_count()
            )));
        }
        if orientation.is_closed() != curve.is_closed() {
            return Err(invalid(
                "the orientation and the path differ in being closed".into(),
            ));
        }
        if let Some(k) = (0..curve.segment_count()).find(|&k| orientation.domain(k) != curve.domain(k)) {
            return Err(invalid(format!(
                "segment {k}'s parameter domain differs: {:?} (orientation) against {:?} (path)",
                orientation.domain(k),
                curve.domain(k)
            )));
        }
        if let Some(f) = free_axis.filter(|&f| f > 2) {
            return Err(PathError::InvalidParameter {
                name: "free_axis",
                reason: format!("a tool axis is 0 (x), 1 (y) or 2 (z), got {f}"),
            });
        }
        Ok(Self {
            position,
            orientation,
            free_axis,
        })
    }

    /// The position path.
    pub fn position(&self) -> &FramedPath<3, C> {
        &self.position
    }
    /// The orientation along it.
    pub fn orientation(&self) -> &OrientationPath {
        &self.orientation
    }
    /// The free tool axis, if any.
    pub fn free_axis(&self) -> Option<usize> {
        self.free_axis
    }

    /// How far the tool's orientation `r` is from the commanded one at (segment `k`,
    /// `lambda`) (rad): the angle between the tool's free axis and the commanded one
    /// when an axis is free, else the angle |log(R_dᵀ R)| of the whole error.
    pub fn orientation_error(&self, k: usize, lambda: f64, r: &Matrix3<f64>) -> f64 {
        let rd = self.orientation.rotation(k, lambda);
        match self.free_axis {
            Some(f) => {
                let (a, b) = (rd.column(f), r.column(f));
                a.cross(&b).norm().atan2(a.dot(&b))
            }
            None => log(&(rd.transpose() * r)).norm(),
        }
    }
}

impl<C: Curve<3>> TubeMap<6> for PoseTube<C> {
    fn start(&self, y: &Vector<6>) -> WarmStart {
        self.position.start(&y.fixed_rows::<3>(0).into_owned())
    }

    fn evaluate(
        &self,
        warm: &mut WarmStart,
        y: &Vector<6>,
        ydot: &Vector<6>,
    ) -> Result<TubeCoordinates<6>, PathError> {
        if let Some(coordinate) = (3..6).find(|&i| !y[i].is_finite()) {
            return Err(PathError::NonFinitePoint {
                coordinate,
                value: y[coordinate],
            });
        }
        if let Some(i) = (3..6).find(|&i| !ydot[i].is_finite()) {
            return Err(PathError::NonFinitePoint {
                coordinate: 6 + i,
                value: ydot[i],
            });
        }
        let p = y.fixed_rows::<3>(0).into_owned();
        let pdot = ydot.fixed_rows::<3>(0).into_owned();
        let omega: Vector3<f64> = ydot.fixed_rows::<3>(3).into_owned();
        let (position, rates) = self.position.evaluate_with_rates(warm, &p, &pdot)?;
        let (k, lambda) = (position.projection.segment, position.projection.lambda);
        let jet = self.orientation.eval(k, lambda);
        let rd = jet.rotation;
        let w = jet.spatial_velocity();
        let w_prime = jet.spatial_acceleration();
        let r = exp(&y.fixed_rows::<3>(3).into_owned());
        let (lambda_dot, lambda_ddot0) = (rates.lambda_dot, rates.lambda_ddot0);
        let dlambda = rates.dlambda;

        let mut yhat = Vector::<6>::zeros();
        let mut yhat_dot = Vector::<6>::zeros();
        let mut jacobian = SMatrix::<f64, 6, 6>::zeros();
        let mut second_order = Vector::<6>::zeros();
        yhat.fixed_rows_mut::<3>(0).copy_from(&position.yhat);
        yhat_dot.fixed_rows_mut::<3>(0).copy_from(&position.yhat_dot);
        jacobian
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&position.jacobian);
        second_order
            .fixed_rows_mut::<3>(0)
            .copy_from(&position.second_order);

        // The whole error e = log(R_dᵀR), its rate and second-order term.
        let e = log(&(rd.transpose() * r));
        let rt = r.transpose();
        let omega_e = rt * (omega - w * lambda_dot);
        let jr_inverse = RightJacobianInverse::new(&e);
        let jinv = jr_inverse.matrix;
        let e_dot = jinv * omega_e;
        let omega_b = rt * omega;
        let e_second = jr_inverse.derivative(&e_dot) * omega_e
            + jinv * (-omega_b.cross(&omega_e) - rt * (w_prime * lambda_dot.powi(2) + w * lambda_ddot0));
        let e_dv = -(jinv * rt * w) * dlambda;
        let e_domega = jinv * rt;
        let mut write =
            |row: usize, value: f64, rate: f64, dv: &SMatrix<f64, 1, 3>, dw: &SMatrix<f64, 1, 3>, so: f64| {
                yhat[row] = value;
                yhat_dot[row] = rate;
                jacobian.fixed_view_mut::<1, 3>(row, 0).copy_from(dv);
                jacobian.fixed_view_mut::<1, 3>(row, 3).copy_from(dw);
                second_order[row] = so;
            };
        match self.free_axis {
            None => {
                for c in 0..3 {
                    write(
                        3 + c,
                        e[c],
                        e_dot[c],
                        &e_dv.fixed_view::<1, 3>(c, 0).into_owned(),
                        &e_domega.fixed_view::<1, 3>(c, 0).into_owned(),
                        e_second[c],
                    );
                }
            }
            Some(f) => {
                let (i, j) = ((f + 1) % 3, (f + 2) % 3);
                let t = r.column(f).into_owned();
                let t_dot = omega.cross(&t);
                let spin = w * lambda_dot;
                for (row, a, s) in [(3, j, -1.0), (4, i, 1.0)] {
                    let d = rd.column(a).into_owned();
                    let d_dot = spin.cross(&d);
                    let value = s * d.dot(&t);
                    let rate = s * (d_dot.dot(&t) + d.dot(&t_dot));
                    let dv = (s * w.cross(&d).dot(&t)) * dlambda;
                    let dw = (s * t.cross(&d)).transpose();
                    let d_ddot0 =
                        (w_prime * lambda_dot.powi(2) + w * lambda_ddot0).cross(&d) + spin.cross(&d_dot);
                    let so = s * (d_ddot0.dot(&t) + 2.0 * d_dot.dot(&t_dot) + d.dot(&omega.cross(&t_dot)));
                    write(row, value, rate, &dv, &dw, so);
                }
                write(
                    5,
                    e[f],
                    e_dot[f],
                    &e_dv.fixed_view::<1, 3>(f, 0).into_owned(),
                    &e_domega.fixed_view::<1, 3>(f, 0).into_owned(),
                    e_second[f],
                );
            }
        }
        let tube = TubeCoordinates {
            yhat,
            yhat_dot,
            jacobian,
            second_order,
            margin: position.margin,
            projection: position.projection,
        };
        tube.check_finite()?;
        Ok(tube)
    }

    fn length(&self) -> f64 {
        self.position.length()
    }

    fn is_closed(&self) -> bool {
        self.position.is_closed()
    }

    fn free_components(&self) -> usize {
        usize::from(self.free_axis.is_some())
    }
}
