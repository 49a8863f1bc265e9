//! The numerical core of [`super::spline`]: the Taylor coefficients (the Hermite data, or
//! jets, σ^(j)(x_k)/j! for j = 0 … d) of the interpolating spline of odd degree
//! d = 2m + 1 at the start of every segment (§4.1, §4.3.2).
//!
//! # Formulation
//!
//! Write x for the cumulative chord length and τ = σ^(m+1), a spline of degree m. The
//! interpolation conditions fix the (m+1)-th divided differences of σ over every m + 2
//! consecutive nodes t_j … t_(j+m+1); by the Peano kernel theorem (de Boor, *A Practical
//! Guide to Splines*, ch. X)
//!
//! ```text
//! ∫ τ N_j dx = m! · ( [t_(j+1) … t_(j+m+1)]y − [t_j … t_(j+m)]y ),
//! ```
//!
//! with N_j the B-spline of degree m on those nodes. Among all interpolants the spline
//! minimizes ∫‖τ‖² (Schoenberg), so τ is the orthogonal projection onto span{N_j}:
//! τ = Σ α_j N_j with the **B-spline Gram system** Σ_j' α_j' ∫ N_j N_j' = (right side
//! above). The Gram matrix is symmetric positive definite and banded with bandwidth m
//! (cyclic for a closed path). After diagonal scaling its condition number is bounded
//! independently of the knots (the L2 stability of B-splines): 7–9, 18–23 and 44–52 for
//! degrees 5, 7 and 9 with chord ratios from 1 to 10⁴. It is factored once, by banded
//! Cholesky when open and by sparse Cholesky (`nalgebra_sparse`) when cyclic, and solved
//! for the P coordinates.
//!
//! The end conditions are the choice of nodes: simple end nodes (natural: the B-splines
//! vanish with m − 1 derivatives at the ends, so σ^(m+1) … σ^(2m) = 0), doubled end nodes
//! carrying σ' (clamped: σ^(m+1) … σ^(2m−1) = 0), or periodically repeated nodes (closed).
//!
//! The Taylor coefficients of order m + 1 … 2m + 1 of segment k come from τ on it. Those
//! of order 1 … m come locally: on any m + 1 consecutive nodes around x_k, σ − g_k is a
//! polynomial of degree ≤ m, where g_k is the (m+1)-fold integral of τ with zero jet at
//! x_k, so Newton interpolation of y − g_k gives them.
//!
//! # Accuracy
//!
//! Worst relative jump of σ' … σ^(d−1) over all stitches (each order relative to its
//! largest value at the knots), on a zig-zag whose chords alternate between 1 and
//! 1/ratio:
//!
//! | degree, open / closed | ratio 1 | 10² | 10⁴ | 10⁶ |
//! |---|---|---|---|---|
//! | 5 | 7e-16 / 5e-15 | 2e-15 / 5e-15 | 5e-14 / 2e-13 | 1e-11 / 2e-11 |
//! | 7 | 2e-15 / 3e-14 | 1e-14 / 6e-14 | 1e-12 / 3e-12 | 1e-10 / 2e-10 |
//! | 9 | 3e-15 / 6e-13 | 2e-14 / 1e-11 | 7e-13 / 2e-11 | 7e-11 / 6e-10 |
//!
//! The two-point Hermite form with the knot derivatives as unknowns also gives SPD banded
//! normal equations (of the energy), but its entries grow like ∫(H^(m+1))² (7·10² for the
//! quintic, 2.5·10⁷ for degree 9) and like powers of the chord ratios, and the
//! continuity of σ^(m+1) … σ^(2m) is only as good as ε times those: on the same zig-zag it
//! lost σ'''' continuity to 10⁻⁸ (quintic, ratio 10²) and σ^(6) continuity to 10⁻³
//! (septic, ratio 10²). In a 60-digit reference computation on that data the B-spline
//! Gram solution was accurate to 10⁻¹³ (ratio 10²) and 10⁻¹¹ (ratio 10⁴), where scipy's
//! B-spline collocation (`make_interp_spline`) was off by 10⁻⁸ and 5·10⁻³.

use nalgebra::DMatrix;
use nalgebra_sparse::factorization::CscCholesky;
use nalgebra_sparse::{CooMatrix, CscMatrix};

use super::curve::Vector;
use super::error::PathError;

/// The largest m = (d − 1)/2 the fixed-size work arrays hold: degree 2m + 1 = 15, whose
/// 2m + 2 coefficients per segment the bounding boxes take.
pub(crate) const MAX_HALF_ORDER: usize = (super::bounds::MAX_COEFFICIENTS - 2) / 2;
const WIDTH: usize = MAX_HALF_ORDER + 1;

