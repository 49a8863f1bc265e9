//! The smallest eigenvalue of a small symmetric matrix, on the stack.
//!
//! nalgebra's `SymmetricEigen` needs `DimSub<U1>` bounds that a const-generic `P` cannot
//! satisfy without leaking type-level bounds into every controller type, so the P × P
//! matrices here get closed forms for P = 2 and P = 3 (the control step's β and J Jᵀ:
//! one `acos` and one `cos` instead of Jacobi sweeps, which were 11 % of the torque
//! Panda's step) and the cyclic Jacobi method (exact to rounding, no allocation) above.

use nalgebra::SMatrix;

/// Smallest eigenvalue of the symmetric `a`: closed form for P ≤ 3, else cyclic Jacobi.
pub fn min_eigenvalue<const P: usize>(a: SMatrix<f64, P, P>) -> f64 {
    match P {
        1 => a[(0, 0)],
        2 => min_eigenvalue_2(a[(0, 0)], a[(0, 1)], a[(1, 1)]),
        3 => min_eigenvalue_3(&a),
        _ => min_eigenvalue_jacobi(a),
    }
}

/// The smaller root of λ² − (a + c)λ + ac − b² for [[a, b], [b, c]], written so that it
/// does not cancel: (a + c)/2 − hypot((a − c)/2, b).
fn min_eigenvalue_2(a: f64, b: f64, c: f64) -> f64 {
    0.5 * (a + c) - (0.5 * (a - c)).hypot(b)
}

/// The smallest eigenvalue of a symmetric 3 × 3 matrix by the trigonometric solution of
/// its characteristic cubic (Smith, CACM 4(4), 1961): with q = tr A / 3 and
/// p = ‖A − qI‖_F / √6, B = (A − qI)/p has eigenvalues 2 cos(φ + 2πk/3), φ = acos(det B / 2)/3;
/// the smallest is k = 1. Absolute error a few ε ‖A‖, what the threshold tests need.
fn min_eigenvalue_3<const P: usize>(a: &SMatrix<f64, P, P>) -> f64 {
    let (a00, a11, a22) = (a[(0, 0)], a[(1, 1)], a[(2, 2)]);
    let (a01, a02, a12) = (
        0.5 * (a[(0, 1)] + a[(1, 0)]),
        0.5 * (a[(0, 2)] + a[(2, 0)]),
        0.5 * (a[(1, 2)] + a[(2, 1)]),
    );
    let off = a01 * a01 + a02 * a02 + a12 * a12;
    let q = (a00 + a11 + a22) / 3.0;
    let (d0, d1, d2) = (a00 - q, a11 - q, a22 - q);
    let p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * off;
    if p2 == 0.0 || !p2.is_finite() {
        // A multiple of I (or not finite: let Jacobi's answer, NaN, say so).
        return if p2 == 0.0 { q } else { min_eigenvalue_jacobi(*a) };
    }
    let p = (p2 / 6.0).sqrt();
    let (b00, b11, b22, b01, b02, b12) = (d0 / p, d1 / p, d2 / p, a01 / p, a02 / p, a12 / p);
    let det = b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02);
    let phi = (0.5 * det).clamp(-1.0, 1.0).acos() / 3.0;
    q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos()
}

/// Smallest eigenvalue of the symmetric `a` by cyclic Jacobi rotations.
fn min_eigenvalue_jacobi<const P: usize>(a: SMatrix<f64, P, P>) -> f64 {
    jacobi(a, None)
}

/// Cyclic Jacobi on the symmetric `a` until its off-diagonal part is rounding, the
/// rotations accumulated into `vectors` (V ← V G) when given; the smallest diagonal.
fn jacobi<const P: usize>(mut a: SMatrix<f64, P, P>, mut vectors: Option<&mut SMatrix<f64, P, P>>) -> f64 {
    for _sweep in 0..50 {
        if converged(&a) {
            break;
        }
        for p in 0..P {
            for q in p + 1..P {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                // Rotation that zeroes a[p][q] (Golub & Van Loan, Alg. 8.4.1), applied as
                // AᵀGA on the symmetric A: the pivot pair from t alone, the other rows
                // of columns p and q rotated and mirrored (a third of the full product).
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                a[(p, p)] -= t * apq;
                a[(q, q)] += t * apq;
                a[(p, q)] = 0.0;
                a[(q, p)] = 0.0;
                for r in 0..P {
                    if r != p && r != q {
                        let (arp, arq) = (a[(r, p)], a[(r, q)]);
                        let (np, nq) = (c * arp - s * arq, s * arp + c * arq);
                        a[(r, p)] = np;
                        a[(p, r)] = np;
                        a[(r, q)] = nq;
                        a[(q, r)] = nq;
                    }
                }
                if let Some(v) = vectors.as_deref_mut() {
                    rotate_columns(v, p, q, c, s);
                }
            }
        }
    }
    // f64::min passes over a NaN; the caller's check for one must see it.
    if a.iter().any(|x| x.is_nan()) {
        return f64::NAN;
    }
    (0..P).map(|i| a[(i, i)]).fold(f64::INFINITY, f64::min)
}

