//! The rotation group SO(3): the exponential and logarithm, the right Jacobian J_r and
//! its inverse, and their directional derivatives — what an orientation along a path
//! ([`super::orientation`]) and a controller of the orientation error need. All are pure
//! functions of stack values: nothing allocates.
//!
//! Conventions: φ ∈ R³ is a rotation vector (axis times angle θ = ‖φ‖), φ^ = [`hat`]`(φ)`
//! its skew matrix, R = exp(φ^). Angular velocities are *body* velocities,
//! ω = (Rᵀ Ṙ)^∨ ([`vee`]); the spatial one is R ω. The right Jacobian is the one with
//!
//! ```text
//! exp(φ + δ) = exp(φ) exp(J_r(φ) δ + O(‖δ‖²)),   so   R(t) = exp(φ(t))  ⇒  ω = J_r(φ) φ̇,
//! ```
//!
//! and J_l(φ) = J_r(−φ) = exp(φ) J_r(φ) is the left one (spatial velocity R ω = J_l φ̇).
//!
//! # The orientation error a controller reads
//!
//! For a desired R_p(λ) (body velocity ω_p, acceleration α_p) and an actual R (ω, α),
//! the error e = log(R_pᵀ R) has, with R_e = R_pᵀ R = exp(e),
//!
//! ```text
//! ω_e = ω − R_eᵀ ω_p                                  (body velocity of R_e)
//! ė   = J_r⁻¹(e) ω_e
//! ω̇_e = α − R_eᵀ α_p + ω_e × (R_eᵀ ω_p)
//! ë   = J_r⁻¹(e) ω̇_e + (d/dt J_r⁻¹)(e, ė) ω_e
//! ```
//!
//! (`tests/orientation.rs` checks these against finite differences.)
//!
//! # Accuracy
//!
//! The coefficient functions of θ below (sin θ/θ, (1 − cos θ)/θ², (θ − sin θ)/θ³, …)
//! cancel catastrophically near θ = 0, worse for their derivatives ((θ − sin θ)/θ³ loses
//! ~2 log₁₀(1/θ) digits, its derivative over θ ~4 log₁₀(1/θ)). Below
//! [`SERIES_ANGLE`] = 1 they are summed from their Taylor series instead, to a
//! truncation error below 10⁻¹⁸ relative. At θ = 1 the two branches agree to
//! ~2·10⁻¹⁶ relative, except d₁ of [`right_jacobian_inverse_derivative`] whose closed
//! form cancels three digits there (6·10⁻¹⁴ relative, 2·10⁻¹⁶ in the matrix; tested).

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

/// The angle θ below which the coefficient functions are summed from their Taylor
/// series (see the module docs).
pub const SERIES_ANGLE: f64 = 1.0;

/// The skew matrix φ^ with φ^ v = φ × v:
///
/// ```text
///        ⎡  0   −φ_z   φ_y ⎤
/// φ^ =   ⎢ φ_z    0   −φ_x ⎥
///        ⎣−φ_y   φ_x    0  ⎦
/// ```
#[must_use]
pub fn hat(phi: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        0.0, -phi.z, phi.y, //
        phi.z, 0.0, -phi.x, //
        -phi.y, phi.x, 0.0,
    )
}

/// The inverse of [`hat`], read from the skew-symmetric part of `m`:
/// m^∨ = ½ (m₃₂ − m₂₃, m₁₃ − m₃₁, m₂₁ − m₁₂). So vee(hat(φ)) = φ exactly, and
/// vee(Rᵀ Ṙ) is the body angular velocity even when Rᵀ Ṙ is skew only to rounding.
#[must_use]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// The exponential map (Rodrigues):
///
/// ```text
/// exp(φ) = I + (sin θ / θ) φ^ + ((1 − cos θ) / θ²) φ^²,   θ = ‖φ‖,
/// ```
///
/// with (1 − cos θ)/θ² computed as 2 sin²(θ/2)/θ² (no cancellation) and both
/// coefficients from their series below [`SERIES_ANGLE`]; exp(0) = I exactly. Defined
/// for every finite φ (angles above π wrap).
#[must_use]
pub fn exp(phi: &Vector3<f64>) -> Matrix3<f64> {
    let c = Coefficients::new(phi.norm());
    let p = hat(phi);
    Matrix3::identity() + p * c.sin_over + p * p * c.b
}