/// How the node sequence continues past the waypoints.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Nodes<const P: usize> {
    /// Simple end nodes (natural ends).
    Natural,
    /// Doubled end nodes carrying σ' = `start`, `end`.
    Clamped { start: Vector<P>, end: Vector<P> },
    /// Nodes repeated with the period of the closed path.
    Periodic,
}

/// The node sequence t_i of the divided differences and B-splines, over the distinct
/// waypoints and their chords. Indices are `isize` so that periodic sequences can be
/// read on both sides of the closure.
struct Sequence<'a, const P: usize> {
    points: &'a [Vector<P>],
    chords: &'a [f64],
    nodes: Nodes<P>,
}

impl<const P: usize> Sequence<'_, P> {
    fn waypoint_count(&self) -> usize {
        self.points.len()
    }

    /// Number of nodes (`None`: infinitely many, periodic).
    fn len(&self) -> Option<isize> {
        let w = self.waypoint_count() as isize;
        match self.nodes {
            Nodes::Natural => Some(w),
            Nodes::Clamped { .. } => Some(w + 2),
            Nodes::Periodic => None,
        }
    }

    /// The (unwrapped) knot of node i: its waypoint is `knot mod W`.
    fn knot(&self, i: isize) -> isize {
        match self.nodes {
            Nodes::Natural | Nodes::Periodic => i,
            Nodes::Clamped { .. } => (i - 1).clamp(0, self.waypoint_count() as isize - 1),
        }
    }

    /// The first node at knot k.
    fn first_node(&self, k: usize) -> isize {
        match self.nodes {
            Nodes::Clamped { .. } if k > 0 => k as isize + 1,
            _ => k as isize,
        }
    }

    /// The gap index of segment s (the node interval it spans).
    fn segment_gap(&self, s: usize) -> isize {
        match self.nodes {
            Nodes::Clamped { .. } => s as isize + 1,
            _ => s as isize,
        }
    }

    /// The segment spanning gap i (`None` for the zero gaps of clamped ends).
    fn gap_segment(&self, i: isize) -> Option<usize> {
        let w = self.waypoint_count() as isize;
        match self.nodes {
            Nodes::Natural => Some(i as usize),
            Nodes::Clamped { .. } => (i >= 1 && i < w).then(|| i as usize - 1),
            Nodes::Periodic => Some(i.rem_euclid(w) as usize),
        }
    }

    /// t_(i+1) − t_i.
    fn gap(&self, i: isize) -> f64 {
        self.gap_segment(i).map_or(0.0, |s| self.chords[s])
    }

    /// t_to − t_from, summed over the gaps in between so that short chords keep their
    /// relative precision (cumulative positions would not).
    fn offset(&self, from: isize, to: isize) -> f64 {
        if to >= from {
            (from..to).map(|i| self.gap(i)).sum()
        } else {
            -(to..from).map(|i| self.gap(i)).sum::<f64>()
        }
    }

    /// y(t_(i+1)) − y(t_i) for a positive gap.
    fn chord_vector(&self, i: isize) -> Vector<P> {
        let w = self.waypoint_count() as isize;
        let a = self.knot(i).rem_euclid(w) as usize;
        let b = self.knot(i + 1).rem_euclid(w) as usize;
        self.points[b] - self.points[a]
    }

    /// [t_i, t_(i+1)]y: the chord slope, or σ' at a doubled end node.
    fn first_difference(&self, i: isize) -> Vector<P> {
        match self.nodes {
            Nodes::Clamped { start, .. } if i == 0 => start,
            Nodes::Clamped { end, .. } if i == self.waypoint_count() as isize => end,
            _ => self.chord_vector(i) / self.gap(i),
        }
    }

    /// [t_i … t_(i+order)]y for order ≥ 1.
    fn divided_difference(&self, i: isize, order: usize) -> Vector<P> {
        let mut table = [Vector::<P>::zeros(); WIDTH];
        for (q, slot) in table.iter_mut().take(order).enumerate() {
            *slot = self.first_difference(i + q as isize);
        }
        for level in 2..=order {
            for q in 0..=order - level {
                let start = i + q as isize;
                let span = self.offset(start, start + level as isize);
                table[q] = (table[q + 1] - table[q]) / span;
            }
        }
        table[0]
    }

    /// Number of B-splines of degree m (unknowns of the Gram system).
    fn basis_count(&self, m: usize) -> usize {
        match self.len() {
            Some(n) => (n - m as isize - 1).max(0) as usize,
            None => self.waypoint_count(),
        }
    }

    /// The unknown of B-spline j (on nodes j … j+m+1), if it exists.
    fn basis_index(&self, j: isize, m: usize) -> Option<usize> {
        match self.nodes {
            Nodes::Periodic => Some(j.rem_euclid(self.waypoint_count() as isize) as usize),
            _ => (j >= 0 && (j as usize) < self.basis_count(m)).then_some(j as usize),
        }
    }

    /// The pieces of the B-splines of degree m that are non-zero on gap a, as polynomials
    /// in u = (x − t_a)/(t_(a+1) − t_a) ∈ [0, 1]: entry r holds N_(a−m+r) (u⁰ first).
    ///
    /// Cox–de Boor recursion on polynomials; every factor (t_a − t_j + l u)/(t_(j+p) − t_j)
    /// has coefficients in [0, 1], so the pieces stay well scaled on any mesh.
    fn pieces<const W: usize>(&self, a: isize, m: usize) -> [[f64; W]; W] {
        let l = self.gap(a);
        let valid = |j: isize, p: usize| match self.len() {
            Some(n) => j >= 0 && j + p as isize + 1 < n,
            None => true,
        };
        // level[r] = N_(a−p+r, p) for r = 0..=p.
        let mut level = [[0.0; W]; W];
        level[0][0] = 1.0;
        for p in 1..=m {
            let mut next = [[0.0; W]; W];
            for (r, out) in next.iter_mut().enumerate().take(p + 1) {
                let j = a - p as isize + r as isize;
                if !valid(j, p) {
                    continue;
                }
                // Left term ω_(j,p) N_(j,p−1): N_(j,p−1) is level[r − 1].
                if r >= 1 {
                    let span = self.offset(j, j + p as isize);
                    if span > 0.0 {
                        let c0 = self.offset(j, a) / span;
                        let c1 = l / span;
                        add_linear_times(out, c0, c1, &level[r - 1], p);
                    }
                }
                // Right term (1 − ω_(j+1,p)) N_(j+1,p−1): N_(j+1,p−1) is level[r].
                if r < p {
                    let span = self.offset(j + 1, j + p as isize + 1);
                    if span > 0.0 {
                        let c0 = self.offset(a, j + p as isize + 1) / span;
                        let c1 = -l / span;
                        add_linear_times(out, c0, c1, &level[r], p);
                    }
                }
            }
            level = next;
        }
        level
    }
}

