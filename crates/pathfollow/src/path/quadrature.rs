//! Gauss–Legendre quadrature rules, computed once by the Golub–Welsch method (the
//! eigenvalues of the Jacobi matrix of the Legendre recurrence are the nodes; the squared
//! first components of its eigenvectors, times 2, are the weights).

use nalgebra::{DMatrix, SymmetricEigen};

/// An n-point Gauss–Legendre rule on [−1, 1], exact for polynomials of degree 2n − 1.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussLegendre<const N: usize> {
    nodes: [f64; N],
    weights: [f64; N],
}

impl<const N: usize> GaussLegendre<N> {
    /// Computes the rule (allocates; call once at construction time).
    pub fn new() -> Self {
        assert!(N >= 1, "a quadrature rule needs at least one node");
        // Jacobi matrix of the Legendre polynomials: off-diagonal k/sqrt(4k² − 1).
        let mut jacobi = DMatrix::<f64>::zeros(N, N);
        for k in 1..N {
            let kf = k as f64;
            let b = kf / (4.0 * kf * kf - 1.0).sqrt();
            jacobi[(k, k - 1)] = b;
            jacobi[(k - 1, k)] = b;
        }
        let eig = SymmetricEigen::new(jacobi);
        let mut pairs: Vec<(f64, f64)> = (0..N)
            .map(|i| (eig.eigenvalues[i], 2.0 * eig.eigenvectors[(0, i)].powi(2)))
            .collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut nodes = [0.0; N];
        let mut weights = [0.0; N];
        for (i, (x, w)) in pairs.into_iter().enumerate() {
            nodes[i] = x;
            weights[i] = w;
        }
        Self { nodes, weights }
    }

    /// ∫_a^b f(x) dx by this rule.
    #[inline]
    pub fn integrate(&self, a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let half = 0.5 * (b - a);
        let mid = 0.5 * (a + b);
        let mut sum = 0.0;
        for i in 0..N {
            sum += self.weights[i] * f(mid + half * self.nodes[i]);
        }
        sum * half
    }
}

impl<const N: usize> Default for GaussLegendre<N> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_polynomials_up_to_degree_2n_minus_1() {
        let gl = GaussLegendre::<8>::new();
        for deg in 0..16 {
            let exact = (2f64.powi(deg + 1) - (-1f64).powi(deg + 1)) / (deg as f64 + 1.0);
            let got = gl.integrate(-1.0, 2.0, |x| x.powi(deg));
            assert!(
                (got - exact).abs() < 1e-12 * exact.abs().max(1.0),
                "deg {deg}: {got} vs {exact}"
            );
        }
        let w: f64 = gl.weights.iter().sum();
        assert!((w - 2.0).abs() < 1e-14);
    }
}