/// The logarithm, the inverse of [`exp`] on |φ| ≤ π: φ = θ u for R the rotation by θ
/// about the unit axis u, with θ ∈ [0, π].
///
/// Stable everywhere: R is converted to a unit quaternion (w, v) = (cos θ/2, u sin θ/2)
/// by nalgebra's branch-on-the-largest-diagonal conversion, then
/// θ = 2 atan2(‖v‖, w) after w ≥ 0 is chosen ([`log_quaternion`]). Neither step loses
/// accuracy near θ = 0 (unlike acos((tr R − 1)/2)) nor near π (unlike an axis from
/// R − Rᵀ).
///
/// At exactly θ = π both ±π u are logarithms; the one returned is the axis direction the
/// quaternion conversion yields (deterministic, but log is discontinuous there: nearby
/// rotations by π − ε and π + ε return opposite vectors). `r` is taken to be a rotation
/// matrix; one that is orthonormal only to δ gives a logarithm of a rotation within
/// O(δ) of it.
#[must_use]
pub fn log(r: &Matrix3<f64>) -> Vector3<f64> {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    log_quaternion(q.quaternion())
}

/// The unit quaternion of a rotation matrix, with w ≥ 0 (of the two, the one a file
/// would write): nalgebra's branch-on-the-largest-diagonal conversion, as [`log`].
#[must_use]
pub fn quaternion(r: &Matrix3<f64>) -> Quaternion<f64> {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r)).into_inner();
    if q.w < 0.0 { -q } else { q }
}

/// The logarithm of the rotation of a non-zero quaternion q = (w, v), of any norm and
/// either sign: with (w, v) replaced by (−w, −v) when w < 0 (the same rotation, so the
/// result has θ ≤ π),
///
/// ```text
/// log(q) = θ v / ‖v‖,   θ = 2 atan2(‖v‖, w)      (0 when v = 0),
/// ```
///
/// exact in the ratio (no normalization of q needed) and accurate for every θ: for small
/// ‖v‖, atan2(‖v‖, w)/‖v‖ → 1/w without cancellation. At w = 0 (θ = π) it returns π times
/// the direction of v as given. The zero quaternion yields NaN.
#[must_use]
pub fn log_quaternion(q: &Quaternion<f64>) -> Vector3<f64> {
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s = v.norm();
    if s == 0.0 {
        return Vector3::zeros();
    }
    v * (2.0 * s.atan2(w) / s)
}

/// The right Jacobian of SO(3):
///
/// ```text
/// J_r(φ) = I − ((1 − cos θ)/θ²) φ^ + ((θ − sin θ)/θ³) φ^²,
/// ```
///
/// so that R(t) = exp(φ(t)) has body angular velocity ω = (Rᵀ Ṙ)^∨ = J_r(φ) φ̇. Defined
/// for every φ; singular where θ is a non-zero multiple of 2π.
#[must_use]
pub fn right_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
    let c = Coefficients::new(phi.norm());
    let p = hat(phi);
    Matrix3::identity() - p * c.b + p * p * c.c
}

/// The inverse right Jacobian:
///
/// ```text
/// J_r⁻¹(φ) = I + ½ φ^ + (1/θ² − (1 + cos θ)/(2θ sin θ)) φ^²,
/// ```
///
/// the coefficient of φ^² being (1 − (θ/2) cot(θ/2))/θ² = 1/12 + θ²/720 + … (Bernoulli
/// series). φ̇ = J_r⁻¹(φ) ω inverts [`right_jacobian`]. Valid for θ < 2π (its
/// coefficient has a pole at 2π); the logarithm's range θ ≤ π is well inside.
#[must_use]
pub fn right_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
    let c = Coefficients::new(phi.norm());
    let p = hat(phi);
    Matrix3::identity() + p * 0.5 + p * p * c.d
}

/// The directional derivative d/dt J_r(φ(t)) at φ with φ̇ = `phi_dot`. With
/// J_r = I − b(θ) φ^ + c(θ) φ^² and dθ/dt = φ·φ̇/θ,
///
/// ```text
/// d/dt J_r = −b φ̇^ + c (φ̇^ φ^ + φ^ φ̇^) + (φ·φ̇) (−b₁ φ^ + c₁ φ^²),
/// b₁ = b'(θ)/θ = (θ sin θ − 2(1 − cos θ))/θ⁴,
/// c₁ = c'(θ)/θ = (θ(1 − cos θ) − 3(θ − sin θ))/θ⁵,
/// ```
///
/// (b₁ → −1/12, c₁ → −1/60 at θ = 0, from their series below [`SERIES_ANGLE`]). It is
/// linear in φ̇ and makes the body angular acceleration of R = exp(φ(t)) exact:
/// ω̇ = J_r(φ) φ̈ + (d/dt J_r)(φ, φ̇) φ̇.
#[must_use]
pub fn right_jacobian_derivative(phi: &Vector3<f64>, phi_dot: &Vector3<f64>) -> Matrix3<f64> {
    let c = Coefficients::new(phi.norm());
    let p = hat(phi);
    let q = hat(phi_dot);
    let rate = phi.dot(phi_dot);
    -q * c.b + (q * p + p * q) * c.c + (p * (-c.b1) + p * p * c.c1) * rate
}

