//! Second-order jets (value, d/dλ, d²/dλ²) of vectors and scalars, and the small
//! fixed-size linear algebra the frames need, all on the stack.
//!
//! Why hand-written jets rather than `num-dual`: the frames only ever need the first
//! and second λ-derivative of a handful of vector operations (dot product, scaling,
//! normalization), and nalgebra's `SVector<f64, P>` is what the rest of the crate
//! passes around. A `Vector<Dual2<f64>>` would need a conversion at every boundary,
//! and the three-field struct below compiles to exactly the arithmetic one writes by
//! hand, so the Frenet evaluation stays well under a microsecond.

use crate::path::curve::Vector;

/// A vector-valued function of λ to second order: (v, v', v'').
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct VJet<const P: usize> {
    pub v: Vector<P>,
    pub d: Vector<P>,
    pub dd: Vector<P>,
}

/// A scalar function of λ to second order: (s, s', s'').
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SJet {
    pub v: f64,
    pub d: f64,
    pub dd: f64,
}

impl<const P: usize> VJet<P> {
    pub fn zero() -> Self {
        Self {
            v: Vector::zeros(),
            d: Vector::zeros(),
            dd: Vector::zeros(),
        }
    }

    /// The jet of σ^(j): (σ^(j), σ^(j+1), σ^(j+2)).
    #[inline]
    pub fn of_derivative(sigma: &[Vector<P>], j: usize) -> Self {
        Self {
            v: sigma[j],
            d: sigma[j + 1],
            dd: sigma[j + 2],
        }
    }

    /// ⟨a, b⟩ and its derivatives (Leibniz rule).
    #[inline]
    pub fn dot(&self, b: &Self) -> SJet {
        SJet {
            v: self.v.dot(&b.v),
            d: self.d.dot(&b.v) + self.v.dot(&b.d),
            dd: self.dd.dot(&b.v) + 2.0 * self.d.dot(&b.d) + self.v.dot(&b.dd),
        }
    }

    /// self ← self − c·b.
    #[inline]
    pub fn sub_scaled(&mut self, c: SJet, b: &Self) {
        self.v -= b.v * c.v;
        self.d -= b.d * c.v + b.v * c.d;
        self.dd -= b.dd * c.v + b.d * (2.0 * c.d) + b.v * c.dd;
    }

    /// (u, n) with u = v/‖v‖ and n = ‖v‖, both as jets.
    ///
    /// n' = ⟨u, v'⟩, n'' = (‖v'‖² + ⟨v, v''⟩ − n'²)/n, u' = (v' − n'u)/n,
    /// u'' = (v'' − 2n'u' − n''u)/n (differentiate v = n·u twice).
    #[inline]
    pub fn normalize(&self) -> (Self, SJet) {
        let n = self.v.norm();
        let inv = 1.0 / n;
        let u = self.v * inv;
        let dn = u.dot(&self.d);
        let ddn = (self.d.norm_squared() + self.v.dot(&self.dd) - dn * dn) * inv;
        let du = (self.d - u * dn) * inv;
        let ddu = (self.dd - du * (2.0 * dn) - u * ddn) * inv;
        (Self { v: u, d: du, dd: ddu }, SJet { v: n, d: dn, dd: ddn })
    }
}

/// The vector that completes orthonormal e_0 … e_{P−2} to a positively oriented
/// orthonormal basis: the generalized cross product (E3).
///
/// P = 2: the +90° rotation of e_0; P = 3: e_0 × e_1; larger P: the coordinate axis
/// least represented in span{e_i} (its residual has norm² ≥ 1/P, so this is well
/// conditioned) orthogonalized against the e_i, with the sign that makes det = +1. The
/// result is unique, so the axis choice does not make it discontinuous.
pub(crate) fn complete_basis<const P: usize>(e: &[Vector<P>; P]) -> Vector<P> {
    let mut x = Vector::<P>::zeros();
    match P {
        2 => {
            x[0] = -e[0][1];
            x[1] = e[0][0];
        }
        3 => {
            let (a, b) = (&e[0], &e[1]);
            x[0] = a[1] * b[2] - a[2] * b[1];
            x[1] = a[2] * b[0] - a[0] * b[2];
            x[2] = a[0] * b[1] - a[1] * b[0];
        }
        _ => {
            let mut best = 0;
            let mut best_weight = f64::INFINITY;
            for k in 0..P {
                let w: f64 = e[..P - 1].iter().map(|ei| ei[k] * ei[k]).sum();
                if w < best_weight {
                    best_weight = w;
                    best = k;
                }
            }
            x[best] = 1.0;
            // Two passes of modified Gram–Schmidt: the second removes what rounding
            // left of the first (twice is enough, Kahan–Parlett).
            for _ in 0..2 {
                for ei in &e[..P - 1] {
                    let c = x.dot(ei);
                    x -= ei * c;
                }
            }
            x /= x.norm();
            let mut m = *e;
            m[P - 1] = x;
            if determinant(&m) < 0.0 {
                x = -x;
            }
        }
    }
    x
}

