//! The outer loops of §3.2.2 and §4.2.2: the linear control of the feedback-linearized
//! η- and ξ-subsystems, each a chain of double integrators (3.16).
//!
//! * Tangential: PI on η2 (3.17) with feed-forward of a time-varying η2_ref(t), or PD on
//!   an η1 profile η1_ref(t) (Example 3, Example 4).
//! * Transversal: PD v_ξ = Kξ, or the robust law (3.20) by Lyapunov redesign (E5).
//!
//! **Sign convention (E5).** ξ = (ξ1, ξ2) stacks the P − 1 positions and velocities;
//! A = [[0, I], [0, 0]], B = [0; I]. Gains are given as positive numbers k_p, k_d per axis
//! and K = −[diag k_p, diag k_d], so that A + BK is Hurwitz exactly when every k_p, k_d is
//! positive (each axis closes to s² + k_d s + k_p). The robust term of
//! [`TransversalLaw::Robust`] uses K1 = −ρ BᵀP/‖BᵀP‖ per axis, with P the Lyapunov matrix
//! of A + BK for Q = I (the Lyapunov-redesign direction), K0 = 0 unless given, and
//! K2 = K1/μ² for continuity at ‖ξ‖ = μ (E5).
//!
//! **Shaping the robust direction.** With Q = I the direction BᵀP = (p12, p22) has the
//! position-to-velocity ratio p12/p22 = k_d/(1 + k_p): for a conventional K (k_p ≫ k_d)
//! the robust term acts almost only on velocity. The optional fields of
//! [`TransversalLaw::Robust`] choose the direction per axis, in one of two ways (at most
//! one given):
//!
//! * `q = [q_pos, q_vel]`: P solves (A + BK)ᵀP + P(A + BK) = −diag(q_pos, q_vel), in
//!   closed form p12 = q_pos/(2k_p), p22 = (q_pos/k_p + q_vel)/(2k_d),
//!   p11 = k_p p22 + k_d p12 (so p12/p22 = q_pos k_d/(q_pos + q_vel k_p)), and
//!   K1 = −ρ BᵀP/‖BᵀP‖ as before (ρ is the magnitude, q only turns the direction);
//! * `k1 = [k1_p, k1_d]`: K1 = −ρ [k1_p, k1_d] as given (signs as for K: positive
//!   entries oppose ξ; ρ scales the row, so ρ = 1 gives K1 = −k1 exactly).
//!
//! With neither (the serde default), Q = I.

use serde::{Deserialize, Serialize};

use super::error::ControlError;

/// A speed reference η2_ref(t) with its derivative, for the feed-forward of (3.17).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "profile", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpeedProfile {
    /// η2_ref = speed (m/s).
    Constant {
        /// The speed.
        speed: f64,
    },
    /// A smooth start: η2_ref rises from 0 to `speed` over `rise_time` as (1 − cos)/2,
    /// then stays (continuous η̇2_ref, so the input stays continuous).
    SmoothStart {
        /// Final speed (m/s).
        speed: f64,
        /// Rise time (s).
        rise_time: f64,
    },
}

impl SpeedProfile {
    /// (η2_ref(t), η̇2_ref(t)).
    pub fn at(&self, t: f64) -> (f64, f64) {
        match *self {
            SpeedProfile::Constant { speed } => (speed, 0.0),
            SpeedProfile::SmoothStart { speed, rise_time } => {
                if t >= rise_time {
                    (speed, 0.0)
                } else {
                    let w = std::f64::consts::PI / rise_time;
                    let t = t.max(0.0);
                    (
                        0.5 * speed * (1.0 - (w * t).cos()),
                        0.5 * speed * w * (w * t).sin(),
                    )
                }
            }
        }
    }
}

/// A position reference η1_ref(t) (arclength along the path) with two derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "profile", rename_all = "snake_case", deny_unknown_fields)]
pub enum PositionProfile {
    /// Regulate to the point η1 = position (Example 3, Example 4).
    Hold {
        /// The arclength to hold (m).
        position: f64,
    },
    /// η1_ref = start + speed·t.
    Cruise {
        /// η1_ref(0) (m).
        start: f64,
        /// Speed (m/s).
        speed: f64,
    },
}

impl PositionProfile {
    /// (η1_ref, η2_ref, η̇2_ref) at t.
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        match *self {
            PositionProfile::Hold { position } => (position, 0.0, 0.0),
            PositionProfile::Cruise { start, speed } => (start + speed * t, speed, 0.0),
        }
    }
}

/// The tangential law for v_η.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum TangentialLaw {
    /// (3.17): v_η = η̇2_ref + k_p (η2_ref − η2) + k_i ∫(η2_ref − η2), integrated by the
    /// first-order rule at the control period, as in the thesis (§4.3.3).
    SpeedPi {
        /// Proportional gain (1/s).
        kp: f64,
        /// Integral gain (1/s²).
        ki: f64,
        /// η2_ref(t).
        reference: SpeedProfile,
    },
    /// v_η = η̈1_ref + k_p (η1_ref − η1) + k_d (η2_ref − η2); on a closed path the
    /// position error is taken modulo the length (the shorter way round).
    PositionPd {
        /// Proportional gain (1/s²).
        kp: f64,
        /// Derivative gain (1/s).
        kd: f64,
        /// η1_ref(t).
        reference: PositionProfile,
    },
}