/// The directional derivative d/dt J_r⁻¹(φ(t)) at φ with φ̇ = `phi_dot`. With
/// J_r⁻¹ = I + ½ φ^ + d(θ) φ^²,
///
/// ```text
/// d/dt J_r⁻¹ = ½ φ̇^ + d (φ̇^ φ^ + φ^ φ̇^) + (φ·φ̇) d₁ φ^²,
/// d₁ = d'(θ)/θ = −2/θ⁴ + cot(θ/2)/(2θ³) + 1/(4θ² sin²(θ/2)),
/// ```
///
/// (d₁ → 1/360 at θ = 0). Equal to −J_r⁻¹ (d/dt J_r) J_r⁻¹, without the products; it
/// gives φ̈ = J_r⁻¹ ω̇ + (d/dt J_r⁻¹)(φ, φ̇) ω for φ = log R. Valid for θ < 2π.
#[must_use]
pub fn right_jacobian_inverse_derivative(phi: &Vector3<f64>, phi_dot: &Vector3<f64>) -> Matrix3<f64> {
    let c = Coefficients::new(phi.norm());
    let p = hat(phi);
    let q = hat(phi_dot);
    let rate = phi.dot(phi_dot);
    q * 0.5 + (q * p + p * q) * c.d + p * p * (c.d1 * rate)
}

/// J_r⁻¹ at one φ with what its time derivative needs, from one evaluation of the angle's
/// coefficients: the pose tube needs the matrix, then its derivative along a rate that
/// the matrix itself gives ([`right_jacobian_inverse`],
/// [`right_jacobian_inverse_derivative`] in one).
#[derive(Debug, Clone, Copy)]
pub struct RightJacobianInverse {
    phi: Vector3<f64>,
    hat: Matrix3<f64>,
    hat2: Matrix3<f64>,
    d: f64,
    d1: f64,
    /// J_r⁻¹(φ).
    pub matrix: Matrix3<f64>,
}

impl RightJacobianInverse {
    /// J_r⁻¹ at `phi`.
    #[must_use]
    pub fn new(phi: &Vector3<f64>) -> Self {
        let c = Coefficients::new(phi.norm());
        let p = hat(phi);
        let p2 = p * p;
        Self {
            phi: *phi,
            hat: p,
            hat2: p2,
            d: c.d,
            d1: c.d1,
            matrix: Matrix3::identity() + p * 0.5 + p2 * c.d,
        }
    }

    /// d/dt J_r⁻¹(φ) along φ̇ = `phi_dot`.
    #[must_use]
    pub fn derivative(&self, phi_dot: &Vector3<f64>) -> Matrix3<f64> {
        let (p, q) = (&self.hat, hat(phi_dot));
        q * 0.5 + (q * p + p * q) * self.d + self.hat2 * (self.d1 * self.phi.dot(phi_dot))
    }
}

/// R = exp(φ) with its body angular velocity and acceleration along a curve φ(t) with
/// φ̇ = `phi_dot`, φ̈ = `phi_ddot`: returns (R, ω, ω̇) with
///
/// ```text
/// ω = J_r(φ) φ̇ = φ̇ − b φ×φ̇ + c φ×(φ×φ̇),
/// ω̇ = J_r(φ) φ̈ + (d/dt J_r)(φ, φ̇) φ̇ = J_r(φ) φ̈ + c φ̇×(φ×φ̇) + (φ·φ̇)(−b₁ φ×φ̇ + c₁ φ×(φ×φ̇)),
/// ```
///
/// (the terms of [`right_jacobian_derivative`] with φ̇^ φ̇ = 0 dropped), with one
/// evaluation of the coefficients for all three.
#[must_use]
pub fn exp_derivatives(
    phi: &Vector3<f64>,
    phi_dot: &Vector3<f64>,
    phi_ddot: &Vector3<f64>,
) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    let c = Coefficients::new(phi.norm());
    let p = hat(phi);
    let rotation = Matrix3::identity() + p * c.sin_over + p * p * c.b;
    let jacobian = |v: &Vector3<f64>| {
        let pv = phi.cross(v);
        v - pv * c.b + phi.cross(&pv) * c.c
    };
    let cross = phi.cross(phi_dot);
    let acceleration = jacobian(phi_ddot)
        + phi_dot.cross(&cross) * c.c
        + (cross * (-c.b1) + phi.cross(&cross) * c.c1) * phi.dot(phi_dot);
    (rotation, jacobian(phi_dot), acceleration)
}

