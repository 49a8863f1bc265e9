//! The decoupling of §4.2.2 through the split of E1: with the system's ẏ and
//! ÿ = a(x) + b(x)u and the tube map's Dŷ and ẏᵀD²ŷẏ,
//!
//! α = Dŷ·a + ẏᵀD²ŷẏ,   β = Dŷ·b,   so that (η̈1, ξ̈1) = α + β·u  ((4.15)–(4.16)).
//!
//! The same code serves level-set paths (Chapter 3), framed splines (Chapter 4) and the
//! mobile manipulator (Chapter 5, E6): only the system's split and the tube map differ.

use nalgebra::DMatrix;

use crate::path::{TubeCoordinates, Vector};
use crate::system::OutputSplit;

/// α(x) ∈ R^P and β(x) ∈ R^{P×m} at one state, in preallocated buffers.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoupling<const P: usize> {
    /// α = Dŷ a + ẏᵀD²ŷẏ (4.15).
    pub alpha: Vector<P>,
    /// β = Dŷ b (the decoupling matrix of §4.2.2), P × m.
    pub beta: DMatrix<f64>,
}

impl<const P: usize> Decoupling<P> {
    /// Zeroed buffers for `inputs` inputs.
    pub fn zeros(inputs: usize) -> Self {
        Self {
            alpha: Vector::<P>::zeros(),
            beta: DMatrix::zeros(P, inputs),
        }
    }

    /// Fills α and β from the tube coordinates and the system's split. Allocates nothing.
    pub fn compute(&mut self, tube: &TubeCoordinates<P>, split: &OutputSplit) {
        let d = &tube.jacobian;
        let m = self.beta.ncols();
        for i in 0..P {
            let mut a = tube.second_order[i];
            for k in 0..P {
                a += d[(i, k)] * split.a[k];
            }
            self.alpha[i] = a;
            for j in 0..m {
                let mut b = 0.0;
                for k in 0..P {
                    b += d[(i, k)] * split.b[(k, j)];
                }
                self.beta[(i, j)] = b;
            }
        }
    }
}