/// out += (c0 + c1 u) · poly, for poly of degree < `degree`.
fn add_linear_times<const W: usize>(out: &mut [f64; W], c0: f64, c1: f64, poly: &[f64; W], degree: usize) {
    for i in (0..degree).rev() {
        out[i + 1] += c1 * poly[i];
        out[i] += c0 * poly[i];
    }
}

/// The monomial coefficients a_0 … a_d in the local λ of every segment (d + 1 per
/// segment), for distinct `points`, their `chords` (one per segment) and `nodes`.
///
/// The caller has validated the input: distinct consecutive points, finite values,
/// enough waypoints for the degree (see `PathError::TooFewWaypoints`).
///
/// # Errors
///
/// [`PathError::SplineSolve`] if the Gram matrix is not numerically positive definite.
pub(crate) fn taylor_coefficients<const P: usize>(
    points: &[Vector<P>],
    chords: &[f64],
    nodes: Nodes<P>,
    degree: usize,
) -> Result<Vec<Vector<P>>, PathError> {
    // The work arrays are sized for the degree at hand (m + 1 entries), not for the
    // largest supported one: zeroing and copying 8×8 tables per segment cost more than
    // the arithmetic for the usual quintic.
    match (degree - 1) / 2 {
        0 => taylor_coefficients_w::<P, 1>(points, chords, nodes, degree),
        1 => taylor_coefficients_w::<P, 2>(points, chords, nodes, degree),
        2 => taylor_coefficients_w::<P, 3>(points, chords, nodes, degree),
        3 => taylor_coefficients_w::<P, 4>(points, chords, nodes, degree),
        4 => taylor_coefficients_w::<P, 5>(points, chords, nodes, degree),
        5 => taylor_coefficients_w::<P, 6>(points, chords, nodes, degree),
        6 => taylor_coefficients_w::<P, 7>(points, chords, nodes, degree),
        _ => taylor_coefficients_w::<P, WIDTH>(points, chords, nodes, degree),
    }
}