impl TangentialLaw {
    /// The speed PI's k_i (None for the PD): k_i·∫(η2_ref − η2) is the acceleration
    /// the integral holds against a steady disturbance along the path.
    pub fn integral_gain(&self) -> Option<f64> {
        match *self {
            TangentialLaw::SpeedPi { ki, .. } => Some(ki),
            TangentialLaw::PositionPd { .. } => None,
        }
    }

    /// [`TangentialLaw::SpeedPi`] with the closed speed loop (s + a)²: k_p = 2a, k_i = a².
    pub fn speed_pi_double_pole(a: f64, reference: SpeedProfile) -> Self {
        TangentialLaw::SpeedPi {
            kp: 2.0 * a,
            ki: a * a,
            reference,
        }
    }

    /// Checks that the η loop is Hurwitz: s² + k_p s + k_i (PI, k_i ≥ 0 with k_p > 0) or
    /// s² + k_d s + k_p (PD).
    pub fn validate(&self) -> Result<(), ControlError> {
        let bad = |x: f64| !(x.is_finite() && x > 0.0);
        let (setting, reason) = match *self {
            TangentialLaw::SpeedPi { kp, ki, reference } => {
                let bad_speed = match reference {
                    SpeedProfile::Constant { speed } => (!speed.is_finite())
                        .then(|| ("tangential.reference.speed", format!("speed = {speed} is not finite"))),
                    SpeedProfile::SmoothStart { speed, rise_time } => {
                        (!speed.is_finite() || bad(rise_time)).then(|| {
                            (
                                if speed.is_finite() {
                                    "tangential.reference.rise_time"
                                } else {
                                    "tangential.reference.speed"
                                },
                                format!(
                                    "a smooth start needs a finite speed and a rise time > 0, got speed = {speed}, rise_time = {rise_time}"
                                ),
                            )
                        })
                    }
                };
                if let Some((name, reason)) = bad_speed {
                    return Err(ControlError::InvalidSetting { name, reason });
                }
                let setting = if bad(kp) {
                    "tangential.kp"
                } else if !(ki.is_finite() && ki >= 0.0) {
                    "tangential.ki"
                } else {
                    return Ok(());
                };
                (
                    setting,
                    format!(
                        "PI on η2 needs k_p > 0 and k_i ≥ 0 (s² + k_p s + k_i Hurwitz), got k_p = {kp}, k_i = {ki}"
                    ),
                )
            }
            TangentialLaw::PositionPd { kp, kd, .. } => {
                let setting = if bad(kp) {
                    "tangential.kp"
                } else if bad(kd) {
                    "tangential.kd"
                } else {
                    return Ok(());
                };
                (
                    setting,
                    format!(
                        "PD on η1 needs k_p > 0 and k_d > 0 (s² + k_d s + k_p Hurwitz), got k_p = {kp}, k_d = {kd}"
                    ),
                )
            }
        };
        Err(ControlError::NotHurwitz {
            law: "tangential",
            setting,
            reason,
        })
    }
}

/// The transversal law for v_ξ, with per-axis gains (P − 1 of each).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum TransversalLaw {
    /// v_ξ^j = −k_p^j ξ1^j − k_d^j ξ2^j (§4.2.2).
    Pd {
        /// k_p per axis (1/s²).
        kp: Vec<f64>,
        /// k_d per axis (1/s).
        kd: Vec<f64>,
    },
    /// (3.20): v_ξ = (K + K0)ξ + K1 ξ/‖ξ‖ for ‖ξ‖ ≥ μ, K2‖ξ‖ξ inside, K2 = K1/μ².
    Robust {
        /// k_p per axis of K.
        kp: Vec<f64>,
        /// k_d per axis of K.
        kd: Vec<f64>,
        /// ρ: magnitude of the robust term (m/s², the perturbation bound it dominates).
        rho: f64,
        /// μ: boundary-layer radius in ‖ξ‖ (mixed units m and m/s, as in (3.20)).
        mu: f64,
        /// Extra linear gains K0 per axis as (k0_p, k0_d), added to K (default 0).
        #[serde(default)]
        k0: Vec<[f64; 2]>,
        /// Integral gains k_i per axis (default none): v_ξ^j −= k_i^j ∫ξ1^j. Not in the
        /// thesis: it removes the slowly varying part of the perturbation that (3.20)
        /// leaves inside its boundary layer (gravity and motor-constant errors). Each axis
        /// then closes to s³ + k_d s² + k_p s + k_i, Hurwitz iff k_d k_p > k_i > 0.
        #[serde(default)]
        ki: Vec<f64>,
        /// Diagonal Lyapunov weight (q_pos, q_vel) per axis, both > 0, that turns the
        /// direction of K1 (module docs; default: Q = I).
        #[serde(default)]
        q: Vec<[f64; 2]>,
        /// Explicit K1 rows (k1_p, k1_d) per axis, K1 = −ρ [k1_p, k1_d] (default: from P;
        /// at most one of `q` and `k1`).
        #[serde(default)]
        k1: Vec<[f64; 2]>,
        /// Conditional integration (anti-windup; not in the thesis): ∫ξ1^j advances only
        /// while |ξ1^j| < `integral_window` (m), so that a large initial error does not
        /// wind the integral up during the approach. Default: always integrate.
        #[serde(default)]
        integral_window: Option<f64>,
    },
}