/// The scalar functions of θ in the maps above, computed together (one trigonometric
/// evaluation for all).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Coefficients {
    /// sin θ / θ.
    sin_over: f64,
    /// b = (1 − cos θ)/θ².
    b: f64,
    /// c = (θ − sin θ)/θ³.
    c: f64,
    /// b₁ = b'(θ)/θ.
    b1: f64,
    /// c₁ = c'(θ)/θ.
    c1: f64,
    /// d = (1 − (θ/2) cot(θ/2))/θ², J_r⁻¹'s coefficient.
    d: f64,
    /// d₁ = d'(θ)/θ.
    d1: f64,
}

/// The coefficients of d(θ) = Σ_(n≥1) D[n−1] θ^(2n−2): (−1)^(n+1) B_2n/(2n)! with the
/// Bernoulli numbers B_2n, from (θ/2) cot(θ/2) = Σ (−1)^n B_2n θ^2n/(2n)!. All positive;
/// the ratio of consecutive terms tends to θ²/(2π)², so eleven terms leave ~10⁻¹⁹ at θ = 1.
const D_SERIES: [f64; 11] = [
    1.0 / 12.0,
    1.0 / 720.0,
    1.0 / 30_240.0,
    1.0 / 1_209_600.0,
    1.0 / 47_900_160.0,
    691.0 / 1_307_674_368_000.0,
    1.0 / 74_724_249_600.0,
    3617.0 / 10_670_622_842_880_000.0,
    43_867.0 / 5_109_094_217_170_944_000.0,
    174_611.0 / 802_857_662_698_291_200_000.0,
    77_683.0 / 14_101_100_039_391_805_440_000.0,
];

impl Coefficients {
    /// The coefficients at angle θ = `theta` ≥ 0: series below [`SERIES_ANGLE`], closed
    /// forms above.
    fn new(theta: f64) -> Self {
        if theta < SERIES_ANGLE {
            Self::series(theta)
        } else {
            Self::closed(theta)
        }
    }

    /// The closed forms (accurate for θ ≥ 1; cancel near 0).
    fn closed(theta: f64) -> Self {
        let s = theta.sin();
        let (half, half_cos) = (0.5 * theta).sin_cos();
        // 1 − cos θ without its cancellation.
        let one_minus_cos = 2.0 * half * half;
        let t2 = theta * theta;
        let t3 = t2 * theta;
        let t4 = t2 * t2;
        let t5 = t4 * theta;
        // Not (1 + cos θ)/sin θ: that cancels near θ = π (relative error ε⁻² at π − ε).
        let cot_half = half_cos / half;
        Self {
            sin_over: s / theta,
            b: one_minus_cos / t2,
            c: (theta - s) / t3,
            b1: (theta * s - 2.0 * one_minus_cos) / t4,
            c1: (theta * one_minus_cos - 3.0 * (theta - s)) / t5,
            d: 1.0 / t2 - cot_half / (2.0 * theta),
            d1: -2.0 / t4 + cot_half / (2.0 * t3) + 1.0 / (4.0 * t2 * half * half),
        }
    }

    /// The Taylor series in x = θ² (accurate for θ ≤ 1, truncation < 10⁻¹⁸ relative):
    ///
    /// ```text
    /// sin θ/θ = Σ (−1)ⁿ xⁿ/(2n+1)!,   b = Σ (−1)ⁿ xⁿ/(2n+2)!,   c = Σ (−1)ⁿ xⁿ/(2n+3)!,
    /// b₁ = Σ_(n≥1) (−1)ⁿ 2n xⁿ⁻¹/(2n+2)!,   c₁ = Σ_(n≥1) (−1)ⁿ 2n xⁿ⁻¹/(2n+3)!,
    /// d = Σ_(n≥1) D_n xⁿ⁻¹,   d₁ = Σ_(n≥2) 2(n−1) D_n xⁿ⁻².
    /// ```
    fn series(theta: f64) -> Self {
        let x = theta * theta;
        Self {
            sin_over: alternating(x, 1),
            b: alternating(x, 2),
            c: alternating(x, 3),
            b1: alternating_derivative(x, 2),
            c1: alternating_derivative(x, 3),
            d: D_SERIES.iter().rev().fold(0.0, |acc, &a| acc * x + a),
            d1: D_SERIES
                .iter()
                .enumerate()
                .skip(1)
                .rev()
                .fold(0.0, |acc, (i, &a)| acc * x + 2.0 * i as f64 * a),
        }
    }
}