fn taylor_coefficients_w<const P: usize, const W: usize>(
    points: &[Vector<P>],
    chords: &[f64],
    nodes: Nodes<P>,
    degree: usize,
) -> Result<Vec<Vector<P>>, PathError> {
    let m = (degree - 1) / 2;
    let sequence = Sequence {
        points,
        chords,
        nodes,
    };
    // Each segment's B-spline pieces, computed once for the Gram matrix and for τ.
    let pieces = all_pieces::<P, W>(&sequence, m);
    let alpha = solve_gram(&sequence, m, &pieces)?;
    let segments = chords.len();
    let mut out = vec![Vector::<P>::zeros(); segments * (degree + 1)];
    // High orders: σ_s^(m+1) = τ on the segment, so a_(i+m+1) = τ_i · i!/(i+m+1)! for
    // τ_s(λ) = Σ τ_i λ^i.
    for (s, coefficients) in out.chunks_mut(degree + 1).enumerate() {
        let a = sequence.segment_gap(s);
        let l = chords[s];
        let mut tau = [Vector::<P>::zeros(); W];
        for (r, piece) in segment_pieces(&pieces, s, m).enumerate() {
            let Some(u) = sequence.basis_index(a - m as isize + r as isize, m) else {
                continue;
            };
            for (t, c) in tau.iter_mut().zip(piece) {
                *t += alpha[u] * *c;
            }
        }
        let mut scale = 1.0;
        for (i, t) in tau.iter().enumerate().take(m + 1) {
            // u^i = λ^i / l^i, then integrate m + 1 times.
            let integration: f64 = ((i + 1)..=(i + m + 1)).map(|x| x as f64).product();
            coefficients[i + m + 1] = *t / (scale * integration);
            scale *= l;
        }
    }
    // Low orders, knot by knot.
    for s in 0..segments {
        let low = knot_jet::<P, W>(&sequence, &out, s, m);
        let coefficients = &mut out[s * (degree + 1)..(s + 1) * (degree + 1)];
        coefficients[0] = points[s];
        coefficients[1..=m].copy_from_slice(&low[1..=m]);
    }
    Ok(out)
}

/// Assembles and solves the Gram system; α_j for every B-spline (P coordinates each).
///
/// Open splines (natural or clamped ends): the B-splines on gap a are a − m … a, so the
/// matrix is banded with half-bandwidth m; it is assembled straight into band storage
/// and factored by banded Cholesky (O(n m²), no index structures). Closed splines wrap
/// the band into the corners and go through the sparse Cholesky of `nalgebra_sparse`.
fn solve_gram<const P: usize>(
    sequence: &Sequence<'_, P>,
    m: usize,
    pieces: &[f64],
) -> Result<Vec<Vector<P>>, PathError> {
    let count = sequence.basis_count(m);
    if count == 0 {
        // Exactly m + 1 conditions: σ is the interpolating polynomial, τ = 0.
        return Ok(Vec::new());
    }
    let factorial: f64 = (1..=m).map(|x| x as f64).product();
    // B-spline u starts at node u (periodic: one per waypoint, u = 0 … W−1); its right
    // side is the difference of the m-th divided differences at nodes u + 1 and u, each
    // computed once.
    let mut rhs: Vec<Vector<P>> = if m == 0 {
        (0..count).map(|u| sequence.chord_vector(u as isize)).collect()
    } else {
        let differences: Vec<Vector<P>> = (0..=count)
            .map(|j| sequence.divided_difference(j as isize, m))
            .collect();
        differences
            .windows(2)
            .map(|w| (w[1] - w[0]) * factorial)
            .collect()
    };
    if matches!(sequence.nodes, Nodes::Periodic) {
        return solve_periodic(sequence, m, count, rhs, pieces);
    }
    let width = m + 1;
    // band[u·width + (u − v)] = A[u][v] for v ≤ u ≤ v + m.
    let mut band = vec![0.0; count * width];
    for s in 0..sequence.chords.len() {
        let a = sequence.segment_gap(s);
        let l = sequence.chords[s];
        for (r, p) in segment_pieces(pieces, s, m).enumerate() {
            let Some(u) = sequence.basis_index(a - m as isize + r as isize, m) else {
                continue;
            };
            for (q_index, q) in segment_pieces(pieces, s, m).enumerate().take(r + 1) {
                let Some(v) = sequence.basis_index(a - m as isize + q_index as isize, m) else {
                    continue;
                };
                band[u * width + (u - v)] += l * integrate_product(p, q, m);
            }
        }
    }
    banded_cholesky_solve(&mut band, width, &mut rhs)?;
    Ok(rhs)
}