/// How the rows of K1 are obtained.
#[derive(Clone, Copy)]
enum Direction<'a> {
    /// −ρ BᵀP/‖BᵀP‖ with Q = diag(q_pos, q_vel) per axis (None: Q = I).
    Lyapunov(Option<&'a [[f64; 2]]>),
    /// −ρ k1 per axis.
    Explicit(&'a [[f64; 2]]),
}

/// Transversal gains, validated and with the robust term's direction precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct TransversalGains {
    /// k_p^j + k0_p^j per axis.
    kp: Vec<f64>,
    /// k_d^j + k0_d^j per axis.
    kd: Vec<f64>,
    /// Robust term: per axis the row of K1 (position, velocity), and μ; None for PD.
    robust: Option<(Vec<[f64; 2]>, f64)>,
    /// Integral gains per axis (zeros: none).
    ki: Vec<f64>,
    /// |ξ1| below which the integral advances (∞: always).
    integral_window: f64,
}

impl TransversalLaw {
    /// The same law with every root of each axis's linear part placed at −a (a > 0, 1/s):
    /// k_p = a², k_d = 2a for the PD law and for the robust law (3.20) without integral
    /// action, (s + a)²; with integral action k_p = 3a², k_d = 3a, k_i = a³, (s + a)³ — the
    /// form S3's gains (a = 20) and the Panda's (a = 60) are written in. The robust term
    /// (ρ, μ, K0, Q, K1) and the integral window are kept. A grid study's axis
    /// (`pathfollow sweep --transversal-pole`).
    pub fn with_pole(&self, a: f64) -> Self {
        let mut law = self.clone();
        match &mut law {
            TransversalLaw::Pd { kp, kd } => {
                kp.iter_mut().for_each(|k| *k = a * a);
                kd.iter_mut().for_each(|k| *k = 2.0 * a);
            }
            TransversalLaw::Robust { kp, kd, ki, .. } => {
                let integral = !ki.is_empty();
                let (p, d) = if integral {
                    (3.0 * a * a, 3.0 * a)
                } else {
                    (a * a, 2.0 * a)
                };
                kp.iter_mut().for_each(|k| *k = p);
                kd.iter_mut().for_each(|k| *k = d);
                ki.iter_mut().for_each(|k| *k = a * a * a);
            }
        }
        law
    }

    /// The robust law (3.20) with integral action and the same gains on each of `axes`
    /// transversal axes: v = −k_p ξ1 − k_d ξ2 − k_i ∫ξ1 + the robust term (ρ, μ), with
    /// the plain direction (no k0, Q or K1 shaping) and no integral window.
    pub fn robust_with_integral(axes: usize, kp: f64, kd: f64, ki: f64, rho: f64, mu: f64) -> Self {
        TransversalLaw::Robust {
            kp: vec![kp; axes],
            kd: vec![kd; axes],
            rho,
            mu,
            k0: Vec::new(),
            ki: vec![ki; axes],
            q: Vec::new(),
            k1: Vec::new(),
            integral_window: None,
        }
    }

    /// [`Self::robust_with_integral`] with the closed loop (s + a)³ on each axis:
    /// k_p = 3a², k_d = 3a, k_i = a³.
    pub fn robust_triple_pole(axes: usize, a: f64, rho: f64, mu: f64) -> Self {
        Self::robust_with_integral(axes, 1.0, 1.0, 1.0, rho, mu).with_pole(a)
    }

