//! Bounding boxes of the segments σ_k(I_k) and a binary tree over them, so that the
//! whole-path searches (the global projection of Assumption 4.2.1, the convexity window
//! of (4.7)/E4) look only at the segments that can matter instead of at all of them.
//!
//! The tree is a complete binary tree over the segment indices in path order: node 1 is
//! the root, node i has children 2i and 2i + 1, and the leaves `leaves + k` hold segment
//! k's box. Each inner node holds the union of its children's boxes, so a query that can
//! rule a box out rules out every segment below it. Because consecutive segments are
//! neighbours in space, the boxes of a subtree are compact and a query for one point of
//! space descends into O(log n) nodes in the usual case.
//!
//! Every box **encloses** its segment (rigorously for splines: the convex-hull property
//! of the Bernstein form, widened by a bound of the conversion's rounding), so a search
//! that skips a box whose lower bound exceeds what it already has returns exactly what
//! the exhaustive search returns.

use nalgebra::SVector;

/// `path::Vector`, named here from nalgebra because the curves stand above their boxes.
type Vector<const P: usize> = SVector<f64, P>;

/// The most polynomial coefficients a segment's box is computed for: degree 15, the
/// splines' cap (`bspline::MAX_HALF_ORDER` derives from it).
pub(crate) const MAX_COEFFICIENTS: usize = 16;

/// An axis-aligned box [lo, hi] in R^P (empty when some lo_i > hi_i).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb<const P: usize> {
    /// Lower corner.
    pub lo: Vector<P>,
    /// Upper corner.
    pub hi: Vector<P>,
}

impl<const P: usize> Aabb<P> {
    /// The empty box (the identity of [`Aabb::union`]).
    #[must_use]
    pub fn empty() -> Self {
        Self {
            lo: Vector::repeat(f64::INFINITY),
            hi: Vector::repeat(f64::NEG_INFINITY),
        }
    }

    /// The smallest box holding both.
    #[must_use]
    pub fn union(&self, other: &Self) -> Self {
        Self {
            lo: self.lo.inf(&other.lo),
            hi: self.hi.sup(&other.hi),
        }
    }

    /// The smallest box holding `self` and the point `x`.
    #[must_use]
    pub fn including(&self, x: &Vector<P>) -> Self {
        Self {
            lo: self.lo.inf(x),
            hi: self.hi.sup(x),
        }
    }

    /// Whether the box holds no point.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.lo.iter().zip(self.hi.iter()).any(|(l, h)| l > h)
    }

    /// Per coordinate, how far `y` lies outside the box (0 inside): the vector from the
    /// box's nearest point to `y`, up to signs.
    #[must_use]
    pub fn gap(&self, y: &Vector<P>) -> Vector<P> {
        Vector::from_fn(|i, _| (self.lo[i] - y[i]).max(y[i] - self.hi[i]).max(0.0))
    }

    /// max over the box of ⟨x, n⟩ (the support function; −∞ for the empty box).
    #[must_use]
    pub fn support(&self, n: &Vector<P>) -> f64 {
        if self.is_empty() {
            return f64::NEG_INFINITY;
        }
        (0..P)
            .map(|i| {
                if n[i] > 0.0 {
                    n[i] * self.hi[i]
                } else if n[i] < 0.0 {
                    n[i] * self.lo[i]
                } else {
                    0.0
                }
            })
            .sum()
    }

    /// The largest absolute coordinate of a corner (0 for the empty box).
    #[must_use]
    pub fn magnitude(&self) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        self.lo.amax().max(self.hi.amax())
    }

    /// The centre (only meaningful for a non-empty box). Computed as lo/2 + hi/2 so that
    /// boxes with coordinates near the largest finite number do not overflow.
    #[must_use]
    pub fn center(&self) -> Vector<P> {
        self.lo * 0.5 + self.hi * 0.5
    }

    /// Half the largest side (0 for the empty box), without overflow.
    #[must_use]
    pub fn half_extent(&self) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        (0..P)
            .map(|i| 0.5 * self.hi[i] - 0.5 * self.lo[i])
            .fold(0.0, f64::max)
    }
}

/// The bounding-box tree of a curve's segments (see the module docs). Built once with
/// the curve; every query is allocation-free.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentTree<const P: usize> {
    segments: usize,
    /// Per segment, an upper bound of ‖σ_k'‖ on I_k (`None` when not known).
    speeds: Option<Vec<f64>>,
    /// Number of leaf slots: the smallest power of two ≥ `segments`.
    leaves: usize,
    /// Node boxes, index 1 is the root (index 0 unused); 2·leaves entries.
    nodes: Vec<Aabb<P>>,
}

impl<const P: usize> SegmentTree<P> {
    /// The tree over `boxes`, one per segment in path order (at least one), with an
    /// upper bound of the speed ‖σ_k'‖ of each segment.
    #[must_use]
    pub fn with_speeds(boxes: &[Aabb<P>], speeds: Vec<f64>) -> Self {
        assert_eq!(boxes.len(), speeds.len(), "one speed bound per segment");
        let mut tree = Self::new(boxes);
        tree.speeds = Some(speeds);
        tree
    }