/// Whether the smallest diagonal of `a` is its smallest eigenvalue to rounding: the
/// off-diagonal part is rounding, or (second order, which a warm start reaches a sweep
/// or two sooner) with d_p the smallest diagonal, r² the squares of its row off the
/// diagonal, g the gap to the next diagonal and ‖E‖_F the off-diagonal part,
/// |λ_min − d_p| ≤ r²/(g − 2‖E‖_F) (the secular equation λ − d_p = eᵀ(λI − B)⁻¹e with
/// B's spectrum moved by at most ‖E‖ from its diagonal) is below 10⁻¹⁵ max |d|.
fn converged<const P: usize>(a: &SMatrix<f64, P, P>) -> bool {
    let (mut off, mut diag) = (0.0, 0.0);
    let mut p = 0;
    for j in 0..P {
        for i in 0..P {
            let x = a[(i, j)] * a[(i, j)];
            if i == j {
                diag += x;
            } else {
                off += x;
            }
        }
        if a[(j, j)] < a[(p, p)] {
            p = j;
        }
    }
    if off <= 1e-30 * f64::max(diag, f64::MIN_POSITIVE) {
        return true;
    }
    let (mut row, mut gap, mut largest) = (0.0, f64::INFINITY, 0.0_f64);
    for q in 0..P {
        largest = largest.max(a[(q, q)].abs());
        if q != p {
            row += a[(p, q)] * a[(p, q)];
            gap = gap.min(a[(q, q)] - a[(p, p)]);
        }
    }
    let separation = gap - 2.0 * off.sqrt();
    separation > 0.0 && row <= 1e-15 * largest * separation
}

/// Columns p and q of `a` times the rotation [[c, s], [−s, c]].
fn rotate_columns<const P: usize>(a: &mut SMatrix<f64, P, P>, p: usize, q: usize, c: f64, s: f64) {
    for k in 0..P {
        let (akp, akq) = (a[(k, p)], a[(k, q)]);
        a[(k, p)] = c * akp - s * akq;
        a[(k, q)] = s * akp + c * akq;
    }
}

/// The smallest eigenvalue of a symmetric matrix that drifts from call to call, by Jacobi
/// warm-started from the last call's eigenvectors (module docs). Holds P × P numbers,
/// sized by [`WarmEigen::with_size`]; a call at another size is answered cold. Allocates
/// nothing after `with_size`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WarmEigen {
    /// The last eigenvectors, column-major P × P (empty: none yet).
    basis: Vec<f64>,
}

impl WarmEigen {
    /// Room for P × P matrices, started at V = I.
    pub fn with_size(size: usize) -> Self {
        let mut warm = Self {
            basis: vec![0.0; size * size],
        };
        warm.reset(size);
        warm
    }

    /// V = I (P × P, in the room there is).
    fn reset(&mut self, size: usize) {
        self.basis.fill(0.0);
        (0..size).for_each(|i| self.basis[i * size + i] = 1.0);
    }

    /// Smallest eigenvalue of the symmetric `a`: the closed forms for P ≤ 3, else Jacobi
    /// on VᵀAV with V re-orthonormalized (modified Gram–Schmidt) so that rounding cannot
    /// accumulate over a run, and V kept for the next call.
    pub fn min_eigenvalue<const P: usize>(&mut self, a: SMatrix<f64, P, P>) -> f64 {
        if P <= 3 || self.basis.len() != P * P {
            return min_eigenvalue(a);
        }
        let mut v = SMatrix::<f64, P, P>::from_column_slice(&self.basis);
        for j in 0..P {
            for i in 0..j {
                let d = v.column(i).dot(&v.column(j));
                for k in 0..P {
                    v[(k, j)] -= d * v[(k, i)];
                }
            }
            let norm = v.column(j).norm();
            if norm.is_nan() || norm <= 1e-8 {
                // Lost (a NaN came through): start again from I.
                v = SMatrix::identity();
                break;
            }
            v.column_mut(j).unscale_mut(norm);
        }
        let rotated = v.transpose() * a * v;
        let smallest = jacobi(rotated, Some(&mut v));
        if v.iter().all(|x| x.is_finite()) {
            self.basis.copy_from_slice(v.as_slice());
        } else {
            self.reset(P);
        }
        smallest
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, Matrix3};