    /// Checks the gains for `axes` = P − 1 transversal axes and precomputes the law.
    pub fn build(&self, axes: usize) -> Result<TransversalGains, ControlError> {
        let (kp, kd) = match self {
            TransversalLaw::Pd { kp, kd } | TransversalLaw::Robust { kp, kd, .. } => (kp, kd),
        };
        for (name, v) in [("transversal.kp", kp), ("transversal.kd", kd)] {
            if v.len() != axes {
                return Err(ControlError::DimensionMismatch {
                    what: name,
                    expected: axes,
                    found: v.len(),
                });
            }
        }
        for j in 0..axes {
            hurwitz(j, kp[j], kd[j])?;
        }
        match self {
            TransversalLaw::Pd { .. } => Ok(TransversalGains {
                kp: kp.clone(),
                kd: kd.clone(),
                robust: None,
                ki: vec![0.0; axes],
                integral_window: f64::INFINITY,
            }),
            TransversalLaw::Robust {
                rho,
                mu,
                k0,
                ki,
                q,
                k1,
                integral_window,
                ..
            } => {
                let window = integral_window.unwrap_or(f64::INFINITY);
                if window.is_nan() || window <= 0.0 {
                    return Err(ControlError::InvalidSetting {
                        name: "transversal.integral_window",
                        reason: format!("the integration window must be > 0 m, got {window}"),
                    });
                }
                let direction = match (q.is_empty(), k1.is_empty()) {
                    (true, true) => Direction::Lyapunov(None),
                    (false, true) => Direction::Lyapunov(Some(q)),
                    (true, false) => Direction::Explicit(k1),
                    (false, false) => {
                        return Err(ControlError::InvalidSetting {
                            name: "transversal.q",
                            reason: "give at most one of `q` (Lyapunov weight) and `k1` (explicit K1 rows)"
                                .to_string(),
                        });
                    }
                };
                for (name, v) in [("transversal.q", q), ("transversal.k1", k1)] {
                    if !v.is_empty() && v.len() != axes {
                        return Err(ControlError::DimensionMismatch {
                            what: name,
                            expected: axes,
                            found: v.len(),
                        });
                    }
                }
                for (j, w) in q.iter().enumerate() {
                    if !(w[0].is_finite() && w[1].is_finite() && w[0] > 0.0 && w[1] > 0.0) {
                        return Err(ControlError::InvalidSetting {
                            name: "transversal.q",
                            reason: format!(
                                "axis ξ^{}: the Lyapunov weight Q = diag(q_pos, q_vel) needs finite \
                                 q_pos > 0 and q_vel > 0, got {w:?}",
                                j + 1
                            ),
                        });
                    }
                }
                for (j, r) in k1.iter().enumerate() {
                    if !(r[0].is_finite() && r[1].is_finite()) {
                        return Err(ControlError::InvalidSetting {
                            name: "transversal.k1",
                            reason: format!("axis ξ^{}: K1 row must be finite, got {r:?}", j + 1),
                        });
                    }
                }
                let mut gains = build_robust(axes, kp, kd, *rho, *mu, k0, ki, direction)?;
                gains.integral_window = window;
                Ok(gains)
            }
        }
    }
}

/// A polynomial's coefficient with its sign as an operator: "+ 60", "− 1200".
fn signed(c: f64) -> String {
    if c < 0.0 {
        format!("− {}", -c)
    } else {
        format!("+ {c}")
    }
}

/// Checks that one axis's s² + d s + p is Hurwitz (gains given positive).
fn hurwitz(j: usize, p: f64, d: f64) -> Result<(), ControlError> {
    if p.is_finite() && d.is_finite() && p > 0.0 && d > 0.0 {
        Ok(())
    } else {
        Err(ControlError::NotHurwitz {
            law: "transversal",
            setting: "transversal",
            reason: format!(
                "axis ξ^{}: A + BK has the characteristic polynomial s² {} s {}, not Hurwitz \
                 (gains are given positive: K = −[k_p, k_d])",
                j + 1,
                signed(d),
                signed(p)
            ),
        })
    }
}

/// The robust law's gains (validated K, K0, k_i, ρ, μ) with K1 from `direction`.
#[allow(clippy::too_many_arguments)]
fn build_robust(
    axes: usize,
    kp: &[f64],
    kd: &[f64],
    rho: f64,
    mu: f64,
    k0: &[[f64; 2]],
    ki: &[f64],
    direction: Direction<'_>,
) -> Result<TransversalGains, ControlError> {
    if !(rho.is_finite() && rho >= 0.0) {
        return Err(ControlError::InvalidSetting {
            name: "transversal.rho",
            reason: format!("must be ≥ 0, got {rho}"),
        });
    }
    if !(mu.is_finite() && mu > 0.0) {
        return Err(ControlError::InvalidSetting {
            name: "transversal.mu",
            reason: format!("must be > 0, got {mu}"),
        });
    }
    if !k0.is_empty() && k0.len() != axes {
        return Err(ControlError::DimensionMismatch {
            what: "transversal.k0",
            expected: axes,
            found: k0.len(),
        });
    }
    let (mut p_all, mut d_all) = (kp.to_vec(), kd.to_vec());
    for (j, g) in k0.iter().enumerate() {
        p_all[j] += g[0];
        d_all[j] += g[1];
        hurwitz(j, p_all[j], d_all[j])?;
    }
    let ki = if ki.is_empty() {
        vec![0.0; axes]
    } else {
        ki.to_vec()
    };
    if ki.len() != axes {
        return Err(ControlError::DimensionMismatch {
            what: "transversal.ki",
            expected: axes,
            found: ki.len(),
        });
    }
    for (j, &i) in ki.iter().enumerate() {
        if !(i.is_finite() && i >= 0.0 && (i == 0.0 || d_all[j] * p_all[j] > i)) {
            return Err(ControlError::NotHurwitz {
                law: "transversal",
                setting: "transversal",
                reason: format!(
                    "axis ξ^{}: s³ + {} s² + {} s + {i} is not Hurwitz (needs k_d k_p > k_i ≥ 0)",
                    j + 1,
                    d_all[j],
                    p_all[j]
                ),
            });
        }
    }
    let k1 = (0..axes)
        .map(|j| match direction {
            Direction::Lyapunov(None) => robust_direction(kp[j], kd[j], [1.0, 1.0], rho),
            Direction::Lyapunov(Some(q)) => robust_direction(kp[j], kd[j], q[j], rho),
            Direction::Explicit(k1) => [-rho * k1[j][0], -rho * k1[j][1]],
        })
        .collect();
    Ok(TransversalGains {
        kp: p_all,
        kd: d_all,
        robust: Some((k1, mu)),
        ki,
        integral_window: f64::INFINITY,
    })
}