    /// An upper bound of ‖σ'‖ over the whole curve, if the tree has speed bounds.
    #[must_use]
    pub fn max_speed(&self) -> Option<f64> {
        self.speeds
            .as_ref()
            .map(|s| s.iter().copied().fold(0.0, f64::max))
    }

    /// The tree over `boxes`, one per segment in path order (at least one).
    #[must_use]
    pub fn new(boxes: &[Aabb<P>]) -> Self {
        let segments = boxes.len();
        let leaves = segments.max(1).next_power_of_two();
        let mut nodes = vec![Aabb::empty(); 2 * leaves];
        nodes[leaves..leaves + segments].copy_from_slice(boxes);
        for i in (1..leaves).rev() {
            nodes[i] = nodes[2 * i].union(&nodes[2 * i + 1]);
        }
        Self {
            segments,
            speeds: None,
            leaves,
            nodes,
        }
    }

    /// Number of segments.
    #[must_use]
    pub fn segment_count(&self) -> usize {
        self.segments
    }

    /// The box of the whole curve.
    #[must_use]
    pub fn root(&self) -> &Aabb<P> {
        &self.nodes[1]
    }

    /// Segment k's box.
    #[must_use]
    pub fn segment_box(&self, k: usize) -> &Aabb<P> {
        &self.nodes[self.leaves + k]
    }

    /// Visits segments whose boxes pass `keep`, depth first, the child with the smaller
    /// `rank` first, skipping every subtree whose box fails `keep`. `visit` returns
    /// `false` to stop. `keep` is asked again before each subtree is entered, so it may
    /// tighten as `visit` finds better answers (branch and bound). No allocation.
    pub fn best_first(
        &self,
        mut keep: impl FnMut(&Aabb<P>) -> bool,
        mut rank: impl FnMut(&Aabb<P>) -> f64,
        mut visit: impl FnMut(usize) -> bool,
    ) {
        // Depth ≤ log2(leaves) + 1 ≤ 64, one pending sibling per level.
        let mut stack = [0usize; 130];
        let mut top = 0;
        stack[top] = 1;
        top += 1;
        while top > 0 {
            top -= 1;
            let i = stack[top];
            if !keep(&self.nodes[i]) {
                continue;
            }
            if i >= self.leaves {
                let k = i - self.leaves;
                if k < self.segments && !visit(k) {
                    return;
                }
                continue;
            }
            let (a, b) = (2 * i, 2 * i + 1);
            let (near, far) = if rank(&self.nodes[b]) < rank(&self.nodes[a]) {
                (b, a)
            } else {
                (a, b)
            };
            stack[top] = far;
            stack[top + 1] = near;
            top += 2;
        }
    }

    /// Visits, in increasing index order (`forward`) or decreasing order, the segments
    /// in `range` (half-open, within 0..segment_count) whose boxes pass `keep`, pruning
    /// subtrees that fail it. `visit` returns `false` to stop; the function returns
    /// `false` if it was stopped. No allocation (recursion depth ≤ log2 n + 1).
    pub fn scan(
        &self,
        range: std::ops::Range<usize>,
        forward: bool,
        keep: &mut impl FnMut(&Aabb<P>) -> bool,
        visit: &mut impl FnMut(usize) -> bool,
    ) -> bool {
        if range.start >= range.end {
            return true;
        }
        self.scan_node(1, 0, self.leaves, &range, forward, keep, visit)
    }

    #[allow(clippy::too_many_arguments)]
    fn scan_node(
        &self,
        i: usize,
        lo: usize,
        hi: usize,
        range: &std::ops::Range<usize>,
        forward: bool,
        keep: &mut impl FnMut(&Aabb<P>) -> bool,
        visit: &mut impl FnMut(usize) -> bool,
    ) -> bool {
        if hi <= range.start || lo >= range.end || lo >= self.segments || !keep(&self.nodes[i]) {
            return true;
        }
        if i >= self.leaves {
            return visit(lo);
        }
        let mid = (lo + hi) / 2;
        let (left, right) = ((2 * i, lo, mid), (2 * i + 1, mid, hi));
        // The order of the two children is the order of the visit.
        let (first, second) = if forward { (left, right) } else { (right, left) };
        self.scan_node(first.0, first.1, first.2, range, forward, keep, visit)
            && self.scan_node(second.0, second.1, second.2, range, forward, keep, visit)
    }
}

/// A box enclosing the polynomial Σ_i a_i λ^i for λ ∈ [0, l] (degree d = a.len() − 1),
/// from its Bernstein coefficients on [0, l] (the curve lies in their convex hull).
///
/// The coefficients are taken relative to a_0 (so the rounding is relative to the
/// segment's own size, not to its distance from the origin) and the box is widened by
/// a bound of the rounding of the conversion and of Horner's evaluation.
#[must_use]
pub fn polynomial_box<const P: usize>(a: &[Vector<P>], l: f64) -> Aabb<P> {
    polynomial_bounds(a, l).0
}

