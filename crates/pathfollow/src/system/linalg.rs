//! A small in-place Cholesky factorization for the inertia matrix.
//!
//! Why not `nalgebra::Cholesky`: it consumes its matrix and drops it on failure, so a
//! workspace would have to reallocate after a non-positive-definite M(q); this one
//! factors a preallocated buffer, reports the failing pivot, and never allocates.

use nalgebra::{DMatrix, DVector};

/// Factors the symmetric matrix `m` in place into its lower Cholesky factor L
/// (M = L Lᵀ, only the lower triangle of `m` is read). On failure returns the index and
/// value of the first pivot that is not positive (or not finite).
pub fn cholesky_in_place(m: &mut DMatrix<f64>) -> Result<(), (usize, f64)> {
    let n = m.nrows();
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= m[(j, k)] * m[(j, k)];
        }
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return Err((j, d));
        }
        let ljj = d.sqrt();
        m[(j, j)] = ljj;
        for i in (j + 1)..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= m[(i, k)] * m[(j, k)];
            }
            m[(i, j)] = s / ljj;
        }
        for i in 0..j {
            // Clear the strict upper triangle so the buffer holds L exactly.
            m[(i, j)] = 0.0;
        }
    }
    Ok(())
}

/// Solves L Lᵀ x = b in place (`b` becomes x), with L from [`cholesky_in_place`].
pub fn cholesky_solve_slice(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

/// Solves L Lᵀ x = b for a vector in place.
pub fn cholesky_solve(l: &DMatrix<f64>, b: &mut DVector<f64>) {
    cholesky_solve_slice(l, b.as_mut_slice());
}

/// Solves L Lᵀ X = B column by column in place (`b` becomes X).
pub fn cholesky_solve_matrix(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    let rows = b.nrows();
    for c in 0..b.ncols() {
        let col = &mut b.as_mut_slice()[c * rows..(c + 1) * rows];
        cholesky_solve_slice(l, col);
    }
}