/// P solving (A+BK)ᵀP + P(A+BK) = −diag(q_pos, q_vel) for one axis with
/// A + BK = [[0, 1], [−k_p, −k_d]], as [[p11, p12], [p12, p22]]:
/// p12 = q_pos/(2k_p), p22 = (q_pos/k_p + q_vel)/(2k_d), p11 = k_p p22 + k_d p12.
fn lyapunov(kp: f64, kd: f64, q: [f64; 2]) -> [[f64; 2]; 2] {
    let p12 = 0.5 * q[0] / kp;
    let p22 = (q[0] / kp + q[1]) / (2.0 * kd);
    let p11 = kp * p22 + kd * p12;
    [[p11, p12], [p12, p22]]
}

/// −ρ BᵀP/‖BᵀP‖ for one axis, P = [`lyapunov`]`(k_p, k_d, q)` (Q = I: q = (1, 1), where
/// p12 = 1/(2k_p), p22 = (1/k_p + 1)/(2k_d)).
fn robust_direction(kp: f64, kd: f64, q: [f64; 2], rho: f64) -> [f64; 2] {
    let [_, [p12, p22]] = lyapunov(kp, kd, q);
    let n = (p12 * p12 + p22 * p22).sqrt();
    [-rho * p12 / n, -rho * p22 / n]
}

impl TransversalGains {
    /// Number of axes P − 1.
    pub fn axes(&self) -> usize {
        self.kp.len()
    }

    /// k_i of axis j (0 without integral action): ki·∫ξ1 is the acceleration the
    /// integral holds against a steady disturbance.
    pub fn integral_gain(&self, j: usize) -> f64 {
        self.ki.get(j).copied().unwrap_or(0.0)
    }

    /// Whether the integral of ξ1 advances at this ξ1 (conditional integration).
    pub fn integrates(&self, xi1: f64) -> bool {
        xi1.abs() < self.integral_window
    }

    /// Whether the law has integral action.
    pub fn has_integral(&self) -> bool {
        self.ki.iter().any(|k| *k != 0.0)
    }

    /// v_ξ for positions `xi1`, velocities `xi2` and integrals `integral` of the positions
    /// (slices of length P − 1) into `out`. Allocates nothing.
    pub fn control(&self, xi1: &[f64], xi2: &[f64], integral: &[f64], out: &mut [f64]) {
        for j in 0..self.kp.len() {
            out[j] = -self.kp[j] * xi1[j] - self.kd[j] * xi2[j] - self.ki[j] * integral[j];
        }
        if let Some((k1, mu)) = &self.robust {
            let norm = xi1.iter().chain(xi2.iter()).map(|x| x * x).sum::<f64>().sqrt();
            // ‖ξ‖ ≥ μ: K1 ξ/‖ξ‖; inside: K2‖ξ‖ξ = K1 ξ ‖ξ‖/μ² (continuous at μ, E5).
            let scale = if norm >= *mu { 1.0 / norm } else { norm / (mu * mu) };
            for j in 0..k1.len() {
                out[j] += scale * (k1[j][0] * xi1[j] + k1[j][1] * xi2[j]);
            }
        }
    }
}

/// A speed reference along the path, η2_ref = v(η1): a planned profile (the fastest
/// within the robot's limits, `crate::planning`) read at the arclength η1. `speed_at(s)`
/// gives (v(s), dv/ds); a closed path's profile takes s modulo its length, an open one's
/// holds its end values beyond its ends. Must not allocate (it runs in the control step).
pub trait SpeedAlongPath: Send + Sync {
    /// (v(s), dv/ds) at arclength `s` (m/s, 1/s).
    fn speed_at(&self, s: f64) -> (f64, f64);
}

/// A shared [`SpeedAlongPath`], as the controller settings hold it (equal when it is the
/// same profile).
#[derive(Clone)]
pub struct AlongPath(pub std::sync::Arc<dyn SpeedAlongPath>);