/// Solves A x = b in place for symmetric positive definite banded A (lower band
/// `band[i·width + (i − j)]`, half-bandwidth width − 1), after scaling A to unit
/// diagonal (which bounds its condition number independently of the knots, see the
/// module docs). `band` is overwritten by the Cholesky factor of the scaled matrix.
fn banded_cholesky_solve<const P: usize>(
    band: &mut [f64],
    width: usize,
    rhs: &mut [Vector<P>],
) -> Result<(), PathError> {
    let n = rhs.len();
    let mut scale = vec![0.0; n];
    for (i, s) in scale.iter_mut().enumerate() {
        let d = band[i * width];
        if !(d.is_finite() && d > 0.0) {
            return Err(PathError::SplineSolve {
                reason: format!("Gram matrix has diagonal entry {d:e} at B-spline {i}"),
            });
        }
        *s = d.sqrt().recip();
    }
    for i in 0..n {
        for k in 0..width.min(i + 1) {
            band[i * width + k] *= scale[i] * scale[i - k];
        }
        rhs[i] *= scale[i];
    }
    // L Lᵀ = A, row by row: L[i][j] = (A[i][j] − Σ_k L[i][k] L[j][k]) / L[j][j].
    for i in 0..n {
        let first = i + 1 - width.min(i + 1);
        for j in first..=i {
            let mut sum = band[i * width + (i - j)];
            for k in first.max(j + 1 - width.min(j + 1))..j {
                sum -= band[i * width + (i - k)] * band[j * width + (j - k)];
            }
            if j == i {
                if !(sum.is_finite() && sum > 0.0) {
                    return Err(PathError::SplineSolve {
                        reason: format!(
                            "Cholesky factorization of the B-spline Gram matrix failed: pivot {sum:e} at B-spline {i}"
                        ),
                    });
                }
                band[i * width] = sum.sqrt();
            } else {
                band[i * width + (i - j)] = sum / band[j * width];
            }
        }
    }
    // L y = b, then Lᵀ x = y.
    for i in 0..n {
        let first = i + 1 - width.min(i + 1);
        let mut y = rhs[i];
        for k in first..i {
            y -= rhs[k] * band[i * width + (i - k)];
        }
        rhs[i] = y / band[i * width];
    }
    for i in (0..n).rev() {
        let mut x = rhs[i];
        for k in (i + 1)..n.min(i + width) {
            x -= rhs[k] * band[k * width + (k - i)];
        }
        rhs[i] = x / band[i * width];
    }
    for (x, s) in rhs.iter_mut().zip(&scale) {
        *x *= *s;
    }
    Ok(())
}

/// The periodic Gram system (band wrapped into the corners) by sparse Cholesky.
fn solve_periodic<const P: usize>(
    sequence: &Sequence<'_, P>,
    m: usize,
    count: usize,
    rhs: Vec<Vector<P>>,
    pieces: &[f64],
) -> Result<Vec<Vector<P>>, PathError> {
    let mut coo = CooMatrix::new(count, count);
    for s in 0..sequence.chords.len() {
        let a = sequence.segment_gap(s);
        // Merge pieces of the same unknown (a short closed path wraps a B-spline onto
        // itself).
        let mut local: [(usize, [f64; WIDTH]); WIDTH] = [(usize::MAX, [0.0; WIDTH]); WIDTH];
        let mut used = 0;
        for (r, piece) in segment_pieces(pieces, s, m).enumerate() {
            let Some(u) = sequence.basis_index(a - m as isize + r as isize, m) else {
                continue;
            };
            match local[..used].iter_mut().find(|(v, _)| *v == u) {
                Some((_, sum)) => sum.iter_mut().zip(piece).for_each(|(x, y)| *x += y),
                None => {
                    let mut full = [0.0; WIDTH];
                    full[..=m].copy_from_slice(piece);
                    local[used] = (u, full);
                    used += 1;
                }
            }
        }
        let l = sequence.chords[s];
        for (u, p) in &local[..used] {
            for (v, q) in &local[..used] {
                coo.push(*u, *v, l * integrate_product(&p[..=m], &q[..=m], m));
            }
        }
    }
    let mut matrix = DMatrix::<f64>::zeros(count, P);
    for (u, b) in rhs.iter().enumerate() {
        for p in 0..P {
            matrix[(u, p)] = b[p];
        }
    }
    let solution = solve_scaled(&coo, matrix)?;
    Ok((0..count)
        .map(|u| Vector::<P>::from_fn(|p, _| solution[(u, p)]))
        .collect())
}

