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
    assert_eq!(m.ncols(), n, "cholesky_in_place: a square matrix");
    // Column-major storage: (r, c) at r + c·n. The same operations in the same order as
    // the indexed form, on the slice, so that the bounds checks leave the loops.
    let a = m.as_mut_slice();
    for j in 0..n {
        let mut d = a[j + j * n];
        for k in 0..j {
            d -= a[j + k * n] * a[j + k * n];
        }
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return Err((j, d));
        }
        let ljj = d.sqrt();
        a[j + j * n] = ljj;
        for i in (j + 1)..n {
            let mut s = a[i + j * n];
            for k in 0..j {
                s -= a[i + k * n] * a[j + k * n];
            }
            a[i + j * n] = s / ljj;
        }
        // Clear the strict upper triangle so the buffer holds L exactly.
        a[j * n..j * n + j].fill(0.0);
    }
    Ok(())
}

/// Solves L Lᵀ x = b in place (`b` becomes x), with L from [`cholesky_in_place`].
pub fn cholesky_solve_slice(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    let l = l.as_slice();
    assert!(
        l.len() == n * n && b.len() == n,
        "cholesky_solve_slice: an n × n factor and n entries"
    );
    for i in 0..n {
        // Row i of L, k < i: strided in column-major storage.
        let mut s = b[i];
        for k in 0..i {
            s -= l[i + k * n] * b[k];
        }
        b[i] = s / l[i + i * n];
    }
    for i in (0..n).rev() {
        // Column i of L below the diagonal: contiguous.
        let column = &l[i * n + i + 1..(i + 1) * n];
        let (head, tail) = b.split_at_mut(i + 1);
        let mut s = head[i];
        for (lk, bk) in column.iter().zip(tail.iter()) {
            s -= lk * bk;
        }
        head[i] = s / l[i + i * n];
    }
}

/// Solves L Lᵀ x = b for a vector in place.
pub fn cholesky_solve(l: &DMatrix<f64>, b: &mut DVector<f64>) {
    cholesky_solve_slice(l, b.as_mut_slice());
}

/// Solves L Lᵀ X = B for every column of B in place (`b` becomes X).
///
/// Each column gets exactly the operations of `cholesky_solve_slice`; the columns go
/// through each row together, so that their independent divisions overlap instead of
/// waiting on one column's chain of substitutions.
pub fn cholesky_solve_matrix(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    let (n, cols) = (l.nrows(), b.ncols());
    let l = l.as_slice();
    assert!(
        l.len() == n * n && b.nrows() == n,
        "cholesky_solve_matrix: an n × n factor and n rows"
    );
    let x = b.as_mut_slice();
    for i in 0..n {
        let d = l[i + i * n];
        for c in 0..cols {
            let col = &mut x[c * n..(c + 1) * n];
            let mut s = col[i];
            for k in 0..i {
                s -= l[i + k * n] * col[k];
            }
            col[i] = s / d;
        }
    }
    for i in (0..n).rev() {
        let d = l[i + i * n];
        let column = &l[i * n + i + 1..(i + 1) * n];
        for c in 0..cols {
            let (head, tail) = x[c * n..(c + 1) * n].split_at_mut(i + 1);
            let mut s = head[i];
            for (lk, bk) in column.iter().zip(tail.iter()) {
                s -= lk * bk;
            }
            head[i] = s / d;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_matrix_solve_is_the_column_solve_to_the_bit() {
        let n = 7;
        // A symmetric positive definite M = RᵀR + n·I from a fixed pseudo-random R.
        let mut seed = 7u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let r = DMatrix::from_fn(n, n, |_, _| next());
        let mut l = r.transpose() * &r + DMatrix::identity(n, n) * n as f64;
        let m = l.clone();
        cholesky_in_place(&mut l).expect("positive definite");
        let b = DMatrix::from_fn(n, 3, |_, _| next());
        let mut x = b.clone();
        cholesky_solve_matrix(&l, &mut x);
        for c in 0..3 {
            let mut col: Vec<f64> = b.column(c).iter().copied().collect();
            cholesky_solve_slice(&l, &mut col);
            for i in 0..n {
                assert_eq!(x[(i, c)].to_bits(), col[i].to_bits(), "({i}, {c})");
            }
        }
        let residual = (&m * &x - &b).amax();
        assert!(residual < 1e-13, "‖MX − B‖ = {residual}");
    }
}