impl std::fmt::Debug for AlongPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("AlongPath(..)")
    }
}

impl PartialEq for AlongPath {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl SpeedProfile {
    /// The speed it rises to (m/s).
    pub fn final_speed(&self) -> f64 {
        match *self {
            SpeedProfile::Constant { speed } | SpeedProfile::SmoothStart { speed, .. } => speed,
        }
    }
}

/// State of the tangential loop: the PI integrator and the previous sample time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TangentialState {
    /// ∫(η2_ref − η2) dt by the first-order rule.
    pub integral: f64,
    /// Time of the previous step (None before the first).
    pub previous_time: Option<f64>,
}

impl TangentialLaw {
    /// (η2_ref, dη2_ref/dt) of the speed PI at time t and (η1, η2), or None for the PD.
    ///
    /// Without a profile along the path η2_ref = s·r(t), the time profile scaled by the
    /// speed scale s. With one, the time profile only shapes the start: η2_ref =
    /// s·ρ(t)·v(η1) with ρ = r/r_final rising from 0 to 1, and dη2_ref/dt =
    /// s·(ρ̇ v + ρ v'(η1) η̇1) with η̇1 = η2 — the derivative along the closed loop, so that
    /// on an exact model the speed error e = η2_ref − η2 still obeys ë + k_p ė + k_i e = 0
    /// (3.17): the tangential response stays exactly linear.
    pub fn speed_reference(
        &self,
        t: f64,
        eta1: f64,
        eta2: f64,
        along: Option<&dyn SpeedAlongPath>,
        scale: f64,
    ) -> Option<(f64, f64)> {
        let TangentialLaw::SpeedPi { reference, .. } = *self else {
            return None;
        };
        let (r, r_dot) = reference.at(t);
        Some(match along {
            None => (scale * r, scale * r_dot),
            Some(profile) => {
                let speed = reference.final_speed();
                let (rho, rho_dot) = (r / speed, r_dot / speed);
                let (v, dv) = profile.speed_at(eta1);
                (scale * rho * v, scale * (rho_dot * v + rho * dv * eta2))
            }
        })
    }

    /// v_η at time t for (η1, η2) with the PI integral given (a pure function, for
    /// continuous-time evaluation where the integral is a state of the integrator).
    /// `length` is the path length of a closed path (position errors modulo it).
    ///
    /// `scale` multiplies the speed reference and its feed-forward (1: as designed; below
    /// 1 near a singular configuration, [`super::slowdown`]); the PD ignores it. `along`
    /// is the speed profile along the path, if any ([`Self::speed_reference`]).
    #[allow(clippy::too_many_arguments)]
    pub fn control_with(
        &self,
        t: f64,
        eta1: f64,
        eta2: f64,
        integral: f64,
        length: Option<f64>,
        scale: f64,
        along: Option<&dyn SpeedAlongPath>,
    ) -> f64 {
        let reference = self.speed_reference(t, eta1, eta2, along, scale);
        self.output(reference, t, eta1, eta2, integral, length)
    }

    /// v_η from the speed PI's (η2_ref, dη2_ref/dt) as [`Self::speed_reference`] gave it
    /// (evaluated once per step: it reads the profile along the path), or the PD's.
    fn output(
        &self,
        reference: Option<(f64, f64)>,
        t: f64,
        eta1: f64,
        eta2: f64,
        integral: f64,
        length: Option<f64>,
    ) -> f64 {
        match *self {
            TangentialLaw::SpeedPi { kp, ki, .. } => {
                let (reference, feed_forward) = reference.unwrap_or_default();
                feed_forward + kp * (reference - eta2) + ki * integral
            }
            TangentialLaw::PositionPd { kp, kd, reference } => {
                let (r1, r2, r3) = reference.at(t);
                let mut e1 = r1 - eta1;
                if let Some(l) = length {
                    e1 = (e1 + 0.5 * l).rem_euclid(l) - 0.5 * l;
                }
                r3 + kp * e1 + kd * (r2 - eta2)
            }
        }
    }

    /// The integrand of the PI integral at (t, η1, η2): η2_ref − η2 (zero for the PD).
    pub fn integrand(
        &self,
        t: f64,
        eta1: f64,
        eta2: f64,
        scale: f64,
        along: Option<&dyn SpeedAlongPath>,
    ) -> f64 {
        self.speed_reference(t, eta1, eta2, along, scale)
            .map_or(0.0, |(reference, _)| reference - eta2)
    }

