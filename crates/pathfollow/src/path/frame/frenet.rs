//! The generalized Frenet–Serret frame by Gram–Schmidt (4.8), with the last vector
//! completed to a positively oriented basis instead of taken from Gram–Schmidt (E3).

use super::FrameJet;
use super::jet::{SJet, VJet, complete_basis, complete_derivatives};
use crate::path::curve::Vector;

/// Highest derivative of σ the Frenet frame needs: e_{P−1} (1-based) comes from
/// σ', …, σ^(P−1), so its second λ-derivative needs σ^(P+1); e_P is the completion
/// and needs nothing more.
pub(crate) const fn derivatives_needed(p: usize) -> usize {
    p + 1
}

/// e_1 … e_{P−1} by modified Gram–Schmidt on the jets of σ', …, σ^(P−1) (4.8), the
/// completion e_P with its derivatives by orthonormality, and χ_i of (4.11).
#[inline]
pub(crate) fn eval<const P: usize>(sigma: &[Vector<P>]) -> FrameJet<P> {
    let mut e = [VJet::<P>::zero(); P];
    let mut speed = SJet {
        v: 0.0,
        d: 0.0,
        dd: 0.0,
    };
    for j in 0..P - 1 {
        let mut b = VJet::of_derivative(sigma, j + 1);
        // Modified Gram–Schmidt: subtract projections of the running residual (equal
        // to (4.8)'s projections of σ^(j) in exact arithmetic, better in floating point).
        for ei in &e[..j] {
            let c = b.dot(ei);
            b.sub_scaled(c, ei);
        }
        let (u, n) = b.normalize();
        if j == 0 {
            speed = n;
        }
        e[j] = u;
    }
    let mut jet = FrameJet::<P>::from_jets(&e);
    jet.e[P - 1] = complete_basis(&jet.e);
    let (d, dd) = complete_derivatives(&jet.e, &jet.de, &jet.dde);
    jet.de[P - 1] = d;
    jet.dde[P - 1] = dd;
    jet.set_curvatures(speed.v);
    jet
}

/// The generalized curvatures χ_1 … χ_{P−2} (the ones E3 needs non-zero) from the
/// Gram–Schmidt residual norms alone: χ_i = ‖ē_{i+1}‖ / (‖ē_i‖ ‖σ'‖), since
/// ⟨e_i', e_{i+1}⟩ = ⟨σ^(i+1), e_{i+1}⟩/‖ē_i‖ = ‖ē_{i+1}‖/‖ē_i‖.
///
/// Cheap and NaN-free even where the frame does not exist (a zero residual gives
/// χ_i = 0 and the later ones are reported as 0), so the build can scan for zeros.
/// Returns (χ, number of entries filled = P − 2).
pub(crate) fn curvatures<const P: usize>(sigma: &[Vector<P>]) -> [f64; P] {
    let mut chi = [0.0; P];
    if P < 3 {
        return chi;
    }
    let mut basis = [Vector::<P>::zeros(); P];
    let mut norms = [0.0; P];
    for j in 0..P - 1 {
        let mut b = sigma[j + 1];
        for _ in 0..2 {
            for ei in &basis[..j] {
                let c = b.dot(ei);
                b -= ei * c;
            }
        }
        let n = b.norm();
        norms[j] = n;
        if n.is_nan() || n <= 0.0 {
            break;
        }
        basis[j] = b / n;
    }
    let speed = norms[0];
    if speed.is_nan() || speed <= 0.0 {
        return chi;
    }
    for i in 0..P - 2 {
        if norms[i + 1].is_nan() || norms[i + 1] <= 0.0 {
            break;
        }
        chi[i] = norms[i + 1] / (norms[i] * speed);
    }
    chi
}
