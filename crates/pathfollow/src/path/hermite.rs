//! The Hermite basis of odd degree d = 2m + 1 on [0, 1] and the Gram matrix of its
//! (m + 1)-th derivatives: the building blocks of the spline fit of [`super::spline`]
//! (§4.1, §4.3.2).
//!
//! A polynomial of degree 2m + 1 on [0, 1] is fixed by its value and its derivatives
//! 1 … m at both ends. Writing
//!
//! ```text
//! p(t) = Σ_{e ∈ {0,1}} Σ_{j=0..m} p^(j)(e) · H_(e,j)(t)
//! ```
//!
//! with H_(e,j)^(i)(e') = δ_(e e') δ_(i j) for i ≤ m, the spline's energy
//! ∫_0^1 (p^(m+1))² dt is the quadratic form cᵀ G c of the end data c, with
//! G_(ab) = ∫_0^1 H_a^(m+1) H_b^(m+1) dt.
//!
//! Everything here is computed in exact integer arithmetic (i128) and rounded once, so
//! the basis and G are correct to the last bit for every supported degree; computing G in
//! floating point from the monomial coefficients loses up to ten digits at degree 15 to
//! cancellation.

/// The highest degree this module supports.
///
/// Two reasons for the bound: the exact i128 computation of G must not overflow (it has
/// headroom up to degree 15), and the monomial form the spline stores loses about
/// log10 of the Hermite coefficients' size (≈ 5 digits at degree 15) when evaluated. The
/// frame of §4.2.1 needs σ up to C^(P+1) with P ≤ 6, i.e. degree 9 at most.
pub const MAX_DEGREE: usize = 15;

/// The 2m + 2 Hermite basis polynomials of degree d = 2m + 1 on [0, 1] and their energy
/// Gram matrix.
///
/// Basis functions are numbered a = e·(m + 1) + j for the end e ∈ {0, 1} and the
/// derivative order j ∈ 0..=m.
#[derive(Debug, Clone, PartialEq)]
pub struct HermiteBasis {
    m: usize,
    /// Monomial coefficients: row a holds the d + 1 coefficients of H_a (t⁰ first).
    monomial: Vec<f64>,
    /// G_(ab), row-major, (2m + 2)².
    gram: Vec<f64>,
}

impl HermiteBasis {
    /// The basis of odd degree `degree`, or `None` if `degree` is even or above
    /// [`MAX_DEGREE`].
    #[must_use]
    pub fn new(degree: usize) -> Option<Self> {
        if degree % 2 == 0 || degree > MAX_DEGREE {
            return None;
        }
        let m = (degree - 1) / 2;
        // Integer forms P_a = j! · H_a, so that every coefficient is an integer.
        let scaled: Vec<Vec<i128>> = (0..2)
            .flat_map(|e| (0..=m).map(move |j| (e, j)))
            .map(|(e, j)| scaled_basis(m, e, j))
            .collect::<Option<_>>()?;
        let factorial = |j: usize| (1..=j).map(|i| i as f64).product::<f64>();
        let size = 2 * m + 2;
        let mut monomial = Vec::with_capacity(size * (degree + 1));
        for (a, p) in scaled.iter().enumerate() {
            let jf = factorial(a % (m + 1));
            monomial.extend((0..=degree).map(|i| p.get(i).copied().unwrap_or(0) as f64 / jf));
        }
        let derivatives: Vec<Vec<i128>> = scaled
            .iter()
            .map(|p| derivative(p, m + 1))
            .collect::<Option<_>>()?;
        // ∫_0^1 Σ c_n tⁿ dt = Σ c_n / (n + 1); with L = lcm(1..=2m+1) the sum is an integer
        // over L (the product of two (m+1)-th derivatives has degree 2m).
        let lcm = (1..=(2 * m + 1) as i128).fold(1_i128, |l, n| l / gcd(l, n) * n);
        let mut gram = vec![0.0; size * size];
        for a in 0..size {
            for b in a..size {
                let product = multiply(&derivatives[a], &derivatives[b])?;
                let mut numerator: i128 = 0;
                for (n, c) in product.iter().enumerate() {
                    let term = c.checked_mul(lcm / (n as i128 + 1))?;
                    numerator = numerator.checked_add(term)?;
                }
                let denominator = lcm as f64 * factorial(a % (m + 1)) * factorial(b % (m + 1));
                let g = numerator as f64 / denominator;
                gram[a * size + b] = g;
                gram[b * size + a] = g;
            }
        }
        Some(Self { m, monomial, gram })
    }

    /// m = (d − 1)/2: the number of derivatives each end of a segment carries.
    #[must_use]
    pub fn half_order(&self) -> usize {
        self.m
    }

    /// The degree d = 2m + 1.
    #[must_use]
    pub fn degree(&self) -> usize {
        2 * self.m + 1
    }

    /// Number of basis functions, 2m + 2.
    #[must_use]
    pub fn len(&self) -> usize {
        2 * self.m + 2
    }

    /// Always false: there is at least the linear basis (two functions).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Index of H_(e,j) in [`HermiteBasis::monomial`] and [`HermiteBasis::gram`].
    #[must_use]
    pub fn index(&self, end: usize, order: usize) -> usize {
        end * (self.m + 1) + order
    }

