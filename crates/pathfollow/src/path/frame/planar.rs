//! The planar frame of Remark 4.1.2: for a curve in an affine 2-plane (or on a
//! straight line), e_1 is the unit tangent, e_2 is e_1 turned +90° within the plane and
//! e_3 … e_P are constant.

use super::FrameJet;
use super::jet::VJet;
use crate::path::curve::Vector;

/// Highest derivative of σ the planar frame needs: e_1'' needs σ'''.
pub(crate) const PLANAR_DERIVATIVES: usize = 3;

/// The plane and its constant complement, fixed at build time.
///
/// `u`, `v` is an orthonormal basis of the plane's direction oriented so that
/// det[u, v, e_3, …, e_P] = +1; the +90° turn is then J x = ⟨x,u⟩ v − ⟨x,v⟩ u, and
/// because J is a rotation within the plane, det[e_1, J e_1, e_3, …] = +1 for every
/// in-plane e_1: the frame is positively oriented everywhere (E3), through
/// inflections included.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Plane<const P: usize> {
    pub u: Vector<P>,
    pub v: Vector<P>,
    /// e_1 … e_P with entries 2.. holding the constant complement (0, 1 unused).
    pub constant: [Vector<P>; P],
}

impl<const P: usize> Plane<P> {
    #[inline]
    fn turn(&self, x: &Vector<P>) -> Vector<P> {
        self.v * x.dot(&self.u) - self.u * x.dot(&self.v)
    }

    /// e_1 = σ'/‖σ'‖ with its jet, e_2 = J e_1 (J is constant, so e_2' = J e_1'), the
    /// rest constant. Then e_1' = ‖σ'‖ κ e_2 with the signed curvature κ = χ_1, and the
    /// frame equations (4.11) hold with χ_2 = … = 0.
    #[inline]
    pub fn eval(&self, sigma: &[Vector<P>]) -> FrameJet<P> {
        let (t, speed) = VJet::of_derivative(sigma, 1).normalize();
        let mut jet = FrameJet::<P> {
            e: self.constant,
            de: [Vector::zeros(); P],
            dde: [Vector::zeros(); P],
            curvature: [0.0; P],
        };
        jet.e[0] = t.v;
        jet.de[0] = t.d;
        jet.dde[0] = t.dd;
        jet.e[1] = self.turn(&t.v);
        jet.de[1] = self.turn(&t.d);
        jet.dde[1] = self.turn(&t.dd);
        jet.set_curvatures(speed.v);
        jet
    }
}