/// [`polynomial_box`] and an upper bound of the speed ‖Σ_i i a_i λ^(i−1)‖ on [0, l]: the
/// derivative's Bernstein control points are (d/l)(β_(j+1) − β_j), and the norm of a
/// convex combination is at most the largest norm.
#[must_use]
pub fn polynomial_bounds<const P: usize>(a: &[Vector<P>], l: f64) -> (Aabb<P>, f64) {
    let d = a.len() - 1;
    // b_i = a_i l^i: the coefficients in t = λ/l ∈ [0, 1].
    let mut b = [Vector::<P>::zeros(); MAX_COEFFICIENTS];
    let mut power = 1.0;
    let mut scale = Vector::<P>::zeros();
    for i in 1..=d {
        power *= l;
        b[i] = a[i] * power;
        scale += b[i].abs();
    }
    // β_j = Σ_{i ≤ j} C(j, i)/C(d, i) b_i (β_0 = 0: relative to a_0).
    let mut lo = Vector::<P>::zeros();
    let mut hi = Vector::<P>::zeros();
    let mut previous = Vector::<P>::zeros();
    let mut step: f64 = 0.0;
    for j in 1..=d {
        let mut beta = Vector::<P>::zeros();
        // ratio = C(j, i)/C(d, i), updated by i: C(j,i+1)/C(j,i) = (j−i)/(i+1).
        let mut ratio = 1.0;
        for (i, bi) in b.iter().enumerate().take(j + 1).skip(1) {
            ratio *= (j - i + 1) as f64 / (d - i + 1) as f64;
            beta += bi * ratio;
        }
        lo = lo.inf(&beta);
        hi = hi.sup(&beta);
        step = step.max((beta - previous).norm());
        previous = beta;
    }
    // Each β_j and each Horner value sums at most d + 1 terms bounded by `scale`, each
    // with a few roundings; 8(d + 1)ε·scale bounds both errors with room to spare. The
    // final addition of a_0 rounds once more, by ε|a_0 + x|.
    let slack = scale * (8.0 * (d + 1) as f64 * f64::EPSILON);
    let a0 = a[0];
    let lo = a0 + lo - slack;
    let hi = a0 + hi + slack;
    let round = |x: f64| x.abs() * (2.0 * f64::EPSILON);
    let bbox = Aabb {
        lo: Vector::from_fn(|i, _| lo[i] - round(lo[i])),
        hi: Vector::from_fn(|i, _| hi[i] + round(hi[i])),
    };
    let speed = (step + 2.0 * slack.norm()) * (d as f64 / l) * (1.0 + 1e-12);
    (bbox, speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_box_encloses_dense_samples() {
        let a = [
            Vector::<2>::new(10.0, -3.0),
            Vector::<2>::new(1.0, 0.5),
            Vector::<2>::new(-2.0, 0.1),
            Vector::<2>::new(0.7, -0.4),
        ];
        let l = 1.7;
        let bx = polynomial_box(&a, l);
        let mut tight = Aabb::empty();
        for j in 0..=1000 {
            let x = l * j as f64 / 1000.0;
            let p = a.iter().rev().fold(Vector::<2>::zeros(), |acc, c| acc * x + c);
            tight = tight.including(&p);
            assert!(
                (0..2).all(|i| bx.lo[i] <= p[i] && p[i] <= bx.hi[i]),
                "{p:?} outside {bx:?}"
            );
        }
        // Not absurdly loose either: within the hull of the control points.
        assert!((bx.hi - bx.lo).amax() < 3.0 * (tight.hi - tight.lo).amax());
        let (_, speed) = polynomial_bounds(&a, l);
        let mut fastest: f64 = 0.0;
        for j in 0..=1000 {
            let x = l * j as f64 / 1000.0;
            let v = a[1] + a[2] * (2.0 * x) + a[3] * (3.0 * x * x);
            fastest = fastest.max(v.norm());
        }
        assert!(
            fastest <= speed && speed < 4.0 * fastest,
            "{fastest} vs bound {speed}"
        );
    }

    #[test]
    fn scan_visits_kept_segments_in_order() {
        let boxes: Vec<Aabb<1>> = (0..13)
            .map(|k| Aabb {
                lo: Vector::<1>::new(k as f64),
                hi: Vector::<1>::new(k as f64 + 1.0),
            })
            .collect();
        let tree = SegmentTree::new(&boxes);
        let mut seen = Vec::new();
        tree.scan(
            2..11,
            true,
            &mut |b: &Aabb<1>| b.hi[0] > 4.5 && b.lo[0] < 9.5,
            &mut |k| {
                seen.push(k);
                true
            },
        );
        assert_eq!(seen, vec![4, 5, 6, 7, 8, 9]);
        seen.clear();
        tree.scan(0..13, false, &mut |_: &Aabb<1>| true, &mut |k| {
            seen.push(k);
            k > 10
        });
        assert_eq!(seen, vec![12, 11, 10]);
    }
}