    /// Monomial coefficients of H_a, t⁰ first (d + 1 of them).
    #[must_use]
    pub fn monomial(&self, a: usize) -> &[f64] {
        let width = self.degree() + 1;
        &self.monomial[a * width..(a + 1) * width]
    }

    /// G_(ab) = ∫_0^1 H_a^(m+1)(t) H_b^(m+1)(t) dt.
    #[must_use]
    pub fn gram(&self, a: usize, b: usize) -> f64 {
        self.gram[a * self.len() + b]
    }
}

/// j! · H_(e,j) as integer monomial coefficients.
///
/// The closed form j! H_(0,j)(t) = t^j (1 − t)^(m+1) Σ_{k=0}^{m−j} C(m+k, k) t^k is the
/// classical two-point Hermite basis; H_(1,j)(t) = (−1)^j H_(0,j)(1 − t) by symmetry.
fn scaled_basis(m: usize, end: usize, j: usize) -> Option<Vec<i128>> {
    let mut monomial_tj = vec![0_i128; j + 1];
    monomial_tj[j] = 1;
    let one_minus_t = power(&[1, -1], m + 1)?;
    let series: Vec<i128> = (0..=m - j)
        .map(|k| binomial(m + k, k))
        .collect::<Option<_>>()?;
    let left = multiply(&multiply(&monomial_tj, &one_minus_t)?, &series)?;
    if end == 0 {
        return Some(left);
    }
    let mut right = reflect(&left)?;
    if j % 2 == 1 {
        right.iter_mut().for_each(|c| *c = -*c);
    }
    Some(right)
}

fn binomial(n: usize, k: usize) -> Option<i128> {
    let mut c: i128 = 1;
    for i in 0..k {
        // Exact at every step: C(n, i+1) = C(n, i)·(n − i)/(i + 1).
        c = c.checked_mul((n - i) as i128)? / (i as i128 + 1);
    }
    Some(c)
}

fn gcd(a: i128, b: i128) -> i128 {
    if b == 0 { a } else { gcd(b, a % b) }
}

fn multiply(a: &[i128], b: &[i128]) -> Option<Vec<i128>> {
    let mut out = vec![0_i128; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] = out[i + j].checked_add(x.checked_mul(*y)?)?;
        }
    }
    Some(out)
}

fn power(p: &[i128], n: usize) -> Option<Vec<i128>> {
    (0..n).try_fold(vec![1_i128], |acc, _| multiply(&acc, p))
}

/// p(1 − t) from p(t).
fn reflect(p: &[i128]) -> Option<Vec<i128>> {
    let mut out = vec![0_i128; p.len()];
    for (i, c) in p.iter().enumerate() {
        let expanded = power(&[1, -1], i)?;
        for (k, e) in expanded.iter().enumerate() {
            out[k] = out[k].checked_add(c.checked_mul(*e)?)?;
        }
    }
    Some(out)
}

/// The `order`-th derivative of p (empty polynomial → [0]).
fn derivative(p: &[i128], order: usize) -> Option<Vec<i128>> {
    if p.len() <= order {
        return Some(vec![0]);
    }
    (order..p.len())
        .map(|i| {
            let falling =
                ((i - order + 1)..=i).try_fold(1_i128, |f, x| f.checked_mul(x as i128))?;
            p[i].checked_mul(falling)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval_derivative(c: &[f64], order: usize, t: f64) -> f64 {
        c.iter()
            .enumerate()
            .skip(order)
            .map(|(i, a)| {
                let falling: f64 = ((i - order + 1)..=i).map(|x| x as f64).product();
                a * falling * t.powi((i - order) as i32)
            })
            .sum()
    }

    #[test]
    fn hermite_conditions_hold_for_every_supported_degree() {
        for degree in (1..=MAX_DEGREE).step_by(2) {
            let basis = HermiteBasis::new(degree).expect("supported degree");
            let m = basis.half_order();
            for e in 0..2 {
                for j in 0..=m {
                    let c = basis.monomial(basis.index(e, j));
                    for e2 in 0..2 {
                        for i in 0..=m {
                            let want = if e == e2 && i == j { 1.0 } else { 0.0 };
                            let got = eval_derivative(c, i, e2 as f64);
                            assert!(
                                (got - want).abs() < 1e-9,
                                "d={degree} H({e},{j})^({i})({e2}) = {got}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn gram_of_cubic_matches_the_closed_form() {
        // For m = 1 the second derivatives of the cubic Hermite basis give the classical
        // stiffness matrix [[12, 6, −12, 6], [6, 4, −6, 2], …] of a beam element.
        let basis = HermiteBasis::new(3).expect("cubic");
        let want = [
            [12.0, 6.0, -12.0, 6.0],
            [6.0, 4.0, -6.0, 2.0],
            [-12.0, -6.0, 12.0, -6.0],
            [6.0, 2.0, -6.0, 4.0],
        ];
        for (a, row) in want.iter().enumerate() {
            for (b, w) in row.iter().enumerate() {
                assert_eq!(basis.gram(a, b), *w, "G[{a}][{b}]");
            }
        }
    }

    #[test]
    fn even_and_too_high_degrees_are_refused() {
        assert!(HermiteBasis::new(0).is_none());
        assert!(HermiteBasis::new(4).is_none());
        assert!(HermiteBasis::new(MAX_DEGREE + 2).is_none());
    }
}