/// Number of series terms: at x = θ² ≤ 1 the first omitted one is below 1/25! ≈ 6·10⁻²⁶.
const TERMS: usize = 12;

/// Σ_(n≥0) (−1)ⁿ xⁿ/(2n+m)! for x ≤ 1, by Horner in x.
fn alternating(x: f64, m: u32) -> f64 {
    // Each term is the next one times −x/((2n+m+1)(2n+m+2)); nesting from the innermost
    // keeps every rounding relative to a partial sum of the size of the result. The
    // ratios are tabled at compile time: the step evaluates these series four times, and
    // their divisions were most of the cost.
    let (ratios, scale) = &ALTERNATING[m as usize];
    ratios.iter().rev().fold(0.0, |acc, r| 1.0 - acc * x * r) * scale
}

/// Σ_(n≥1) (−1)ⁿ 2n xⁿ⁻¹/(2n+m)! for x ≤ 1: the θ-derivative of [`alternating`] over θ.
fn alternating_derivative(x: f64, m: u32) -> f64 {
    // Term n+1 over term n is −x (n+1)/(n (2n+m+1)(2n+m+2)); Horner from the innermost.
    let (ratios, scale) = &ALTERNATING_DERIVATIVE[m as usize];
    -2.0 * ratios.iter().rev().fold(0.0, |acc, r| 1.0 - acc * x * r) * scale
}

/// For m = 0…3: the term ratios 1/((2n+m+1)(2n+m+2)), n < [`TERMS`], and 1/m!.
const ALTERNATING: [([f64; TERMS], f64); 4] = [
    alternating_table(0),
    alternating_table(1),
    alternating_table(2),
    alternating_table(3),
];

/// For m = 0…3: the ratios (n+1)/(n (2n+m+1)(2n+m+2)), 1 ≤ n < [`TERMS`], and 1/(m+2)!.
const ALTERNATING_DERIVATIVE: [([f64; TERMS - 1], f64); 4] = [
    derivative_table(0),
    derivative_table(1),
    derivative_table(2),
    derivative_table(3),
];

const fn alternating_table(m: u32) -> ([f64; TERMS], f64) {
    let mut ratios = [0.0; TERMS];
    let mut n = 0;
    while n < TERMS {
        let k = (2 * n as u32 + m) as f64;
        ratios[n] = 1.0 / ((k + 1.0) * (k + 2.0));
        n += 1;
    }
    (ratios, 1.0 / factorial(m))
}

const fn derivative_table(m: u32) -> ([f64; TERMS - 1], f64) {
    let mut ratios = [0.0; TERMS - 1];
    let mut n = 1;
    while n < TERMS {
        let k = (2 * n as u32 + m) as f64;
        ratios[n - 1] = (n as f64 + 1.0) / (n as f64 * (k + 1.0) * (k + 2.0));
        n += 1;
    }
    (ratios, 1.0 / factorial(m + 2))
}

