//! The curve interface every path is made of: a finite sequence of segments
//! σ_k: I_k → R^P (4.1)–(4.2), each smooth on a neighbourhood of its interval so that
//! Algorithm 1 may step slightly outside I_k before it switches segment (E2).

use nalgebra::SVector;

use super::bounds::{Aabb, SegmentTree};

/// A point or a vector of the output space R^P.
pub type Vector<const P: usize> = SVector<f64, P>;

/// The highest derivative order any curve of this crate evaluates. The frame of §4.2.1
/// needs σ^(P) for e_j, σ^(P+1) for e_j' and σ^(P+2) for e_j''; with P ≤ 6 that is 8.
pub const MAX_DERIVATIVE: usize = 8;

/// A piecewise curve in R^P (the path 𝒫 of (4.2)).
///
/// Segments are numbered `0..segment_count()` (the thesis numbers them from 1). Segment
/// `k` is parametrized on `domain(k) = [λ_(k,min), λ_(k,max)]`. Consecutive segments meet
/// at their ends with as many continuous derivatives as [`Curve::continuity`] says
/// (Assumption 4.1.1); on a closed curve the last segment meets the first.
pub trait Curve<const P: usize>: Send + Sync {
    /// Number of segments n_spline.
    fn segment_count(&self) -> usize;

    /// The parameter interval I_k of segment `k`.
    fn domain(&self, k: usize) -> (f64, f64);

    /// Whether the last segment joins the first (a closed path).
    fn is_closed(&self) -> bool;

    /// The number of derivatives that are continuous across every stitch (and across the
    /// closure of a closed curve): d − 1 for a spline of degree d, `usize::MAX` for an
    /// analytic curve.
    fn continuity(&self) -> usize;

    /// The polynomial degree d of the segments, for piecewise-polynomial curves (splines);
    /// `None` for analytic curves. Only used to word errors about too low a degree.
    fn polynomial_degree(&self) -> Option<usize> {
        None
    }

    /// Writes σ_k^(i)(λ) into `out[i]` for `i in 0..out.len()` (`out[0]` is the point).
    ///
    /// `λ` may lie outside I_k: the segment's own analytic continuation is evaluated
    /// (a polynomial for splines). `out.len()` is at most [`MAX_DERIVATIVE`] + 1.
    /// Must not allocate.
    fn eval(&self, k: usize, lambda: f64, out: &mut [Vector<P>]);

    /// The bounding-box tree of the segments, if the curve keeps one (splines do; see
    /// [`super::bounds`]). The whole-path searches use it to skip segments; without it
    /// they look at every segment, with the same result.
    fn bounds(&self) -> Option<&SegmentTree<P>> {
        None
    }

    /// A box enclosing the whole curve σ(I_0 ∪ … ∪ I_(n−1)), if known cheaply: what the
    /// projection uses to choose its scaling for far points and huge coordinates.
    fn bounding_box(&self) -> Option<Aabb<P>> {
        self.bounds().map(|t| *t.root())
    }

    /// σ_k(λ) alone.
    fn point(&self, k: usize, lambda: f64) -> Vector<P> {
        let mut out = [Vector::<P>::zeros(); 1];
        self.eval(k, lambda, &mut out);
        out[0]
    }

    /// Length of the parameter interval of segment `k`.
    fn span(&self, k: usize) -> f64 {
        let (a, b) = self.domain(k);
        b - a
    }

    /// The segment after `k` along the path, if any (wraps on closed curves).
    fn next_segment(&self, k: usize) -> Option<usize> {
        if k + 1 < self.segment_count() {
            Some(k + 1)
        } else if self.is_closed() {
            Some(0)
        } else {
            None
        }
    }

    /// The segment before `k` along the path, if any (wraps on closed curves).
    fn previous_segment(&self, k: usize) -> Option<usize> {
        if k > 0 {
            Some(k - 1)
        } else if self.is_closed() {
            Some(self.segment_count() - 1)
        } else {
            None
        }
    }
}