    #[test]
    fn matches_nalgebra_on_random_symmetric_matrices() {
        let mut seed = 1u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..200 {
            let b = Matrix3::from_fn(|_, _| next());
            let a = b * b.transpose() + Matrix3::identity() * next().abs() * 1e-6;
            let reference = DMatrix::from_column_slice(3, 3, a.as_slice())
                .symmetric_eigenvalues()
                .min();
            let got = min_eigenvalue(a);
            assert!((got - reference).abs() < 1e-13 * a.norm(), "{got} vs {reference}");
            assert!((min_eigenvalue_jacobi(a) - reference).abs() < 1e-13 * a.norm());
        }
    }

    #[test]
    fn the_closed_forms_hold_near_singular_and_repeated_and_for_other_sizes() {
        // Rank one plus 1e-12: the smallest is 1e-12 to a few ε‖A‖.
        let v = nalgebra::Vector3::new(0.3, -1.2, 0.7);
        let a = v * v.transpose() + Matrix3::identity() * 1e-12;
        assert!((min_eigenvalue(a) - 1e-12).abs() < 1e-15, "{}", min_eigenvalue(a));
        // Two equal eigenvalues, and a multiple of I.
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.5, 1.1).into_inner();
        let a = r * Matrix3::from_diagonal(&nalgebra::Vector3::new(2.0, 2.0, 5.0)) * r.transpose();
        assert!((min_eigenvalue(a) - 2.0).abs() < 1e-13);
        assert_eq!(min_eigenvalue(Matrix3::identity() * 4.0), 4.0);
        let a = r * Matrix3::from_diagonal(&nalgebra::Vector3::new(-1.0, 5.0, 5.0)) * r.transpose();
        assert!((min_eigenvalue(a) + 1.0).abs() < 1e-13);
        // P = 2 and P = 4 (Jacobi) against nalgebra.
        let a2 = nalgebra::Matrix2::new(2.0, 0.7, 0.7, 1e-3);
        let e2 = DMatrix::from_column_slice(2, 2, a2.as_slice())
            .symmetric_eigenvalues()
            .min();
        assert!((min_eigenvalue(a2) - e2).abs() < 1e-15);
        let b = nalgebra::Matrix4::from_fn(|i, j| ((i * 7 + j * 3) as f64).sin());
        let a4 = b * b.transpose();
        let e4 = DMatrix::from_column_slice(4, 4, a4.as_slice())
            .symmetric_eigenvalues()
            .min();
        assert!((min_eigenvalue(a4) - e4).abs() < 1e-13 * a4.norm());
    }

    /// A 6 × 6 matrix drifting along a path of rotations and spectra, and jumps: the warm
    /// answer is the cold one's to rounding at every call, and its basis stays orthonormal.
    #[test]
    fn the_warm_start_agrees_with_the_cold_solve_along_a_drift_and_after_jumps() {
        type M6 = nalgebra::SMatrix<f64, 6, 6>;
        let b = M6::from_fn(|i, j| ((i * 5 + j * 11) as f64 * 0.7).sin());
        let mut warm = WarmEigen::with_size(6);
        for step in 0..3000 {
            let t = step as f64 * 1e-3;
            let jump = if step % 997 == 0 { step as f64 } else { 0.0 };
            let c = M6::from_fn(|i, j| (t * (1.0 + i as f64) + jump + j as f64).cos());
            let a = (b + 0.3 * c) * (b + 0.3 * c).transpose() + M6::identity() * 1e-6;
            let reference = DMatrix::from_column_slice(6, 6, a.as_slice())
                .symmetric_eigenvalues()
                .min();
            let got = warm.min_eigenvalue(a);
            assert!(
                (got - reference).abs() < 1e-13 * a.norm(),
                "step {step}: {got} vs {reference}"
            );
        }
        let v = M6::from_column_slice(&warm.basis);
        assert!((v.transpose() * v - M6::identity()).norm() < 1e-13);
        // A NaN answers NaN and does not poison the next call.
        let mut bad = M6::identity();
        bad[(0, 1)] = f64::NAN;
        bad[(1, 0)] = f64::NAN;
        assert!(warm.min_eigenvalue(bad).is_nan());
        assert_eq!(warm.min_eigenvalue(M6::identity() * 2.0), 2.0);
    }
}