/// m! as f64 (exact for the small m used).
const fn factorial(m: u32) -> f64 {
    let (mut product, mut i) = (1.0, 2);
    while i <= m {
        product *= i as f64;
        i += 1;
    }
    product
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// Largest absolute entry.
    fn max_abs<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> f64 {
        m.iter().fold(0.0, |a, x| a.max(x.abs()))
    }

    fn unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
        loop {
            let v = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
            if v.norm() > 0.1 {
                return v.normalize();
            }
        }
    }

    /// Angles at which every branch and every hard spot is exercised: 0, tiny, both sides
    /// of the series switch, and up to a hair below π.
    const ANGLES: [f64; 16] = [
        0.0,
        1e-300,
        1e-12,
        1e-8,
        1e-4,
        0.1,
        0.5,
        1.0 - 1e-12,
        1.0,
        1.0 + 1e-12,
        2.0,
        3.0,
        PI - 1e-3,
        PI - 1e-6,
        PI - 1e-9,
        PI - 1e-12,
    ];

    /// Rotation vectors: each angle of [`ANGLES`] about several random axes, and random
    /// ones with |φ| < π.
    fn rotation_vectors(seed: u64) -> Vec<Vector3<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut out = Vec::new();
        for &theta in &ANGLES {
            for _ in 0..8 {
                out.push(unit(&mut rng) * theta);
            }
        }
        for _ in 0..200 {
            out.push(unit(&mut rng) * rng.random_range(0.0..PI));
        }
        out
    }

    #[test]
    fn hat_is_the_cross_product_and_vee_its_inverse() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..100 {
            let a = unit(&mut rng) * rng.random_range(0.0..10.0);
            let b = unit(&mut rng);
            assert!(max_abs(&(hat(&a) * b - a.cross(&b))) <= 1e-15 * a.norm().max(1.0));
            assert_eq!(vee(&hat(&a)), a);
            assert_eq!(hat(&a).transpose(), -hat(&a));
        }
    }

    #[test]
    fn exp_is_a_rotation_and_matches_nalgebra() {
        let (mut orthonormal, mut determinant, mut worst) = (0.0_f64, 0.0_f64, 0.0_f64);
        for phi in rotation_vectors(2) {
            let r = exp(&phi);
            orthonormal = orthonormal.max(max_abs(&(r.transpose() * r - Matrix3::identity())));
            determinant = determinant.max((r.determinant() - 1.0).abs());
            // An independent construction: nalgebra's axis-angle rotation.
            worst = worst.max(max_abs(&(r - Rotation3::new(phi).into_inner())));
        }
        eprintln!("exp: |RᵀR − I| {orthonormal:e}, |det − 1| {determinant:e}, vs Rotation3::new {worst:e}");
        assert!(
            orthonormal <= 4e-15 && determinant <= 4e-15,
            "{orthonormal:e} {determinant:e}"
        );
        assert!(worst <= 4e-15, "exp vs Rotation3::new: {worst:e}");
        assert_eq!(exp(&Vector3::zeros()), Matrix3::identity());
    }

    #[test]
    fn log_inverts_exp_below_pi() {
        let mut worst = 0.0_f64;
        for phi in rotation_vectors(3) {
            let back = log(&exp(&phi));
            worst = worst.max((back - phi).norm());
            assert!((back - phi).norm() <= 1e-14, "log(exp({phi})) = {back}");
        }
        assert_eq!(log(&Matrix3::identity()), Vector3::zeros());
        // The relative accuracy of tiny angles is kept (acos((tr − 1)/2) would give 0).
        let tiny = Vector3::new(3e-9, -4e-9, 1e-9);
        assert!((log(&exp(&tiny)) - tiny).norm() <= 1e-15 * tiny.norm());
        eprintln!("worst |log(exp φ) − φ| = {worst:e}");
    }

    #[test]
    fn exp_inverts_log_on_random_rotations() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for i in 0..2000 {
            // Uniform rotations, and rotations near the identity and near a half turn.
            let q = match i % 3 {
                0 => UnitQuaternion::from_quaternion(nalgebra::Quaternion::from_vector(
                    nalgebra::Vector4::from_fn(|_, _| rng.random_range(-1.0..1.0)),
                )),
                1 => UnitQuaternion::from_scaled_axis(unit(&mut rng) * rng.random_range(0.0..1e-6)),
                _ => UnitQuaternion::from_scaled_axis(unit(&mut rng) * (PI - rng.random_range(0.0..1e-6))),
            };
            let r = q.to_rotation_matrix().into_inner();
            let phi = log(&r);
            assert!(phi.norm() <= PI, "|log R| = {} > π", phi.norm());
            assert!(max_abs(&(exp(&phi) - r)) <= 1e-14, "exp(log R) ≠ R for {r}");
            // The quaternion route agrees with the matrix route (either sign of q).
            let from_q = log_quaternion(q.quaternion());
            let from_minus_q = log_quaternion(&-q.into_inner());
            assert!(
                (from_q - phi).norm() <= 1e-13 || phi.norm() > PI - 1e-6,
                "{from_q} vs {phi}"
            );
            assert_eq!(from_q, from_minus_q);
        }
    }

    #[test]
    fn log_at_exactly_pi_is_a_half_turn() {
        for r in [
            Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
            Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0)),
            Matrix3::from_diagonal(&Vector3::new(-1.0, -1.0, 1.0)),
            exp(&(Vector3::new(1.0, 2.0, -2.0) * (PI / 3.0))),
        ] {
            let phi = log(&r);
            assert!((phi.norm() - PI).abs() <= 1e-15, "{}", phi.norm());
            assert!(max_abs(&(exp(&phi) - r)) <= 1e-15, "{r}");
            // Both signs are logarithms.
            assert!(max_abs(&(exp(&-phi) - r)) <= 1e-15, "{r}");
        }
    }

    /// The body angular velocity of t ↦ exp(φ + t φ̇) at t = 0 by a central difference of
    /// R (step h): (Rᵀ (R(h) − R(−h))/(2h))^∨.
    fn body_velocity_fd(phi: &Vector3<f64>, phi_dot: &Vector3<f64>, h: f64) -> Vector3<f64> {
        let dr = (exp(&(phi + phi_dot * h)) - exp(&(phi - phi_dot * h))) / (2.0 * h);
        vee(&(exp(phi).transpose() * dr))
    }

    #[test]
    fn right_jacobian_maps_the_rate_of_phi_to_the_body_velocity() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut worst = 0.0_f64;
        for phi in rotation_vectors(6) {
            let phi_dot = unit(&mut rng);
            let omega = right_jacobian(&phi) * phi_dot;
            let fd = body_velocity_fd(&phi, &phi_dot, 1e-5);
            worst = worst.max((omega - fd).norm());
        }
        eprintln!("worst |J_r φ̇ − FD| = {worst:e} (h = 1e-5)");
        assert!(worst <= 1e-9, "{worst:e}");
    }

    #[test]
    fn right_jacobian_times_its_inverse_is_the_identity() {
        let mut worst = 0.0_f64;
        for phi in rotation_vectors(7) {
            let j = right_jacobian(&phi);
            let ji = right_jacobian_inverse(&phi);
            worst = worst.max(max_abs(&(j * ji - Matrix3::identity())));
            worst = worst.max(max_abs(&(ji * j - Matrix3::identity())));
        }
        eprintln!("worst |J_r J_r⁻¹ − I| = {worst:e}");
        assert!(worst <= 1e-14, "{worst:e}");
    }

    #[test]
    fn jacobian_derivatives_match_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let h = 1e-5;
        let (mut worst, mut worst_inverse, mut worst_identity) = (0.0_f64, 0.0_f64, 0.0_f64);
        for phi in rotation_vectors(9) {
            let v = unit(&mut rng);
            let fd = (right_jacobian(&(phi + v * h)) - right_jacobian(&(phi - v * h))) / (2.0 * h);
            let dj = right_jacobian_derivative(&phi, &v);
            worst = worst.max(max_abs(&(dj - fd)));
            let fd_inverse =
                (right_jacobian_inverse(&(phi + v * h)) - right_jacobian_inverse(&(phi - v * h))) / (2.0 * h);
            let dji = right_jacobian_inverse_derivative(&phi, &v);
            worst_inverse = worst_inverse.max(max_abs(&(dji - fd_inverse)));
            let ji = right_jacobian_inverse(&phi);
            worst_identity = worst_identity.max(max_abs(&(dji + ji * dj * ji)));
        }
        eprintln!(
            "worst dJ_r − FD {worst:e}, dJ_r⁻¹ − FD {worst_inverse:e} (h = 1e-5), \
             dJ_r⁻¹ + J_r⁻¹ dJ_r J_r⁻¹ {worst_identity:e}"
        );
        assert!(worst <= 1e-9, "{worst:e}");
        assert!(worst_inverse <= 1e-9, "{worst_inverse:e}");
        assert!(worst_identity <= 1e-13, "{worst_identity:e}");
    }

    #[test]
    fn angular_acceleration_from_the_jacobian_derivative_is_exact() {
        // φ(t) = φ0 + t v + t² a / 2: ω̇ = J_r φ̈ + (dJ_r)(φ, φ̇) φ̇ against a central
        // difference of ω(t) = J_r(φ(t)) φ̇(t), and ω against a difference of R.
        let mut rng = ChaCha8Rng::seed_from_u64(10);
        let h = 1e-5;
        let mut worst = 0.0_f64;
        for phi in rotation_vectors(11) {
            let (v, a) = (unit(&mut rng), unit(&mut rng) * 0.7);
            let at = |t: f64| (phi + v * t + a * (0.5 * t * t), v + a * t);
            let omega = |t: f64| {
                let (p, pd) = at(t);
                right_jacobian(&p) * pd
            };
            let alpha = right_jacobian(&phi) * a + right_jacobian_derivative(&phi, &v) * v;
            let fd = (omega(h) - omega(-h)) / (2.0 * h);
            worst = worst.max((alpha - fd).norm());
        }
        eprintln!("worst |ω̇ − FD| = {worst:e} (h = 1e-5)");
        assert!(worst <= 1e-9, "{worst:e}");
    }

    #[test]
    fn exp_derivatives_agree_with_the_matrix_forms() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for phi in rotation_vectors(13) {
            let (v, a) = (unit(&mut rng), unit(&mut rng));
            let (r, omega, alpha) = exp_derivatives(&phi, &v, &a);
            assert!(max_abs(&(r - exp(&phi))) <= 1e-16);
            assert!((omega - right_jacobian(&phi) * v).norm() <= 1e-14);
            let expected = right_jacobian(&phi) * a + right_jacobian_derivative(&phi, &v) * v;
            assert!((alpha - expected).norm() <= 1e-14, "{alpha} vs {expected}");
        }
    }

    #[test]
    fn the_inverse_jacobian_in_one_agrees_with_its_two_functions() {
        let mut rng = ChaCha8Rng::seed_from_u64(14);
        for phi in rotation_vectors(15) {
            let v = unit(&mut rng);
            let both = RightJacobianInverse::new(&phi);
            assert_eq!(both.matrix, right_jacobian_inverse(&phi));
            assert!(max_abs(&(both.derivative(&v) - right_jacobian_inverse_derivative(&phi, &v))) <= 1e-15);
        }
    }

    #[test]
    fn series_and_closed_forms_agree_at_the_switch() {
        let series = Coefficients::series(SERIES_ANGLE);
        let closed = Coefficients::closed(SERIES_ANGLE);
        let pairs = [
            ("sin θ/θ", series.sin_over, closed.sin_over),
            ("b", series.b, closed.b),
            ("c", series.c, closed.c),
            ("b1", series.b1, closed.b1),
            ("c1", series.c1, closed.c1),
            ("d", series.d, closed.d),
            ("d1", series.d1, closed.d1),
        ];
        // Compared by what each contributes to its matrix: the coefficient times the power
        // of θ its term carries (b θ, c θ², b₁ θ³ and c₁ θ⁴ per unit φ̇, d θ², d₁ θ⁴). The
        // closed form of d₁ cancels ~3 digits at θ = 1 (its terms are ~2/θ⁴, its value
        // 1/360), a relative 10⁻¹³ but an absolute 10⁻¹⁶ in d/dt J_r⁻¹.
        let theta = SERIES_ANGLE;
        let powers = [0, 1, 2, 3, 4, 2, 4];
        for ((name, s, c), power) in pairs.into_iter().zip(powers) {
            let relative = (s - c).abs() / c.abs();
            let contribution = (s - c).abs() * theta.powi(power);
            eprintln!(
                "{name}: series {s:e}, closed {c:e}, relative {relative:e}, in the matrix {contribution:e}"
            );
            assert!(contribution <= 1e-15, "{name}: {s} vs {c} ({contribution:e})");
            assert!(relative <= 1e-13, "{name}: {s} vs {c} ({relative:e})");
        }
        // The limits at θ = 0.
        let zero = Coefficients::series(0.0);
        let limits = [
            1.0,
            0.5,
            1.0 / 6.0,
            -1.0 / 12.0,
            -1.0 / 60.0,
            1.0 / 12.0,
            1.0 / 360.0,
        ];
        let got = [zero.sin_over, zero.b, zero.c, zero.b1, zero.c1, zero.d, zero.d1];
        for (l, g) in limits.iter().zip(got) {
            assert!((l - g).abs() <= 1e-17, "{l} vs {g}");
        }
        // Where both are accurate (θ = 1 … 1.2) the branches keep agreeing: the series
        // holds there too, a check that its terms are right beyond the first few.
        for theta in [1.05, 1.1, 1.2] {
            let (s, c) = (Coefficients::series(theta), Coefficients::closed(theta));
            let pairs = [
                (s.c, c.c, 2),
                (s.c1, c.c1, 4),
                (s.d, c.d, 2),
                (s.d1, c.d1, 4),
                (s.b1, c.b1, 3),
            ];
            for (a, b, power) in pairs {
                assert!(
                    (a - b).abs() * theta.powi(power) <= 1e-15,
                    "θ = {theta}: {a} vs {b}"
                );
            }
        }
    }
}
