//! The smallest eigenvalue of a small symmetric matrix, on the stack.
//!
//! nalgebra's `SymmetricEigen` needs `DimSub<U1>` bounds that a const-generic `P` cannot
//! satisfy without leaking type-level bounds into every controller type, so the cyclic
//! Jacobi method (exact to rounding, no allocation) is used for the P × P matrices here.

use nalgebra::SMatrix;

/// Smallest eigenvalue of the symmetric `a` by cyclic Jacobi rotations.
pub fn min_eigenvalue<const P: usize>(mut a: SMatrix<f64, P, P>) -> f64 {
    for _sweep in 0..50 {
        let off: f64 = (0..P)
            .flat_map(|i| (0..P).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)].powi(2))
            .sum();
        let diag: f64 = (0..P).map(|i| a[(i, i)].powi(2)).sum();
        if off <= 1e-30 * diag.max(f64::MIN_POSITIVE) {
            break;
        }
        for p in 0..P {
            for q in p + 1..P {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                // Rotation that zeroes a[p][q] (Golub & Van Loan, Alg. 8.4.1).
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..P {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..P {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
            }
        }
    }
    (0..P).map(|i| a[(i, i)]).fold(f64::INFINITY, f64::min)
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
        }
    }
}