/// Every segment's B-spline pieces (see [`Sequence::pieces`]), (m + 1)² numbers per
/// segment: piece r's coefficient i at `s(m+1)² + r(m+1) + i`.
fn all_pieces<const P: usize, const W: usize>(sequence: &Sequence<'_, P>, m: usize) -> Vec<f64> {
    let w = m + 1;
    let mut out = Vec::with_capacity(sequence.chords.len() * w * w);
    for s in 0..sequence.chords.len() {
        let pieces = sequence.pieces::<W>(sequence.segment_gap(s), m);
        for piece in pieces.iter().take(w) {
            out.extend_from_slice(&piece[..w]);
        }
    }
    out
}

/// Segment s's pieces (m + 1 of them, m + 1 coefficients each) from [`all_pieces`].
fn segment_pieces(pieces: &[f64], s: usize, m: usize) -> std::slice::ChunksExact<'_, f64> {
    let w = m + 1;
    pieces[s * w * w..(s + 1) * w * w].chunks_exact(w)
}

/// 1/(k + 1) for k = 0 … 2·MAX_HALF_ORDER: ∫_0^1 u^k du.
const MONOMIAL_INTEGRALS: [f64; 2 * WIDTH] = {
    let mut out = [0.0; 2 * WIDTH];
    let mut k = 0;
    while k < 2 * WIDTH {
        out[k] = 1.0 / (k + 1) as f64;
        k += 1;
    }
    out
};

/// ∫_0^1 p(u) q(u) du for polynomials of degree ≤ m: the product's coefficients
/// c_k = Σ_(i+j=k) p_i q_j against ∫u^k = 1/(k + 1) (a constant table, so no division
/// in the assembly loop).
fn integrate_product(p: &[f64], q: &[f64], m: usize) -> f64 {
    let mut sum = 0.0;
    for k in 0..=2 * m {
        let mut c = 0.0;
        for i in k.saturating_sub(m)..=k.min(m) {
            c += p[i] * q[k - i];
        }
        sum += c * MONOMIAL_INTEGRALS[k];
    }
    sum
}

/// Solves A x = b by sparse Cholesky after scaling A to unit diagonal.
fn solve_scaled(coo: &CooMatrix<f64>, mut rhs: DMatrix<f64>) -> Result<DMatrix<f64>, PathError> {
    let mut matrix = CscMatrix::from(coo);
    let mut diagonal = vec![0.0; matrix.nrows()];
    for (i, j, v) in matrix.triplet_iter() {
        if i == j {
            diagonal[i] = *v;
        }
    }
    if let Some(i) = diagonal.iter().position(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(PathError::SplineSolve {
            reason: format!("Gram matrix has diagonal entry {:e} at B-spline {i}", diagonal[i]),
        });
    }
    let scale: Vec<f64> = diagonal.iter().map(|d| d.sqrt().recip()).collect();
    for (i, j, v) in matrix.triplet_iter_mut() {
        *v *= scale[i] * scale[j];
    }
    for (i, mut row) in rhs.row_iter_mut().enumerate() {
        row *= scale[i];
    }
    let cholesky = CscCholesky::factor(&matrix).map_err(|e| PathError::SplineSolve {
        reason: format!("Cholesky factorization of the B-spline Gram matrix failed: {e}"),
    })?;
    let mut solution = cholesky.solve(&rhs);
    for (i, mut row) in solution.row_iter_mut().enumerate() {
        row *= scale[i];
    }
    Ok(solution)
}