    /// v_η at time t, updating the integrator by the first-order (backward-rectangle)
    /// rule over the elapsed period, as the thesis discretizes (3.17) (§4.3.3).
    #[allow(clippy::too_many_arguments)]
    pub fn control(
        &self,
        state: &mut TangentialState,
        t: f64,
        eta1: f64,
        eta2: f64,
        length: Option<f64>,
        scale: f64,
        along: Option<&dyn SpeedAlongPath>,
    ) -> f64 {
        let reference = self.speed_reference(t, eta1, eta2, along, scale);
        if let (Some(t0), Some((r, _))) = (state.previous_time, reference) {
            state.integral += (r - eta2) * (t - t0);
        }
        state.previous_time = Some(t);
        self.output(reference, t, eta1, eta2, state.integral, length)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn with_pole_places_a_double_root_without_integral_and_keeps_the_robust_term() {
        let a = 12.0;
        let pd = TransversalLaw::Pd {
            kp: vec![1.0, 2.0],
            kd: vec![3.0, 4.0],
        }
        .with_pole(a);
        let TransversalLaw::Pd { kp, kd } = pd else {
            panic!("PD law expected");
        };
        for j in 0..2 {
            // p(s) = s² + k_d s + k_p and p' vanish at s = −a.
            let s = -a;
            assert!((s * s + kd[j] * s + kp[j]).abs() < 1e-12 && (2.0 * s + kd[j]).abs() < 1e-12);
        }
        let robust = TransversalLaw::robust_triple_pole(2, 20.0, 1.0, 0.01).with_pole(a);
        let TransversalLaw::Robust {
            kp, kd, ki, rho, mu, ..
        } = robust
        else {
            panic!("robust law expected");
        };
        assert_eq!(
            (kp[1], kd[1], ki[1], rho, mu),
            (3.0 * a * a, 3.0 * a, a * a * a, 1.0, 0.01)
        );
    }

    #[test]
    fn the_triple_pole_gains_place_every_root_at_minus_a() {
        let a = 8.0;
        let TransversalLaw::Robust { kp, kd, ki, .. } = TransversalLaw::robust_triple_pole(2, a, 1.0, 0.01)
        else {
            panic!("robust law expected");
        };
        // p(s) = s³ + k_d s² + k_p s + k_i and its first two derivatives vanish at s = −a.
        let s = -a;
        let (p, dp, ddp) = (
            s * s * s + kd[0] * s * s + kp[0] * s + ki[0],
            3.0 * s * s + 2.0 * kd[0] * s + kp[0],
            6.0 * s + 2.0 * kd[0],
        );
        assert!(
            p.abs() < 1e-9 && dp.abs() < 1e-9 && ddp.abs() < 1e-9,
            "{p} {dp} {ddp}"
        );
        assert_eq!((kp.len(), kd.len(), ki.len()), (2, 2, 2));
    }

    #[test]
    fn the_double_pole_speed_gains_place_both_roots_at_minus_a() {
        let a = 10.0;
        let law = TangentialLaw::speed_pi_double_pole(a, SpeedProfile::Constant { speed: 0.1 });
        let TangentialLaw::SpeedPi { kp, ki, .. } = law else {
            panic!("speed PI expected");
        };
        // p(s) = s² + k_p s + k_i and p′(s) vanish at s = −a.
        let s = -a;
        let (p, dp) = (s * s + kp * s + ki, 2.0 * s + kp);
        assert!(p.abs() < 1e-12 && dp.abs() < 1e-12, "{p} {dp}");
        assert!(law.validate().is_ok());
    }

    /// (A+BK)ᵀP + P(A+BK) + Q for one axis, A + BK = [[0, 1], [−k_p, −k_d]].
    fn residual(kp: f64, kd: f64, q: [f64; 2]) -> [[f64; 2]; 2] {
        let p = lyapunov(kp, kd, q);
        let a = [[0.0, 1.0], [-kp, -kd]];
        let mut r = [[q[0], 0.0], [0.0, q[1]]];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                for k in 0..2 {
                    *x += a[k][i] * p[k][j] + p[i][k] * a[k][j];
                }
            }
        }
        r
    }

    fn shaped(q: Vec<[f64; 2]>, k1: Vec<[f64; 2]>) -> TransversalLaw {
        TransversalLaw::Robust {
            kp: vec![400.0, 1.0],
            kd: vec![40.0, 100.0],
            rho: 20.0,
            mu: 0.01,
            k0: Vec::new(),
            ki: Vec::new(),
            q,
            k1,
            integral_window: None,
        }
    }

    #[test]
    fn the_integral_advances_only_inside_its_window() {
        let mut law = shaped(Vec::new(), Vec::new());
        assert!(law.build(2).expect("gains").integrates(1e3), "no window: always");
        if let TransversalLaw::Robust { integral_window, .. } = &mut law {
            *integral_window = Some(0.005);
        }
        let g = law.build(2).expect("gains");
        assert!(g.integrates(0.004) && g.integrates(-0.004));
        assert!(!g.integrates(0.006) && !g.integrates(-0.006));
        for bad in [0.0, -1.0, f64::NAN] {
            if let TransversalLaw::Robust { integral_window, .. } = &mut law {
                *integral_window = Some(bad);
            }
            let err = law.build(2).expect_err("a window must be > 0");
            assert!(err.to_string().contains("integral_window"), "{err}");
        }
    }

    #[test]
    fn lyapunov_solves_the_equation_for_diagonal_q() {
        for &(kp, kd) in &[
            (1.0, 100.0),
            (400.0, 40.0),
            (16.0, 8.0),
            (0.3, 2.5),
            (1600.0, 80.0),
        ] {
            for &q in &[[1.0, 1.0], [4000.0, 1.0], [1.0, 50.0], [0.01, 0.2], [7.5, 3.25]] {
                let r = residual(kp, kd, q);
                for x in r.iter().flatten() {
                    assert!(x.abs() <= 1e-12, "k = ({kp}, {kd}), q = {q:?}: residual {r:?}");
                }
                let p = lyapunov(kp, kd, q);
                assert!(
                    p[0][0] > 0.0 && p[0][0] * p[1][1] - p[0][1] * p[1][0] > 0.0,
                    "P is positive definite: {p:?}"
                );
            }
        }
    }

    #[test]
    fn identity_weight_is_the_robust_law() {
        let robust = shaped(Vec::new(), Vec::new()).build(2).unwrap();
        assert_eq!(shaped(vec![[1.0, 1.0]; 2], Vec::new()).build(2).unwrap(), robust);
        // The closed form of Q = I: K1 ∝ −(1/(2k_p), (1/k_p + 1)/(2k_d)), of norm ρ.
        let (k1, _) = robust.robust.as_ref().unwrap();
        let (p12, p22): (f64, f64) = (0.5 / 400.0, (1.0 / 400.0 + 1.0) / 80.0);
        let n = p12.hypot(p22);
        assert!((k1[0][0] + 20.0 * p12 / n).abs() < 1e-12 && (k1[0][1] + 20.0 * p22 / n).abs() < 1e-12);
    }

    #[test]
    fn weight_turns_the_direction_and_k1_is_scaled_by_rho() {
        let g = shaped(vec![[4000.0, 1.0], [1.0, 1.0]], Vec::new())
            .build(2)
            .unwrap();
        let (k1, _) = g.robust.as_ref().unwrap();
        // p12/p22 = q_pos k_d/(q_pos + q_vel k_p) = 4000·40/4400.
        assert!(
            (k1[0][0] / k1[0][1] - 4000.0 * 40.0 / 4400.0).abs() < 1e-9,
            "{k1:?}"
        );
        assert!((k1[0][0].hypot(k1[0][1]) - 20.0).abs() < 1e-12);
        let g = shaped(Vec::new(), vec![[3.0, 0.5], [0.0, 2.0]]).build(2).unwrap();
        assert_eq!(g.robust.as_ref().unwrap().0, vec![[-60.0, -10.0], [-0.0, -40.0]]);
    }

    #[test]
    fn bad_direction_settings_are_refused() {
        let err = |law: TransversalLaw| law.build(2).expect_err("refused").to_string();
        for q in [[0.0, 1.0], [1.0, -1.0], [f64::NAN, 1.0], [1.0, f64::INFINITY]] {
            let e = err(shaped(vec![[1.0, 1.0], q], Vec::new()));
            assert!(e.contains("transversal.q") && e.contains("ξ^2"), "{e}");
        }
        let e = err(shaped(vec![[1.0, 1.0]], Vec::new()));
        assert!(e.contains("transversal.q") && e.contains("expected 2"), "{e}");
        let e = err(shaped(Vec::new(), vec![[1.0, 1.0]; 3]));
        assert!(e.contains("transversal.k1") && e.contains("expected 2"), "{e}");
        let e = err(shaped(Vec::new(), vec![[1.0, 1.0], [f64::NAN, 0.0]]));
        assert!(e.contains("transversal.k1") && e.contains("finite"), "{e}");
        let e = err(shaped(vec![[1.0, 1.0]; 2], vec![[1.0, 1.0]; 2]));
        assert!(e.contains("at most one"), "{e}");
    }

    #[test]
    fn serde_defaults_keep_the_robust_law() {
        #[derive(Deserialize)]
        struct S {
            transversal: TransversalLaw,
        }
        let robust: S = toml::from_str(
            "[transversal]\nlaw = \"robust\"\nkp = [400.0]\nkd = [40.0]\nrho = 20.0\nmu = 0.01\n",
        )
        .unwrap();
        let explicit = TransversalLaw::Robust {
            kp: vec![400.0],
            kd: vec![40.0],
            rho: 20.0,
            mu: 0.01,
            k0: Vec::new(),
            ki: Vec::new(),
            q: vec![[1.0, 1.0]],
            k1: Vec::new(),
            integral_window: None,
        };
        assert_eq!(robust.transversal.build(1).unwrap(), explicit.build(1).unwrap());
        let weighted: S = toml::from_str(
            "[transversal]\nlaw = \"robust\"\nkp = [400.0]\nkd = [40.0]\nrho = 20.0\nmu = 0.01\n\
             q = [[4000.0, 1.0]]\n",
        )
        .unwrap();
        assert!(matches!(weighted.transversal, TransversalLaw::Robust { ref q, .. } if q.len() == 1));
    }
}