/// Derivatives of the completing vector e_{P−1} from those of e_0 … e_{P−2}, by
/// orthonormality alone: ⟨e_last', e_i⟩ = −⟨e_last, e_i'⟩ and ⟨e_last', e_last⟩ = 0, so
/// e_last' = −Σ ⟨e_last, e_i'⟩ e_i and, differentiating once more,
/// e_last'' = −Σ (⟨e_last', e_i'⟩ + ⟨e_last, e_i''⟩) e_i − Σ ⟨e_last, e_i'⟩ e_i'.
#[inline]
pub(crate) fn complete_derivatives<const P: usize>(
    e: &[Vector<P>; P],
    de: &[Vector<P>; P],
    dde: &[Vector<P>; P],
) -> (Vector<P>, Vector<P>) {
    let last = &e[P - 1];
    let mut d = Vector::<P>::zeros();
    for i in 0..P - 1 {
        d -= e[i] * last.dot(&de[i]);
    }
    let mut dd = Vector::<P>::zeros();
    for i in 0..P - 1 {
        let c = last.dot(&de[i]);
        let dc = d.dot(&de[i]) + last.dot(&dde[i]);
        dd -= e[i] * dc + de[i] * c;
    }
    (d, dd)
}

/// det[v_0 … v_{P−1}] (columns) by Gaussian elimination with partial pivoting; on the
/// stack because nalgebra's LU needs dimension bounds a const generic cannot state.
pub(crate) fn determinant<const P: usize>(cols: &[Vector<P>; P]) -> f64 {
    let mut a = [[0.0f64; P]; P];
    for (j, c) in cols.iter().enumerate() {
        for i in 0..P {
            a[i][j] = c[i];
        }
    }
    let mut det = 1.0;
    for col in 0..P {
        let mut piv = col;
        for r in col + 1..P {
            if a[r][col].abs() > a[piv][col].abs() {
                piv = r;
            }
        }
        if a[piv][col] == 0.0 {
            return 0.0;
        }
        if piv != col {
            a.swap(piv, col);
            det = -det;
        }
        det *= a[col][col];
        let pivot = a[col];
        for row in a.iter_mut().skip(col + 1) {
            let f = row[col] / pivot[col];
            for (x, p) in row[col..].iter_mut().zip(&pivot[col..]) {
                *x -= f * p;
            }
        }
    }
    det
}

/// Quintic Hermite basis on t ∈ [0, 1]: p(t) = H0 f0 + H1 h f0' + H2 h² f0'' + H3 f1 +
/// H4 h f1' + H5 h² f1'' matches value, first and second derivative at both ends.
#[inline]
pub(crate) fn hermite5(t: f64) -> [f64; 6] {
    let t2 = t * t;
    let t3 = t2 * t;
    let t4 = t3 * t;
    let t5 = t4 * t;
    [
        1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
        t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
        0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5),
        10.0 * t3 - 15.0 * t4 + 6.0 * t5,
        -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
        0.5 * (t3 - 2.0 * t4 + t5),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_basis_interpolates_value_and_two_derivatives() {
        // Values and the first two derivatives (by finite differences) at both ends.
        let h = 1e-4;
        let b0 = hermite5(0.0);
        let b1 = hermite5(1.0);
        assert_eq!(b0, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((b1[3] - 1.0).abs() < 1e-15 && b1.iter().enumerate().all(|(i, x)| i == 3 || x.abs() < 1e-15));
        for (t0, want_d, want_dd) in [(0.0, 1, 2), (1.0, 4, 5)] {
            let p = hermite5(t0 + h);
            let m = hermite5(t0 - h);
            let c = hermite5(t0);
            for i in 0..6 {
                let d = (p[i] - m[i]) / (2.0 * h);
                let dd = (p[i] - 2.0 * c[i] + m[i]) / (h * h);
                assert!(
                    (d - if i == want_d { 1.0 } else { 0.0 }).abs() < 1e-6,
                    "d H{i} at {t0}"
                );
                assert!(
                    (dd - if i == want_dd { 1.0 } else { 0.0 }).abs() < 1e-4,
                    "dd H{i} at {t0}"
                );
            }
        }
    }

    #[test]
    fn completion_is_positive_in_every_dimension() {
        fn check<const P: usize>() {
            let mut e = [Vector::<P>::zeros(); P];
            // A rotated basis: Gram–Schmidt of a fixed, well-conditioned matrix.
            for (j, ej) in e.iter_mut().enumerate() {
                for i in 0..P {
                    ej[i] = ((i * 7 + j * 3 + 1) as f64).sin() + if i == j { 2.0 } else { 0.0 };
                }
            }
            for j in 0..P {
                for i in 0..j {
                    let c = e[j].dot(&e[i]);
                    let ei = e[i];
                    e[j] -= ei * c;
                }
                e[j] /= e[j].norm();
            }
            e[P - 1] = complete_basis(&e);
            assert!((determinant(&e) - 1.0).abs() < 1e-12, "P = {P}");
            for i in 0..P - 1 {
                assert!(e[P - 1].dot(&e[i]).abs() < 1e-14);
            }
        }
        check::<2>();
        check::<3>();
        check::<4>();
        check::<5>();
        check::<6>();
    }
}