/// σ^(j)(x_k)/j! for j = 0 … m at the knot starting segment `k`, by Newton interpolation
/// of y − g_k over m + 1 consecutive nodes around x_k (see [`window_start`]).
///
/// `high` holds every segment's coefficients of order m + 1 … 2m + 1 (already set).
fn knot_jet<const P: usize, const W: usize>(
    sequence: &Sequence<'_, P>,
    high: &[Vector<P>],
    k: usize,
    m: usize,
) -> [Vector<P>; W] {
    let width = 2 * m + 2;
    let own = sequence.first_node(k);
    let first = window_start(sequence, own, m);
    let knot_k = sequence.knot(own);
    let knot_lo = sequence.knot(first);
    let knot_hi = sequence.knot(first + m as isize);
    // Jets of g_k (orders 0 … m) at knots knot_lo … knot_hi, starting from zero at k.
    // The window's m + 1 nodes span at most m + 1 distinct knots.
    let mut jets = [[Vector::<P>::zeros(); W]; W];
    let slot = |knot: isize| (knot - knot_lo) as usize;
    let w = sequence.waypoint_count() as isize;
    let segment = |knot: isize| {
        (
            knot.rem_euclid(w) as usize,
            sequence.chords[knot.rem_euclid(w) as usize],
        )
    };
    for knot in knot_k..knot_hi {
        let (s, l) = segment(knot);
        let c = &high[s * width + m + 1..(s + 1) * width];
        jets[slot(knot + 1)] = shift_forward(&jets[slot(knot)], c, l, m);
    }
    for knot in (knot_lo..knot_k).rev() {
        let (s, l) = segment(knot);
        let c = &high[s * width + m + 1..(s + 1) * width];
        jets[slot(knot)] = shift_backward(&jets[slot(knot + 1)], c, l, m);
    }
    // Newton divided differences of r = y − g_k over the window's nodes.
    let mut table = [Vector::<P>::zeros(); W];
    let k_point = sequence.points[knot_k.rem_euclid(w) as usize];
    let first_point = sequence.points[knot_lo.rem_euclid(w) as usize];
    let newton0 = first_point - k_point - jets[slot(knot_lo)][0];
    for (q, entry) in table.iter_mut().take(m).enumerate() {
        let i = first + q as isize;
        let (a, b) = (sequence.knot(i), sequence.knot(i + 1));
        *entry = if a == b {
            // Doubled end node: r' = σ' − g'.
            sequence.first_difference(i) - jets[slot(a)][1]
        } else {
            (sequence.chord_vector(i) - (jets[slot(b)][0] - jets[slot(a)][0])) / sequence.gap(i)
        };
    }
    let mut newton = [Vector::<P>::zeros(); W];
    newton[0] = newton0;
    if m >= 1 {
        newton[1] = table[0];
    }
    for (level, coefficient) in newton.iter_mut().enumerate().take(m + 1).skip(2) {
        for q in 0..=m - level {
            let start = first + q as isize;
            let span = sequence.offset(start, start + level as isize);
            table[q] = (table[q + 1] - table[q]) / span;
        }
        *coefficient = table[0];
    }
    // Expand Σ c_j Π_(i<j) (λ − e_i) about x_k, e_i = t_(first+i) − x_k.
    let mut poly = [Vector::<P>::zeros(); W];
    poly[0] = newton[m];
    for j in (0..m).rev() {
        let e = sequence.offset(own, first + j as isize);
        for i in (1..=m - j).rev() {
            poly[i] = poly[i - 1] - poly[i] * e;
        }
        poly[0] = newton[j] - poly[0] * e;
    }
    poly
}

/// The first of the m + 1 consecutive nodes used to recover the jet at node `own`.
///
/// Any window gives the same polynomial in exact arithmetic. Windows that contain x_k and
/// x_(k+1) make σ_k(l_k) = w_(k+1) an interpolation rather than an extrapolation; among
/// them the shortest keeps g_k (which grows like the window's length to the power m + 1)
/// small, so that a long chord next to short ones does not spoil the short ones' knots.
/// Ties (even chords) go to the most centred window.
fn window_start<const P: usize>(sequence: &Sequence<'_, P>, own: isize, m: usize) -> isize {
    let m = m as isize;
    // The window must reach the node after `own`'s knot (own + 1; for a doubled start node
    // of a clamped spline, own + 2).
    let next = match sequence.nodes {
        Nodes::Clamped { .. } if own == 0 => 2,
        _ => own + 1,
    };
    let (lowest, highest) = match sequence.len() {
        Some(n) => ((next - m).max(0), own.min(n - 1 - m)),
        None => (next - m, own),
    };
    if lowest > highest {
        // Too few nodes to reach x_(k+1) (m + 1 nodes all at the first knots): any window.
        return own.min(sequence.len().map_or(own, |n| n - 1 - m));
    }
    let mut best = highest;
    let mut best_span = f64::INFINITY;
    for start in lowest..=highest {
        let span = sequence.offset(start, start + m);
        let centred = (2 * (own - start) - m).abs() < (2 * (own - best) - m).abs();
        if span < best_span * (1.0 - 1e-9) || (span <= best_span * (1.0 + 1e-9) && centred) {
            best = start;
            best_span = span;
        }
    }
    best
}

/// The jet (orders 0 … m, as derivatives) of g at λ = l from its jet at 0, where
/// g(λ) = Σ_(i≤m) J_i λ^i/i! + Σ_p c_p λ^(m+1+p) on the segment.
fn shift_forward<const P: usize, const W: usize>(
    jet: &[Vector<P>; W],
    high: &[Vector<P>],
    l: f64,
    m: usize,
) -> [Vector<P>; W] {
    let mut out = high_part_jet(high, l, m);
    for (i, o) in out.iter_mut().enumerate().take(m + 1) {
        let mut power = 1.0;
        for (q, j) in jet.iter().enumerate().take(m + 1).skip(i) {
            *o += *j * power;
            power *= l / (q - i + 1) as f64;
        }
    }
    out
}

/// The jet of g at λ = 0 from its jet at λ = l (the inverse of [`shift_forward`]).
fn shift_backward<const P: usize, const W: usize>(
    jet: &[Vector<P>; W],
    high: &[Vector<P>],
    l: f64,
    m: usize,
) -> [Vector<P>; W] {
    let high_jet = high_part_jet::<P, W>(high, l, m);
    let mut low = [Vector::<P>::zeros(); W];
    for i in 0..=m {
        low[i] = jet[i] - high_jet[i];
    }
    let mut out = [Vector::<P>::zeros(); W];
    for (i, o) in out.iter_mut().enumerate().take(m + 1) {
        let mut power = 1.0;
        for (q, v) in low.iter().enumerate().take(m + 1).skip(i) {
            *o += *v * power;
            power *= -l / (q - i + 1) as f64;
        }
    }
    out
}

/// Derivatives 0 … m at λ = l of Σ_p c_p λ^(m+1+p).
fn high_part_jet<const P: usize, const W: usize>(high: &[Vector<P>], l: f64, m: usize) -> [Vector<P>; W] {
    let mut out = [Vector::<P>::zeros(); W];
    for (i, o) in out.iter_mut().enumerate().take(m + 1) {
        // l^(m+1−i), then one more factor l per higher term.
        let mut power: f64 = (0..m + 1 - i).map(|_| l).product();
        for (p, c) in high.iter().enumerate() {
            let exponent = m + 1 + p;
            let falling: f64 = ((exponent - i + 1)..=exponent).map(|x| x as f64).product();
            *o += *c * (falling * power);
            power *= l;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sequence<'a>(points: &'a [Vector<1>], chords: &'a [f64], nodes: Nodes<1>) -> Sequence<'a, 1> {
        Sequence {
            points,
            chords,
            nodes,
        }
    }

    #[test]
    fn b_spline_pieces_form_a_partition_of_unity() {
        let points: Vec<Vector<1>> = [0.0, 1.0, 1.5, 4.0, 4.1, 6.0, 9.0]
            .iter()
            .map(|x| Vector::<1>::new(*x))
            .collect();
        let chords: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let closed_chords: Vec<f64> = chords.iter().copied().chain([9.0]).collect();
        for m in 0..=MAX_HALF_ORDER {
            for (nodes, chords) in [(Nodes::Periodic, &closed_chords), (Nodes::Natural, &chords)] {
                let seq = sequence(&points, chords, nodes);
                // Interior gaps of an open sequence (all gaps of a periodic one) are covered
                // by m + 1 B-splines that sum to one.
                let gaps: Vec<isize> = match nodes {
                    Nodes::Periodic => (0..7).collect(),
                    _ => (m as isize..(6 - m as isize)).collect(),
                };
                for a in gaps {
                    let pieces = seq.pieces::<WIDTH>(a, m);
                    for u in [0.0, 0.3, 1.0] {
                        let sum: f64 = pieces
                            .iter()
                            .take(m + 1)
                            .map(|p| p.iter().rev().fold(0.0, |acc, c| acc * u + c))
                            .sum();
                        assert!((sum - 1.0).abs() < 1e-12, "m = {m}, gap {a}, u = {u}: {sum}");
                    }
                }
            }
        }
    }

    #[test]
    fn jet_shifts_are_inverse() {
        let jet: [Vector<2>; WIDTH] = std::array::from_fn(|i| Vector::<2>::new(i as f64 + 1.0, -(i as f64)));
        let high = [
            Vector::<2>::new(0.3, 0.1),
            Vector::<2>::new(-0.2, 0.5),
            Vector::<2>::new(0.7, 0.0),
        ];
        let forward = shift_forward(&jet, &high, 0.7, 2);
        let back = shift_backward(&forward, &high, 0.7, 2);
        for i in 0..=2 {
            assert!((back[i] - jet[i]).norm() < 1e-13, "order {i}");
        }
    }
}
